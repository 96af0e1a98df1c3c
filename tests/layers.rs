//! The layers of ARCHITECTURE.md, checked on the source: the core (`sim`) imports none of the layers
//! above it, and no two modules import each other, directly or around a loop.
//!
//! Every `crate::…` and `super::…` path in `src/` (imports and inline paths, test modules included;
//! comments left out) is resolved to the module it names. The modules compared are the crate's
//! top-level modules and the direct children of `sim`, `scene` and `output` (`sim::control`,
//! `sim::plan`, …): a path from one of them into another is an edge, and the edges must form no
//! cycle.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Layers the core must never import.
const ABOVE_THE_CORE: [&str; 7] = ["scene", "render", "ui", "app", "output", "record", "figures"];

/// Top-level modules whose children are compared as modules of their own.
const SPLIT: [&str; 3] = ["sim", "scene", "output"];

/// The module path of a source file: `src/sim/plan/auv_poly/mod.rs` → `[sim, plan, auv_poly]`.
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).expect("file under src");
    let mut parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    let last = parts.pop().expect("a file name");
    let stem = last.trim_end_matches(".rs").to_string();
    if stem != "mod" && stem != "lib" && stem != "main" {
        parts.push(stem);
    }
    parts
}

/// The unit a path belongs to: `sim::plan::auv_poly::X` → `sim::plan`, `render::camera` →
/// `render`, `sim::SimError` → `sim` (an item of the parent's own file, not a child module).
/// `modules` holds every module path that has a file.
fn unit_of(path: &[String], modules: &BTreeSet<Vec<String>>) -> Option<String> {
    let first = path.first()?;
    if SPLIT.contains(&first.as_str()) && path.len() >= 2 && modules.contains(&path[..2].to_vec()) {
        Some(format!("{first}::{}", path[1]))
    } else {
        Some(first.clone())
    }
}

/// Strips line comments (doc comments included) and string literals' contents, so that only code
/// is scanned.
fn code_only(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let mut in_str = false;
        let mut prev = '\0';
        let mut kept = String::new();
        let chars: Vec<char> = line.chars().collect();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            if !in_str && c == '/' && chars.get(i + 1) == Some(&'/') {
                break;
            }
            if c == '"' && prev != '\\' && !(prev == '\'' && chars.get(i + 1) == Some(&'\'')) {
                in_str = !in_str;
                kept.push(c);
            } else if !in_str {
                kept.push(c);
            }
            prev = if prev == '\\' && c == '\\' { '\0' } else { c };
            i += 1;
        }
        out.push_str(&kept);
        out.push('\n');
    }
    out
}

/// Every path a piece of code names from `crate::` or `super::`, as full module paths (expanded
/// through `{a, b::c}` groups), resolved against the file's module `here`.
fn referenced_paths(code: &str, here: &[String]) -> Vec<Vec<String>> {
    let bytes: Vec<char> = code.chars().collect();
    let mut found = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let at_word_start = i == 0 || !(bytes[i - 1].is_alphanumeric() || bytes[i - 1] == '_' || bytes[i - 1] == ':');
        let rest: String = bytes[i..bytes.len().min(i + 7)].iter().collect();
        let base: Option<Vec<String>> = if at_word_start && rest.starts_with("crate::") {
            i += "crate::".len();
            Some(Vec::new())
        } else if at_word_start && rest.starts_with("super::") {
            let mut base = here.to_vec();
            while bytes[i..].iter().collect::<String>().starts_with("super::") {
                base.pop();
                i += "super::".len();
            }
            Some(base)
        } else {
            None
        };
        match base {
            Some(base) => {
                let (paths, next) = parse_tree(&bytes, i);
                for p in paths {
                    let mut full = base.clone();
                    full.extend(p);
                    found.push(full);
                }
                i = next.max(i + 1);
            }
            None => i += 1,
        }
    }
    found
}

/// Parses `a::b::{c, d::e}` starting at `i`; returns the paths (segments) and the index after it.
fn parse_tree(s: &[char], mut i: usize) -> (Vec<Vec<String>>, usize) {
    let mut prefix = Vec::new();
    loop {
        while i < s.len() && s[i].is_whitespace() {
            i += 1;
        }
        if i < s.len() && s[i] == '{' {
            i += 1;
            let mut out = Vec::new();
            loop {
                while i < s.len() && (s[i].is_whitespace() || s[i] == ',') {
                    i += 1;
                }
                if i >= s.len() || s[i] == '}' {
                    return (out.into_iter().map(|p: Vec<String>| [prefix.clone(), p].concat()).collect(), i + 1);
                }
                let (sub, next) = parse_tree(s, i);
                out.extend(sub);
                if next <= i {
                    return (out, i + 1);
                }
                i = next;
            }
        }
        let start = i;
        while i < s.len() && (s[i].is_alphanumeric() || s[i] == '_') {
            i += 1;
        }
        if start == i {
            return (vec![prefix], i);
        }
        prefix.push(s[start..i].iter().collect());
        if s.get(i) == Some(&':') && s.get(i + 1) == Some(&':') {
            i += 2;
        } else {
            return (vec![prefix], i);
        }
    }
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).expect("readable src") {
        let p = e.expect("entry").path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The edges between units: `from -> {to}` with, for each, one file that makes it.
type Edges = BTreeMap<String, BTreeMap<String, String>>;

fn edges_of(src: &Path) -> Edges {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    files.sort();
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(src, f)).collect();
    let mut edges: Edges = BTreeMap::new();
    for f in files {
        let here = module_of(src, &f);
        let Some(from) = unit_of(&here, &modules) else { continue };
        let code = code_only(&std::fs::read_to_string(&f).expect("readable file"));
        for path in referenced_paths(&code, &here) {
            let Some(to) = unit_of(&path, &modules) else { continue };
            // A module and its parent's own file (`sim` and `sim::plan`) may use each other's
            // items, as Rust modules do.
            let related = to.starts_with(&format!("{from}::")) || from.starts_with(&format!("{to}::"));
            if to != from && !related {
                let where_ = f.strip_prefix(src).unwrap_or(&f).display().to_string();
                edges.entry(from.clone()).or_default().entry(to).or_insert(where_);
            }
        }
    }
    edges
}

