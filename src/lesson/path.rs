//! Answers read from the run's `run --json` results by a path.
//!
//! A path is dot-separated: object keys, array indices (`controllers.0.final_norm`), and at
//! most one `*`, which ranges over an array's entries or an object's values
//! (`plan_duration.*`, `controllers.*.final_norm`). With a `*`, the step's `pick` (`min` or
//! `max`) chooses the entry whose value at the rest of the path is smallest or largest, and the
//! answer is that entry's key (an object) or its `label` field (an array entry; `id` by
//! default).

use serde_json::Value;

/// An answer: a number, a yes/no, or a name.
#[derive(Debug, Clone, PartialEq)]
pub enum Answer {
    /// A number.
    Number(f64),
    /// A boolean.
    Flag(bool),
    /// A name (a picked key or label, or a string result such as a branch name).
    Text(String),
}

impl std::fmt::Display for Answer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Answer::Number(v) => write!(f, "{}", crate::sim::scenario::explain::num(*v)),
            Answer::Flag(b) => write!(f, "{}", if *b { "yes" } else { "no" }),
            Answer::Text(s) => write!(f, "{s}"),
        }
    }
}

impl Answer {
    /// The number, if it is one.
    pub fn number(&self) -> Option<f64> {
        match self {
            Answer::Number(v) => Some(*v),
            _ => None,
        }
    }
}

/// The value at `path` (no `*`) in `v`.
pub fn lookup<'a>(v: &'a Value, path: &str) -> Result<&'a Value, String> {
    let mut cur = v;
    for seg in path.split('.') {
        cur = match cur {
            Value::Object(m) => m.get(seg).ok_or_else(|| format!("no key `{seg}`"))?,
            Value::Array(a) => {
                let i: usize = seg.parse().map_err(|_| format!("`{seg}` is not an index into a list"))?;
                a.get(i).ok_or_else(|| format!("index {i} beyond the list's {} entries", a.len()))?
            }
            _ => return Err(format!("`{seg}`: the value before it is not a table or list")),
        };
    }
    Ok(cur)
}

/// A JSON value as an answer (`null`: none).
fn as_answer(v: &Value) -> Result<Answer, String> {
    match v {
        Value::Number(n) => n.as_f64().map(Answer::Number).ok_or_else(|| "not a finite number".into()),
        Value::Bool(b) => Ok(Answer::Flag(*b)),
        Value::String(s) => Ok(Answer::Text(s.clone())),
        Value::Null => Err("no value (null: the run did not reach it)".into()),
        _ => Err("a table or list, not one value".into()),
    }
}

/// The answer at `path` in `results`, picking with `pick` (`min` / `max`) over its `*`, entries
/// of an array named by their `label` field.
pub fn answer(results: &Value, path: &str, pick: Option<&str>, label: &str) -> Result<Answer, String> {
    let Some((before, after)) = path.split_once('*') else { return as_answer(lookup(results, path)?) };
    let before = before.trim_end_matches('.');
    let after = after.trim_start_matches('.');
    let base = if before.is_empty() { results } else { lookup(results, before)? };
    let entries: Vec<(String, &Value)> = match base {
        Value::Object(m) => m.iter().map(|(k, v)| (k.clone(), v)).collect(),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .map(|(i, v)| (v.get(label).and_then(Value::as_str).map_or_else(|| i.to_string(), str::to_string), v))
            .collect(),
        _ => return Err("`*` over a value that is not a table or list".into()),
    };
    let sign = match pick {
        Some("min") => 1.0,
        Some("max") => -1.0,
        _ => return Err("a path with `*` needs `pick = \"min\"` or `\"max\"`".into()),
    };
    let mut best: Option<(String, f64)> = None;
    for (name, v) in entries {
        let x = if after.is_empty() { v } else { lookup(v, after)? };
        let Some(x) = x.as_f64() else { continue };
        if best.as_ref().is_none_or(|(_, b)| sign * x < sign * b) {
            best = Some((name, x));
        }
    }
    best.map(|(n, _)| Answer::Text(n)).ok_or_else(|| "no entry has a number there".into())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn paths_index_tables_and_lists() {
        let v = json!({"a": {"b": [1.5, {"c": true}]}, "s": "x", "n": null});
        assert_eq!(answer(&v, "a.b.0", None, "id"), Ok(Answer::Number(1.5)));
        assert_eq!(answer(&v, "a.b.1.c", None, "id"), Ok(Answer::Flag(true)));
        assert_eq!(answer(&v, "s", None, "id"), Ok(Answer::Text("x".into())));
        assert!(answer(&v, "a.q", None, "id").unwrap_err().contains("no key `q`"));
        assert!(answer(&v, "a.b.7", None, "id").unwrap_err().contains("beyond"));
        assert!(answer(&v, "n", None, "id").unwrap_err().contains("null"));
    }

    #[test]
    fn a_star_picks_the_smallest_or_largest_entry() {
        let v = json!({"d": {"x": 9.0, "y": 10.0}, "c": [{"id": "p", "f": 0.3}, {"id": "q", "f": 1e-7}]});
        assert_eq!(answer(&v, "d.*", Some("min"), "id"), Ok(Answer::Text("x".into())));
        assert_eq!(answer(&v, "d.*", Some("max"), "id"), Ok(Answer::Text("y".into())));
        assert_eq!(answer(&v, "c.*.f", Some("min"), "id"), Ok(Answer::Text("q".into())));
        assert!(answer(&v, "c.*.f", None, "id").is_err());
    }
}
