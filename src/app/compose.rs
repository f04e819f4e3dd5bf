//! Compositing onto egui's target with our own two cheap pipelines, drawn in
//! egui's render pass through paint callbacks: the 3D view's texture copied
//! 1:1 into the view's rectangle, the panels' cached pixels copied in
//! place ([`super::panel_cache`]), and a flat fill of the whole window behind
//! the (transparent) panels.
//!
//! Why: egui draws every pixel of an image or a panel background with its
//! general shader (texture sample, vertex colour, dithering, blending). On a
//! software rasteriser (llvmpipe, lavapipe), which is all that CI and many
//! laptops without a working GPU driver have, that costs about as much per
//! pixel as drawing the scene: measured on the 2-core host, an egui window
//! whose only content is one filled 900 x 500 rectangle takes 60 ms a frame,
//! against 10 ms without it. The copy and the fill here are a few
//! instructions per pixel; the copy does not blend, and the fill's blend
//! only puts its constant colour in place (so each fill needs no buffer).
//! On a software adapter the widgets also get square corners
//! ([`square_corners`]), which saves about a seventh of a frame.

use eframe::egui;
use eframe::egui_wgpu::{self, CallbackResources, CallbackTrait, RenderState, wgpu};

/// The compose pipelines' WGSL.
pub const COMPOSE_WGSL: &str = include_str!("../../shaders/compose.wgsl");

/// Pipelines and bindings, kept in egui's callback resources.
struct Compositor {
    copy: wgpu::RenderPipeline,
    /// Copies a texture of the target's size and format in place (the panel cache).
    copy_as_is: wgpu::RenderPipeline,
    fill: wgpu::RenderPipeline,
    copy_layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    /// The view texture's bind group, set whenever the texture is (re)allocated.
    view: Option<wgpu::BindGroup>,
    /// The panel caches' bind groups, by slot ([`super::panel_cache`]).
    panels: [Option<wgpu::BindGroup>; PANEL_SLOTS],
    /// The target encodes sRGB on store: colours are written linear.
    srgb_target: bool,
}

/// Square corners for every widget and window, for a software rasteriser:
/// egui draws a rounded corner as a fan of thin triangles with an
/// anti-aliasing fringe, and on llvmpipe each small triangle costs about as
/// much as a large one. Measured under Xvfb at 1280x720 while planning:
/// 50.0-51.7 ms a frame with rounded corners, 43.6-43.9 ms with square ones.
pub fn square_corners(ctx: &egui::Context) {
    ctx.all_styles_mut(|style| {
        let w = &mut style.visuals.widgets;
        for v in [
            &mut w.noninteractive,
            &mut w.inactive,
            &mut w.hovered,
            &mut w.active,
            &mut w.open,
        ] {
            v.corner_radius = egui::CornerRadius::ZERO;
        }
        style.visuals.window_corner_radius = egui::CornerRadius::ZERO;
        style.visuals.menu_corner_radius = egui::CornerRadius::ZERO;
    });
}

/// Builds the pipelines for eframe's target and keeps them in its renderer.
pub fn install(rs: &RenderState) {
    let device = &rs.device;
    let srgb_target = rs.target_format.is_srgb();
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("compose.wgsl"),
        source: wgpu::ShaderSource::Wgsl(COMPOSE_WGSL.into()),
    });
    let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty,
        count: None,
    };
    let copy_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("view copy"),
        entries: &[
            entry(
                0,
                wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: true },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
            ),
            entry(1, wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering)),
        ],
    });
    let pipeline = |label: &str, layout: Option<&wgpu::BindGroupLayout>, fragment: &str, blend| {
        let layouts: Vec<Option<&wgpu::BindGroupLayout>> = layout.into_iter().map(Some).collect();
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &layouts,
            immediate_size: 0,
        });
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some(fragment),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: rs.target_format,
                    blend,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    let copy_entry = if srgb_target { "fs_copy_decode" } else { "fs_copy" };
    let copy = pipeline("view copy", Some(&copy_layout), copy_entry, None);
    // The panel cache has the target's format and size: each pixel is loaded
    // from its own position (loading decodes what storing re-encodes).
    let copy_as_is = pipeline("panel copy", Some(&copy_layout), "fs_copy_pixel", None);
    // colour = 1 x constant + 0 x destination: the blend constant, written as is.
    let constant = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::Constant,
        dst_factor: wgpu::BlendFactor::Zero,
        operation: wgpu::BlendOperation::Add,
    };
    let fill = pipeline(
        "background fill",
        None,
        "fs_fill",
        Some(wgpu::BlendState {
            color: constant,
            alpha: constant,
        }),
    );
    // The texture is drawn at the view's physical size: nearest is a 1:1 copy.
    let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("view copy"),
        ..Default::default()
    });
    rs.renderer.write().callback_resources.insert(Compositor {
        copy,
        copy_as_is,
        fill,
        copy_layout,
        sampler,
        view: None,
        panels: Default::default(),
        srgb_target,
    });
}

