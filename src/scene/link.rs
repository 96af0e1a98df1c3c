//! Shareable links: a scene and every override in one string, and the state of a scenario as
//! `--set` overrides.
//!
//! A link is a URL fragment, `#scene=ch6_auv_single_obstacle&set=obstacles.0.xp=45&t=12.5`:
//! `scene` names a shipped scene (or `toml` carries a whole scene file, for one that was loaded
//! from disk), each `set` is one `--set PATH=VALUE` in order, `t` the timeline's time. Values are
//! percent-encoded. The web page reads it from its address; natively `nhsim view
//! 'nhsim:#scene=…'`, `nhsim view --link '…'` and `nhsim run --link '…'` take the same string, so a
//! link opened anywhere gives the same run.
//!
//! [`SceneState`] turns what a panel edit, a dragged handle or an action changed into overrides:
//! it records every visited parameter ([`crate::sim::params::Tunable`]) and every
//! [`Scenario::scene_values`] entry as one tree of TOML values, and the overrides are the
//! difference between the tree at load time and now, at the finest path that expresses it (an
//! array whose length changed is set whole).

use super::{SceneError, SceneSource, TextScene};
use crate::sim::params::{toml_float, ParamMeta, ParamVisitor};
use crate::sim::scenario::Scenario;
use toml::{Table, Value};

/// What a link names: a shipped scene, or a whole scene file.
#[derive(Debug, Clone, PartialEq)]
pub enum LinkScene {
    /// A scene shipped in the binary, by name.
    Shipped(String),
    /// A scene file's text (a scene loaded from disk or dropped on the page).
    Toml(String),
}

/// A parsed link.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// The scene.
    pub scene: LinkScene,
    /// `--set PATH=VALUE` overrides, applied in order.
    pub overrides: Vec<String>,
    /// The timeline's time, s.
    pub t: Option<f64>,
}

/// The prefix a native link carries: `nhsim:#scene=…`.
pub const SCHEME: &str = "nhsim:";

/// The longest link accepted (a scene file is at most 4 MiB; its encoding up to three times that).
const MAX_LINK_BYTES: usize = 16 << 20;

fn link_error(message: impl Into<String>) -> SceneError {
    SceneError::Link { message: message.into() }
}

impl Link {
    /// A link to the shipped scene `name` with `overrides`.
    pub fn shipped(name: &str, overrides: Vec<String>) -> Link {
        Link { scene: LinkScene::Shipped(name.to_string()), overrides, t: None }
    }

    /// True when `s` looks like a link rather than a scene name or path: it starts with
    /// `nhsim:`, `#`, or holds a `#scene=` or `#toml=` fragment.
    pub fn looks_like_link(s: &str) -> bool {
        let s = s.trim();
        s.starts_with(SCHEME) || s.starts_with('#') || s.contains("#scene=") || s.contains("#toml=")
    }

    /// Parses `nhsim:#…`, `#…`, a bare fragment `scene=…&…`, or a whole address whose fragment
    /// holds the link (`https://host/nhsim/#scene=…`).
    pub fn parse(s: &str) -> Result<Link, SceneError> {
        let s = s.trim();
        if s.len() > MAX_LINK_BYTES {
            return Err(link_error(format!("longer than {} MiB", MAX_LINK_BYTES >> 20)));
        }
        let s = s.strip_prefix(SCHEME).unwrap_or(s);
        let fragment = match s.find('#') {
            Some(i) => &s[i + 1..],
            None => s,
        };
        let mut scene = None;
        let mut overrides = Vec::new();
        let mut t = None;
        for part in fragment.split('&').filter(|p| !p.is_empty()) {
            let (key, raw) = part.split_once('=').unwrap_or((part, ""));
            let value = percent_decode(raw).map_err(|e| link_error(format!("`{key}`: {e}")))?;
            match key {
                "scene" | "toml" if scene.is_some() => {
                    return Err(link_error("more than one `scene` or `toml`; expected one"));
                }
                "scene" if value.is_empty() => return Err(link_error("`scene` is empty; expected a scene name")),
                "scene" => scene = Some(LinkScene::Shipped(value)),
                "toml" => scene = Some(LinkScene::Toml(value)),
                "set" => overrides.push(value),
                "t" => {
                    let v: f64 = value
                        .parse()
                        .ok()
                        .filter(|v: &f64| v.is_finite() && *v >= 0.0)
                        .ok_or_else(|| link_error(format!("`t`: expected a time in seconds ≥ 0, got `{value}`")))?;
                    t = Some(v);
                }
                other => {
                    return Err(link_error(format!("unknown key `{other}`; expected scene, toml, set or t")));
                }
            }
        }
        let scene = scene.ok_or_else(|| link_error("no `scene=NAME` (or `toml=`) in it"))?;
        Ok(Link { scene, overrides, t })
    }

