//! The scene renderer: long-lived pipelines and buffers that draw a
//! [`DrawData`] into a render pass the caller owns.
//!
//! [`SceneRenderer::prepare`] uploads one frame's instances and camera;
//! [`SceneRenderer::paint`] records the draws: opaque spheres,
//! the terrain, opaque lines, translucent lines, the translucent walls of
//! shapes, then translucent spheres back to front. The same two calls serve an off-screen
//! target, a window surface and an egui paint callback.

use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use super::buffer::GrowableBuffer as InstanceBuffer;
use super::mesh::{SPHERE_LEVELS, icosphere, level_runs, sphere_level};
use super::meshes::MeshRenderer;
use crate::scene::glyphs::label_segments;
use crate::scene::palette::linear_to_srgb;
use crate::scene::{DrawData, LineSegment, OrbitCamera, SphereInstance};

/// Depth format of every pass that uses this renderer.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct CameraUniform {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    light_dir: [f32; 4],
    viewport: [f32; 4],
    fog: [f32; 4],
    background: [f32; 4],
}

/// Pipelines, the sphere mesh and per-frame buffers.
pub struct SceneRenderer {
    sphere_opaque: wgpu::RenderPipeline,
    sphere_translucent: wgpu::RenderPipeline,
    lines: wgpu::RenderPipeline,
    lines_translucent: wgpu::RenderPipeline,
    labels: wgpu::RenderPipeline,
    mesh_vertices: wgpu::Buffer,
    mesh_indices: wgpu::Buffer,
    /// Index ranges of the icosphere levels in `mesh_indices`, coarse to fine.
    mesh_lods: [std::ops::Range<u32>; SPHERE_LEVELS.len()],
    /// Instance runs of one level each: opaque spheres grouped by level,
    /// translucent ones in their back-to-front order.
    opaque_runs: Vec<(usize, std::ops::Range<u32>)>,
    translucent_runs: Vec<(usize, std::ops::Range<u32>)>,
    camera_buffer: wgpu::Buffer,
    camera_bind_group: wgpu::BindGroup,
    opaque: InstanceBuffer,
    translucent: InstanceBuffer,
    segments: InstanceBuffer,
    faint_segments: InstanceBuffer,
    label_segments: InstanceBuffer,
    meshes: MeshRenderer,
    background: wgpu::Color,
    encode_srgb: bool,
}

const VERTEX: wgpu::BufferUsages = wgpu::BufferUsages::VERTEX;

/// The shared WGSL prelude: the camera uniform and the sRGB encode.
pub const PRELUDE_WGSL: &str = include_str!("../../shaders/prelude.wgsl");
/// The sphere pipeline's WGSL, the prelude included.
pub const SPHERE_WGSL: &str = concat!(
    include_str!("../../shaders/prelude.wgsl"),
    "\n",
    include_str!("../../shaders/sphere.wgsl")
);
/// The line pipeline's WGSL, the prelude included.
pub const LINE_WGSL: &str = concat!(
    include_str!("../../shaders/prelude.wgsl"),
    "\n",
    include_str!("../../shaders/line.wgsl")
);

