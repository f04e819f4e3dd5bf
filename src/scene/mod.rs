//! What a frame shows, as plain data: the orbit camera, the draw lists and the
//! builder that fills them from maps, plans, swarms and flights.
//!
//! Pure core (no wgpu): the renderer in `crate::render` only draws these lists.

pub mod build;
pub mod camera;
pub mod compose;
pub mod draw;
pub mod glyphs;
pub mod palette;
mod solids;
mod terrain;
mod terrain_tiles;
pub mod walls;

pub use build::{MapStyle, SceneBuilder};
pub use camera::{OrbitCamera, map_extent};
pub use compose::Stage;
pub use draw::{DrawData, Label, LineSegment, Mesh, MeshVertex, SphereInstance};
pub use terrain::contour_interval_m;
pub use terrain_tiles::{MIN_CELL_PX, TILE_CELLS, TerrainTiles, TileKey, step_for, tile_mesh};
