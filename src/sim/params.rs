//! Tuning parameters, described once for panels, validation and documentation.
//!
//! Parameter structs are plain `pub` structs with `Default`. Each implements [`Tunable`] by
//! visiting its fields with their name, unit, valid range and a one-line description. The UI turns
//! a visit into sliders; scene validation turns the same visit into range checks, so the ranges
//! live in one place.

/// One field's metadata, handed to a [`ParamVisitor`].
#[derive(Debug, Clone, Copy)]
pub struct ParamMeta<'a> {
    /// Field name as the scene file spells it (dotted path below the scenario's table).
    pub name: &'a str,
    /// Unit, e.g. `"m"`, `"s"`, `"rad"`, `""` for dimensionless.
    pub unit: &'a str,
    /// Smallest valid value (inclusive unless `min_exclusive`).
    pub min: f64,
    /// Largest valid value (inclusive).
    pub max: f64,
    /// True when the minimum itself is not allowed (e.g. ε > 0).
    pub min_exclusive: bool,
    /// One line: what the parameter does.
    pub help: &'a str,
    /// What the panel calls the field when its dotted `name` reads poorly (`unicycle_start.2`);
    /// `None` shows the name.
    pub label: Option<&'a str>,
}

impl<'a> ParamMeta<'a> {
    /// A parameter valid on `[min, max]`.
    pub const fn new(name: &'a str, unit: &'a str, min: f64, max: f64, help: &'a str) -> Self {
        ParamMeta { name, unit, min, max, min_exclusive: false, help, label: None }
    }

    /// A parameter valid on `(min, max]`.
    pub const fn positive(name: &'a str, unit: &'a str, min: f64, max: f64, help: &'a str) -> Self {
        ParamMeta { name, unit, min, max, min_exclusive: true, help, label: None }
    }

    /// The same parameter shown in panels as `label`.
    pub const fn labelled(self, label: &'a str) -> Self {
        ParamMeta { label: Some(label), ..self }
    }

    /// What a panel shows: the label, or the name.
    pub fn display_name(&self) -> &'a str {
        match self.label {
            Some(l) => l,
            None => self.name,
        }
    }

    /// True when `v` lies in the valid range.
    pub fn accepts(&self, v: f64) -> bool {
        v.is_finite() && v <= self.max && if self.min_exclusive { v > self.min } else { v >= self.min }
    }

    /// The valid range in words, e.g. `"a number in (0, 1]"`.
    pub fn expected(&self) -> String {
        format!(
            "a number in {}{}, {}]{}",
            if self.min_exclusive { "(" } else { "[" },
            self.min,
            self.max,
            if self.unit.is_empty() { String::new() } else { format!(" {}", self.unit) }
        )
    }
}