impl SceneRenderer {
    /// Builds the pipelines for colour targets of `color_format` with `sample_count` samples.
    pub fn new(device: &wgpu::Device, color_format: wgpu::TextureFormat, sample_count: u32) -> Self {
        let camera_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("camera"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let camera_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("camera"),
            size: std::mem::size_of::<CameraUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let camera_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("camera"),
            layout: &camera_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: camera_buffer.as_entire_binding(),
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene"),
            bind_group_layouts: &[Some(&camera_layout)],
            immediate_size: 0,
        });
        let sphere_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("sphere.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SPHERE_WGSL.into()),
        });
        let line_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("line.wgsl"),
            source: wgpu::ShaderSource::Wgsl(LINE_WGSL.into()),
        });
        let blend = Some(wgpu::BlendState::ALPHA_BLENDING);
        let multisample = wgpu::MultisampleState {
            count: sample_count,
            mask: !0,
            alpha_to_coverage_enabled: false,
        };
        let sphere_vertex_layouts = [
            Some(wgpu::VertexBufferLayout {
                array_stride: 12,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3],
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<SphereInstance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &wgpu::vertex_attr_array![1 => Float32x4, 2 => Float32x4],
            }),
        ];
        let sphere_pipeline = |label: &str, depth_write: bool, cull: Option<wgpu::Face>| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &sphere_module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &sphere_vertex_layouts,
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: cull,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(depth_write),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample,
                fragment: Some(wgpu::FragmentState {
                    module: &sphere_module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: color_format,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        // The icosphere is wound clockwise seen from outside in this frame, so front faces are Cw.
        let sphere_opaque = sphere_pipeline("spheres (opaque)", true, Some(wgpu::Face::Back));
        let sphere_translucent = sphere_pipeline("spheres (translucent)", false, Some(wgpu::Face::Back));
        let line_pipeline = |label: &str, depth_write: bool, depth_compare: wgpu::CompareFunction| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &line_module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<LineSegment>() as u64,
                    step_mode: wgpu::VertexStepMode::Instance,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4, 3 => Float32x4],
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(depth_write),
                depth_compare: Some(depth_compare),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: &line_module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: color_format,
                    blend,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
        };
        let lines = line_pipeline("lines (opaque)", true, wgpu::CompareFunction::LessEqual);
        let lines_translucent = line_pipeline("lines (translucent)", false, wgpu::CompareFunction::LessEqual);
        // Labels are drawn last and on top, so a number behind a translucent obstacle stays readable.
        let labels = line_pipeline("labels (on top)", false, wgpu::CompareFunction::Always);
        // Every level in one vertex and one index buffer; indices are offset
        // to their level's vertices (no base vertex: WebGL2 lacks it).
        let (mut verts, mut indices) = (Vec::new(), Vec::new());
        let mesh_lods = SPHERE_LEVELS.map(|level| {
            let (v, i) = icosphere(level);
            let (first_vertex, first_index) = (verts.len() as u32, indices.len() as u32);
            verts.extend(v);
            indices.extend(i.iter().map(|k| k + first_vertex));
            first_index..indices.len() as u32
        });
        let mesh_vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("icosphere vertices"),
            contents: bytemuck::cast_slice(&verts),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let mesh_indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("icosphere indices"),
            contents: bytemuck::cast_slice(&indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        Self {
            sphere_opaque,
            sphere_translucent,
            lines,
            lines_translucent,
            labels,
            mesh_vertices,
            mesh_indices,
            mesh_lods,
            opaque_runs: Vec::new(),
            translucent_runs: Vec::new(),
            camera_buffer,
            camera_bind_group,
            opaque: InstanceBuffer::new(device, "opaque spheres", VERTEX),
            translucent: InstanceBuffer::new(device, "translucent spheres", VERTEX),
            segments: InstanceBuffer::new(device, "line segments", VERTEX),
            faint_segments: InstanceBuffer::new(device, "translucent line segments", VERTEX),
            label_segments: InstanceBuffer::new(device, "label segments", VERTEX),
            meshes: MeshRenderer::new(device, &layout, color_format, multisample),
            background: wgpu::Color::WHITE,
            // Shaders work in linear colour; a non-sRGB target gets the sRGB encoding from the shader.
            encode_srgb: !color_format.is_srgb(),
        }
    }

    /// Triangles of the terrain the last prepared frame draws (its level of detail).
    pub fn terrain_triangles(&self) -> u32 {
        self.meshes.terrain_triangles()
    }

    /// The colour to clear with for the last prepared frame.
    pub fn clear_color(&self) -> wgpu::Color {
        self.background
    }

    /// Uploads one frame: camera for a `width` x `height` viewport, and the draw lists.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        draw: &DrawData,
        camera: &OrbitCamera,
        width: u32,
        height: u32,
    ) {
        let (w, h) = (width.max(1) as f32, height.max(1) as f32);
        let eye = camera.eye_m();
        let light = glam::Vec3::new(-0.35, -0.55, 0.75).normalize();
        let bg = draw.background;
        let uniform = CameraUniform {
            view_proj: camera.view_proj(w / h).to_cols_array_2d(),
            eye: eye.extend(1.0).to_array(),
            light_dir: light.extend(0.0).to_array(),
            viewport: [w, h, draw.contour_m, 0.0],
            fog: [
                camera.distance_m * 0.6,
                camera.distance_m * 1.6,
                0.35,
                if self.encode_srgb { 1.0 } else { 0.0 },
            ],
            background: bg,
        };
        queue.write_buffer(&self.camera_buffer, 0, bytemuck::bytes_of(&uniform));
        let height_px = height.max(1);
        let level = |s: &SphereInstance| {
            sphere_level(camera.projected_radius_px(glam::Vec3::from(s.center_m), s.radius_m, height_px))
        };
        let mut opaque = draw.opaque_spheres.clone();
        opaque.sort_by_key(level);
        self.opaque_runs = level_runs(&opaque, level);
        self.opaque.upload(device, queue, &opaque);
        let (right, up) = camera.basis();
        self.segments.upload(device, queue, &draw.lines);
        let labels: Vec<LineSegment> = draw
            .labels
            .iter()
            .flat_map(|label| label_segments(label, right, up))
            .collect();
        self.label_segments.upload(device, queue, &labels);
        self.faint_segments.upload(device, queue, &draw.translucent_lines);
        let translucent = draw.translucent_back_to_front(eye);
        self.translucent_runs = level_runs(&translucent, level);
        self.translucent.upload(device, queue, &translucent);
        // The terrain's tiles in view, each at its level of detail.
        self.meshes.prepare(device, queue, draw, camera, (width, height));
        // The clear colour is stored as given: encode it for a non-sRGB target.
        let enc = |c: f32| f64::from(if self.encode_srgb { linear_to_srgb(c) } else { c });
        self.background = wgpu::Color {
            r: enc(bg[0]),
            g: enc(bg[1]),
            b: enc(bg[2]),
            a: f64::from(bg[3]),
        };
    }

    /// Records the prepared frame into `pass` (which must use [`DEPTH_FORMAT`]
    /// and the colour format and sample count given to [`SceneRenderer::new`]).
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_bind_group(0, &self.camera_bind_group, &[]);
        pass.set_vertex_buffer(0, self.mesh_vertices.slice(..));
        pass.set_index_buffer(self.mesh_indices.slice(..), wgpu::IndexFormat::Uint32);
        if self.opaque.count > 0 {
            pass.set_pipeline(&self.sphere_opaque);
            pass.set_vertex_buffer(1, self.opaque.buffer.slice(..));
            for (level, instances) in &self.opaque_runs {
                pass.draw_indexed(self.mesh_lods[*level].clone(), 0, instances.clone());
            }
        }
        self.meshes.paint_opaque(pass);
        if self.segments.count > 0 {
            pass.set_pipeline(&self.lines);
            pass.set_vertex_buffer(0, self.segments.buffer.slice(..));
            pass.draw(0..6, 0..self.segments.count);
        }
        if self.faint_segments.count > 0 {
            pass.set_pipeline(&self.lines_translucent);
            pass.set_vertex_buffer(0, self.faint_segments.buffer.slice(..));
            pass.draw(0..6, 0..self.faint_segments.count);
        }
        self.meshes.paint_translucent(pass);
        if self.translucent.count > 0 {
            pass.set_pipeline(&self.sphere_translucent);
            pass.set_vertex_buffer(0, self.mesh_vertices.slice(..));
            pass.set_index_buffer(self.mesh_indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.set_vertex_buffer(1, self.translucent.buffer.slice(..));
            for (level, instances) in &self.translucent_runs {
                pass.draw_indexed(self.mesh_lods[*level].clone(), 0, instances.clone());
            }
        }
        if self.label_segments.count > 0 {
            pass.set_pipeline(&self.labels);
            pass.set_vertex_buffer(0, self.label_segments.buffer.slice(..));
            pass.draw(0..6, 0..self.label_segments.count);
        }
    }
}
