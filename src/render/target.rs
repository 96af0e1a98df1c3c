//! The offscreen colour + depth target that a frame is drawn into, its readback and its copy
//! into another texture (the window's view, the `record --ui` canvas).

use std::sync::Mutex;

use super::{Readback, RenderError};

/// Format of [`Target::color`]: 8-bit RGBA, **sRGB-encoded** (the shaders light in linear colour
/// and the hardware encodes). Bytes read back are ready for PNG.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Format of the depth texture (reversed-Z: cleared to 0, nearer is larger).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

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
    /// Staging for [`Target::read_rgba`], made on first use and kept between frames.
    readback: Mutex<Option<Readback>>,
}

impl Target {
    /// Makes a target of `width` × `height` pixels (each clamped to at least 1).
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Target {
        Target::with_format(device, width, height, COLOR_FORMAT)
    }

    /// A target whose colour texture has `format` (8-bit RGBA): the app draws its view into an
    /// `Rgba8Unorm` one (the renderer then encodes sRGB in the shader), which egui samples as
    /// it is, with no copy, on WebGL2 as natively.
    pub fn with_format(device: &wgpu::Device, width: u32, height: u32, format: wgpu::TextureFormat) -> Target {
        let width = width.max(1);
        let height = height.max(1);
        let size = wgpu::Extent3d { width, height, depth_or_array_layers: 1 };
        let color = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("nhsim target colour"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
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
        Target { width, height, color, color_view, depth_view, depth, readback: Mutex::new(None) }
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
    /// sRGB-encoded, `width * height * 4` bytes (through the one [`Readback`], kept between calls).
    pub fn read_rgba(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Vec<u8>, RenderError> {
        let mut guard =
            self.readback.lock().map_err(|_| RenderError::Readback("staging buffer lock poisoned".into()))?;
        let readback = guard.get_or_insert_with(|| Readback::new(device, self.width, self.height, 1));
        readback.read(device, queue, &self.color)
    }

    /// Records a copy of the colour bytes (sRGB-encoded) into `to`, a texture of the same
    /// 8-bit RGBA layout (sRGB or not: the bytes are copied as they are), with this target's
    /// top-left corner at `origin` in `to`; what does not fit is cut off.
    pub fn copy_color_into(&self, encoder: &mut wgpu::CommandEncoder, to: &wgpu::Texture, origin: [u32; 2]) {
        let [x, y] = origin;
        let width = self.width.min(to.width().saturating_sub(x));
        let height = self.height.min(to.height().saturating_sub(y));
        if width == 0 || height == 0 {
            return;
        }
        encoder.copy_texture_to_texture(
            self.color.as_image_copy(),
            wgpu::TexelCopyTextureInfo {
                texture: to,
                mip_level: 0,
                origin: wgpu::Origin3d { x, y, z: 0 },
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        );
    }
}
