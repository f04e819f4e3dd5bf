//! Lit triangle meshes in the scene pass: the terrain, meshed once per
//! terrain and level of detail and kept on the GPU, and the translucent
//! walls of the shaped solids, uploaded each frame back to front.

use std::sync::Arc;

use wgpu::util::DeviceExt;

use super::buffer::GrowableBuffer;
use crate::scene::{DrawData, MeshVertex, terrain_mesh};
use crate::world::Terrain;

/// The mesh pipeline's WGSL, the prelude included.
pub const MESH_WGSL: &str = concat!(
    include_str!("../../shaders/prelude.wgsl"),
    "\n",
    include_str!("../../shaders/mesh.wgsl")
);

/// A terrain's mesh of one level on the GPU, the terrain it was made from
/// and its side.
struct TerrainBuffers {
    source: Arc<Terrain>,
    side: usize,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

/// The mesh pipelines and their buffers.
pub(super) struct MeshRenderer {
    opaque: wgpu::RenderPipeline,
    translucent: wgpu::RenderPipeline,
    /// The levels made so far for the terrain last drawn.
    terrain: Vec<TerrainBuffers>,
    /// The level the last prepared frame draws, if any.
    draw_terrain: Option<usize>,
    walls_vertices: GrowableBuffer,
    walls_indices: GrowableBuffer,
}

impl MeshRenderer {
    /// Pipelines on the scene's `layout` (the camera bind group) for targets
    /// of `color_format` and `multisample`.
    pub(super) fn new(
        device: &wgpu::Device,
        layout: &wgpu::PipelineLayout,
        color_format: wgpu::TextureFormat,
        multisample: wgpu::MultisampleState,
    ) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("mesh.wgsl"),
            source: wgpu::ShaderSource::Wgsl(MESH_WGSL.into()),
        });
        let buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<MeshVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x4],
        })];
        let pipeline = |label: &str, depth_write: bool| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &buffers,
                },
                // Both sides drawn: the terrain seen from below, a wall from inside.
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: super::renderer::DEPTH_FORMAT,
                    depth_write_enabled: Some(depth_write),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample,
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: color_format,
                        blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        Self {
            opaque: pipeline("meshes (opaque)", true),
            translucent: pipeline("meshes (translucent)", false),
            terrain: Vec::new(),
            draw_terrain: None,
            walls_vertices: GrowableBuffer::new(device, "wall vertices", wgpu::BufferUsages::VERTEX),
            walls_indices: GrowableBuffer::new(device, "wall indices", wgpu::BufferUsages::INDEX),
        }
    }

    /// Uploads the walls back to front for the eye at `eye_m`, and the
    /// terrain's mesh of `side` points a side where the frame shows a
    /// terrain whose level it does not hold yet.
    pub(super) fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        draw: &DrawData,
        eye_m: glam::Vec3,
        side: usize,
    ) {
        self.draw_terrain = None;
        if let Some(t) = &draw.terrain {
            if self.terrain.first().is_some_and(|held| !Arc::ptr_eq(&held.source, t)) {
                self.terrain.clear();
            }
            let level = match self.terrain.iter().position(|b| b.side == side) {
                Some(k) => k,
                None => {
                    let mesh = terrain_mesh(t, side);
                    self.terrain.push(TerrainBuffers {
                        source: t.clone(),
                        side,
                        vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                            label: Some("terrain vertices"),
                            contents: bytemuck::cast_slice(&mesh.vertices),
                            usage: wgpu::BufferUsages::VERTEX,
                        }),
                        indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                            label: Some("terrain indices"),
                            contents: bytemuck::cast_slice(&mesh.indices),
                            usage: wgpu::BufferUsages::INDEX,
                        }),
                        index_count: mesh.indices.len() as u32,
                    });
                    self.terrain.len() - 1
                }
            };
            self.draw_terrain = Some(level);
        }
        let walls = draw.translucent_meshes_back_to_front(eye_m);
        self.walls_vertices.upload(device, queue, &walls.vertices);
        self.walls_indices.upload(device, queue, &walls.indices);
    }

    /// Triangles of the terrain the last prepared frame draws.
    pub(super) fn terrain_triangles(&self) -> u32 {
        self.draw_terrain
            .and_then(|k| self.terrain.get(k))
            .map_or(0, |t| t.index_count / 3)
    }

    /// Draws the terrain (opaque, depth written).
    pub(super) fn paint_opaque(&self, pass: &mut wgpu::RenderPass<'_>) {
        if let Some(t) = self.draw_terrain.and_then(|k| self.terrain.get(k)) {
            pass.set_pipeline(&self.opaque);
            pass.set_vertex_buffer(0, t.vertices.slice(..));
            pass.set_index_buffer(t.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..t.index_count, 0, 0..1);
        }
    }

    /// Draws the walls (blended, depth tested, not written).
    pub(super) fn paint_translucent(&self, pass: &mut wgpu::RenderPass<'_>) {
        if self.walls_indices.count > 0 {
            pass.set_pipeline(&self.translucent);
            pass.set_vertex_buffer(0, self.walls_vertices.buffer.slice(..));
            pass.set_index_buffer(self.walls_indices.buffer.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..self.walls_indices.count, 0, 0..1);
        }
    }
}
