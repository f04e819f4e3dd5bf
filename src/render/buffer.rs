//! A growable GPU buffer for per-frame lists: instances, vertices, indices.

use bytemuck::Pod;

/// A buffer that grows to the next power of two when a list outgrows it.
pub(super) struct GrowableBuffer {
    pub(super) buffer: wgpu::Buffer,
    capacity_bytes: u64,
    /// Items of the last upload.
    pub(super) count: u32,
    label: &'static str,
    usage: wgpu::BufferUsages,
}

impl GrowableBuffer {
    /// An empty buffer of `usage` (COPY_DST is added).
    pub(super) fn new(device: &wgpu::Device, label: &'static str, usage: wgpu::BufferUsages) -> Self {
        let capacity_bytes = 4096;
        let usage = usage | wgpu::BufferUsages::COPY_DST;
        Self {
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: capacity_bytes,
                usage,
                mapped_at_creation: false,
            }),
            capacity_bytes,
            count: 0,
            label,
            usage,
        }
    }

    /// Writes `items` from the start, growing first if they do not fit.
    pub(super) fn upload<T: Pod>(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, items: &[T]) {
        let bytes: &[u8] = bytemuck::cast_slice(items);
        if bytes.len() as u64 > self.capacity_bytes {
            self.capacity_bytes = (bytes.len() as u64).next_power_of_two();
            self.buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(self.label),
                size: self.capacity_bytes,
                usage: self.usage,
                mapped_at_creation: false,
            });
        }
        if !bytes.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
        self.count = items.len() as u32;
    }
}