    /// The fragment, without `#`: `scene=NAME&set=PATH=VALUE&…&t=…`.
    pub fn fragment(&self) -> String {
        let mut parts = vec![match &self.scene {
            LinkScene::Shipped(name) => format!("scene={}", percent_encode(name)),
            LinkScene::Toml(text) => format!("toml={}", percent_encode(text)),
        }];
        parts.extend(self.overrides.iter().map(|o| format!("set={}", percent_encode(o))));
        if let Some(t) = self.t {
            parts.push(format!("t={}", toml_float(t)));
        }
        parts.join("&")
    }

    /// The native form, `nhsim:#…`.
    pub fn to_uri(&self) -> String {
        format!("{SCHEME}#{}", self.fragment())
    }

    /// The scene it names (a `toml` link's text goes by the name `link`).
    pub fn source(&self) -> Result<SceneSource, SceneError> {
        match &self.scene {
            LinkScene::Shipped(name) => SceneSource::shipped(name),
            LinkScene::Toml(text) => Ok(TextScene::source("link", text.clone())),
        }
    }

    /// Loads (and simulates) the scene it names with its overrides.
    pub fn load(&self) -> Result<super::LoadedScene, SceneError> {
        self.source()?.load(&self.overrides)
    }

    /// The link to `source` with `overrides`: by name for a shipped scene, with the whole text
    /// otherwise (a file's text as it is on disk now).
    pub fn to_scene(source: &SceneSource, overrides: Vec<String>, t: Option<f64>) -> Result<Link, SceneError> {
        let scene = match source {
            SceneSource::Shipped(s) => LinkScene::Shipped(s.name.to_string()),
            other => LinkScene::Toml(other.text()?),
        };
        Ok(Link { scene, overrides, t })
    }
}

/// Characters a link leaves as they are: RFC 3986's unreserved ones and a few that read well in
/// a fragment (`=`, `,`, `:`).
fn kept(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b"-._~=,:".contains(&b)
}

