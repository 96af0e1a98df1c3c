//! The `--vary` grammar: one varied scene value per argument.
//!
//! ```text
//! PATH=START:STOP:COUNT     COUNT evenly spaced values from START to STOP (both included)
//! PATH=[v1, v2, ...]        the listed values (TOML syntax: numbers, strings, booleans, arrays)
//! PATH=normal(MU,SIGMA)     a normal sample per Monte-Carlo run (SIGMA >= 0)
//! PATH=uniform(A,B)         a uniform sample in [A, B) per Monte-Carlo run (A < B)
//! ```
//!
//! Grid values are `(START·(COUNT−1−i) + STOP·i)/(COUNT−1)`, computed with IEEE-754
//! arithmetic only (the same bits everywhere).
//!
//! `PATH` is a `--set` path (`controller.alpha`, `initial_state.1`, `obstacles.0.xp`). A grid
//! whose ends are written as integers and whose step is a whole number gives integers (so that
//! integer parameters can be swept); any other grid gives floats. Values are written into the
//! scene as `--set PATH=VALUE` with VALUE in Rust's shortest round-trip form (`0.3`, `1e-7`),
//! which TOML reads back to the same `f64`.

use super::row::{Cell, ColumnType};
use super::SweepError;

/// Most values of one grid axis or list.
pub const MAX_AXIS_VALUES: usize = 1_000_000;

/// One varied scene value.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// The argument as given (what errors name).
    pub arg: String,
    /// The `--set` path.
    pub path: String,
    /// Its values.
    pub values: Values,
}

/// The values a [`Vary`] takes.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// `START:STOP:COUNT`.
    Grid {
        /// First value.
        start: f64,
        /// Last value (≥ start).
        stop: f64,
        /// Number of values (≥ 1).
        count: usize,
        /// Integer ends and a whole step: the values are written as integers.
        integer: bool,
    },
    /// `[v1, v2, ...]`: each value's `--set` text and its cell.
    List(Vec<Value>),
    /// `normal(mu, sigma)`.
    Normal {
        /// Mean.
        mu: f64,
        /// Standard deviation (≥ 0).
        sigma: f64,
    },
    /// `uniform(a, b)`: [a, b).
    Uniform {
        /// Lower end.
        lo: f64,
        /// Upper end (> lo).
        hi: f64,
    },
}

/// One value of a varied path: what `--set` gets and what the row shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Value {
    /// The TOML text after `PATH=`.
    pub toml: String,
    /// The row's cell.
    pub cell: Cell,
}

impl Value {
    /// A float value (shortest round-trip text).
    pub fn float(x: f64) -> Value {
        let text = format!("{x:?}");
        Value { toml: text.clone(), cell: Cell::Number(text) }
    }

    /// An integer value.
    pub fn integer(i: i64) -> Value {
        let text = i.to_string();
        Value { toml: text.clone(), cell: Cell::Number(text) }
    }
}

impl Vary {
    /// Parses one `--vary` argument.
    pub fn parse(arg: &str) -> Result<Vary, SweepError> {
        let err = |m: String| SweepError::arg("--vary", arg, m);
        let (path, spec) = arg.split_once('=').ok_or_else(|| {
            err("expected PATH=START:STOP:COUNT, PATH=[v1,v2,...], PATH=normal(mu,sigma) or PATH=uniform(a,b)".into())
        })?;
        let path = path.trim();
        if path.is_empty() || path.split('.').any(|s| s.trim().is_empty()) {
            return Err(err("the path is empty or has an empty segment (expected e.g. controller.alpha)".into()));
        }
        let spec = spec.trim();
        let values = if spec.starts_with('[') {
            parse_list(spec).map_err(err)?
        } else if let Some(open) = spec.find('(') {
            parse_distribution(&spec[..open], &spec[open..]).map_err(err)?
        } else if spec.contains(':') {
            parse_grid(spec).map_err(err)?
        } else {
            return Err(err(format!(
                "`{spec}` is not a grid START:STOP:COUNT, a list [v1,v2,...] or a distribution normal(mu,sigma) / uniform(a,b)"
            )));
        };
        Ok(Vary { arg: arg.to_string(), path: path.to_string(), values })
    }

    /// True for a random axis (sampled per Monte-Carlo run); false for a grid or a list.
    pub fn is_random(&self) -> bool {
        matches!(self.values, Values::Normal { .. } | Values::Uniform { .. })
    }

    /// Number of values of a grid or list axis (1 for a random one).
    pub fn len(&self) -> usize {
        match &self.values {
            Values::Grid { count, .. } => *count,
            Values::List(v) => v.len(),
            Values::Normal { .. } | Values::Uniform { .. } => 1,
        }
    }

