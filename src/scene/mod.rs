//! Scene files: TOML -> validated configuration -> a simulated [`Scenario`].
//!
//! A scene is one TOML file in `scenes/`. Its top level names the scenario family and carries the
//! `[sim]` table (`dt`, `duration`); the rest are the scenario's own tables, deserialised straight
//! into the scenario's `pub` parameter structs. Unknown keys are rejected, every value is checked
//! against the range its parameter declares ([`crate::sim::params::Tunable`]), and every error
//! names the file, line and column, the field, and what was expected.
//!
//! `--set PATH=VALUE` overrides ([`apply_override`]) edit the parsed document before it is
//! deserialised; an error in an overridden field names the `--set` argument instead of a line.

pub mod families;
pub mod link;
mod overrides;
mod registry;
pub mod shipped;
mod spans;
pub mod summary;

pub use families::SceneConfig;
pub use overrides::apply_override;
pub use registry::scenario_kinds;
pub use shipped::{ShippedScene, SHIPPED};
pub use summary::scenario_summary;

use crate::sim::scenario::Scenario;
use crate::sim::SimError;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Where an error points: a place in a file, or a `--set` argument.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// `file:line:col` (1-based).
    File {
        /// File name as given.
        file: String,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        col: usize,
    },
    /// The file as a whole (no better location is known).
    WholeFile(String),
    /// A `--set` argument.
    Override(String),
}

impl std::fmt::Display for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Origin::File { file, line, col } => write!(f, "{file}:{line}:{col}"),
            Origin::WholeFile(file) => write!(f, "{file}"),
            Origin::Override(arg) => write!(f, "--set {arg}"),
        }
    }
}

/// Why a scene could not be loaded. The `Display` text is one line, fit for stderr.
#[derive(Debug, Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{path}: cannot read scene file: {source}")]
    Io {
        /// The path.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file is not valid TOML.
    #[error("{origin}: invalid TOML: {message}")]
    Syntax {
        /// Where.
        origin: Origin,
        /// The parser's message.
        message: String,
    },
    /// A field is missing, unknown, of the wrong type or out of range.
    #[error("{origin}: field `{field}`: {message}")]
    Field {
        /// Where.
        origin: Origin,
        /// Dotted path of the field (`lie_bracket.epsilon`, `obstacles.0.xp`).
        field: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// The scene was accepted but its run failed: it diverged, a planner found no solution, the
    /// state reached a transform's singular set, or the run needs more work than its budget.
    #[error("{origin}: the run failed: {message}")]
    Run {
        /// The scene file.
        origin: Origin,
        /// What happened, and when.
        message: String,
    },
    /// A link (`nhsim:#scene=…`) is malformed.
    #[error("link: {message}")]
    Link {
        /// What is wrong.
        message: String,
    },
    /// A `--set` argument is malformed or names a path that cannot be set.
    #[error("--set {arg}: {message}")]
    Override {
        /// The argument as given.
        arg: String,
        /// What is wrong.
        message: String,
    },
}

/// A loaded, validated and simulated scene.
pub struct LoadedScene {
    /// Where it came from.
    pub source: SceneSource,
    /// The file it came from (for a shipped scene, `scenes/<name>.toml`, its place in the source).
    pub path: PathBuf,
    /// The file stem (`ch2_lie_bracket`).
    pub name: String,
    /// The scenario, already simulated over its horizon.
    pub scenario: Box<dyn Scenario>,
    /// The resolved scene (the file with every `--set` applied) as TOML text: written beside
    /// recordings so that they can be reproduced.
    pub resolved: String,
}

impl std::fmt::Debug for LoadedScene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LoadedScene").field("path", &self.path).field("name", &self.name).finish_non_exhaustive()
    }
}

/// Largest scene file nhsim reads (4 MiB; the shipped scenes are a few kB).
pub const MAX_SCENE_BYTES: u64 = 4 << 20;

/// Reads a scene file: a regular file (a FIFO or a device is refused before it is opened, so
/// nothing blocks or streams forever) of at most [`MAX_SCENE_BYTES`], as UTF-8.
pub fn read_scene_text(path: &Path) -> Result<String, SceneError> {
    use std::io::Read;
    let err = |source: std::io::Error| SceneError::Io { path: path.display().to_string(), source };
    let refuse = |why: String| err(std::io::Error::new(std::io::ErrorKind::InvalidInput, why));
    let meta = std::fs::metadata(path).map_err(err)?;
    if !meta.is_file() {
        let kind = if meta.is_dir() { "a directory" } else { "not a regular file (a FIFO, socket or device)" };
        return Err(refuse(format!("{kind}; expected a TOML scene file")));
    }
    let too_large = || refuse(format!("larger than {} MiB; a scene file is a few kB of TOML", MAX_SCENE_BYTES >> 20));
    if meta.len() > MAX_SCENE_BYTES {
        return Err(too_large());
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path).and_then(|f| f.take(MAX_SCENE_BYTES + 1).read_to_end(&mut bytes)).map_err(err)?;
    if bytes.len() as u64 > MAX_SCENE_BYTES {
        return Err(too_large());
    }
    String::from_utf8(bytes)
        .map_err(|e| refuse(format!("not UTF-8 text (invalid byte at offset {})", e.utf8_error().valid_up_to())))
}

