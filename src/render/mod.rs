//! The wgpu renderer (feature `render`): a headless context, the scene
//! renderer that draws [`crate::scene::DrawData`] into a pass the caller owns,
//! and off-screen targets that read images back.

pub mod context;
pub mod mesh;
pub mod offscreen;
pub mod renderer;

pub use context::{GpuContext, RenderError};
#[cfg(not(target_arch = "wasm32"))]
pub use offscreen::save_png;
pub use offscreen::{FrameTiming, OffscreenTarget};
pub use renderer::SceneRenderer;
