//! The bar above the layout: what only the app has (the recorder and the figures have no use
//! for it) — copy the link, save the scene, open a scene, save the frame shown, record the next
//! seconds to a GIF — and the state of its captures.

use super::view::Capture;
use crate::output::gif::GifWriter;

/// Frames per second of scene time in a GIF the app records.
pub(super) const GIF_FPS: f64 = 15.0;
/// Widest GIF the app records (pixels); a wider view is scaled down to this.
pub(super) const GIF_MAX_WIDTH: u32 = 640;
/// Longest GIF the app records, s.
pub(super) const GIF_MAX_SECONDS: f64 = 30.0;

/// What the user asked of the bar this frame.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum BarAction {
    /// Copy the link of the state shown.
    CopyLink,
    /// Save the scene (every change applied) as TOML.
    SaveScene,
    /// Open the browser's file picker for a scene.
    #[cfg(target_arch = "wasm32")]
    PickFile,
    /// Open the scene file at this path.
    #[cfg(not(target_arch = "wasm32"))]
    OpenPath(String),
    /// Open this link.
    OpenLink(String),
    /// Save the 3D view as PNG.
    SaveFrame,
    /// Record the next seconds of scene time to a GIF.
    RecordGif(f64),
}

/// A captured frame: RGBA8 rows, top first, and its size.
pub(super) type Frame = (Vec<u8>, [u32; 2]);

/// A "save frame" in progress.
pub(super) struct Snapshot {
    /// Its size (the view's).
    pub size: [u32; 2],
    /// Its target, once drawn.
    pub capture: Option<Capture>,
}

/// A GIF being recorded: frame `k` shows `t0 + k / GIF_FPS`.
struct GifRecording {
    size: [u32; 2],
    t0: f64,
    frames: usize,
    /// Frames drawn and copied so far.
    requested: usize,
    capture: Option<Capture>,
    writer: Option<GifWriter<Vec<u8>>>,
}

/// The bar's state.
pub(super) struct Share {
    /// Natively, the folder saved files go to.
    pub save_dir: String,
    /// The last thing done, in words.
    pub status: String,
    /// The link last copied (shown for selecting by hand).
    pub link_shown: String,
    /// Seconds the GIF button records.
    pub gif_seconds: f64,
    /// A path or link typed to open.
    open_text: String,
    /// A "save frame" in progress.
    pub snapshot: Option<Snapshot>,
    gif: Option<GifRecording>,
}

impl Default for Share {
    fn default() -> Self {
        Share {
            save_dir: ".".into(),
            status: String::new(),
            link_shown: String::new(),
            gif_seconds: 3.0,
            open_text: String::new(),
            snapshot: None,
            gif: None,
        }
    }
}

impl Share {
    /// True while a capture is under way (the app keeps drawing frames).
    pub fn busy(&self) -> bool {
        self.gif.is_some() || self.snapshot.is_some()
    }

    /// Starts a GIF of `seconds` from `t` (earlier when the run ends before), at most
    /// [`GIF_MAX_WIDTH`] wide.
    pub fn start_gif(&mut self, view: [u32; 2], seconds: f64, t: f64, horizon: f64, name: &str) {
        let seconds = seconds.clamp(1.0 / GIF_FPS, GIF_MAX_SECONDS);
        let scale = (f64::from(GIF_MAX_WIDTH) / f64::from(view[0].max(1))).min(1.0);
        let size = [
            ((f64::from(view[0]) * scale).round() as u32).max(16),
            ((f64::from(view[1]) * scale).round() as u32).max(16),
        ];
        let t0 = if t + seconds > horizon { (horizon - seconds).max(0.0) } else { t };
        let frames = ((seconds.min(horizon - t0).max(0.0) * GIF_FPS + 1e-9).floor() as usize + 1).max(1);
        match GifWriter::new(Vec::new(), size[0], size[1], GIF_FPS) {
            Ok(w) => {
                self.gif = Some(GifRecording { size, t0, frames, requested: 0, capture: None, writer: Some(w) });
                self.status = format!("recording {frames} frames of {name}…");
            }
            Err(e) => self.status = format!("cannot record a GIF: {e}"),
        }
    }

    /// The time of the next GIF frame to draw, when one is due (none is in flight).
    pub fn gif_frame_due(&self) -> Option<f64> {
        let g = self.gif.as_ref()?;
        let busy = g.capture.as_ref().is_some_and(Capture::busy);
        (!busy && g.requested < g.frames).then(|| g.t0 + g.requested as f64 / GIF_FPS)
    }

    /// The GIF's capture target (made on first use).
    pub fn gif_capture(&mut self, device: &wgpu::Device) -> Option<&mut Capture> {
        let g = self.gif.as_mut()?;
        let size = g.size;
        Some(g.capture.get_or_insert_with(|| Capture::new(device, size)))
    }

