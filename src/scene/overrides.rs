//! `--set PATH=VALUE` overrides of scene values.

use super::SceneError;
use toml::{Table, Value};

/// Applies one `--set PATH=VALUE` to a parsed scene and returns the dotted path it set.
///
/// `PATH` is dotted; numeric segments index arrays (`obstacles.0.xp=45`). `VALUE` uses TOML value
/// syntax (`1.5`, `"are"`, `[0.7, -1.2, 0.4]`, `true`); a value that is not valid TOML is taken as a
/// string, so that `controller.u2=are` works after the shell has eaten the quotes. Tables along the
/// path are created when missing (an unknown key is then rejected when the scene is validated);
/// an array index past the end, or an index into an array the scene does not hold, is an error.
pub fn apply_override(doc: &mut Table, arg: &str) -> Result<String, SceneError> {
    let err = |message: String| SceneError::Override { arg: arg.to_string(), message };
    let (path, raw) =
        arg.split_once('=').ok_or_else(|| err("expected PATH=VALUE, e.g. lie_bracket.epsilon=0.3".into()))?;
    let path = path.trim();
    let segs: Vec<&str> = path.split('.').collect();
    if path.is_empty() || segs.iter().any(|s| s.trim().is_empty()) {
        return Err(err("the path is empty or has an empty segment (expected e.g. sim.dt)".into()));
    }
    let value = parse_value(raw.trim());
    // Set on a copy, so that a failed override leaves the document as it was.
    let mut root = Value::Table(doc.clone());
    set_path(&mut root, &segs, 0, value).map_err(err)?;
    if let Value::Table(t) = root {
        *doc = t;
    }
    Ok(path.to_string())
}

/// Sets `segs[k..]` below `cur` to `value`.
fn set_path(cur: &mut Value, segs: &[&str], k: usize, value: Value) -> Result<(), String> {
    let seg = segs[k];
    let last = k + 1 == segs.len();
    match cur {
        Value::Table(t) => {
            if last {
                t.insert(seg.to_string(), value);
                return Ok(());
            }
            if !t.contains_key(seg) && segs[k + 1].parse::<usize>().is_ok() {
                // A missing array cannot be indexed (a table `{ "2" = … }` would be made instead).
                let array = segs[..=k].join(".");
                return Err(format!(
                    "`{array}` is not in the scene, so `{}` cannot index it: set the whole array, e.g. {array}=[…]",
                    segs[k + 1]
                ));
            }
            let next = t.entry(seg.to_string()).or_insert_with(|| Value::Table(Table::new()));
            set_path(next, segs, k + 1, value)
        }
        Value::Array(a) => {
            let i = seg.parse::<usize>().map_err(|_| format!("`{seg}` indexes an array: expected a number"))?;
            let len = a.len();
            let slot = a
                .get_mut(i)
                .ok_or_else(|| format!("index {i} is past the end of `{}` (length {len})", segs[..k].join(".")))?;
            if last {
                *slot = value;
                return Ok(());
            }
            set_path(slot, segs, k + 1, value)
        }
        other => Err(format!("`{}` is a {}, not a table or array", segs[..k].join("."), other.type_str())),
    }
}

/// Parses a TOML value; falls back to a plain string.
fn parse_value(raw: &str) -> Value {
    match format!("v = {raw}").parse::<Table>() {
        Ok(mut t) => t.remove("v").unwrap_or_else(|| Value::String(raw.to_string())),
        Err(_) => Value::String(raw.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc() -> Table {
        "scenario = \"x\"\n[sim]\ndt = 0.01\n[[obstacles]]\nxp = 1.0\n[[obstacles]]\nxp = 2.0\n".parse().unwrap()
    }

    #[test]
    fn sets_nested_values_arrays_and_strings() {
        let mut d = doc();
        assert_eq!(apply_override(&mut d, "sim.dt=0.5").unwrap(), "sim.dt");
        assert_eq!(d["sim"]["dt"].as_float(), Some(0.5));
        apply_override(&mut d, "obstacles.1.xp=45").unwrap();
        assert_eq!(d["obstacles"][1]["xp"].as_integer(), Some(45));
        apply_override(&mut d, "controller.u2=\"are\"").unwrap();
        assert_eq!(d["controller"]["u2"].as_str(), Some("are"));
        apply_override(&mut d, "controller.u2=dre").unwrap();
        assert_eq!(d["controller"]["u2"].as_str(), Some("dre"));
        apply_override(&mut d, "initial_state=[0.7,-1.2,0.4]").unwrap();
        assert_eq!(d["initial_state"].as_array().map(|a| a.len()), Some(3));
    }

    #[test]
    fn rejects_malformed_arguments() {
        let mut d = doc();
        for bad in ["sim.dt", "=3", "sim..dt=1", "obstacles.7.xp=1", "obstacles.a.xp=1", "sim.dt.x=1", "noise.bias.2=1"]
        {
            let e = apply_override(&mut d, bad).unwrap_err();
            assert!(e.to_string().starts_with(&format!("--set {bad}:")), "{e}");
        }
        let e = apply_override(&mut d, "noise.bias.2=1").unwrap_err().to_string();
        assert!(e.contains("`noise.bias` is not in the scene") && e.contains("noise.bias=[…]"), "{e}");
        // A failed override leaves the document intact.
        assert_eq!(d["sim"]["dt"].as_float(), Some(0.01));
        assert!(!d.contains_key("noise"), "a failed override made a table: {d:?}");
    }
}
