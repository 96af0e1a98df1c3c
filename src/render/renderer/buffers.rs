//! GPU buffers the layers share: [`GrowBuffer`] (reused across frames, grown to the next power of
//! two) and [`GpuMesh`] (the vertex and index buffers of one mesh).

use wgpu::util::DeviceExt;

use super::super::mesh::MeshData;

/// A GPU buffer that is reused across frames and grows to the next power of two when needed.
pub(super) struct GrowBuffer {
    /// The buffer; its first bytes are the last upload.
    pub buffer: wgpu::Buffer,
    capacity: u64,
    usage: wgpu::BufferUsages,
    label: &'static str,
}

impl GrowBuffer {
    /// An empty buffer of 16 KiB for `usage` (copies into it are added).
    pub fn new(device: &wgpu::Device, label: &'static str, usage: wgpu::BufferUsages) -> GrowBuffer {
        let capacity = 16 * 1024;
        GrowBuffer { buffer: Self::make(device, label, usage, capacity), capacity, usage, label }
    }

    fn make(device: &wgpu::Device, label: &str, usage: wgpu::BufferUsages, size: u64) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Uploads `bytes` at offset 0, growing first when they do not fit.
    pub fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) {
        let need = bytes.len() as u64;
        if need > self.capacity {
            self.capacity = need.next_power_of_two();
            self.buffer = Self::make(device, self.label, self.usage, self.capacity);
        }
        if need > 0 {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
    }
}

/// Vertex and index buffers of one mesh.
pub(super) struct GpuMesh {
    /// [`super::super::mesh::Vertex`]es.
    pub vertices: wgpu::Buffer,
    /// Triangle indices (u32).
    pub indices: wgpu::Buffer,
    /// Number of indices.
    pub index_count: u32,
}

impl GpuMesh {
    /// Uploads a mesh; `None` when it has no triangles.
    pub fn new(device: &wgpu::Device, label: &str, m: &MeshData) -> Option<GpuMesh> {
        if m.indices.is_empty() || m.vertices.is_empty() {
            return None;
        }
        Some(GpuMesh {
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(&m.vertices),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(&m.indices),
                usage: wgpu::BufferUsages::INDEX,
            }),
            index_count: m.indices.len() as u32,
        })
    }

    /// Draws `instances` of this mesh, whose records are `instance_records` (a slice of the
    /// mesh instance buffer), with the pipeline already set.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, instance_records: wgpu::BufferSlice<'_>, instances: u32) {
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_vertex_buffer(1, instance_records);
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..self.index_count, 0, 0..instances);
    }
}
