//! The one GPU → CPU pixel path: a ring of staging buffers that colour textures are copied into
//! and read back from as tightly packed RGBA8 rows.
//!
//! [`Target::read_rgba`](super::Target::read_rgba), the recorder and the figure canvas all read
//! pixels through [`Readback`]. A one-shot read is [`Readback::read`]; the recorder pipelines
//! with a ring of two slots: it records the copy of frame `k` ([`Readback::copy`]), submits,
//! notes the submission ([`Readback::submitted`]) and, while the GPU renders frame `k + 1`,
//! takes frame `k`'s pixels ([`Readback::finish_into`]).

use std::sync::mpsc::{self, Receiver};

use super::RenderError;

/// Row pitch alignment of texture-to-buffer copies (bytes).
const ROW_ALIGN: u32 = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;

/// Staging buffers for reading back RGBA8 textures of one size.
pub struct Readback {
    width: u32,
    height: u32,
    padded_row: u32,
    buffers: Vec<wgpu::Buffer>,
    /// Per slot: the frame it holds, its submission and its map result.
    pending: Vec<Option<Pending>>,
}

/// A copy recorded into a slot and not yet read.
struct Pending {
    frame: usize,
    submission: Option<wgpu::SubmissionIndex>,
    mapped: Option<Receiver<Result<(), wgpu::BufferAsyncError>>>,
}

impl Readback {
    /// Staging for `width` × `height` RGBA8 images (each side at least 1) in `slots` buffers
    /// (at least one).
    pub fn new(device: &wgpu::Device, width: u32, height: u32, slots: usize) -> Readback {
        let (width, height) = (width.max(1), height.max(1));
        let padded_row = (width * 4).div_ceil(ROW_ALIGN) * ROW_ALIGN;
        let size = u64::from(padded_row) * u64::from(height);
        let slots = slots.max(1);
        let buffers = (0..slots)
            .map(|i| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(&format!("nhsim readback {i}")),
                    size,
                    usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                    mapped_at_creation: false,
                })
            })
            .collect();
        Readback { width, height, padded_row, buffers, pending: (0..slots).map(|_| None).collect() }
    }

    /// The image size this readback holds, in pixels.
    pub fn size(&self) -> [u32; 2] {
        [self.width, self.height]
    }

    /// Records the copy of `texture` (RGBA8, at least this readback's size; its top-left part is
    /// read) into the slot of frame `k`.
    pub fn copy(&mut self, encoder: &mut wgpu::CommandEncoder, texture: &wgpu::Texture, k: usize) {
        let slot = k % self.buffers.len();
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.buffers[slot],
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d {
                width: self.width.min(texture.width()),
                height: self.height.min(texture.height()),
                depth_or_array_layers: 1,
            },
        );
        self.pending[slot] = Some(Pending { frame: k, submission: None, mapped: None });
    }

    /// Notes that the commands holding frame `k`'s copy were submitted as `index`, and asks for
    /// its buffer to be mapped.
    pub fn submitted(&mut self, k: usize, index: wgpu::SubmissionIndex) {
        let slot = k % self.buffers.len();
        if let Some(p) = self.pending[slot].as_mut() {
            let (tx, rx) = mpsc::channel();
            self.buffers[slot].map_async(wgpu::MapMode::Read, .., move |r| {
                let _ = tx.send(r);
            });
            p.submission = Some(index);
            p.mapped = Some(rx);
        }
    }

    /// Waits for frame `k` and appends its pixels to `rgba` (tightly packed RGBA8 rows, top row
    /// first, `width * height * 4` bytes). Appends nothing when no copy of frame `k` is pending.
    pub fn finish_into(&mut self, device: &wgpu::Device, k: usize, rgba: &mut Vec<u8>) -> Result<(), RenderError> {
        let slot = k % self.buffers.len();
        let Some(p) = self.pending[slot].take() else {
            return Ok(());
        };
        debug_assert_eq!(p.frame, k);
        let err = |m: String| RenderError::Readback(m);
        device
            .poll(wgpu::PollType::Wait { submission_index: p.submission, timeout: None })
            .map_err(|e| err(e.to_string()))?;
        if let Some(rx) = p.mapped {
            rx.recv().map_err(|e| err(e.to_string()))?.map_err(|e| err(e.to_string()))?;
        }
        self.copy_out(slot, rgba)
    }

    /// Appends the mapped buffer of `slot` to `rgba` (unpadded) and unmaps it.
    fn copy_out(&mut self, slot: usize, rgba: &mut Vec<u8>) -> Result<(), RenderError> {
        let err = |m: String| RenderError::Readback(m);
        let unpadded = (self.width * 4) as usize;
        rgba.reserve(unpadded * self.height as usize);
        let buffer = &self.buffers[slot];
        {
            let view = buffer.get_mapped_range(..).map_err(|e| err(e.to_string()))?;
            if self.padded_row as usize == unpadded {
                // Rows need no unpadding (widths that are multiples of 64): one copy.
                rgba.extend_from_slice(&view);
            } else {
                for row in view.chunks_exact(self.padded_row as usize) {
                    rgba.extend_from_slice(&row[..unpadded]);
                }
            }
        }
        buffer.unmap();
        Ok(())
    }

    /// [`Readback::finish_into`] without waiting: appends frame `k`'s pixels and returns true
    /// once its buffer is mapped, else returns false and keeps it pending (the web build, whose
    /// page may not block; natively it polls the device once).
    pub fn try_finish_into(
        &mut self,
        device: &wgpu::Device,
        k: usize,
        rgba: &mut Vec<u8>,
    ) -> Result<bool, RenderError> {
        let slot = k % self.buffers.len();
        let Some(p) = self.pending[slot].as_ref() else {
            return Ok(false);
        };
        let err = |m: String| RenderError::Readback(m);
        if p.mapped.is_none() {
            return Ok(false);
        }
        device.poll(wgpu::PollType::Poll).map_err(|e| err(e.to_string()))?;
        let result = match p.mapped.as_ref().map(|rx| rx.try_recv()) {
            Some(Ok(r)) => r,
            Some(Err(mpsc::TryRecvError::Empty)) => return Ok(false),
            Some(Err(e)) => return Err(err(e.to_string())),
            None => return Ok(false),
        };
        self.pending[slot] = None;
        result.map_err(|e| err(e.to_string()))?;
        self.copy_out(slot, rgba)?;
        Ok(true)
    }

    /// Copies `texture` to the CPU and waits: a one-shot [`Readback::copy`], submit and
    /// [`Readback::finish_into`].
    pub fn read(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        texture: &wgpu::Texture,
    ) -> Result<Vec<u8>, RenderError> {
        let mut encoder =
            device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("nhsim readback") });
        self.copy(&mut encoder, texture, 0);
        let index = queue.submit(Some(encoder.finish()));
        self.submitted(0, index);
        let mut rgba = Vec::new();
        self.finish_into(device, 0, &mut rgba)?;
        Ok(rgba)
    }
}
