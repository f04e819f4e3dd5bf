//! Lit triangle meshes in the scene pass: the terrain, tile by tile at
//! each tile's level of detail, each tile meshed once per step and kept on
//! the GPU (the unused dropped when many pile up), and the translucent
//! walls of the shaped solids, uploaded each frame back to front.

use std::collections::HashMap;
use std::sync::Arc;

use wgpu::util::DeviceExt;

use super::buffer::GrowableBuffer;
use crate::scene::camera::OrbitCamera;
use crate::scene::{DrawData, MeshVertex, TerrainTiles, TileKey, tile_mesh};
use crate::world::Terrain;

/// The mesh pipeline's WGSL, the prelude included.
pub const MESH_WGSL: &str = concat!(
    include_str!("../../shaders/prelude.wgsl"),
    "\n",
    include_str!("../../shaders/mesh.wgsl")
);

/// One tile of the terrain at one step, on the GPU.
struct TileBuffers {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

/// The terrain last drawn: its tiles, and the tile meshes made so far.
struct TerrainOnGpu {
    source: Arc<Terrain>,
    tiles: TerrainTiles,
    meshes: HashMap<TileKey, TileBuffers>,
}

/// Tile meshes kept beyond those a frame draws, before the unused are dropped.
const SPARE_TILE_MESHES: usize = 256;

/// The mesh pipelines and their buffers.
pub(super) struct MeshRenderer {
    opaque: wgpu::RenderPipeline,
    translucent: wgpu::RenderPipeline,
    /// The terrain last drawn and its tile meshes.
    terrain: Option<TerrainOnGpu>,
    /// The tiles the last prepared frame draws.
    draw_tiles: Vec<TileKey>,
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
            terrain: None,
            draw_tiles: Vec::new(),
            walls_vertices: GrowableBuffer::new(device, "wall vertices", wgpu::BufferUsages::VERTEX),
            walls_indices: GrowableBuffer::new(device, "wall indices", wgpu::BufferUsages::INDEX),
        }
    }

    /// Uploads the walls back to front for the eye at `eye_m`, and the
    /// meshes of the terrain's tiles that the `width` x `height` view from
    /// `camera` shows, each at its step, where they are not on the GPU yet.
    pub(super) fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        draw: &DrawData,
        camera: &OrbitCamera,
        (width, height): (u32, u32),
    ) {
        self.draw_tiles.clear();
        if let Some(t) = &draw.terrain {
            if self.terrain.as_ref().is_none_or(|held| !Arc::ptr_eq(&held.source, t)) {
                self.terrain = Some(TerrainOnGpu {
                    source: t.clone(),
                    tiles: TerrainTiles::new(t),
                    meshes: HashMap::new(),
                });
            }
            let Some(held) = self.terrain.as_mut() else {
                return;
            };
            self.draw_tiles = held.tiles.visible(t, camera, width, height);
            for &key in &self.draw_tiles {
                held.meshes.entry(key).or_insert_with(|| {
                    let mesh = tile_mesh(t, key);
                    TileBuffers {
                        vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                            label: Some("terrain tile vertices"),
                            contents: bytemuck::cast_slice(&mesh.vertices),
                            usage: wgpu::BufferUsages::VERTEX,
                        }),
                        indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                            label: Some("terrain tile indices"),
                            contents: bytemuck::cast_slice(&mesh.indices),
                            usage: wgpu::BufferUsages::INDEX,
                        }),
                        index_count: mesh.indices.len() as u32,
                    }
                });
            }
            if held.meshes.len() > self.draw_tiles.len() + SPARE_TILE_MESHES {
                let drawn: std::collections::HashSet<TileKey> = self.draw_tiles.iter().copied().collect();
                held.meshes.retain(|k, _| drawn.contains(k));
            }
        } else {
            // A frame with no terrain: its tiles need not stay on the GPU.
            self.terrain = None;
        }
        let walls = draw.translucent_meshes_back_to_front(camera.eye_m());
        self.walls_vertices.upload(device, queue, &walls.vertices);
        self.walls_indices.upload(device, queue, &walls.indices);
    }

    /// The terrain's tiles the last prepared frame draws, and their meshes.
    fn drawn_tiles(&self) -> impl Iterator<Item = &TileBuffers> {
        let meshes = self.terrain.as_ref().map(|t| &t.meshes);
        self.draw_tiles
            .iter()
            .filter_map(move |k| meshes.and_then(|m| m.get(k)))
    }

    /// Triangles of the terrain the last prepared frame draws.
    pub(super) fn terrain_triangles(&self) -> u32 {
        self.drawn_tiles().map(|t| t.index_count / 3).sum()
    }

    /// Draws the terrain's tiles (opaque, depth written).
    pub(super) fn paint_opaque(&self, pass: &mut wgpu::RenderPass<'_>) {
        let mut tiles = self.drawn_tiles().peekable();
        if tiles.peek().is_some() {
            pass.set_pipeline(&self.opaque);
        }
        for t in tiles {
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