/// Percent-encodes `s` (UTF-8) for a link.
pub fn percent_encode(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for &b in s.as_bytes() {
        if kept(b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// Decodes `%XX` escapes (and `+` as a space, as forms send it) into UTF-8 text.
pub fn percent_decode(s: &str) -> Result<String, String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'%' => {
                let hex = bytes.get(i + 1..i + 3).and_then(|h| std::str::from_utf8(h).ok());
                let b = hex.and_then(|h| u8::from_str_radix(h, 16).ok()).ok_or_else(|| {
                    format!("bad escape `{}` at byte {i}; expected % and two hex digits", &s[i..(i + 3).min(s.len())])
                })?;
                out.push(b);
                i += 3;
            }
            b'+' => {
                out.push(b' ');
                i += 1;
            }
            b => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8(out).map_err(|_| "not UTF-8 once decoded".to_string())
}

/// The scene values a scenario holds now, as one tree: every visited parameter at its dotted
/// path, every [`Scenario::scene_values`] entry in place of what was visited below it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SceneState {
    tree: Table,
}

/// Collects visited parameters into a tree.
struct Collect {
    prefix: Vec<String>,
    tree: Table,
}

impl Collect {
    fn put(&mut self, name: &str, value: Value) {
        let path: Vec<String> =
            self.prefix.iter().flat_map(|p| p.split('.')).chain(name.split('.')).map(String::from).collect();
        insert(&mut self.tree, &path, value);
    }
}

impl ParamVisitor for Collect {
    fn real(&mut self, meta: ParamMeta<'_>, value: &mut f64) {
        self.put(meta.name, Value::Float(*value));
    }
    fn integer(&mut self, meta: ParamMeta<'_>, value: &mut usize) {
        self.put(meta.name, i64::try_from(*value).map_or(Value::Float(*value as f64), Value::Integer));
    }
    fn choice(&mut self, meta: ParamMeta<'_>, _options: &[&str], value: &mut String) {
        self.put(meta.name, Value::String(value.clone()));
    }
    fn flag(&mut self, meta: ParamMeta<'_>, value: &mut bool) {
        self.put(meta.name, Value::Boolean(*value));
    }
    fn begin_group(&mut self, name: &str) {
        self.prefix.push(name.to_string());
    }
    fn end_group(&mut self) {
        self.prefix.pop();
    }
}

/// Puts `value` at `path` below `tree`, creating tables on the way (replacing what was there).
fn insert(tree: &mut Table, path: &[String], value: Value) {
    let Some((last, parents)) = path.split_last() else { return };
    let mut cur = tree;
    for seg in parents {
        let slot = cur.entry(seg.clone()).or_insert_with(|| Value::Table(Table::new()));
        if !slot.is_table() {
            *slot = Value::Table(Table::new());
        }
        let Value::Table(t) = slot else { return };
        cur = t;
    }
    cur.insert(last.clone(), value);
}

/// Parses one TOML value (`[1.0, 2.0]`, `{ kind = "hill" }`, `"are"`).
fn parse_value(text: &str) -> Option<Value> {
    format!("v = {text}").parse::<Table>().ok().and_then(|mut t| t.remove("v"))
}

impl SceneState {
    /// The state of `scenario` now.
    pub fn of(scenario: &mut dyn Scenario) -> SceneState {
        let mut c = Collect { prefix: Vec::new(), tree: Table::new() };
        scenario.params().visit(&mut c);
        for (path, text) in scenario.scene_values() {
            if let Some(v) = parse_value(&text) {
                let segs: Vec<String> = path.split('.').map(String::from).collect();
                insert(&mut c.tree, &segs, v);
            }
        }
        SceneState { tree: c.tree }
    }

    /// The `--set PATH=VALUE` overrides that turn the scene in state `before` into this one,
    /// in path order.
    pub fn overrides_since(&self, before: &SceneState) -> Vec<String> {
        let mut out = Vec::new();
        diff_tables(&before.tree, &self.tree, "", &mut out);
        out
    }

    /// [`overrides_since`](Self::overrides_since), said so that they apply to `file` (the scene
    /// file with the overrides it was loaded with): a changed element of an array that `file`
    /// does not hold (a default the scenario filled in) is said as the whole array, since
    /// `--set` cannot index an array that is not there.
    pub fn overrides_for(&self, before: &SceneState, file: &Table) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for o in self.overrides_since(before) {
            let path = o.split_once('=').map_or(o.as_str(), |(p, _)| p);
            let segs: Vec<&str> = path.split('.').collect();
            let absent =
                (1..segs.len()).find(|&i| segs[i].parse::<usize>().is_ok() && lookup(file, &segs[..i]).is_none());
            let said = match absent.and_then(|i| lookup(&self.tree, &segs[..i]).map(|v| (i, v))) {
                Some((i, whole)) => format!("{}={}", segs[..i].join("."), value_text(&indexed_as_array(whole))),
                None => o,
            };
            if !out.contains(&said) {
                out.push(said);
            }
        }
        out
    }
}

/// `v` with every table whose keys are exactly `0`…`n-1` as the array it stands for (visited
/// parameters named `center.0`, `center.1` are collected as such a table).
fn indexed_as_array(v: &Value) -> Value {
    match v {
        Value::Table(t) if !t.is_empty() && (0..t.len()).all(|i| t.contains_key(&i.to_string())) => {
            Value::Array((0..t.len()).map(|i| indexed_as_array(&t[&i.to_string()])).collect())
        }
        Value::Table(t) => Value::Table(t.iter().map(|(k, x)| (k.clone(), indexed_as_array(x))).collect()),
        Value::Array(a) => Value::Array(a.iter().map(indexed_as_array).collect()),
        other => other.clone(),
    }
}

/// The value at `path` below `tree` (numeric segments index arrays).
fn lookup<'a>(tree: &'a Table, path: &[&str]) -> Option<&'a Value> {
    let (first, rest) = path.split_first()?;
    let mut cur = tree.get(*first)?;
    for seg in rest {
        cur = match cur {
            Value::Table(t) => t.get(*seg)?,
            Value::Array(a) => a.get(seg.parse::<usize>().ok()?)?,
            _ => return None,
        };
    }
    Some(cur)
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

fn diff_tables(a: &Table, b: &Table, prefix: &str, out: &mut Vec<String>) {
    for (k, vb) in b {
        let path = join(prefix, k);
        match a.get(k) {
            Some(va) => diff_values(va, vb, &path, out),
            None => out.push(format!("{path}={}", value_text(vb))),
        }
    }
}