    /// Notes the submission of this frame's copies.
    pub fn submitted(&mut self, index: wgpu::SubmissionIndex, gif: bool, snapshot: bool) {
        if gif {
            if let Some(g) = self.gif.as_mut() {
                if let Some(c) = g.capture.as_mut() {
                    c.submitted(index.clone());
                    g.requested += 1;
                }
            }
        }
        if snapshot {
            if let Some(c) = self.snapshot.as_mut().and_then(|s| s.capture.as_mut()) {
                c.submitted(index);
            }
        }
    }

    /// Adds the GIF frame that arrived; the GIF's bytes once the last one has.
    pub fn collect_gif(&mut self, device: &wgpu::Device) -> Option<Result<Vec<u8>, String>> {
        let g = self.gif.as_mut()?;
        let mut failed = None;
        if let Some(c) = g.capture.as_mut() {
            match c.take(device) {
                Ok(Some(mut rgba)) => {
                    if let Some(w) = g.writer.as_mut() {
                        if let Err(e) = w.push(&mut rgba) {
                            failed = Some(e);
                        }
                    }
                }
                Ok(None) => {}
                Err(e) => failed = Some(e),
            }
        }
        let busy = g.capture.as_ref().is_some_and(Capture::busy);
        if failed.is_none() && (busy || g.requested < g.frames) {
            self.status = format!("recording GIF frame {} of {}…", g.requested, g.frames);
            return None;
        }
        let writer = g.writer.take();
        self.gif = None;
        Some(match (failed, writer) {
            (Some(e), _) => Err(e),
            (None, Some(w)) => w.finish(),
            (None, None) => Err("no frames".into()),
        })
    }

    /// The saved frame's pixels and size once they arrived.
    pub fn collect_snapshot(&mut self, device: &wgpu::Device) -> Option<Result<Frame, String>> {
        let c = self.snapshot.as_mut()?.capture.as_mut()?;
        let size = c.size();
        let got = c.take(device).transpose()?;
        self.snapshot = None;
        Some(got.map(|rgba| (rgba, size)))
    }
}

/// The bar, above the layout; returns what was asked of it.
pub(super) fn bar_ui(root: &mut egui::Ui, share: &mut Share) -> Option<BarAction> {
    let mut action = None;
    egui::Panel::top("nhsim_share").show(root, |ui| {
        ui.horizontal_wrapped(|ui| {
            if ui.button("Copy link").on_hover_text("the scene and every change, as a link").clicked() {
                action = Some(BarAction::CopyLink);
            }
            if ui.button("Save scene").on_hover_text("the scene with every change, as TOML").clicked() {
                action = Some(BarAction::SaveScene);
            }
            #[cfg(target_arch = "wasm32")]
            if ui.button("Open scene…").on_hover_text("a .toml scene file (or drop one on the page)").clicked() {
                action = Some(BarAction::PickFile);
            }
            ui.separator();
            let save_frame = ui.button("Save frame").on_hover_text("the 3D view as PNG");
            crate::ui::record_rect(ui.ctx(), "save_frame", save_frame.rect);
            if save_frame.clicked() {
                action = Some(BarAction::SaveFrame);
            }
            let recording = share.gif.is_some();
            let record = ui
                .add_enabled(!recording, egui::Button::new("Record GIF"))
                .on_hover_text("the next seconds of the run");
            crate::ui::record_rect(ui.ctx(), "record_gif", record.rect);
            if record.clicked() {
                action = Some(BarAction::RecordGif(share.gif_seconds));
            }
            ui.add(egui::DragValue::new(&mut share.gif_seconds).range(0.5..=GIF_MAX_SECONDS).speed(0.1).suffix(" s"));
            ui.separator();
            let hint = if cfg!(target_arch = "wasm32") { "paste a link" } else { "a scene file or link" };
            let edit = ui.add(egui::TextEdit::singleline(&mut share.open_text).hint_text(hint).desired_width(180.0));
            let enter = edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            if (ui.button("Open").clicked() || enter) && !share.open_text.trim().is_empty() {
                let text = share.open_text.trim().to_string();
                action = Some(open_action(text));
            }
            #[cfg(not(target_arch = "wasm32"))]
            {
                ui.separator();
                ui.label("save to");
                ui.add(egui::TextEdit::singleline(&mut share.save_dir).desired_width(90.0));
            }
            if !share.status.is_empty() {
                ui.separator();
                ui.weak(&share.status);
            }
        });
        if !share.link_shown.is_empty() {
            ui.horizontal(|ui| {
                ui.weak("link:");
                let mut shown = share.link_shown.clone();
                ui.add(
                    egui::TextEdit::singleline(&mut shown)
                        .desired_width(f32::INFINITY)
                        .font(egui::TextStyle::Monospace),
                );
            });
        }
    });
    action
}

/// What "Open" does with `text`: a link opens as one; natively anything else is a path.
fn open_action(text: String) -> BarAction {
    #[cfg(not(target_arch = "wasm32"))]
    if !crate::scene::link::Link::looks_like_link(&text) {
        return BarAction::OpenPath(text);
    }
    BarAction::OpenLink(text)
}