    /// False: an axis always has at least one value.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Value `i` of a grid or list axis (`i < len()`); `None` for a random axis.
    pub fn value(&self, i: usize) -> Option<Value> {
        match &self.values {
            Values::Grid { start, stop, count, integer } => {
                let (start, stop, count) = (*start, *stop, *count);
                if *integer {
                    let step = if count > 1 { (stop - start) as i64 / (count as i64 - 1) } else { 0 };
                    return Some(Value::integer(start as i64 + step * i as i64));
                }
                if count == 1 {
                    return Some(Value::float(start));
                }
                // (START·(n−1−i) + STOP·i)/(n−1): both ends exact, 0 exact on a symmetric grid,
                // one rounding of a ratio (so 0:1:11 gives 0.3, not 0.30000000000000004).
                let n = (count - 1) as f64;
                Some(Value::float((start * (n - i as f64) + stop * i as f64) / n))
            }
            Values::List(v) => v.get(i).cloned(),
            Values::Normal { .. } | Values::Uniform { .. } => None,
        }
    }

    /// The row column's type.
    pub fn column_type(&self) -> ColumnType {
        match &self.values {
            Values::List(v) if v.iter().all(|x| matches!(x.cell, Cell::Bool(_))) => ColumnType::Bool,
            Values::List(v) if !v.iter().all(|x| matches!(x.cell, Cell::Number(_))) => ColumnType::Text,
            _ => ColumnType::Number,
        }
    }

    /// A representative value (the first of a grid or list, the mean or the lower end of a
    /// distribution), used to check the path before the sweep starts.
    pub fn first(&self) -> Value {
        match &self.values {
            Values::Normal { mu, .. } => Value::float(*mu),
            Values::Uniform { lo, .. } => Value::float(*lo),
            _ => self.value(0).unwrap_or_else(|| Value::float(0.0)),
        }
    }
}

/// A finite number in TOML/Rust syntax.
fn number(text: &str, what: &str) -> Result<f64, String> {
    let t = text.trim();
    match t.replace('_', "").parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(format!("{what} `{t}` is not a finite number")),
    }
}

/// True when `text` is written as an integer (`3`, `-2`; not `3.0`, `1e3`).
fn integer_text(text: &str) -> bool {
    let t = text.trim().trim_start_matches(['-', '+']);
    !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit() || b == b'_')
}

fn parse_grid(spec: &str) -> Result<Values, String> {
    let parts: Vec<&str> = spec.split(':').collect();
    let [a, b, c] = parts[..] else {
        return Err(format!("`{spec}`: a grid is START:STOP:COUNT (three parts), got {} parts", parts.len()));
    };
    let start = number(a, "START")?;
    let stop = number(b, "STOP")?;
    let count: usize =
        c.trim().parse().map_err(|_| format!("COUNT `{}` is not a whole number (expected 1 or more)", c.trim()))?;
    if count == 0 {
        return Err("COUNT = 0: expected at least 1 value".into());
    }
    if count > MAX_AXIS_VALUES {
        return Err(format!("COUNT = {count}: at most {MAX_AXIS_VALUES} values"));
    }
    if start > stop {
        return Err(format!("START = {start} > STOP = {stop}: expected START <= STOP"));
    }
    let whole_step = count == 1 || ((stop - start) as i64) % (count as i64 - 1) == 0;
    let integer = integer_text(a) && integer_text(b) && whole_step && stop.abs() < 9e15 && start.abs() < 9e15;
    Ok(Values::Grid { start, stop, count, integer })
}

