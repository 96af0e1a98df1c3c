//! The web page's entry (wasm32): [`WebHandle`] starts [`NhsimApp`] in a canvas with eframe's
//! web runner, and is the page's JavaScript hook (`web/index.html` wraps it as `window.nhsim`).
//!
//! The page's address holds the link of the state shown (`#scene=…&set=…`): the app opens the
//! link it finds there and writes the new one back (`history.replaceState`) whenever a panel
//! edit, a drag or an action changes the state.

use wasm_bindgen::prelude::*;

use super::shell::{NhsimApp, StartOptions};
use crate::scene::link::Link;

/// The running app, for the page.
#[wasm_bindgen]
pub struct WebHandle {
    runner: eframe::WebRunner,
}

fn js_error(e: impl std::fmt::Display) -> JsValue {
    JsValue::from(js_sys::Error::new(&e.to_string()))
}

/// What the app opens on for the page's address fragment `hash` (`#scene=…`, or empty).
fn start_options(hash: &str) -> StartOptions {
    let hash = hash.trim_start_matches('#');
    if hash.is_empty() {
        return StartOptions::default();
    }
    match Link::parse(hash).and_then(|l| Ok((l.source()?, l))) {
        Ok((source, link)) => {
            StartOptions { scene: Some(source), overrides: link.overrides, t: link.t, error: None, lesson: None }
        }
        Err(e) => StartOptions { error: Some(e.to_string()), ..StartOptions::default() },
    }
}

/// Writes `#fragment` into the page's address without a reload or a history entry.
fn show_link(fragment: &str) {
    if let Some(history) = web_sys::window().and_then(|w| w.history().ok()) {
        let _ = history.replace_state_with_url(&JsValue::NULL, "", Some(&format!("#{fragment}")));
    }
}

#[wasm_bindgen]
impl WebHandle {
    /// A handle with the console logger installed (warnings and nhsim's timing lines).
    #[wasm_bindgen(constructor)]
    #[allow(clippy::new_without_default)]
    pub fn new() -> WebHandle {
        let _ = eframe::WebLogger::init(log::LevelFilter::Info);
        WebHandle { runner: eframe::WebRunner::new() }
    }

    /// Starts the app in `canvas` on the link of the page's address (the default scene without
    /// one; a bad link shows the default scene and the error).
    pub async fn start(&self, canvas: web_sys::HtmlCanvasElement) -> Result<(), JsValue> {
        let hash = web_sys::window().and_then(|w| w.location().hash().ok()).unwrap_or_default();
        let opts = start_options(&hash);
        let web_options =
            eframe::WebOptions { wgpu_options: super::view::wgpu_options(), ..eframe::WebOptions::default() };
        self.runner
            .start(
                canvas,
                web_options,
                Box::new(move |cc| {
                    let mut app = NhsimApp::new(cc, opts);
                    app.on_link(Box::new(show_link));
                    Ok(Box::new(app))
                }),
            )
            .await
    }

    fn with_app<R>(&self, f: impl FnOnce(&mut NhsimApp) -> R) -> Result<R, JsValue> {
        let mut app = self.runner.app_mut::<NhsimApp>().ok_or_else(|| js_error("the app is not running"))?;
        let r = f(&mut app);
        app.repaint();
        Ok(r)
    }

    /// The run's results as `nhsim run --json` prints them (JSON text).
    pub fn results(&self) -> Result<String, JsValue> {
        self.with_app(|a| a.results_json())
    }

    /// Sets one scene value as `--set PATH=VALUE` does, and re-simulates.
    pub fn set(&self, path: &str, value: &str) -> Result<(), JsValue> {
        self.with_app(|a| a.set(path, value))?.map_err(js_error)
    }

    /// Opens the shipped scene `name`.
    pub fn scene(&self, name: &str) -> Result<(), JsValue> {
        self.with_app(|a| a.open_scene(name))?.map_err(js_error)
    }

    /// The name of the scene shown.
    pub fn scene_name(&self) -> Result<String, JsValue> {
        self.with_app(|a| a.scene_name())
    }

