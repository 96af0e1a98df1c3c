//! The sampled constraints of one family: a row of (6.2.9) per sample and hill over its seabed
//! ellipse, a sphere row per sample within its reach ([`Constraints`]), the cheap rejection of
//! candidates at the samples, and the regions of Fig. 6.4 they give in the (b4, c4) plane
//! ([`hill_forbidden_boundary`], [`sphere_forbidden_intervals`]).

use std::fmt;

use super::family::Family;
use super::fast_family::FastFamily;
use super::params::AuvPlanParams;
use crate::sim::math::interval::merge_intervals;
use crate::sim::world::{Hill, ObstacleId, Sphere, World};

/// One sample of (6.2.9) for one hill: `(yr + b4 f1)²/n² + a − c4 f3 > 0`.
#[derive(Debug, Clone, Copy)]
pub(super) struct HillRow {
    pub(super) obstacle: usize,
    pub(super) t: f64,
    pub(super) f1: f64,
    pub(super) yr: f64,
    pub(super) f3: f64,
    pub(super) a: f64,
    pub(super) inv_n2: f64,
}

/// One sample of the sphere criterion: `xr² + (yr + b4 f1)² + (zr + c4 f3)² > r²`.
#[derive(Debug, Clone, Copy)]
struct SphereRow {
    obstacle: usize,
    t: f64,
    xr2: f64,
    f1: f64,
    yr: f64,
    f3: f64,
    zr: f64,
    r2: f64,
}

/// The sampled constraints (6.2.9) and (6.2.10) of one family.
#[derive(Debug, Clone)]
pub(super) struct Constraints {
    pub(super) hills: Vec<HillRow>,
    /// The numbers of `hills` that [`Constraints::hill_ok`] uses, column by column (the scan over
    /// every row vectorises).
    columns: HillColumns,
    spheres: Vec<SphereRow>,
}

/// Rows `start..end` of [`HillColumns`]: `(f1, yr, f3, a, inv_n2)`.
type ColumnBlock<'a> = (&'a [f64], &'a [f64], &'a [f64], &'a [f64], &'a [f64]);

/// [`HillRow`]s' `f1, yr, f3, a, inv_n2` as columns, one after the other in one allocation, so
/// that the scan over every row vectorises ([`HillColumns::first_rejecting`]; the plain reference
/// is [`Constraints::hill_ok`] row by row, tested).
#[derive(Debug, Clone, Default)]
struct HillColumns {
    n: usize,
    data: Vec<f64>,
}

impl HillColumns {
    fn new(rows: &[HillRow]) -> HillColumns {
        let mut data = Vec::with_capacity(5 * rows.len());
        data.extend(rows.iter().map(|r| r.f1));
        data.extend(rows.iter().map(|r| r.yr));
        data.extend(rows.iter().map(|r| r.f3));
        data.extend(rows.iter().map(|r| r.a));
        data.extend(rows.iter().map(|r| r.inv_n2));
        HillColumns { n: rows.len(), data }
    }

    /// The columns `(f1, yr, f3, a, inv_n2)` of rows `start..end`.
    fn block(&self, start: usize, end: usize) -> ColumnBlock<'_> {
        let col = |k: usize| &self.data[k * self.n + start..k * self.n + end];
        (col(0), col(1), col(2), col(3), col(4))
    }

    /// The first row that rejects `(b4, c4)` ([`Constraints::hill_ok`] false): each block of rows
    /// is tested without a branch per row, and only a block with a rejecting row is searched.
    fn first_rejecting(&self, b4: f64, c4: f64) -> Option<usize> {
        const BLOCK: usize = 16;
        let n = self.n;
        let mut start = 0;
        while start < n {
            let end = (start + BLOCK).min(n);
            let (f1, yr, f3, a, inv) = self.block(start, end);
            let ok = |k: usize| {
                let y = yr[k] + b4 * f1[k];
                y * y * inv[k] + a[k] - c4 * f3[k] > 0.0 // false for NaN, as in `hill_ok`
            };
            let mut any = false;
            for k in 0..f1.len() {
                any |= !ok(k);
            }
            if any {
                return (0..f1.len()).find(|&k| !ok(k)).map(|k| start + k);
            }
            start = end;
        }
        None
    }
}