fn diff_values(a: &Value, b: &Value, path: &str, out: &mut Vec<String>) {
    match (a, b) {
        // (A key that went away cannot be said with `--set`; the scenarios' tables keep theirs.)
        (Value::Table(ta), Value::Table(tb)) => diff_tables(ta, tb, path, out),
        (Value::Array(xa), Value::Array(xb)) if xa.len() == xb.len() => {
            for (i, (va, vb)) in xa.iter().zip(xb).enumerate() {
                diff_values(va, vb, &join(path, &i.to_string()), out);
            }
        }
        (Value::Float(x), Value::Float(y)) if x.to_bits() == y.to_bits() => {}
        _ if a == b => {}
        _ => out.push(format!("{path}={}", value_text(b))),
    }
}

/// A value as `--set` reads it back exactly (floats to the bit).
fn value_text(v: &Value) -> String {
    match v {
        Value::Float(x) => toml_float(*x),
        Value::Array(items) => format!("[{}]", items.iter().map(value_text).collect::<Vec<_>>().join(", ")),
        Value::Table(t) => {
            let fields: Vec<String> = t.iter().map(|(k, v)| format!("{} = {}", key_text(k), value_text(v))).collect();
            format!("{{ {} }}", fields.join(", "))
        }
        other => other.to_string(),
    }
}

/// A table key, quoted when it is not a bare key.
fn key_text(k: &str) -> String {
    if !k.is_empty() && k.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-') {
        k.to_string()
    } else {
        Value::String(k.to_string()).to_string()
    }
}

/// The scene file `text` with `overrides` applied, as TOML (what "save scene" writes; comments
/// are not kept). Errors as loading would report them.
pub fn resolved_text(text: &str, file: &str, overrides: &[String]) -> Result<String, SceneError> {
    let doc = resolved_doc(text, file, overrides)?;
    toml::to_string_pretty(&doc)
        .map_err(|e| link_error(format!("cannot write the scene as TOML: {}", e.to_string().trim())))
}

/// The scene file `text` parsed, with `overrides` applied. Errors as loading would report them.
pub fn resolved_doc(text: &str, file: &str, overrides: &[String]) -> Result<Table, SceneError> {
    let mut doc: Table = text.parse().map_err(|e: toml::de::Error| SceneError::Syntax {
        origin: super::Origin::WholeFile(file.to_string()),
        message: e.message().trim().to_string(),
    })?;
    for o in overrides {
        super::apply_override(&mut doc, o)?;
    }
    Ok(doc)
}

