//! The 3D view: the one [`Renderer`] drawing into a [`Target`] that egui shows as a native
//! texture, and the offscreen targets of "save frame" and "record GIF".

use crate::render::{Camera, Readback, Renderer, Target};
use crate::sim::draw::DrawList;

/// Format of the view's target: the renderer encodes sRGB in its shaders and egui samples the
/// texture as it is (no copy, the same on WebGL2 as natively); read back, the bytes are sRGB.
pub(super) const VIEW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The GPU handles eframe shares with the app.
pub(super) struct Gpu<'a> {
    pub device: &'a wgpu::Device,
    pub queue: &'a wgpu::Queue,
}

/// The view's renderer and target, and the egui texture showing the target.
pub(super) struct View {
    renderer: Renderer,
    target: Target,
    texture: Option<egui::TextureId>,
}

impl View {
    /// A renderer for [`VIEW_FORMAT`] and a 1 × 1 target (resized on the first frame).
    pub fn new(device: &wgpu::Device) -> View {
        View {
            renderer: Renderer::new(device, VIEW_FORMAT),
            target: Target::with_format(device, 1, 1, VIEW_FORMAT),
            texture: None,
        }
    }

    /// The egui texture showing the view, with the target made `px` in size first when it is
    /// not (the texture id stays the same).
    pub fn texture_for(&mut self, rs: &egui_wgpu::RenderState, px: [u32; 2]) -> egui::TextureId {
        let resized = px != [self.target.width, self.target.height];
        if resized {
            self.target = Target::with_format(&rs.device, px[0], px[1], VIEW_FORMAT);
        }
        let mut egui_renderer = rs.renderer.write();
        match self.texture {
            Some(id) => {
                if resized {
                    egui_renderer.update_egui_texture_from_wgpu_texture(
                        &rs.device,
                        &self.target.color_view,
                        wgpu::FilterMode::Linear,
                        id,
                    );
                }
                id
            }
            None => {
                let id = egui_renderer.register_native_texture(
                    &rs.device,
                    &self.target.color_view,
                    wgpu::FilterMode::Linear,
                );
                self.texture = Some(id);
                id
            }
        }
    }

    /// Records the drawing of `list` seen by `camera` into the view's target.
    pub fn encode(&mut self, gpu: &Gpu<'_>, encoder: &mut wgpu::CommandEncoder, list: &DrawList, camera: &Camera) {
        self.renderer.encode(gpu.device, gpu.queue, encoder, &self.target, list, camera);
    }

    /// Records the drawing of `list` into `target` (a capture's own, of [`VIEW_FORMAT`]).
    pub fn encode_into(
        &mut self,
        gpu: &Gpu<'_>,
        encoder: &mut wgpu::CommandEncoder,
        target: &Target,
        list: &DrawList,
        camera: &Camera,
    ) {
        self.renderer.encode(gpu.device, gpu.queue, encoder, target, list, camera);
    }

    /// The view's size in pixels.
    pub fn size(&self) -> [u32; 2] {
        [self.target.width, self.target.height]
    }
}

/// An offscreen target and its readback: one frame at a time in flight, read without blocking
/// (the web page may not wait on the GPU).
pub(super) struct Capture {
    pub target: Target,
    readback: Readback,
    /// A copy was submitted and its pixels are not yet taken.
    in_flight: bool,
}

impl Capture {
    /// A capture of `size` pixels.
    pub fn new(device: &wgpu::Device, size: [u32; 2]) -> Capture {
        let target = Target::with_format(device, size[0], size[1], VIEW_FORMAT);
        let readback = Readback::new(device, target.width, target.height, 1);
        Capture { target, readback, in_flight: false }
    }

    /// Its size in pixels.
    pub fn size(&self) -> [u32; 2] {
        [self.target.width, self.target.height]
    }

    /// True while a frame is in flight.
    pub fn busy(&self) -> bool {
        self.in_flight
    }

    /// Records the copy of the target (after it was drawn into `encoder`).
    pub fn copy(&mut self, encoder: &mut wgpu::CommandEncoder) {
        self.readback.copy(encoder, &self.target.color, 0);
    }

    /// Notes the submission holding the copy and asks for the buffer to be mapped.
    pub fn submitted(&mut self, index: wgpu::SubmissionIndex) {
        self.readback.submitted(0, index);
        self.in_flight = true;
    }

    /// The pixels (RGBA8 rows, top first) once the GPU has them; `None` while waiting.
    pub fn take(&mut self, device: &wgpu::Device) -> Result<Option<Vec<u8>>, String> {
        if !self.in_flight {
            return Ok(None);
        }
        let mut rgba = Vec::new();
        match self.readback.try_finish_into(device, 0, &mut rgba) {
            Ok(true) => {
                self.in_flight = false;
                Ok(Some(rgba))
            }
            Ok(false) => Ok(None),
            Err(e) => {
                self.in_flight = false;
                Err(e.to_string())
            }
        }
    }
}

/// eframe's wgpu set-up for the app: its defaults (any adapter, `WGPU_BACKEND` honoured;
/// WebGPU in a browser that has it, WebGL2 otherwise) with the limits the renderer needs and
/// every adapter can give: the downlevel defaults (WebGL2's on GL) at the adapter's resolution.
pub(super) fn wgpu_options() -> egui_wgpu::WgpuConfiguration {
    let mut config = egui_wgpu::WgpuConfiguration::default();
    if let egui_wgpu::WgpuSetup::CreateNew(setup) = &mut config.wgpu_setup {
        setup.device_descriptor = std::sync::Arc::new(|adapter| {
            let base = if adapter.get_info().backend == wgpu::Backend::Gl {
                wgpu::Limits::downlevel_webgl2_defaults()
            } else {
                wgpu::Limits::downlevel_defaults()
            };
            wgpu::DeviceDescriptor {
                label: Some("nhsim app device"),
                required_limits: base.using_resolution(adapter.limits()),
                ..Default::default()
            }
        });
    }
    config
}
