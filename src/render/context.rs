//! A headless GPU context: instance, adapter, device, queue.
//!
//! On machines without a GPU this finds Mesa's lavapipe (software Vulkan) or
//! llvmpipe (software GL); `mesa-vulkan-drivers` provides lavapipe on Debian.

use thiserror::Error;

/// Why rendering could not start.
#[derive(Debug, Error)]
pub enum RenderError {
    /// No adapter, not even a software one.
    #[error("no GPU adapter found (install Mesa's software Vulkan driver: apt-get install mesa-vulkan-drivers): {0}")]
    NoAdapter(String),
    /// The adapter refused the device.
    #[error("cannot open the GPU device: {0}")]
    Device(String),
    /// Reading the image back failed.
    #[error("cannot read the rendered image back: {0}")]
    Readback(String),
    /// A requested size is unusable.
    #[error("invalid image size {width}x{height}: {reason}")]
    Size {
        /// Width (px).
        width: u32,
        /// Height (px).
        height: u32,
        /// Why.
        reason: String,
    },
}

/// Device and queue for off-screen work.
pub struct GpuContext {
    /// The adapter in use.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

impl GpuContext {
    /// Opens the first adapter on Vulkan (lavapipe included), or on GL if
    /// Vulkan has none (GL is only probed then: its EGL probe is noisy).
    pub fn headless() -> Result<Self, RenderError> {
        let adapter = Self::adapter_on(wgpu::Backends::VULKAN).or_else(|vk| {
            Self::adapter_on(wgpu::Backends::GL).map_err(|gl| RenderError::NoAdapter(format!("Vulkan: {vk}; GL: {gl}")))
        })?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("quadplan"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device(e.to_string()))?;
        Ok(Self { adapter, device, queue })
    }

    fn adapter_on(backends: wgpu::Backends) -> Result<wgpu::Adapter, String> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = backends;
        let instance = wgpu::Instance::new(desc);
        pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        }))
        .map_err(|e| e.to_string())
    }

    /// Adapter name and backend, for logs and benchmark output.
    pub fn describe(&self) -> String {
        let info = self.adapter.get_info();
        format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
    }

    /// The largest MSAA sample count in {4, 1} the adapter supports for `format`.
    pub fn msaa_samples(&self, format: wgpu::TextureFormat) -> u32 {
        let flags = self.adapter.get_texture_format_features(format).flags;
        if flags.sample_count_supported(4) { 4 } else { 1 }
    }
}