/// Merges `later` into `earlier`: an override of `later` drops every one of `earlier` for the
/// same path or a path below it, then comes after the rest.
pub fn merge_overrides(earlier: &[String], later: &[String]) -> Vec<String> {
    let path_of = |o: &str| o.split_once('=').map_or(o, |(p, _)| p).trim().to_string();
    let later_paths: Vec<String> = later.iter().map(|o| path_of(o)).collect();
    let covered = |p: &str| later_paths.iter().any(|l| p == l || p.starts_with(&format!("{l}.")));
    earlier.iter().filter(|o| !covered(&path_of(o))).chain(later).cloned().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_link_round_trips_with_awkward_values() {
        let link = Link {
            scene: LinkScene::Shipped("ch6_auv_single_obstacle".into()),
            overrides: vec![
                "obstacles.0.xp=45".into(),
                "controller.u2=\"are\"".into(),
                "x.v=[1.0, -2e-7]".into(),
                "title=a & b # c % d + é".into(),
            ],
            t: Some(12.5),
        };
        let f = link.fragment();
        assert!(f.starts_with("scene=ch6_auv_single_obstacle&set=obstacles.0.xp=45&"), "{f}");
        assert!(!f[1..].contains('#') && f.matches('&').count() == 5, "{f}");
        assert_eq!(Link::parse(&f).unwrap(), link);
        assert_eq!(Link::parse(&link.to_uri()).unwrap(), link);
        assert_eq!(Link::parse(&format!("https://example.org/nhsim/index.html#{f}")).unwrap(), link);
        let toml = Link { scene: LinkScene::Toml("a = 1\n[b]\nc = \"&=#\"\n".into()), overrides: vec![], t: None };
        assert_eq!(Link::parse(&toml.to_uri()).unwrap(), toml);
    }

    #[test]
    fn bad_links_say_what_is_wrong() {
        let msg = |s: &str| Link::parse(s).unwrap_err().to_string();
        assert!(msg("nhsim:#set=a=1").contains("no `scene=NAME`"), "{}", msg("#set=a=1"));
        assert!(msg("#scene=a&scene=b").contains("more than one"));
        assert!(msg("#scene=a&set=x%2").contains("bad escape"));
        assert!(msg("#scene=a&set=x%ff").contains("UTF-8"));
        assert!(msg("#scene=a&foo=1").contains("unknown key `foo`"));
        assert!(msg("#scene=a&t=-1").contains("`t`"));
        assert!(msg("#scene=").contains("empty"));
        assert!(Link::parse("#scene=a").is_ok());
    }

    #[test]
    fn links_are_told_from_names_and_paths() {
        assert!(Link::looks_like_link("nhsim:#scene=ch4_smooth"));
        assert!(Link::looks_like_link("#scene=ch4_smooth"));
        assert!(Link::looks_like_link("http://localhost:8000/#scene=ch4_smooth"));
        assert!(!Link::looks_like_link("ch4_smooth"));
        assert!(!Link::looks_like_link("scenes/ch4_smooth.toml"));
    }

    #[test]
    fn the_state_difference_is_the_finest_override() {
        let tree = |text: &str| SceneState { tree: text.parse().unwrap() };
        let a = tree("x = 1.0\nn = 3\no = [{ k = \"h\", xp = 1.0 }, { k = \"s\", r = 2.0 }]\n[c]\nu = \"are\"\n");
        let b = tree("x = 1.0\nn = 4\no = [{ k = \"h\", xp = 45.5 }, { k = \"s\", r = 2.0 }]\n[c]\nu = \"dre\"\n");
        assert_eq!(b.overrides_since(&a), ["c.u=\"dre\"", "n=4", "o.0.xp=45.5"]);
        let c = tree("x = 1.0\nn = 3\no = [{ k = \"h\", xp = 1.0 }]\n[c]\nu = \"are\"\n");
        assert_eq!(c.overrides_since(&a), ["o=[{ k = \"h\", xp = 1.0 }]"]);
        assert!(a.overrides_since(&a).is_empty());
    }

    #[test]
    fn an_element_of_an_array_the_file_lacks_is_said_whole() {
        let tree = |text: &str| SceneState { tree: text.parse().unwrap() };
        let a = tree("o = [{ xp = 1.0 }]\n[noise]\nsigma = 0.1\nbias = { 0 = 0.0, 1 = 0.0, 2 = 0.0 }\n");
        // Visited parameters `bias.0`… are collected as a table with numeric keys.
        let b = tree("o = [{ xp = 2.0 }]\n[noise]\nsigma = 0.1\nbias = { 0 = 0.0, 1 = 0.0, 2 = 0.5 }\n");
        let file: Table = "o = [{ xp = 1.0 }]\n".parse().unwrap();
        let said = b.overrides_for(&a, &file);
        assert_eq!(said, ["noise.bias=[0.0, 0.0, 0.5]", "o.0.xp=2.0"]);
        // What is said applies to the file and gives the state's array, not a table `{ "2" = … }`.
        let mut doc = file.clone();
        for o in &said {
            crate::scene::apply_override(&mut doc, o).unwrap();
        }
        assert_eq!(lookup(&doc, &["noise", "bias"]).and_then(Value::as_array).map(Vec::len), Some(3));
        assert_eq!(lookup(&doc, &["noise", "bias", "2"]).and_then(Value::as_float), Some(0.5));
        // Where the file holds the array, the finest override stays.
        let file: Table = "o = [{ xp = 1.0 }]\n[noise]\nbias = [0.0, 0.0, 0.0]\n".parse().unwrap();
        assert_eq!(b.overrides_for(&a, &file), b.overrides_since(&a));
    }

    #[test]
    fn later_overrides_replace_earlier_ones_of_the_same_path() {
        let m = merge_overrides(
            &["a.b=1".into(), "obstacles.0.xp=3".into(), "c=2".into()],
            &["obstacles=[]".into(), "a.b=5".into()],
        );
        assert_eq!(m, ["c=2", "obstacles=[]", "a.b=5"]);
    }

    #[test]
    fn resolved_text_applies_the_overrides() {
        let t = resolved_text("scenario = \"x\"\n[sim]\ndt = 0.01\n", "f.toml", &["sim.dt=0.5".into()]).unwrap();
        let doc: Table = t.parse().unwrap();
        assert_eq!(doc["sim"]["dt"].as_float(), Some(0.5));
        assert!(resolved_text("x = ", "f.toml", &[]).unwrap_err().to_string().starts_with("f.toml"));
    }
}
