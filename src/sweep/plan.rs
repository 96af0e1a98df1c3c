//! The runs of a sweep: the Cartesian product of the grid and list axes, times `--runs N`
//! Monte-Carlo samples of the random axes, and the shard a process makes.
//!
//! Run `r` is grid cell `c = r / N` and sample `j = r % N`. Cells count in row-major order:
//! the first grid `--vary` changes slowest, the last fastest (as nested loops in the order
//! written). Sample `j` is the same draw in every cell ([`super::sample::sample_rng`]): cells
//! are compared on common random numbers, and a run's values depend only on the seed and `r`,
//! never on the machine, the thread count, the shard or the order of the runs.
//!
//! Shard `K/N` makes the runs `⌊K·T/N⌋ .. ⌊(K+1)·T/N⌋` of the `T`: contiguous blocks, so the
//! shards' rows concatenated in shard order are the whole sweep's.

use super::sample::{normal, sample_rng, uniform};
use super::vary::{Value, Values, Vary};
use super::SweepError;

/// Most runs of one sweep.
pub const MAX_RUNS: usize = 1_000_000;

/// The runs of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The varied values, in the order given.
    pub axes: Vec<Vary>,
    /// Monte-Carlo samples per grid cell (`--runs`, 1 without random axes).
    pub samples: usize,
    /// The seed of the random axes.
    pub seed: u64,
    /// Number of runs (grid cells × samples).
    pub total: usize,
}

impl Plan {
    /// The plan of `axes` with `runs` samples (`None`: 1) seeded `seed`; an error for more than
    /// [`MAX_RUNS`] runs, `--runs` without a random axis, or a path varied twice.
    pub fn new(axes: Vec<Vary>, runs: Option<usize>, seed: u64) -> Result<Plan, SweepError> {
        if axes.is_empty() {
            return Err(SweepError::arg("--vary", "", "at least one --vary PATH=... is needed"));
        }
        for (i, a) in axes.iter().enumerate() {
            if let Some(b) = axes[..i].iter().find(|b| b.path == a.path) {
                return Err(SweepError::arg(
                    "--vary",
                    &a.arg,
                    format!("`{}` is varied twice (also by {})", a.path, b.arg),
                ));
            }
        }
        let random = axes.iter().any(Vary::is_random);
        let samples = match runs {
            Some(0) => return Err(SweepError::arg("--runs", "0", "expected at least 1")),
            Some(n) if !random => return Err(SweepError::arg(
                "--runs",
                &n.to_string(),
                "no --vary draws random values (normal(mu,sigma) or uniform(a,b)): every sample would be the same run",
            )),
            Some(n) => n,
            None => 1,
        };
        let too_many = |t: String| {
            SweepError::arg("--vary", &axes.iter().map(|a| a.arg.as_str()).collect::<Vec<_>>().join(" --vary "), {
                format!("the sweep has {t} runs; at most {MAX_RUNS} (shard it, or use fewer values)")
            })
        };
        let mut total = samples;
        for a in axes.iter().filter(|a| !a.is_random()) {
            total = total.checked_mul(a.len()).filter(|&t| t <= MAX_RUNS).ok_or_else(|| {
                too_many(
                    axes.iter()
                        .filter(|a| !a.is_random())
                        .map(|a| a.len())
                        .fold(samples as f64, |t, n| t * n as f64)
                        .to_string(),
                )
            })?;
        }
        if total > MAX_RUNS {
            return Err(too_many(total.to_string()));
        }
        Ok(Plan { axes, samples, seed, total })
    }

    /// The values of run `r` (< total), one per axis in axis order.
    pub fn point(&self, r: usize) -> Vec<Value> {
        let mut cell = r / self.samples;
        let j = r % self.samples;
        let mut grid: Vec<Option<Value>> = vec![None; self.axes.len()];
        for (k, a) in self.axes.iter().enumerate().rev() {
            if !a.is_random() {
                grid[k] = a.value(cell % a.len());
                cell /= a.len();
            }
        }
        let mut rng = sample_rng(self.seed, j);
        self.axes
            .iter()
            .zip(grid)
            .map(|(a, g)| match (&a.values, g) {
                (_, Some(v)) => v,
                (Values::Normal { mu, sigma }, None) => Value::float(normal(&mut rng, *mu, *sigma)),
                (Values::Uniform { lo, hi }, None) => Value::float(uniform(&mut rng, *lo, *hi)),
                // A grid or list axis always has its value above.
                (_, None) => a.first(),
            })
            .collect()
    }

    /// The `--set` overrides of run `r`: `fixed` then one `PATH=VALUE` per axis.
    pub fn overrides(&self, fixed: &[String], point: &[Value]) -> Vec<String> {
        let mut set = fixed.to_vec();
        set.extend(self.axes.iter().zip(point).map(|(a, v)| format!("{}={}", a.path, v.toml)));
        set
    }

    /// The grid sizes of the grid and list axes, in axis order (empty for pure Monte Carlo).
    pub fn grid_shape(&self) -> Vec<usize> {
        self.axes.iter().filter(|a| !a.is_random()).map(Vary::len).collect()
    }
}