/// Loads, validates and simulates the scene file at `path`, with `--set` overrides applied.
pub fn load_file(path: &Path, overrides: &[String]) -> Result<LoadedScene, SceneError> {
    let text = read_scene_text(path)?;
    let mut scene = load_str(&text, &path.display().to_string(), overrides)?;
    scene.path = path.to_path_buf();
    scene.source = SceneSource::File(path.to_path_buf());
    scene.name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    Ok(scene)
}

/// Loads a scene from TOML text; `file` names it in error messages.
pub fn load_str(text: &str, file: &str, overrides: &[String]) -> Result<LoadedScene, SceneError> {
    let spans = spans::SpanIndex::parse(text, file)?;
    let mut doc: toml::Table = toml::from_str(text).map_err(|e| SceneError::Syntax {
        origin: spans.origin_of_range(e.span()),
        message: e.message().trim().to_string(),
    })?;
    let mut overridden: Vec<(String, String)> = Vec::new();
    for arg in overrides {
        let path = apply_override(&mut doc, arg)?;
        overridden.push((path, arg.clone()));
    }
    let locate = |field: &str| -> Origin {
        // The most specific override that covers the field wins; otherwise the file position.
        if let Some((_, arg)) = overridden
            .iter()
            .rev()
            .find(|(p, _)| field == p || field.starts_with(&format!("{p}.")) || p.starts_with(&format!("{field}.")))
        {
            return Origin::Override(arg.clone());
        }
        spans.origin_of_field(field)
    };
    check_array_lengths(&doc, "", &locate)?;
    let kind = match doc.get("scenario") {
        Some(toml::Value::String(s)) => s.clone(),
        Some(other) => {
            return Err(SceneError::Field {
                origin: locate("scenario"),
                field: "scenario".into(),
                message: format!("expected a string, one of {}, got {}", registry::kinds_in_words(), other.type_str()),
            })
        }
        None => {
            return Err(SceneError::Field {
                origin: Origin::WholeFile(file.to_string()),
                field: "scenario".into(),
                message: format!("missing; expected one of {}", registry::kinds_in_words()),
            })
        }
    };
    let scenario = registry::build(&kind, &doc, &locate)?;
    let resolved = toml::to_string_pretty(&doc).unwrap_or_else(|_| text.to_string());
    let source = SceneSource::File(PathBuf::from(file));
    Ok(LoadedScene { source, path: PathBuf::from(file), name: file.to_string(), scenario, resolved })
}

/// Longest array a scene may hold (the shipped scenes' longest has a few dozen entries); longer
/// ones are refused before any value is collected, so that a million-entry array costs no more
/// than its parse.
pub const MAX_ARRAY_LEN: usize = 10_000;

/// Refuses any array of `table` (at any depth) longer than [`MAX_ARRAY_LEN`], naming its field.
fn check_array_lengths(table: &toml::Table, prefix: &str, locate: &dyn Fn(&str) -> Origin) -> Result<(), SceneError> {
    fn walk(v: &toml::Value, path: &str, locate: &dyn Fn(&str) -> Origin) -> Result<(), SceneError> {
        match v {
            toml::Value::Array(a) if a.len() > MAX_ARRAY_LEN => Err(SceneError::Field {
                origin: locate(path),
                field: path.to_string(),
                message: format!("expected at most {MAX_ARRAY_LEN} entries, got {}", a.len()),
            }),
            toml::Value::Array(a) => {
                a.iter().enumerate().try_for_each(|(i, item)| walk(item, &format!("{path}.{i}"), locate))
            }
            toml::Value::Table(t) => check_array_lengths(t, path, locate),
            _ => Ok(()),
        }
    }
    for (key, value) in table {
        let path = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
        walk(value, &path, locate)?;
    }
    Ok(())
}

/// Turns a core error raised while building or simulating into a scene error: a refused
/// parameter at its field (its line in the file, or its `--set` argument), a failed run against
/// the scene as a whole.
pub(crate) fn sim_error(e: SimError, locate: &dyn Fn(&str) -> Origin) -> SceneError {
    match e {
        SimError::InvalidParameter { name, expected, got } => {
            SceneError::Field { origin: locate(&name), field: name, message: format!("expected {expected}, got {got}") }
        }
        other => SceneError::Run { origin: locate(""), message: other.to_string() },
    }
}

