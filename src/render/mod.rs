//! The wgpu renderer (feature `render`): a headless context, the scene
//! renderer that draws [`crate::scene::DrawData`] into a pass the caller owns,
//! the render targets every view draws into, and off-screen targets that read
//! images back.

mod buffer;
pub mod context;
pub mod mesh;
pub mod meshes;
pub mod offscreen;
pub mod renderer;
pub mod target;

pub use context::{GpuContext, RenderError};
#[cfg(not(target_arch = "wasm32"))]
pub use offscreen::save_png;
pub use offscreen::{FrameTiming, OffscreenTarget};
pub use renderer::SceneRenderer;