/// Why a candidate fails: which obstacle ("hill i" / "sphere i") at which time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Hit {
    pub(super) sphere: bool,
    pub(super) obstacle: usize,
    pub(super) t: f64,
}

impl fmt::Display for Hit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Named as everywhere else: counted from 1 (`ObstacleId`'s display).
        let id = if self.sphere { ObstacleId::Sphere(self.obstacle) } else { ObstacleId::Hill(self.obstacle) };
        write!(f, "{id} at t = {:.2} s", self.t)
    }
}

impl Constraints {
    pub(super) fn new(f: &FastFamily, world: &World, p: &AuvPlanParams) -> Constraints {
        let (t0, tf) = (f.t0, f.tf);
        let mut hills = Vec::with_capacity(p.samples * world.hills.len().min(4) / 2);
        let mut spheres = Vec::new();
        let eh: Vec<(f64, f64, f64)> = world
            .hills
            .iter()
            .map(|h| (h.m * h.m, 1.0 / (h.n * h.n), h.seabed_ellipse(world.depth).semi_axes[0]))
            .collect();
        // The family at the samples, a block at a time (the same arithmetic as `FastFamily::at`, without
        // branches, so that it vectorises), then the rows.
        const BLOCK: usize = 32;
        let (mut ts, mut xs, mut f1s, mut f2s, mut f3s, mut f4s) =
            ([0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK]);
        let cubic = |c: &[f64; 4], v: f64| c[0] + v * (c[1] + v * (c[2] + v * c[3]));
        for first in (1..p.samples).step_by(BLOCK) {
            let len = BLOCK.min(p.samples - first);
            for i in 0..len {
                let t = t0 + (tf - t0) * (first + i) as f64 / p.samples as f64;
                let x = cubic(&f.x, t);
                let (g, h) = ((x - f.x0) * (x - f.xf), (t - t0) * (t - tf));
                (ts[i], xs[i], f1s[i], f2s[i], f3s[i], f4s[i]) = (t, x, g * g, cubic(&f.f2, x), h * h, cubic(&f.f4, t));
            }
            for i in 0..len {
                Self::sample_rows(
                    world,
                    p,
                    &eh,
                    (ts[i], xs[i], f1s[i], f2s[i], f3s[i], f4s[i]),
                    &mut hills,
                    &mut spheres,
                );
            }
        }
        Constraints { columns: HillColumns::new(&hills), hills, spheres }
    }

    /// The rows of one sample `(t, x, f1, f2, f3, f4)`.
    fn sample_rows(
        world: &World,
        p: &AuvPlanParams,
        eh: &[(f64, f64, f64)],
        (t, x, f1, f2, f3, f4): (f64, f64, f64, f64, f64, f64),
        hills: &mut Vec<HillRow>,
        spheres: &mut Vec<SphereRow>,
    ) {
        for (k, h0) in world.hills.iter().enumerate() {
            let (m2, inv_n2, mut ax) = eh[k];
            let (xp, yp, zp) = if h0.velocity == [0.0; 3] {
                (h0.xp, h0.yp, h0.zp)
            } else {
                let h = h0.at(t);
                ax = h.seabed_ellipse(world.depth).semi_axes[0];
                (h.xp, h.yp, h.zp)
            };
            let dx = x - xp;
            if dx.abs() > ax {
                continue; // only over the seabed ellipse (section 6.2.2)
            }
            let ux = dx * dx / m2;
            let ux = if p.printed_sign { -ux } else { ux };
            hills.push(HillRow { obstacle: k, t, f1, yr: f2 - yp, f3, a: ux + zp - f4 - p.margin, inv_n2 });
        }
        for (k, s0) in world.spheres.iter().enumerate() {
            let s = s0.at(t);
            let r = s.radius + p.margin;
            if (x - s.center[0]).abs() > r {
                continue;
            }
            spheres.push(SphereRow {
                obstacle: k,
                t,
                xr2: (x - s.center[0]).powi(2),
                f1,
                yr: f2 - s.center[1],
                f3,
                zr: f4 - s.center[2],
                r2: r * r,
            });
        }
    }

