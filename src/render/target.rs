//! The offscreen colour + depth target that a frame is drawn into, and its readback.

use std::sync::Mutex;

use super::RenderError;

/// Format of [`Target::color`]: 8-bit RGBA, **sRGB-encoded** (the shaders light in linear colour
/// and the hardware encodes). Bytes read back are ready for PNG.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Format of the depth texture (reversed-Z: cleared to 0, nearer is larger).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Row pitch alignment of texture-to-buffer copies (bytes).
const ROW_ALIGN: u32 = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;

/// A colour + depth target owned by the caller; the renderer draws into it.
pub struct Target {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Colour texture ([`COLOR_FORMAT`]; RENDER_ATTACHMENT | TEXTURE_BINDING | COPY_SRC).
    pub color: wgpu::Texture,
    /// A view of the colour texture.
    pub color_view: wgpu::TextureView,
    /// A view of the depth texture ([`DEPTH_FORMAT`]).
    pub depth_view: wgpu::TextureView,
    /// The depth texture itself.
    depth: wgpu::Texture,
    /// Staging buffer for readback, kept between frames.
    staging: Mutex<Option<wgpu::Buffer>>,
}

impl Target {
    /// Makes a target of `width` × `height` pixels (each clamped to at least 1).
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Target {
        let width = width.max(1);
        let height = height.max(1);
        let size = wgpu::Extent3d { width, height, depth_or_array_layers: 1 };
        let color = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("nhsim target colour"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: COLOR_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let depth = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("nhsim target depth"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        let color_view = color.create_view(&wgpu::TextureViewDescriptor::default());
        let depth_view = depth.create_view(&wgpu::TextureViewDescriptor::default());
        Target { width, height, color, color_view, depth_view, depth, staging: Mutex::new(None) }
    }

    /// The depth texture.
    pub fn depth_texture(&self) -> &wgpu::Texture {
        &self.depth
    }

    /// Width / height.
    pub fn aspect(&self) -> f64 {
        f64::from(self.width) / f64::from(self.height)
    }

    /// Copies the colour texture to the CPU and waits: tightly packed RGBA8 rows, top row first,
    /// sRGB-encoded, `width * height * 4` bytes.
    pub fn read_rgba(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Vec<u8>, RenderError> {
        let unpadded = self.width * 4;
        let padded = unpadded.div_ceil(ROW_ALIGN) * ROW_ALIGN;
        let size = u64::from(padded) * u64::from(self.height);
        let mut guard =
            self.staging.lock().map_err(|_| RenderError::Readback("staging buffer lock poisoned".into()))?;
        let buffer = guard.get_or_insert_with(|| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("nhsim readback"),
                size,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            })
        });
        let mut encoder =
            device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("nhsim readback") });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.color,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d { width: self.width, height: self.height, depth_or_array_layers: 1 },
        );
        queue.submit(Some(encoder.finish()));
        let (tx, rx) = std::sync::mpsc::channel();
        buffer.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| RenderError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mut out = Vec::with_capacity((unpadded * self.height) as usize);
        {
            let view = buffer.get_mapped_range(..).map_err(|e| RenderError::Readback(e.to_string()))?;
            if padded == unpadded {
                // Rows need no unpadding (widths that are multiples of 64): one copy.
                out.extend_from_slice(&view);
            } else {
                for row in view.chunks_exact(padded as usize) {
                    out.extend_from_slice(&row[..unpadded as usize]);
                }
            }
        }
        buffer.unmap();
        Ok(out)
    }
}
