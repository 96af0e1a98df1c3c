//! A recorder of named signals: the time series that every scenario fills.

use serde::Serialize;

/// One named time series, sampled at the run's common time vector.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Signal {
    /// Name as it appears in CSV headers and plot legends (`x1`, `theta`, `u2`, ...).
    pub name: String,
    /// Group, used to arrange plots: `"state"`, `"input"` or a scenario-specific word.
    pub group: String,
    /// One sample per entry of [`Run::t`].
    pub values: Vec<f64>,
}

impl Signal {
    /// A signal from its name, its group and its samples.
    pub fn new(name: impl Into<String>, group: &str, values: Vec<f64>) -> Self {
        Signal { name: name.into(), group: group.to_string(), values }
    }
}

/// A recorded run: a common time vector and any number of signals sampled on it.
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct Run {
    /// Sample times in seconds, increasing.
    pub t: Vec<f64>,
    /// The signals, in CSV column order.
    pub signals: Vec<Signal>,
}

impl Run {
    /// An empty run with the given signals, each tagged with its group.
    pub fn with_signals<'a>(names: impl IntoIterator<Item = (&'a str, &'a str)>) -> Self {
        Run {
            t: Vec::new(),
            signals: names
                .into_iter()
                .map(|(name, group)| Signal { name: name.to_string(), group: group.to_string(), values: Vec::new() })
                .collect(),
        }
    }

    /// A run from a time vector and whole signals, each as long as `t`.
    pub fn from_signals(t: Vec<f64>, signals: Vec<Signal>) -> Self {
        debug_assert!(signals.iter().all(|s| s.values.len() == t.len()));
        Run { t, signals }
    }

    /// Appends one sample: a time and one value per signal, in order.
    ///
    /// Non-finite values are stored as they are; [`Run::first_non_finite`] finds them.
    pub fn push(&mut self, t: f64, values: &[f64]) {
        debug_assert_eq!(values.len(), self.signals.len());
        self.t.push(t);
        for (s, v) in self.signals.iter_mut().zip(values) {
            s.values.push(*v);
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when nothing has been recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The signal called `name`.
    pub fn signal(&self, name: &str) -> Option<&Signal> {
        self.signals.iter().find(|s| s.name == name)
    }

    /// Index of the last sample at or before `t` (clamped to the run).
    pub fn index_at(&self, t: f64) -> usize {
        if self.t.is_empty() {
            return 0;
        }
        match self.t.binary_search_by(|s| s.partial_cmp(&t).unwrap_or(std::cmp::Ordering::Less)) {
            Ok(i) => i,
            Err(0) => 0,
            Err(i) => (i - 1).min(self.t.len() - 1),
        }
    }

    /// Value of signal `name` at time `t`, linearly interpolated between samples.
    pub fn value_at(&self, name: &str, t: f64) -> Option<f64> {
        let s = self.signal(name)?;
        let i = self.index_at(t);
        let j = (i + 1).min(self.t.len() - 1);
        if i == j || self.t[j] <= self.t[i] {
            return s.values.get(i).copied();
        }
        let w = ((t - self.t[i]) / (self.t[j] - self.t[i])).clamp(0.0, 1.0);
        Some(s.values[i] * (1.0 - w) + s.values[j] * w)
    }

    /// Duration covered by the run.
    pub fn duration(&self) -> f64 {
        match (self.t.first(), self.t.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// The run itself, or [`crate::sim::SimError::Diverged`] at the first non-finite value: what every
    /// scenario checks before a run reaches the plots, the CSV or the renderer.
    pub fn into_finite(self) -> Result<Run, crate::sim::SimError> {
        match self.first_non_finite() {
            Some((what, t)) => Err(crate::sim::SimError::Diverged { t, what }),
            None => Ok(self),
        }
    }

    /// The first signal and time that hold a non-finite value, if any.
    pub fn first_non_finite(&self) -> Option<(String, f64)> {
        // A double is not finite exactly when its 11 exponent bits are all ones: then adding one
        // to the lowest of them carries into the sign bit. Whether a block holds such a value is
        // an OR of those sums over it, with no early exit and integer lanes only (so it runs as
        // vector code; `!v.is_finite()` per value did not); the value is looked for only in such
        // a block, by `is_finite` (tested against it).
        const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
        const EXPONENT_LSB: u64 = 1 << 52;
        for s in &self.signals {
            for (b, block) in s.values.chunks(256).enumerate() {
                let carry = block.iter().fold(0u64, |acc, v| acc | (v.to_bits() & EXPONENT).wrapping_add(EXPONENT_LSB));
                if carry >> 63 != 0 {
                    let i = block.iter().position(|v| !v.is_finite()).map_or(0, |i| i + 256 * b);
                    return Some((s.name.clone(), self.t.get(i).copied().unwrap_or(f64::NAN)));
                }
            }
        }
        None
    }

    /// Writes the run as CSV: header `t,<signal names...>`, one row per sample.
    ///
    /// Numbers are written with Rust's shortest round-trip formatting, so two identical runs give
    /// byte-identical files.
    pub fn write_csv<W: std::io::Write>(&self, w: W) -> Result<(), csv::Error> {
        let mut out = csv::Writer::from_writer(w);
        let mut header = vec!["t".to_string()];
        header.extend(self.signals.iter().map(|s| s.name.clone()));
        out.write_record(&header)?;
        let mut row: Vec<String> = Vec::with_capacity(header.len());
        for i in 0..self.t.len() {
            row.clear();
            row.push(format!("{}", self.t[i]));
            for s in &self.signals {
                row.push(format!("{}", s.values[i]));
            }
            out.write_record(&row)?;
        }
        out.flush()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_writes_csv() {
        let mut r = Run::with_signals([("x", "state"), ("u", "input")]);
        r.push(0.0, &[0.0, 1.0]);
        r.push(1.0, &[2.0, 3.0]);
        assert_eq!(r.value_at("x", 0.5), Some(1.0));
        assert_eq!(r.value_at("x", 5.0), Some(2.0));
        assert_eq!(r.index_at(-1.0), 0);
        let mut buf = Vec::new();
        r.write_csv(&mut buf).unwrap();
        assert_eq!(String::from_utf8(buf).unwrap(), "t,x,u\n0,0,1\n1,2,3\n");
    }

    #[test]
    fn finds_non_finite() {
        let mut r = Run::with_signals([("x", "state")]);
        r.push(0.0, &[1.0]);
        r.push(0.1, &[f64::NAN]);
        assert_eq!(r.first_non_finite(), Some(("x".to_string(), 0.1)));
        // Beyond the first block of 256, an infinity in a later signal, and the clean run.
        let mut r = Run::with_signals([("a", "state"), ("b", "state")]);
        for k in 0..1000 {
            let b = if k == 700 { f64::NEG_INFINITY } else { 1e300 };
            r.push(k as f64, &[k as f64, b]);
        }
        assert_eq!(r.first_non_finite(), Some(("b".to_string(), 700.0)));
        let mut r = Run::with_signals([("a", "state")]);
        for k in 0..1000 {
            r.push(k as f64, &[f64::MAX]);
        }
        assert_eq!(r.first_non_finite(), None);
    }

    /// The exponent-carry test of `first_non_finite` agrees with `is_finite` on every class of
    /// double (zeros, subnormals, the extremes, the infinities, quiet and signalling NaNs with
    /// payloads, either sign) and on random bit patterns, one value at a time in a clean run.
    #[test]
    fn the_carry_test_is_is_finite() {
        let mut rng = crate::sim::math::rng::Rng::new(7);
        let special = [
            0.0,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 3.0,
            f64::MAX,
            f64::EPSILON,
            f64::INFINITY,
            f64::NAN,
            f64::from_bits(0x7ff0_0000_0000_0001),
            f64::from_bits(0x7ff8_dead_beef_0000),
            f64::from_bits(0x7fef_ffff_ffff_ffff),
        ];
        let random = (0..4_000).map(|_| f64::from_bits(rng.next_u64()));
        for v in special.into_iter().flat_map(|v| [v, -v]).chain(random) {
            let mut r = Run::with_signals([("x", "state")]);
            for k in 0..260 {
                r.push(k as f64, &[if k == 259 { v } else { 1.0 }]);
            }
            let found = r.first_non_finite();
            assert_eq!(found.is_some(), !v.is_finite(), "{v:e} ({:#x})", v.to_bits());
            if let Some((_, t)) = found {
                assert_eq!(t, 259.0);
            }
        }
    }
}