    /// The link of the state shown, as a fragment (`scene=…&set=…`).
    pub fn link(&self) -> Result<String, JsValue> {
        self.with_app(|a| a.link().map(|l| l.fragment()).unwrap_or_default())
    }

    /// The `--set` overrides of the state shown, one per entry.
    pub fn overrides(&self) -> Result<Vec<String>, JsValue> {
        self.with_app(|a| a.overrides())
    }

    /// Opens a link (`#scene=…`, a fragment, or a whole address).
    pub fn open_link(&self, link: &str) -> Result<(), JsValue> {
        let link = Link::parse(link).map_err(js_error)?;
        self.with_app(|a| a.open_link(&link))?.map_err(js_error)
    }

    /// The scene shown as a TOML file, every change applied.
    pub fn scene_toml(&self) -> Result<String, JsValue> {
        self.with_app(|a| a.scene_toml().map(|(t, _)| t))?.map_err(js_error)
    }

    /// Opens the scene file `text` called `name` (as dropping it on the page does).
    pub fn load_toml(&self, name: &str, text: &str) -> Result<(), JsValue> {
        let source = crate::scene::TextScene::source(name, text.to_string());
        self.with_app(|a| a.load(source, Vec::new()))?.map_err(js_error)
    }

    /// Re-simulates the scene shown and returns the seconds the simulation took.
    pub fn resimulate(&self) -> Result<f64, JsValue> {
        self.with_app(|a| a.resimulate())?.map_err(js_error)
    }

    /// Seconds the last load or re-simulation took.
    pub fn last_simulate_s(&self) -> Result<f64, JsValue> {
        self.with_app(|a| a.last_simulate_s())
    }

    /// The error the panel shows, if any.
    pub fn error(&self) -> Result<Option<String>, JsValue> {
        self.with_app(|a| a.error())
    }

    /// True once the app has drawn a frame.
    pub fn drew_a_frame(&self) -> bool {
        self.with_app(|a| a.drew_a_frame()).unwrap_or(false)
    }

    /// Where a part of the layout is, in CSS pixels `[x, y, width, height]`: `"view"` (the 3D
    /// view), `"picker"` (the scene picker), `"picker:NAME"` (a scene in its open list),
    /// `"save_frame"` and `"record_gif"` (the bar's buttons).
    pub fn ui_rect(&self, name: &str) -> Result<Option<Vec<f32>>, JsValue> {
        self.with_app(|a| a.ui_rect(name).map(|r| vec![r.min.x, r.min.y, r.width(), r.height()]))
    }

    /// Where the draggable handles are, in CSS pixels: `[x0, y0, x1, y1, …]` (NaN for one out of
    /// view).
    pub fn handles(&self) -> Result<Vec<f32>, JsValue> {
        self.with_app(|a| {
            a.handle_positions().into_iter().flat_map(|p| p.map_or([f32::NAN; 2], |p| [p.x, p.y])).collect()
        })
    }

    /// The name and size in bytes of the last file offered as a download (`["", 0]` before one).
    pub fn last_download(&self) -> Vec<JsValue> {
        super::files::LAST_DOWNLOAD.with(|d| match &*d.borrow() {
            Some((name, bytes)) => vec![JsValue::from(name.as_str()), JsValue::from(bytes.len() as f64)],
            None => vec![JsValue::from(""), JsValue::from(0.0)],
        })
    }

    /// The text of the last download (a saved scene), if it is UTF-8.
    pub fn last_download_text(&self) -> Option<String> {
        super::files::LAST_DOWNLOAD.with(|d| d.borrow().as_ref().and_then(|(_, b)| String::from_utf8(b.clone()).ok()))
    }

    /// True when the app has panicked (the page then shows the message).
    pub fn has_panicked(&self) -> bool {
        self.runner.has_panicked()
    }

    /// The panic's message, if it panicked.
    pub fn panic_message(&self) -> Option<String> {
        self.runner.panic_summary().map(|s| s.message())
    }
}