/// Receives each tunable field of a parameter struct.
pub trait ParamVisitor {
    /// A real-valued field.
    fn real(&mut self, meta: ParamMeta<'_>, value: &mut f64);
    /// An integer field (the range in `meta` is inclusive on both ends).
    fn integer(&mut self, meta: ParamMeta<'_>, value: &mut usize);
    /// A choice among named options; `value` is the chosen one.
    fn choice(&mut self, meta: ParamMeta<'_>, options: &[&str], value: &mut String);
    /// A boolean switch.
    fn flag(&mut self, meta: ParamMeta<'_>, value: &mut bool);
    /// Enters a named group of fields (a sub-struct or one vehicle of several).
    fn begin_group(&mut self, _name: &str) {}
    /// Leaves the group entered last.
    fn end_group(&mut self) {}
}

/// A parameter struct whose fields can be visited.
pub trait Tunable {
    /// Visits every tunable field in display order.
    fn visit(&mut self, v: &mut dyn ParamVisitor);
}

/// A visitor that checks every field against its range and collects the violations.
#[derive(Debug, Default)]
pub struct RangeCheck {
    prefix: Vec<String>,
    /// `(dotted field path, expected, got)` for each field out of range.
    pub violations: Vec<(String, String, String)>,
}

impl RangeCheck {
    fn path(&self, name: &str) -> String {
        let mut p = self.prefix.join(".");
        if !p.is_empty() {
            p.push('.');
        }
        p.push_str(name);
        p
    }
}

impl ParamVisitor for RangeCheck {
    fn real(&mut self, meta: ParamMeta<'_>, value: &mut f64) {
        if !meta.accepts(*value) {
            self.violations.push((
                self.path(meta.name),
                meta.expected(),
                crate::sim::error::shorten_value(&format!("{value}")),
            ));
        }
    }
    fn integer(&mut self, meta: ParamMeta<'_>, value: &mut usize) {
        let v = *value as f64;
        if !(v >= meta.min && v <= meta.max) {
            self.violations.push((
                self.path(meta.name),
                format!("an integer in [{}, {}]", meta.min, meta.max),
                format!("{value}"),
            ));
        }
    }
    fn choice(&mut self, meta: ParamMeta<'_>, options: &[&str], value: &mut String) {
        if !options.contains(&value.as_str()) {
            self.violations.push((
                self.path(meta.name),
                format!("one of {}", options.iter().map(|o| format!("\"{o}\"")).collect::<Vec<_>>().join(", ")),
                format!("\"{value}\""),
            ));
        }
    }
    fn flag(&mut self, _meta: ParamMeta<'_>, _value: &mut bool) {}
    fn begin_group(&mut self, name: &str) {
        self.prefix.push(name.to_string());
    }
    fn end_group(&mut self) {
        self.prefix.pop();
    }
}

/// Offers the enum `value` through [`ParamVisitor::choice`] as one of `options` (its scene
/// spelling, the variant), and sets the variant chosen; a spelling not in `options` leaves it.
pub fn choose<T: Copy + PartialEq>(
    v: &mut dyn ParamVisitor,
    meta: ParamMeta<'_>,
    options: &[(&str, T)],
    value: &mut T,
) {
    let names: Vec<&str> = options.iter().map(|o| o.0).collect();
    let mut name = options.iter().find(|o| o.1 == *value).map_or("", |o| o.0).to_string();
    v.choice(meta, &names, &mut name);
    if let Some(o) = options.iter().find(|o| o.0 == name) {
        *value = o.1;
    }
}

/// `x` as a TOML float that parses back to the same bits (for links and saved scenes).
pub fn toml_float(x: f64) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    // Debug prints the shortest text that parses back exactly, always with `.` or an exponent.
    format!("{x:?}")
}

/// `xs` as a TOML array of floats, each as [`toml_float`] writes it.
pub fn toml_floats(xs: &[f64]) -> String {
    format!("[{}]", xs.iter().map(|&x| toml_float(x)).collect::<Vec<_>>().join(", "))
}

/// Rows of floats as a TOML array of arrays.
pub fn toml_rows<R: AsRef<[f64]>>(rows: &[R]) -> String {
    format!("[{}]", rows.iter().map(|r| toml_floats(r.as_ref())).collect::<Vec<_>>().join(", "))
}

/// Checks every field of `p` against its range; the violations, empty when all are valid.
pub fn check_ranges(p: &mut dyn Tunable) -> Vec<(String, String, String)> {
    let mut c = RangeCheck::default();
    p.visit(&mut c);
    c.violations
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `choose` shows the variant's spelling and the options, and sets the variant picked; a
    /// spelling it does not know leaves the value.
    #[test]
    fn toml_floats_parse_back_to_the_same_bits() {
        for x in [0.0, -0.0, 1.0, 45.0, 0.1, 1e-7, -3.25e12, std::f64::consts::PI, f64::MAX, f64::MIN_POSITIVE, 1e300] {
            let t: toml::Table = format!("v = {}", toml_float(x)).parse().unwrap();
            assert_eq!(t["v"].as_float().map(f64::to_bits), Some(x.to_bits()), "{x:?}");
        }
        assert_eq!(toml_rows(&[[1.0, 2.5], [3.0, -4.0]]), "[[1.0, 2.5], [3.0, -4.0]]");
    }

    #[test]
    fn choose_maps_spellings_to_variants() {
        #[derive(Debug, Clone, Copy, PartialEq)]
        enum E {
            A,
            B,
        }
        struct Pick(&'static str, Vec<String>);
        impl ParamVisitor for Pick {
            fn real(&mut self, _: ParamMeta<'_>, _: &mut f64) {}
            fn integer(&mut self, _: ParamMeta<'_>, _: &mut usize) {}
            fn flag(&mut self, _: ParamMeta<'_>, _: &mut bool) {}
            fn choice(&mut self, _: ParamMeta<'_>, options: &[&str], value: &mut String) {
                self.1 = options.iter().map(|o| o.to_string()).chain([value.clone()]).collect();
                *value = self.0.to_string();
            }
        }
        let opts = [("a", E::A), ("b", E::B)];
        let mut e = E::A;
        let mut pick = Pick("b", Vec::new());
        choose(&mut pick, ParamMeta::new("e", "", 0.0, 0.0, ""), &opts, &mut e);
        assert_eq!(e, E::B);
        assert_eq!(pick.1, ["a", "b", "a"]);
        choose(&mut Pick("c", Vec::new()), ParamMeta::new("e", "", 0.0, 0.0, ""), &opts, &mut e);
        assert_eq!(e, E::B);
    }

    struct P {
        eps: f64,
        n: usize,
        method: String,
    }
    impl Tunable for P {
        fn visit(&mut self, v: &mut dyn ParamVisitor) {
            v.real(ParamMeta::positive("epsilon", "s", 0.0, 2.0, "flow time"), &mut self.eps);
            v.begin_group("chain");
            v.integer(ParamMeta::new("n", "", 3.0, 8.0, "order"), &mut self.n);
            v.end_group();
            v.choice(
                ParamMeta::new("method", "", 0.0, 0.0, "steering"),
                &["sinusoids", "polynomial"],
                &mut self.method,
            );
        }
    }

    #[test]
    fn range_check_names_each_violation() {
        let mut p = P { eps: 0.0, n: 2, method: "spline".into() };
        let v = check_ranges(&mut p);
        assert_eq!(v.len(), 3);
        assert_eq!(v[0].0, "epsilon");
        assert!(v[0].1.contains("(0, 2]"));
        assert_eq!(v[1].0, "chain.n");
        assert_eq!(v[2].2, "\"spline\"");
        let mut ok = P { eps: 0.5, n: 3, method: "polynomial".into() };
        assert!(check_ranges(&mut ok).is_empty());
    }
}