/// The core's imports of the layers above it: `(file, unit)`.
fn core_violations(edges: &Edges) -> Vec<String> {
    let mut v = Vec::new();
    for (from, tos) in edges {
        if from != "sim" && !from.starts_with("sim::") {
            continue;
        }
        for (to, file) in tos {
            let top = to.split("::").next().unwrap_or(to);
            if ABOVE_THE_CORE.contains(&top) {
                v.push(format!("src/{file} ({from}) imports {to}"));
            }
        }
    }
    v
}

/// One cycle of the graph, if there is one, as the units around it.
fn find_cycle(edges: &Edges) -> Option<Vec<String>> {
    fn visit(u: &str, edges: &Edges, state: &mut BTreeMap<String, u8>, stack: &mut Vec<String>) -> Option<Vec<String>> {
        state.insert(u.to_string(), 1);
        stack.push(u.to_string());
        for to in edges.get(u).map(|m| m.keys().cloned().collect::<Vec<_>>()).unwrap_or_default() {
            match state.get(&to).copied().unwrap_or(0) {
                1 => {
                    let at = stack.iter().position(|s| *s == to).unwrap_or(0);
                    let mut cycle = stack[at..].to_vec();
                    cycle.push(to);
                    return Some(cycle);
                }
                0 => {
                    if let Some(c) = visit(&to, edges, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(u.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    let nodes: BTreeSet<String> = edges.keys().cloned().collect();
    for n in nodes {
        if state.get(&n).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(&n, edges, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

fn describe(cycle: &[String], edges: &Edges) -> String {
    cycle
        .windows(2)
        .map(|w| format!("{} -> {} (src/{})", w[0], w[1], edges[&w[0]][&w[1]]))
        .collect::<Vec<_>>()
        .join(", ")
}

#[test]
fn the_core_imports_no_layer_above_it() {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src");
    let v = core_violations(&edges_of(&src));
    assert!(v.is_empty(), "the core (src/sim) must not import {ABOVE_THE_CORE:?}:\n{}", v.join("\n"));
}

#[test]
fn no_modules_import_each_other() {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src");
    let edges = edges_of(&src);
    if let Some(c) = find_cycle(&edges) {
        panic!("import cycle: {}", describe(&c, &edges));
    }
}

/// The checker itself: it finds a planted cycle and a planted core import, through a group import,
/// `super::` and an inline path, and ignores comments and strings.
#[test]
fn the_checker_finds_planted_cycles_and_core_imports() {
    let dir = std::env::temp_dir().join(format!("nhsim-layers-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let w = |rel: &str, text: &str| {
        let p = dir.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    };
    w("lib.rs", "pub mod sim;\n");
    w("sim/mod.rs", "pub mod plan;\npub mod control;\n");
    w("sim/plan.rs", "use crate::sim::{draw::X, control::law::Y};\n// use crate::scene::Z;\n");
    w("sim/control/mod.rs", "pub mod law;\n");
    w("sim/control/law.rs", "fn f() { let s = \"crate::ui::no\"; super::super::plan::g(); }\n");
    w("sim/world.rs", "fn f() -> crate::render::Camera { todo!() }\n");
    let edges = edges_of(&dir);
    let cycle = find_cycle(&edges).expect("the planted cycle");
    assert!(cycle.contains(&"sim::plan".to_string()) && cycle.contains(&"sim::control".to_string()), "{cycle:?}");
    let v = core_violations(&edges);
    assert_eq!(v.len(), 1, "{v:?}");
    assert!(v[0].contains("sim/world.rs") && v[0].contains("render"), "{v:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Lines of a source file before its unit-test module (`#[cfg(test)]` at the start of a line).
fn code_lines(text: &str) -> usize {
    text.lines().take_while(|l| !l.starts_with("#[cfg(test)]")).count()
}

/// No source file holds more than [`MAX_FILE_LINES`] lines of non-test code: a file that grows
/// past it is split by responsibility (issue 15). Files named `tests.rs` are test modules.
#[test]
fn no_source_file_is_overgrown() {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut big: Vec<String> = files
        .iter()
        .filter(|f| f.file_name().is_some_and(|n| n != "tests.rs"))
        .filter_map(|f| {
            let n = code_lines(&std::fs::read_to_string(f).ok()?);
            (n > MAX_FILE_LINES).then(|| format!("{} ({n} lines)", f.strip_prefix(&src).unwrap_or(f).display()))
        })
        .collect();
    big.sort();
    assert!(
        big.is_empty(),
        "over {MAX_FILE_LINES} lines of non-test code, split by responsibility:\n{}",
        big.join("\n")
    );
}

/// Most lines of non-test code in one source file.
const MAX_FILE_LINES: usize = 800;

#[test]
fn code_lines_stop_at_the_test_module() {
    assert_eq!(code_lines("a\nb\n#[cfg(test)]\nmod tests {\n}\n"), 2);
    assert_eq!(code_lines("a\n    #[cfg(test)]\nb\n"), 3);
}