/// Where a scene comes from: a file on disk, or one of the scenes shipped in the binary.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SceneSource {
    /// A TOML file.
    File(PathBuf),
    /// A shipped scene ([`SHIPPED`]).
    Shipped(&'static ShippedScene),
    /// A scene file's text held in memory: one a link carried, or one dropped on the web page.
    Text(std::sync::Arc<TextScene>),
}

/// A scene file's text with the name it goes by.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TextScene {
    /// The name (a file stem: `my_scene`).
    pub name: String,
    /// The TOML text.
    pub text: String,
}

impl TextScene {
    /// A [`SceneSource::Text`] of `text` called `name` (a trailing `.toml` is dropped).
    pub fn source(name: &str, text: String) -> SceneSource {
        let name = name.strip_suffix(".toml").unwrap_or(name).to_string();
        SceneSource::Text(std::sync::Arc::new(TextScene { name, text }))
    }
}

impl SceneSource {
    /// Resolves a scene argument: an existing path is a file; otherwise a shipped scene's name
    /// (with or without `.toml`); otherwise an error listing the shipped names.
    pub fn resolve(arg: &str) -> Result<Self, SceneError> {
        let p = PathBuf::from(arg);
        if p.exists() || p.is_symlink() {
            return Ok(SceneSource::File(p));
        }
        Self::shipped(arg)
    }

    /// The shipped scene called `name` (with or without `.toml`), or an error listing the names.
    pub fn shipped(name: &str) -> Result<Self, SceneError> {
        if let Some(s) = shipped::find(name) {
            return Ok(SceneSource::Shipped(s));
        }
        let arg = name;
        let names: Vec<&str> = SHIPPED.iter().map(|s| s.name).collect();
        Err(SceneError::Io {
            path: arg.to_string(),
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!("no such file, and no shipped scene of that name (shipped: {})", names.join(", ")),
            ),
        })
    }

    /// The scene's name: the file stem, or the shipped name.
    pub fn name(&self) -> String {
        match self {
            SceneSource::File(p) => p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
            SceneSource::Shipped(s) => s.name.to_string(),
            SceneSource::Text(t) => t.name.clone(),
        }
    }

    /// How errors and titles name it: the path, or `scenes/<name>.toml`.
    pub fn label(&self) -> String {
        match self {
            SceneSource::File(p) => p.display().to_string(),
            SceneSource::Shipped(s) => s.label(),
            SceneSource::Text(t) => format!("{}.toml", t.name),
        }
    }

    /// Loads, validates and simulates it with `--set` overrides applied.
    pub fn load(&self, overrides: &[String]) -> Result<LoadedScene, SceneError> {
        match self {
            SceneSource::File(p) => load_file(p, overrides),
            SceneSource::Shipped(s) => {
                let mut scene = load_str(s.text, &s.label(), overrides)?;
                scene.path = PathBuf::from(s.label());
                scene.source = SceneSource::Shipped(s);
                scene.name = s.name.to_string();
                Ok(scene)
            }
            SceneSource::Text(t) => {
                let mut scene = load_str(&t.text, &self.label(), overrides)?;
                scene.source = self.clone();
                scene.name = t.name.clone();
                Ok(scene)
            }
        }
    }

    /// The scene file's text: read from disk, or the one held.
    pub fn text(&self) -> Result<String, SceneError> {
        match self {
            SceneSource::File(p) => read_scene_text(p),
            SceneSource::Shipped(s) => Ok(s.text.to_string()),
            SceneSource::Text(t) => Ok(t.text.clone()),
        }
    }
}

/// The scene files in `dir` (`*.toml`), sorted by name.
pub fn list_scenes(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|x| x == "toml")).collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// The scene sources the app's picker offers beside `current`: the `*.toml` files of its folder
/// for a file (the file itself first when the folder listing misses it), the shipped scenes
/// otherwise; with the index of `current` among them.
pub fn picker_sources(current: &SceneSource) -> (Vec<SceneSource>, usize) {
    match current {
        SceneSource::File(p) => {
            let dir = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
            let mut files: Vec<SceneSource> = list_scenes(dir).into_iter().map(SceneSource::File).collect();
            let same = |s: &SceneSource| match s {
                SceneSource::File(f) => same_file(f, p),
                SceneSource::Shipped(_) | SceneSource::Text(_) => false,
            };
            match files.iter().position(same) {
                Some(i) => (files, i),
                None => {
                    files.insert(0, current.clone());
                    (files, 0)
                }
            }
        }
        SceneSource::Shipped(s) => {
            let all: Vec<SceneSource> = SHIPPED.iter().map(SceneSource::Shipped).collect();
            let i = SHIPPED.iter().position(|x| x.name == s.name).unwrap_or(0);
            (all, i)
        }
        // The shipped scenes, then the one in memory.
        SceneSource::Text(_) => {
            let mut all: Vec<SceneSource> = SHIPPED.iter().map(SceneSource::Shipped).collect();
            all.push(current.clone());
            let i = all.len() - 1;
            (all, i)
        }
    }
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}
