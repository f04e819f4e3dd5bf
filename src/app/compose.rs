//! Compositing onto egui's target with our own two cheap pipelines, drawn in
//! egui's render pass through paint callbacks: the 3D view's texture copied
//! 1:1 into the view's rectangle, and a flat fill of the whole window behind
//! the (transparent) panels.
//!
//! Why: egui draws every pixel of an image or a panel background with its
//! general shader (texture sample, vertex colour, dithering, blending). On a
//! software rasteriser (llvmpipe, lavapipe), which is all that CI and many
//! laptops without a working GPU driver have, that costs about as much per
//! pixel as drawing the scene: measured on the 2-core host, an egui window
//! whose only content is one filled 900 x 500 rectangle takes 60 ms a frame,
//! against 10 ms without it. The copy and the fill here are a few
//! instructions per pixel with no blending.

use eframe::egui;
use eframe::egui_wgpu::{self, CallbackResources, CallbackTrait, RenderState, wgpu};

/// The compose pipelines' WGSL.
pub const COMPOSE_WGSL: &str = include_str!("../../shaders/compose.wgsl");

/// Pipelines and bindings, kept in egui's callback resources.
struct Compositor {
    copy: wgpu::RenderPipeline,
    fill: wgpu::RenderPipeline,
    copy_layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    fill_buffer: wgpu::Buffer,
    fill_bind_group: wgpu::BindGroup,
    /// The view texture's bind group, set whenever the texture is (re)allocated.
    view: Option<wgpu::BindGroup>,
    /// The target encodes sRGB on store: colours are written linear.
    srgb_target: bool,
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
    let fill_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("background fill"),
        entries: &[entry(
            2,
            wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
        )],
    });
    let pipeline = |label: &str, layout: &wgpu::BindGroupLayout, fragment: &str| {
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &[Some(layout)],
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
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    let copy_entry = if srgb_target { "fs_copy_decode" } else { "fs_copy" };
    let copy = pipeline("view copy", &copy_layout, copy_entry);
    let fill = pipeline("background fill", &fill_layout, "fs_fill");
    let fill_buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("background fill"),
        size: 16,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let fill_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("background fill"),
        layout: &fill_layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 2,
            resource: fill_buffer.as_entire_binding(),
        }],
    });
    // The texture is drawn at the view's physical size: nearest is a 1:1 copy.
    let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("view copy"),
        ..Default::default()
    });
    rs.renderer.write().callback_resources.insert(Compositor {
        copy,
        fill,
        copy_layout,
        sampler,
        fill_buffer,
        fill_bind_group,
        view: None,
        srgb_target,
    });
}

/// Points the view copy at `texture` (call whenever it is reallocated).
pub fn set_view_texture(rs: &RenderState, texture: &wgpu::TextureView) {
    let mut renderer = rs.renderer.write();
    if let Some(c) = renderer.callback_resources.get_mut::<Compositor>() {
        c.view = Some(rs.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("view copy"),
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
        }));
    }
}

/// The view texture copied into `rect` (which must match its size in physical pixels).
pub fn view_copy(rect: egui::Rect) -> egui::Shape {
    egui::Shape::Callback(egui_wgpu::Callback::new_paint_callback(rect, ViewCopy))
}

/// `rect` filled with `color`, without egui's shader.
pub fn background_fill(rect: egui::Rect, color: egui::Color32) -> egui::Shape {
    egui::Shape::Callback(egui_wgpu::Callback::new_paint_callback(rect, BackgroundFill(color)))
}

struct ViewCopy;

impl CallbackTrait for ViewCopy {
    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &CallbackResources,
    ) {
        if let Some(c) = resources.get::<Compositor>()
            && let Some(view) = &c.view
        {
            pass.set_pipeline(&c.copy);
            pass.set_bind_group(0, view, &[]);
            pass.draw(0..3, 0..1);
        }
    }
}

struct BackgroundFill(egui::Color32);

impl CallbackTrait for BackgroundFill {
    fn prepare(
        &self,
        _device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        resources: &mut CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        if let Some(c) = resources.get::<Compositor>() {
            let color = if c.srgb_target {
                egui::Rgba::from(self.0).to_array()
            } else {
                self.0.to_normalized_gamma_f32()
            };
            queue.write_buffer(&c.fill_buffer, 0, bytemuck::cast_slice(&color));
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &CallbackResources,
    ) {
        if let Some(c) = resources.get::<Compositor>() {
            pass.set_pipeline(&c.fill);
            pass.set_bind_group(0, &c.fill_bind_group, &[]);
            pass.draw(0..3, 0..1);
        }
    }
}