    fn hill_ok(r: &HillRow, b4: f64, c4: f64) -> bool {
        let y = r.yr + b4 * r.f1;
        y * y * r.inv_n2 + r.a - c4 * r.f3 > 0.0
    }

    fn sphere_ok(r: &SphereRow, b4: f64, c4: f64) -> bool {
        let y = r.yr + b4 * r.f1;
        let z = r.zr + c4 * r.f3;
        r.xr2 + y * y + z * z > r.r2
    }

    /// The plain reference of the checks below: true when some sampled row (a hill's or a
    /// sphere's) rejects `(b4, c4)`, found row by row.
    #[cfg(test)]
    pub(super) fn rejects(&self, b4: f64, c4: f64) -> bool {
        self.hills.iter().any(|r| !Self::hill_ok(r, b4, c4)) || self.spheres.iter().any(|r| !Self::sphere_ok(r, b4, c4))
    }

    /// The first violated sphere sample, trying the one that failed last time first (`last`).
    pub(super) fn first_sphere_hit(&self, b4: f64, c4: f64, last: &mut LastRejection) -> Option<Hit> {
        let LastRejection { sphere: sph, row: idx } = *last;
        let i = Some(idx)
            .filter(|&i| sph && i < self.spheres.len() && !Self::sphere_ok(&self.spheres[i], b4, c4))
            .or_else(|| self.spheres.iter().position(|r| !Self::sphere_ok(r, b4, c4)))?;
        *last = LastRejection { sphere: true, row: i };
        let r = &self.spheres[i];
        Some(Hit { sphere: true, obstacle: r.obstacle, t: r.t })
    }

    /// The first violated sample, trying the one that failed last time first (`last`).
    pub(super) fn first_hit(&self, b4: f64, c4: f64, last: &mut LastRejection) -> Option<Hit> {
        let LastRejection { sphere: sph, row: idx } = *last;
        if !sph && idx < self.hills.len() && !Self::hill_ok(&self.hills[idx], b4, c4) {
            let r = &self.hills[idx];
            return Some(Hit { sphere: false, obstacle: r.obstacle, t: r.t });
        }
        if sph && idx < self.spheres.len() && !Self::sphere_ok(&self.spheres[idx], b4, c4) {
            let r = &self.spheres[idx];
            return Some(Hit { sphere: true, obstacle: r.obstacle, t: r.t });
        }
        if let Some(i) = self.columns.first_rejecting(b4, c4) {
            *last = LastRejection { sphere: false, row: i };
            let r = &self.hills[i];
            return Some(Hit { sphere: false, obstacle: r.obstacle, t: r.t });
        }
        if let Some(i) = self.spheres.iter().position(|r| !Self::sphere_ok(r, b4, c4)) {
            *last = LastRejection { sphere: true, row: i };
            let r = &self.spheres[i];
            return Some(Hit { sphere: true, obstacle: r.obstacle, t: r.t });
        }
        None
    }
}

/// The sampled row that rejected the last candidate checked by [`Constraints::first_hit`] (a
/// hill's or a sphere's), tried first next time: neighbouring candidates tend to fail at the same
/// sample. It can change only which failure is reported, never whether one is found
/// ([`Constraints::rejects`] is the plain check; tested).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct LastRejection {
    sphere: bool,
    row: usize,
}

impl Default for LastRejection {
    /// No row yet.
    fn default() -> Self {
        LastRejection { sphere: false, row: usize::MAX }
    }
}