/// `--shard K/N`: the K-th of N contiguous blocks of runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// This shard (0-based, < n).
    pub k: usize,
    /// The number of shards (≥ 1).
    pub n: usize,
}

impl Shard {
    /// Parses `K/N`.
    pub fn parse(arg: &str) -> Result<Shard, SweepError> {
        let err = |m: String| SweepError::arg("--shard", arg, m);
        let (k, n) = arg.split_once('/').ok_or_else(|| err("expected K/N, e.g. 0/4 (shards 0..N-1)".into()))?;
        let k: usize = k.trim().parse().map_err(|_| err(format!("K `{}` is not a whole number", k.trim())))?;
        let n: usize = n.trim().parse().map_err(|_| err(format!("N `{}` is not a whole number", n.trim())))?;
        if n == 0 {
            return Err(err("N = 0: expected at least 1 shard".into()));
        }
        if n > MAX_RUNS {
            return Err(err(format!("N = {n}: at most {MAX_RUNS} shards")));
        }
        if k >= n {
            return Err(err(format!("K = {k} >= N = {n}: shards are numbered 0..{}", n - 1)));
        }
        Ok(Shard { k, n })
    }

    /// The runs this shard makes of `total`.
    pub fn range(&self, total: usize) -> std::ops::Range<usize> {
        let at = |k: usize| ((k as u128 * total as u128) / self.n as u128) as usize;
        at(self.k)..at(self.k + 1)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(args: &[&str], runs: Option<usize>, seed: u64) -> Result<Plan, SweepError> {
        Plan::new(args.iter().map(|a| Vary::parse(a).unwrap()).collect(), runs, seed)
    }

    fn texts(p: &Plan, r: usize) -> Vec<String> {
        p.point(r).into_iter().map(|v| v.toml).collect()
    }

    #[test]
    fn grids_count_row_major_with_samples_innermost() {
        let p = plan(&["a=0.0:1:2", "b=[10,20,30]"], None, 0).unwrap();
        assert_eq!(p.total, 6);
        let all: Vec<Vec<String>> = (0..6).map(|r| texts(&p, r)).collect();
        assert_eq!(all[0], ["0.0", "10"]);
        assert_eq!(all[1], ["0.0", "20"]);
        assert_eq!(all[3], ["1.0", "10"]);
        assert_eq!(all[5], ["1.0", "30"]);
        let mc = plan(&["a=0.0:1:2", "x=normal(0,1)"], Some(3), 9).unwrap();
        assert_eq!(mc.total, 6);
        // Sample j is the same draw in every cell (common random numbers).
        for j in 0..3 {
            assert_eq!(texts(&mc, j)[1], texts(&mc, 3 + j)[1]);
            assert_eq!(texts(&mc, j)[0], "0.0");
            assert_eq!(texts(&mc, 3 + j)[0], "1.0");
        }
        assert_ne!(texts(&mc, 0)[1], texts(&mc, 1)[1]);
    }

    #[test]
    fn the_same_seed_gives_the_same_runs_and_another_seed_others() {
        let a = plan(&["x=normal(0,1)", "y=uniform(-2,2)"], Some(100), 1).unwrap();
        let b = plan(&["x=normal(0,1)", "y=uniform(-2,2)"], Some(100), 1).unwrap();
        let c = plan(&["x=normal(0,1)", "y=uniform(-2,2)"], Some(100), 2).unwrap();
        let runs = |p: &Plan| (0..100).map(|r| texts(p, r)).collect::<Vec<_>>();
        assert_eq!(runs(&a), runs(&b));
        assert_ne!(runs(&a), runs(&c));
        // A run's values do not depend on which runs were made before it.
        assert_eq!(texts(&a, 57), runs(&a)[57]);
    }

    #[test]
    fn shards_cover_the_runs_once_in_order() {
        for (total, n) in [(10, 4), (3, 5), (1_000_000, 7), (0, 2)] {
            let mut next = 0;
            for k in 0..n {
                let r = Shard { k, n }.range(total);
                assert_eq!(r.start, next);
                next = r.end;
            }
            assert_eq!(next, total);
        }
        assert_eq!(Shard::parse("3/4").unwrap().range(10), 7..10);
    }

    #[test]
    fn bad_plans_and_shards_are_refused() {
        assert!(plan(&["a=0:1:1000", "b=0:1:1001"], None, 0).unwrap_err().to_string().contains("at most 1000000"));
        assert!(plan(&["a=0:1:2"], Some(5), 0).unwrap_err().to_string().starts_with("--runs 5:"));
        assert!(plan(&["a=0:1:2", "a=[1]"], None, 0).unwrap_err().to_string().contains("varied twice"));
        assert!(plan(&["x=normal(0,1)"], Some(0), 0).is_err());
        for (arg, says) in [("4/4", "K = 4 >= N = 4"), ("1/0", "N = 0"), ("x/2", "K `x`"), ("2", "expected K/N")] {
            let e = Shard::parse(arg).unwrap_err().to_string();
            assert!(e.starts_with(&format!("--shard {arg}: ")) && e.contains(says), "{e}");
        }
    }
}