fn parse_list(spec: &str) -> Result<Values, String> {
    let table: toml::Table = format!("v = {spec}")
        .parse()
        .map_err(|e: toml::de::Error| format!("not a TOML list: {}", e.message().trim()))?;
    let Some(toml::Value::Array(items)) = table.get("v") else {
        return Err("expected a list [v1, v2, ...]".into());
    };
    if items.is_empty() {
        return Err("the list is empty: expected at least 1 value".into());
    }
    if items.len() > MAX_AXIS_VALUES {
        return Err(format!("{} values: at most {MAX_AXIS_VALUES}", items.len()));
    }
    let values = items
        .iter()
        .map(|v| match v {
            toml::Value::Float(x) if !x.is_finite() => Err(format!("`{v}` is not a finite number")),
            toml::Value::Float(x) => Ok(Value::float(*x)),
            toml::Value::Integer(i) => Ok(Value::integer(*i)),
            toml::Value::Boolean(b) => Ok(Value { toml: b.to_string(), cell: Cell::Bool(*b) }),
            toml::Value::String(s) => Ok(Value { toml: v.to_string(), cell: Cell::text(s.clone()) }),
            other => Ok(Value { toml: other.to_string(), cell: Cell::Text(other.to_string()) }),
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Values::List(values))
}

fn parse_distribution(name: &str, args: &str) -> Result<Values, String> {
    let name = name.trim();
    let inner = args
        .strip_prefix('(')
        .and_then(|a| a.trim_end().strip_suffix(')'))
        .ok_or_else(|| format!("`{name}{args}`: expected {name}(a,b) with a closing parenthesis"))?;
    let parts: Vec<&str> = inner.split(',').collect();
    let two = |what: [&str; 2]| -> Result<(f64, f64), String> {
        match parts[..] {
            [a, b] => Ok((number(a, what[0])?, number(b, what[1])?)),
            _ => Err(format!("{name}(...) takes two numbers, got {}", parts.len())),
        }
    };
    match name {
        "normal" => {
            let (mu, sigma) = two(["mu", "sigma"])?;
            if sigma < 0.0 {
                return Err(format!("normal(mu, sigma): sigma = {sigma}: expected sigma >= 0"));
            }
            Ok(Values::Normal { mu, sigma })
        }
        "uniform" => {
            let (lo, hi) = two(["a", "b"])?;
            if lo >= hi {
                return Err(format!("uniform(a, b): a = {lo} >= b = {hi}: expected a < b"));
            }
            Ok(Values::Uniform { lo, hi })
        }
        other => Err(format!("unknown distribution `{other}`: expected normal(mu,sigma) or uniform(a,b)")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texts(v: &Vary) -> Vec<String> {
        (0..v.len()).map(|i| v.value(i).unwrap().toml).collect()
    }

    #[test]
    fn grids_include_both_ends() {
        let v = Vary::parse("controller.alpha=0:1:11").unwrap();
        assert_eq!(v.path, "controller.alpha");
        assert_eq!(texts(&v), ["0.0", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9", "1.0"]);
        let v = Vary::parse("initial_state.1 = -1.5:1.5:3").unwrap();
        assert_eq!(texts(&v), ["-1.5", "0.0", "1.5"]);
        assert_eq!(
            texts(&Vary::parse("a=-1:1.0:4").unwrap()),
            ["-1.0", "-0.3333333333333333", "0.3333333333333333", "1.0"]
        );
        assert_eq!(texts(&Vary::parse("a=2.0:2:1").unwrap()), ["2.0"]);
        assert_eq!(texts(&Vary::parse("a=2:2:1").unwrap()), ["2"]);
        assert_eq!(texts(&Vary::parse("a=1e-7:3e-7:3").unwrap()), ["1e-7", "2e-7", "3e-7"]);
    }

    #[test]
    fn integer_grids_stay_integers() {
        assert_eq!(texts(&Vary::parse("n=1:5:5").unwrap()), ["1", "2", "3", "4", "5"]);
        assert_eq!(texts(&Vary::parse("n=0:10:3").unwrap()), ["0", "5", "10"]);
        // A fractional step, or ends written as floats, gives floats.
        assert_eq!(texts(&Vary::parse("n=0:1:3").unwrap()), ["0.0", "0.5", "1.0"]);
        assert_eq!(texts(&Vary::parse("n=1.0:3:3").unwrap()), ["1.0", "2.0", "3.0"]);
    }

    #[test]
    fn lists_keep_their_types() {
        let v = Vary::parse("controller.u2=[\"are\", \"dre\"]").unwrap();
        assert_eq!(texts(&v), ["\"are\"", "\"dre\""]);
        assert_eq!(v.value(1).unwrap().cell, Cell::Text("dre".into()));
        assert_eq!(v.column_type(), ColumnType::Text);
        let v = Vary::parse("x=[1, 2.5, -3]").unwrap();
        assert_eq!(texts(&v), ["1", "2.5", "-3"]);
        assert_eq!(v.column_type(), ColumnType::Number);
        assert_eq!(Vary::parse("b=[true,false]").unwrap().column_type(), ColumnType::Bool);
    }

    #[test]
    fn distributions_parse() {
        assert_eq!(Vary::parse("x=normal(0, 0.1)").unwrap().values, Values::Normal { mu: 0.0, sigma: 0.1 });
        assert_eq!(Vary::parse("x=uniform(-1,1)").unwrap().values, Values::Uniform { lo: -1.0, hi: 1.0 });
        assert!(Vary::parse("x=normal(0,0.1)").unwrap().is_random());
    }

    #[test]
    fn bad_arguments_name_themselves() {
        for (arg, says) in [
            ("x=1:0:3", "START = 1 > STOP = 0"),
            ("x=0:1:0", "COUNT = 0"),
            ("x=0:1", "three parts"),
            ("x=a:1:2", "START `a`"),
            ("x=0:1:2.5", "COUNT `2.5`"),
            ("x=cauchy(0,1)", "unknown distribution `cauchy`"),
            ("x=normal(0,-1)", "sigma >= 0"),
            ("x=uniform(1,1)", "a < b"),
            ("x=normal(0)", "two numbers"),
            ("x=[]", "empty"),
            ("x=[1,", "not a TOML list"),
            ("x", "expected PATH="),
            ("=1:2:3", "empty"),
            ("x=3", "is not a grid"),
            ("x=0:1:2000000", "at most"),
        ] {
            let e = Vary::parse(arg).unwrap_err().to_string();
            assert!(e.starts_with(&format!("--vary {arg}: ")), "{e}");
            assert!(e.contains(says), "{arg}: {e}");
        }
    }
}