/// Points the view copy at `texture` (call whenever it is reallocated).
pub fn set_view_texture(rs: &RenderState, texture: &wgpu::TextureView) {
    set_texture(rs, texture, |c| &mut c.view);
}

/// Panel caches the compositor can copy from (the side and the bottom panel).
pub const PANEL_SLOTS: usize = 2;

/// Points panel copy `slot` (below [`PANEL_SLOTS`]) at `texture`, which has
/// the target's format and size.
pub fn set_panel_texture(rs: &RenderState, slot: usize, texture: &wgpu::TextureView) {
    set_texture(rs, texture, |c| &mut c.panels[slot]);
}

fn set_texture(
    rs: &RenderState,
    texture: &wgpu::TextureView,
    slot: impl Fn(&mut Compositor) -> &mut Option<wgpu::BindGroup>,
) {
    let mut renderer = rs.renderer.write();
    if let Some(c) = renderer.callback_resources.get_mut::<Compositor>() {
        let group = rs.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("texture copy"),
            layout: &c.copy_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(texture),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&c.sampler),
                },
            ],
        });
        *slot(c) = Some(group);
    }
}

/// The view texture copied into `rect` (which must match its size in physical pixels).
pub fn view_copy(rect: egui::Rect) -> egui::Shape {
    egui::Shape::Callback(egui_wgpu::Callback::new_paint_callback(rect, TextureCopy::View))
}

/// Panel cache `slot`'s pixels inside `rect` copied in place.
pub fn panel_copy(rect: egui::Rect, slot: usize) -> egui::Shape {
    egui::Shape::Callback(egui_wgpu::Callback::new_paint_callback(rect, TextureCopy::Panel(slot)))
}

/// The panels' fill colour as the target stores it (encoded for non-sRGB targets, linear for sRGB ones).
pub fn target_color(rs: &RenderState, color: egui::Color32) -> wgpu::Color {
    encoded(color, rs.target_format.is_srgb())
}

fn encoded(color: egui::Color32, srgb_target: bool) -> wgpu::Color {
    let [r, g, b, a] = if srgb_target {
        egui::Rgba::from(color).to_array()
    } else {
        color.to_normalized_gamma_f32()
    };
    let f = f64::from;
    wgpu::Color {
        r: f(r),
        g: f(g),
        b: f(b),
        a: f(a),
    }
}

/// `rect` filled with `color`, without egui's shader. Each colour's
/// callback is made once and shared: egui compares callbacks by pointer, and
/// the panel caches need the same fill to compare equal from frame to frame.
pub fn background_fill(rect: egui::Rect, color: egui::Color32) -> egui::Shape {
    type Shared = std::sync::Arc<dyn std::any::Any + Send + Sync>;
    // A few colours at most (the panel fill and the plots' background).
    static FILLS: std::sync::Mutex<Vec<(egui::Color32, Shared)>> = std::sync::Mutex::new(Vec::new());
    let mut fills = FILLS.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    let callback = match fills.iter().find(|(c, _)| *c == color) {
        Some((_, shared)) => shared.clone(),
        None => {
            let shared = egui_wgpu::Callback::new_paint_callback(rect, BackgroundFill(color)).callback;
            if fills.len() < 16 {
                fills.push((color, shared.clone()));
            }
            shared
        }
    };
    egui::Shape::Callback(egui::epaint::PaintCallback { rect, callback })
}

/// Which texture a copy draws.
enum TextureCopy {
    View,
    Panel(usize),
}

impl CallbackTrait for TextureCopy {
    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &CallbackResources,
    ) {
        let Some(c) = resources.get::<Compositor>() else {
            return;
        };
        let (pipeline, group) = match self {
            Self::View => (&c.copy, &c.view),
            Self::Panel(slot) => match c.panels.get(*slot) {
                Some(group) => (&c.copy_as_is, group),
                None => return,
            },
        };
        if let Some(group) = group {
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, group, &[]);
            pass.draw(0..3, 0..1);
        }
    }
}

struct BackgroundFill(egui::Color32);

impl CallbackTrait for BackgroundFill {
    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &CallbackResources,
    ) {
        if let Some(c) = resources.get::<Compositor>() {
            pass.set_pipeline(&c.fill);
            pass.set_blend_constant(encoded(self.0, c.srgb_target));
            pass.draw(0..3, 0..1);
        }
    }
}
