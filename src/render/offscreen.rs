//! Off-screen rendering: an MSAA colour target resolved into an 8-bit
//! texture holding sRGB-encoded colour, read back into an RGBA image (for
//! PNGs, tests and benchmarks).

use std::time::{Duration, Instant};

use super::context::{GpuContext, RenderError};
use super::renderer::{DEPTH_FORMAT, SceneRenderer};
use super::target::{draw_into, target_texture};
use crate::scene::{DrawData, OrbitCamera};

/// Colour format of off-screen images: `Rgba8Unorm`, with the shaders
/// encoding sRGB themselves, the same as the app's 3D view
/// (`app::view3d`). So translucent spheres blend in the same (encoded) space
/// in a screenshot as in the window, and a PNG shows what the window shows.
/// It is also cheaper on a software rasteriser: with an `Rgba8UnormSrgb`
/// target lavapipe decodes and re-encodes every blended pixel, and
/// `bench render` (1x MSAA) took 7-10 % longer, and the whole
/// `bench render --runs 2` ran 20 % more instructions (callgrind, the
/// rasteriser on one thread: 3565M against 2965M).
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Largest side accepted for an off-screen image (px).
pub const MAX_SIDE_PX: u32 = 8192;

/// Render target, depth buffer and readback buffer for one image size.
pub struct OffscreenTarget {
    width: u32,
    height: u32,
    samples: u32,
    msaa_view: Option<wgpu::TextureView>,
    resolve: wgpu::Texture,
    resolve_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    readback: wgpu::Buffer,
    padded_row_bytes: u32,
    format: wgpu::TextureFormat,
}

/// Time spent in each phase of one off-screen frame.
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameTiming {
    /// Upload, encode, submit and wait for the GPU to finish drawing.
    pub render: Duration,
    /// Copy to the readback buffer, map it and unpad the rows.
    pub readback: Duration,
}

impl OffscreenTarget {
    /// Allocates a `width` x `height` target with 4x MSAA if the adapter has it.
    pub fn new(ctx: &GpuContext, width: u32, height: u32) -> Result<Self, RenderError> {
        Self::with_samples(ctx, width, height, 4)
    }

    /// As [`Self::new`] with at most `max_samples` MSAA samples (1 turns MSAA
    /// off; lines stay anti-aliased by their shader's coverage fringe).
    pub fn with_samples(ctx: &GpuContext, width: u32, height: u32, max_samples: u32) -> Result<Self, RenderError> {
        Self::with_format(ctx, width, height, max_samples, OFFSCREEN_FORMAT)
    }

    /// As [`Self::with_samples`] into `format`, which must be `Rgba8UnormSrgb`
    /// or `Rgba8Unorm` (the renderer encodes sRGB itself for the latter).
    pub fn with_format(
        ctx: &GpuContext,
        width: u32,
        height: u32,
        max_samples: u32,
        format: wgpu::TextureFormat,
    ) -> Result<Self, RenderError> {
        let max = MAX_SIDE_PX.min(ctx.device.limits().max_texture_dimension_2d);
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::Size {
                width,
                height,
                reason: format!("each side must be 1..={max} px"),
            });
        }
        let samples = if max_samples >= 4 {
            ctx.msaa_samples(OFFSCREEN_FORMAT)
        } else {
            1
        };
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = |label, format, samples, usage| target_texture(&ctx.device, label, size, format, samples, usage);
        let msaa_view = (samples > 1).then(|| {
            texture(
                "msaa colour",
                OFFSCREEN_FORMAT,
                samples,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            )
            .create_view(&Default::default())
        });
        let resolve = texture(
            "colour",
            format,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let resolve_view = resolve.create_view(&Default::default());
        let depth_view = texture("depth", DEPTH_FORMAT, samples, wgpu::TextureUsages::RENDER_ATTACHMENT)
            .create_view(&Default::default());
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row_bytes = (width * 4).div_ceil(align) * align;
        let readback = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: u64::from(padded_row_bytes) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Ok(Self {
            width,
            height,
            samples,
            msaa_view,
            resolve,
            resolve_view,
            depth_view,
            readback,
            padded_row_bytes,
            format,
        })
    }

    /// Colour format of the image.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// MSAA samples in use.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// Draws `draw` into the target's texture view and returns the RGBA8 pixels (sRGB).
    pub fn render(
        &self,
        ctx: &GpuContext,
        renderer: &mut SceneRenderer,
        draw: &DrawData,
        camera: &OrbitCamera,
    ) -> Result<(image::RgbaImage, FrameTiming), RenderError> {
        let t0 = Instant::now();
        renderer.prepare(&ctx.device, &ctx.queue, draw, camera, self.width, self.height);
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        draw_into(
            &mut encoder,
            renderer,
            self.msaa_view.as_ref().unwrap_or(&self.resolve_view),
            self.msaa_view.as_ref().map(|_| &self.resolve_view),
            &self.depth_view,
        );
        ctx.queue.submit([encoder.finish()]);
        ctx.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let t1 = Instant::now();

        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        encoder.copy_texture_to_buffer(
            self.resolve.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row_bytes),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d {
                width: self.width,
                height: self.height,
                depth_or_array_layers: 1,
            },
        );
        ctx.queue.submit([encoder.finish()]);
        let slice = self.readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        ctx.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mut pixels = Vec::with_capacity((self.width * self.height * 4) as usize);
        {
            let data = slice
                .get_mapped_range()
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            for row in data.chunks(self.padded_row_bytes as usize) {
                pixels.extend_from_slice(&row[..(self.width * 4) as usize]);
            }
        }
        self.readback.unmap();
        let img = image::RgbaImage::from_raw(self.width, self.height, pixels)
            .ok_or_else(|| RenderError::Readback("pixel count mismatch".into()))?;
        Ok((
            img,
            FrameTiming {
                render: t1 - t0,
                readback: t1.elapsed(),
            },
        ))
    }
}

/// Writes `img` as a PNG at `path` through [`crate::fsio::write_atomic`].
#[cfg(not(target_arch = "wasm32"))]
pub fn save_png(img: &image::RgbaImage, path: &std::path::Path) -> std::io::Result<()> {
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(std::io::Error::other)?;
    crate::fsio::write_atomic(path, &png)
}