/// The hill rows that rejected recent candidates of the contour search, tried before the full
/// scan, which they only shortcut (a row that rejects is a rejection either way;
/// [`Constraints::rejects`] is the plain check, tested): per contour angle the row that rejected
/// that angle on an earlier contour, and the row that rejected the previous candidate.
#[derive(Debug, Clone)]
pub(super) struct RowHints {
    per_angle: Vec<usize>,
    last: usize,
}

impl RowHints {
    /// No hints yet, for `angles` contour angles.
    pub(super) fn new(angles: usize) -> RowHints {
        RowHints { per_angle: vec![usize::MAX; angles], last: usize::MAX }
    }

    /// True when the row hinted for angle `j`, or the last rejecting row, rejects `(b4, c4)`;
    /// the rejecting row is remembered for both.
    #[inline]
    pub(super) fn hinted_rejects(&mut self, cons: &Constraints, j: usize, b4: f64, c4: f64) -> bool {
        let rows = &cons.hills;
        for i in [self.per_angle[j], self.last] {
            if i < rows.len() && !Constraints::hill_ok(&rows[i], b4, c4) {
                self.per_angle[j] = i;
                self.last = i;
                return true;
            }
        }
        false
    }

    /// True when some hill row rejects `(b4, c4)` (the full scan); the first such row is
    /// remembered for angle `j` and as the last.
    #[inline]
    pub(super) fn scanned_rejects(&mut self, cons: &Constraints, j: usize, b4: f64, c4: f64) -> bool {
        match cons.columns.first_rejecting(b4, c4) {
            Some(i) => {
                self.per_angle[j] = i;
                self.last = i;
                true
            }
            None => false,
        }
    }
}

