//! The app's remembered settings: a small TOML file in the user's config directory
//! (`$NHSIM_CONFIG_DIR`, else `$XDG_CONFIG_HOME/nhsim`, else `~/.config/nhsim`), written whole
//! through [`crate::output::atomic`]. Today it holds the UI scale that Ctrl + / Ctrl − set.

use std::path::{Path, PathBuf};

/// The settings file's name in its directory.
pub const FILE_NAME: &str = "settings.toml";

/// Smallest and largest UI scale kept (egui's zoom factor).
pub const SCALE_RANGE: (f32, f32) = (0.5, 3.0);

/// What the app remembers between runs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Settings {
    /// The UI scale (egui zoom factor; 1 = normal, 1.5 for a projector).
    pub ui_scale: f32,
}

impl Default for Settings {
    fn default() -> Self {
        Settings { ui_scale: 1.0 }
    }
}

impl Settings {
    /// `s` with the scale made finite and clamped to [`SCALE_RANGE`].
    fn sane(mut self) -> Self {
        self.ui_scale = if self.ui_scale.is_finite() { self.ui_scale.clamp(SCALE_RANGE.0, SCALE_RANGE.1) } else { 1.0 };
        self
    }
}

/// The directory the settings live in, if one can be named.
pub fn config_dir() -> Option<PathBuf> {
    let var = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty()).map(PathBuf::from);
    var("NHSIM_CONFIG_DIR")
        .or_else(|| var("XDG_CONFIG_HOME").map(|d| d.join("nhsim")))
        .or_else(|| var("HOME").map(|h| h.join(".config").join("nhsim")))
}

/// The settings in `dir` (the defaults when the file is missing or unreadable: a settings file
/// never stops the app).
pub fn load_from(dir: &Path) -> Settings {
    let path = dir.join(FILE_NAME);
    let text = std::fs::metadata(&path)
        .ok()
        .filter(|m| m.is_file() && m.len() < 64 * 1024)
        .and_then(|_| std::fs::read_to_string(&path).ok());
    match text.map(|t| toml::from_str::<Settings>(&t)) {
        Some(Ok(s)) => s.sane(),
        Some(Err(e)) => {
            log::warn!("{}: ignored ({})", path.display(), e.message());
            Settings::default()
        }
        None => Settings::default(),
    }
}

/// Writes `s` to `dir` (created when missing), whole or not at all.
pub fn save_to(dir: &Path, s: &Settings) -> Result<(), crate::output::OutputError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| crate::output::OutputError::CreateDir { path: dir.to_path_buf(), source: e })?;
    let text = format!(
        "# nhsim's remembered settings (Ctrl + / Ctrl − in the app set ui_scale)\nui_scale = {}\n",
        s.sane().ui_scale
    );
    crate::output::atomic::write_file(&dir.join(FILE_NAME), text.as_bytes())
}

/// The settings of [`config_dir`] (the defaults without one).
pub fn load() -> Settings {
    config_dir().map_or_else(Settings::default, |d| load_from(&d))
}

/// Saves to [`config_dir`]; a failure is logged, not fatal.
pub fn save(s: &Settings) {
    if let Some(d) = config_dir() {
        if let Err(e) = save_to(&d, s) {
            log::warn!("cannot remember the settings: {e}");
        }
    }
}