/// The boundary of the region of the (b4, c4) plane where members of `fam` meet `hill` (Fig. 6.4),
/// at each of `b4s`, on the planner's samples of (6.2.9) (same rows, margin and sign reading as
/// [`plan`](super::plan) uses): the member (b4, c4) is rejected by the hill exactly when c4 ≥ B(b4), because at
/// every sample inside (t0, tf) f3 = (t − t0)²(t − tf)² > 0, so (6.2.9) reads
/// c4 < ((y − yp)²/n² + (x − xp)²/m² + zp − f4 − margin)/f3 with y = f2 + b4 f1: B is the lower
/// envelope of one parabola in b4 per sample ("the parabola boundary" of the text). `+∞` where no
/// sample lies over the hill's seabed ellipse (the hill constrains nothing).
pub fn hill_forbidden_boundary(fam: &Family, hill: &Hill, depth: f64, params: &AuvPlanParams, b4s: &[f64]) -> Vec<f64> {
    let fast = FastFamily::new(fam);
    let world = World { depth, hills: vec![*hill], spheres: Vec::new() };
    let rows = Constraints::new(&fast, &world, params).hills;
    b4s.iter()
        .map(|&b4| {
            rows.iter()
                .filter(|r| r.f3 > 0.0)
                .map(|r| {
                    let y = r.yr + b4 * r.f1;
                    (y * y * r.inv_n2 + r.a) / r.f3
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// Where members of `fam` meet `sphere` in the (b4, c4) plane, at each of `b4s`: the c4 intervals
/// (closed, merged, increasing) that the planner's samples of the sphere criterion reject. At a
/// sample inside (t0, tf), (x − xc)² + (y − yc)² + (z − zc)² ≤ ρ² with y = f2 + b4 f1,
/// z = f4 + c4 f3, f3 > 0 and ρ = radius + margin is the interval
/// |zr + c4 f3| ≤ √(ρ² − (x − xc)² − (y − yc)²) of c4 (empty when the root's argument is < 0).
pub fn sphere_forbidden_intervals(
    fam: &Family,
    sphere: &Sphere,
    depth: f64,
    params: &AuvPlanParams,
    b4s: &[f64],
) -> Vec<Vec<(f64, f64)>> {
    let fast = FastFamily::new(fam);
    let world = World { depth, hills: Vec::new(), spheres: vec![*sphere] };
    let rows = Constraints::new(&fast, &world, params).spheres;
    b4s.iter()
        .map(|&b4| {
            let iv: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.f3 > 0.0)
                .filter_map(|r| {
                    let y = r.yr + b4 * r.f1;
                    let q = r.r2 - r.xr2 - y * y;
                    (q >= 0.0).then(|| {
                        let h = q.sqrt();
                        ((-r.zr - h) / r.f3, (-r.zr + h) / r.f3)
                    })
                })
                .collect();
            merge_intervals(iv)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::model::auv_kinematics::PitchSign;
    use crate::sim::plan::auv_poly::Boundary;

    /// The carried rows ([`RowHints`], [`LastRejection`]) and the column scan only shortcut the
    /// plain row-by-row check: on a sweep of contours around the optimum (Table 6.1's family among
    /// five hills and a sphere) they reject exactly the candidates it rejects, the column scan
    /// finds its first rejecting row, and every reported hit is a real one.
    #[test]
    fn carried_rows_and_the_column_scan_agree_with_the_plain_check() {
        let fam = Family::new(&Boundary::table_6_1_start(), &Boundary::table_6_1_goal(), PitchSign::NoseDown).unwrap();
        let world = World {
            depth: 100.0,
            hills: vec![
                Hill::new(50.0, 50.0, 36.0, 4.0, 2.0),
                Hill::new(20.0, 30.0, 64.0, 3.0, 2.0),
                Hill::new(64.0, 30.0, 75.0, 4.0, 2.0),
                Hill::new(44.0, 74.0, 51.0, 4.0, 2.0),
                Hill::new(90.0, 60.0, 36.0, 2.0, 1.5),
            ],
            spheres: vec![Sphere { center: [30.0, 32.0, 30.0], radius: 4.0, velocity: [0.0; 3] }],
        };
        let cons = Constraints::new(&FastFamily::new(&fam), &world, &AuvPlanParams::default());
        let pi = fam.pi_coefficients();
        let angles = 72;
        let (mut hints, mut last) = (RowHints::new(angles), LastRejection::default());
        let (mut rejected, mut passed) = (0, 0);
        for ring in 1..300 {
            let level = 100.0 * ring as f64 * ring as f64;
            for j in 0..angles {
                let alpha = std::f64::consts::TAU * j as f64 / angles as f64;
                let (b4, c4) = pi.contour_point(level, alpha);
                let plain = cons.rejects(b4, c4);
                let plain_row = cons.hills.iter().position(|r| !Constraints::hill_ok(r, b4, c4));
                assert_eq!(cons.columns.first_rejecting(b4, c4), plain_row, "ring {ring}, angle {j}");
                let hit = cons.first_hit(b4, c4, &mut last);
                assert_eq!(hit.is_some(), plain, "ring {ring}, angle {j}");
                let hinted = hints.hinted_rejects(&cons, j, b4, c4) || hints.scanned_rejects(&cons, j, b4, c4);
                assert_eq!(hinted, plain_row.is_some(), "ring {ring}, angle {j}");
                if let Some(h) = hit {
                    let real = if h.sphere {
                        cons.spheres
                            .iter()
                            .any(|r| r.obstacle == h.obstacle && r.t == h.t && !Constraints::sphere_ok(r, b4, c4))
                    } else {
                        cons.hills
                            .iter()
                            .any(|r| r.obstacle == h.obstacle && r.t == h.t && !Constraints::hill_ok(r, b4, c4))
                    };
                    assert!(real, "{h:?}");
                }
                if plain {
                    rejected += 1;
                } else {
                    passed += 1;
                }
            }
        }
        eprintln!("{rejected} candidates rejected, {passed} passed");
        assert!(rejected > 1000 && passed > 1000, "{rejected} rejected, {passed} passed");
    }
}
