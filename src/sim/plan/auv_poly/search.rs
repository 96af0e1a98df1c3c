//! The search of section 6.2.4, Steps 1–3 ([`plan`]): the optimum (6.2.13), then the contours
//! (6.2.15)–(6.2.16) angle by angle, each candidate rejected at the samples or certified, the
//! first collision-free one inside the depth strip returned.

use std::fmt;

use super::boundary::Boundary;
use super::certify::{Candidate, Verdict, SEARCH_SEGMENTS};
use super::constraints::{Constraints, Hit, LastRejection, RowHints};
use super::contour_angles::ContourAngles;
use super::depth::depth_strip_fast;
use super::envelope::{envelope_lower_bound, Envelope, Parabola};
use super::family::Family;
use super::fast_family::FastFamily;
use super::feasibility::{with_feasibility, FeasibleStage, PlanCheck};
use super::params::AuvPlanParams;
use super::refutation::{certify_world_hinted, refutation, Refutations};
use super::trajectory::{Plan, PlanKind};
use crate::sim::world::{ObstacleId, World};
use crate::sim::SimError;

/// The smallest contour level `iδ` (with the step doubling every [`AuvPlanParams::doubling_rings`]
/// contours, as [`plan`] steps them) that is `≥ x`, up to rounding: a block `k` of `D` contours has
/// the step `δ 2^k` and starts at `δ D (2^k − 1)`.
fn next_contour_level(x: f64, p: &AuvPlanParams) -> f64 {
    let (delta, d) = (p.delta, p.doubling_rings as f64);
    if x.is_nan() || x <= 0.0 {
        return 0.0;
    }
    if p.doubling_rings == 0 {
        return (x / delta).ceil() * delta;
    }
    let k = (x / (delta * d) + 1.0).log2().floor().clamp(0.0, 1000.0);
    let (start, step) = (delta * d * (k.exp2() - 1.0), delta * k.exp2());
    start + ((x - start) / step).ceil().max(0.0) * step
}

/// Which contour search [`search`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum SearchMode {
    /// The planner's: contours and angles below the envelope bound skipped, candidates tried first
    /// at the points where recent ones failed the certification (refutation hints).
    Pruned,
    /// The plain reference: every angle of every contour in order, no envelope bound and no
    /// refutation hints, each candidate certified from scratch. It returns the plans of
    /// [`SearchMode::Pruned`], bit for bit (tested). The sampled rows are checked as there: their
    /// carried shortcuts ([`RowHints`], [`LastRejection`]) are tested against the plain row
    /// check on their own.
    #[cfg_attr(not(test), allow(dead_code))] // the tests' reference
    Plain,
}

/// Why a candidate is not collision-free.
#[derive(Debug, Clone, Copy)]
enum Failure {
    /// A sampled row of (6.2.9) or of a sphere rejects it.
    Sample(Hit),
    /// The certification found it inside an obstacle, or could not decide.
    Certification(ObstacleId, Verdict),
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Failure::Sample(hit) => write!(f, "{hit}"),
            Failure::Certification(id, Verdict::Hit(t)) => write!(f, "{id} at t = {t:.2} s"),
            Failure::Certification(id, Verdict::Undecided(t)) => write!(f, "{id} near t = {t:.2} s (not certified)"),
            Failure::Certification(id, Verdict::Clear) => write!(f, "{id}"),
        }
    }
}

/// Plans from `start` to `goal` among the obstacles of `world` (section 6.2.4, Steps 1–3).
///
/// Every returned plan is certified (module docs): `s > margin` for every hill wherever the path
/// is over its seabed ellipse x-range, clear of every sphere by the margin, and `0 ≤ z ≤ d`, all
/// over the whole of `[t0, tf]`.
///
/// Errors: invalid parameters or world, Assumption 3 ([`Family::new`]), a boundary point inside an
/// obstacle (Assumption 2), an empty depth strip, and no feasible point within `max_rings` contours.
pub fn plan(start: &Boundary, goal: &Boundary, world: &World, params: &AuvPlanParams) -> Result<Plan, SimError> {
    search(start, goal, world, params, SearchMode::Pruned, None)
}

/// [`plan`] for a vehicle that `check` judges (module docs, "Plans the vehicle can fly"): the
/// collision-free plan inside the depth strip [`plan`] returns when the vehicle can fly it, else
/// a feasible one further out in J (the module docs' second stage); when none is within
/// [`PlanCheck::max_levels`] levels, the first, with its (negative) margin in
/// [`Plan::feasibility`] and the best margin seen in its reason. With `check = None` it is
/// [`plan`].
pub fn plan_within(
    start: &Boundary,
    goal: &Boundary,
    world: &World,
    params: &AuvPlanParams,
    check: Option<&dyn PlanCheck>,
) -> Result<Plan, SimError> {
    search(start, goal, world, params, SearchMode::Pruned, check)
}

/// [`plan`] by the search `mode` ([`SearchMode::Plain`] is the reference the planner's pruned
/// search is tested against).
pub(super) fn search(
    start: &Boundary,
    goal: &Boundary,
    world: &World,
    params: &AuvPlanParams,
    mode: SearchMode,
    check: Option<&dyn PlanCheck>,
) -> Result<Plan, SimError> {
    let pruned = mode == SearchMode::Pruned;
    params.validate()?;
    world.validate()?;
    let fam = Family::new(start, goal, params.pitch)?;
    for (name, b) in [("start", start), ("goal", goal)] {
        let p = b.pose.position();
        for (k, h) in world.hills.iter().enumerate() {
            if h.at(b.t).s(p) <= params.margin {
                return Err(SimError::invalid(
                    &format!("{name}.pose"),
                    &format!("a point outside {} by more than the margin (Assumption 2)", ObstacleId::Hill(k)),
                    format!("({}, {}, {}) with s = {:.4}", p[0], p[1], p[2], h.at(b.t).s(p)),
                ));
            }
        }
        for (k, s) in world.spheres.iter().enumerate() {
            if s.at(b.t).distance(p) <= params.margin {
                return Err(SimError::invalid(
                    &format!("{name}.pose"),
                    &format!("a point outside {} by more than the margin (Assumption 2)", ObstacleId::Sphere(k)),
                    format!("({}, {}, {})", p[0], p[1], p[2]),
                ));
            }
        }
    }
    let fast = FastFamily::new(&fam);
    let strip = depth_strip_fast(&fam, &fast, world.depth, params.samples)?;
    let cons = Constraints::new(&fast, world, params);
    let pi = fam.pi_coefficients();
    if !(pi.p1 > 0.0 && pi.p3 > 0.0 && pi.p1.is_finite() && pi.p3.is_finite()) {
        return Err(SimError::Singular { what: "p1, p3 of Theorem 9 must be > 0".into(), at: format!("{pi:?}") });
    }
    let (t0, z0, zf, depth) = (fam.start.t, fam.start.pose.z, fam.goal.pose.z, world.depth);
    // A candidate is collision-free when no sampled row rejects it and the certification proves it.
    // The printed sign of (6.2.9) is compared as printed: its hills are not certified.
    let hills = !params.printed_sign;
    let mut last_rejection = LastRejection::default();
    let mut refute = Refutations::default();
    // `hill_rows_pass`: the hill rows are known to pass (the contour search checked them).
    // (Why a candidate fails is only put into words for the optimum.)
    let mut free = |b4: f64, c4: f64, hill_rows_pass: bool, refute: &mut Refutations| -> Result<(), Failure> {
        let hit = if hill_rows_pass {
            cons.first_sphere_hit(b4, c4, &mut last_rejection)
        } else {
            cons.first_hit(b4, c4, &mut last_rejection)
        };
        if let Some(hit) = hit {
            return Err(Failure::Sample(hit));
        }
        if !pruned {
            *refute = Refutations::default();
        }
        // The contour search has tried the hints already (`hill_rows_pass`).
        let try_hints = !hill_rows_pass;
        match certify_world_hinted(&fast, b4, c4, world, params.margin, t0, hills, SEARCH_SEGMENTS, refute, try_hints) {
            None => Ok(()),
            Some((id, v)) => Err(Failure::Certification(id, v)),
        }
    };
    let in_water = |c4: f64| {
        strip.contains(c4) && {
            let (lo, hi) = fast.depth_range(c4, t0, z0, zf);
            lo >= 0.0 && hi <= depth
        }
    };
    let (b_opt, c_opt) = pi.optimum();
    let first = free(b_opt, c_opt, false, &mut refute);
    // The first collision-free plan inside the strip when the vehicle cannot fly it, and its
    // contour level J − J* (a checked search goes on from there: `feasible_search`).
    let mut infeasible: Option<(Plan, f64)> = None;
    let why_not_optimal = match &first {
        Ok(()) if in_water(c_opt) => {
            let reason = "the optimum (6.2.13) is collision-free and inside the depth strip (6.2.10)".to_string();
            let plan = Plan::from_family_with_pi(
                fam.clone(),
                pi,
                b_opt,
                c_opt,
                PlanKind::Optimal,
                reason,
                strip,
                params.roll_gain,
            );
            let Some(check) = check else { return Ok(plan) };
            let f = check.check(&plan, true);
            if f.feasible() {
                return Ok(with_feasibility(plan, f));
            }
            infeasible = Some((with_feasibility(plan, f), 0.0));
            format!("the optimum is beyond the actuators ({f})")
        }
        Ok(()) => format!("the optimum leaves the depth strip [{:.6e}, {:.6e}]", strip.lo, strip.hi),
        Err(hit) => format!("the optimum collides with {hit}"),
    };
    let mut free_outside_strip = first.is_ok();
    let (sp1, sp3) = (pi.p1.sqrt(), pi.p3.sqrt());
    // Contours below these levels hold no collision-free point (rows) / no point in the strip.
    let strip_bound = {
        let d = (strip.lo - c_opt).max(c_opt - strip.hi).max(0.0);
        pi.p3 * d * d
    };
    let mut envelope = Envelope::default();
    let mut skip_below = if !pruned {
        f64::NEG_INFINITY
    } else if first.is_ok() {
        strip_bound
    } else {
        let mut rows: Vec<Parabola> = cons
            .hills
            .iter()
            .map(|r| Parabola::of_row(r, b_opt, c_opt, sp1, sp3))
            .filter(|p| p.c0 < 0.0 && p.a2.is_finite() && p.b0.is_finite())
            .collect();
        // The minimum of B² + min(0, U(B))² is at most its value U(0)² at B = 0 (U(0) ≤ 0 when
        // the rows reject the optimum), so it lies within |B| ≤ |U(0)|.
        let u0 = rows.iter().map(|p| p.eval(0.0)).fold(f64::INFINITY, f64::min);
        let b_max = if u0 < 0.0 { 1.25 * -u0 } else { 0.0 };
        // A row that is ≥ 0 all over [−b_max, b_max] never takes min(0, U) below 0 there, which
        // is all the bound uses: left out.
        rows.retain(|p| p.eval(p.b0.clamp(-b_max, b_max)) < 0.0);
        // Refining pays only while a contour level lies between the bound and the value seen.
        let enough = |lb: f64, seen: f64| next_contour_level(lb, params) >= seen;
        envelope = envelope_lower_bound(rows, b_max, enough);
        envelope.bound()
    };
    skip_below *= 1.0 - 1e-6; // rounding in the bound
    let step = std::f64::consts::TAU / params.angle_steps as f64;
    let angles = ContourAngles::cached(params.angle_steps);
    let mut id = 0.0;
    let mut skipped = 0usize;
    let mut row_hints = RowHints::new(angles.len());
    let mut ranges = Vec::new();
    for i in 1..=params.max_rings {
        if infeasible.is_some() {
            break;
        }
        let doublings = (i - 1).checked_div(params.doubling_rings).map_or(0, |d| d.min(1000));
        id += params.delta * 2f64.powi(doublings as i32);
        if id < skip_below {
            skipped += 1;
            continue;
        }
        let (rb, rc) = ((id / pi.p1).sqrt(), (id / pi.p3).sqrt());
        // Only the angles where the contour can meet a point that passes the rows (all of them
        // when the optimum passes the rows and no envelope was needed).
        if envelope.ivs.is_empty() {
            ranges.clear();
            ranges.push((0, angles.len()));
        } else {
            envelope.candidate_angles(id, step, angles.len(), &mut ranges);
        }
        for j in ranges.iter().flat_map(|&(j0, j1)| j0..j1) {
            let (sa, ca) = angles[j];
            let (b4, c4) = (b_opt + rb * ca, c_opt + rc * sa);
            if free_outside_strip && !strip.contains(c4) {
                continue;
            }
            // Cheapest first: two rows, then the points where recent candidates failed the
            // certification (a sound rejection: see `certify_world_hinted`), then every row.
            if row_hints.hinted_rejects(&cons, j, b4, c4) {
                continue;
            }
            if pruned
                && refutation(&fast, &Candidate::new(&fast, b4, c4), world, params.margin, t0, hills, &refute).is_some()
            {
                continue;
            }
            if row_hints.scanned_rejects(&cons, j, b4, c4) {
                continue;
            }
            if free(b4, c4, true, &mut refute).is_err() {
                continue;
            }
            if !in_water(c4) {
                if !free_outside_strip {
                    free_outside_strip = true;
                    if pruned {
                        skip_below = skip_below.max(strip_bound * (1.0 - 1e-6));
                    }
                }
                continue;
            }
            let kind = if free_outside_strip { PlanKind::DepthAdjusted } else { PlanKind::Suboptimal };
            let reason = format!(
                "{why_not_optimal}; first {} point on contour i = {i} (J = J* + {id:.4e} m³), α = {:.1}° \
                 ({skipped} contours skipped by the bound)",
                if free_outside_strip { "collision-free point inside the depth strip" } else { "collision-free" },
                j as f64 * step.to_degrees()
            );
            let Some(check) = check else {
                return Ok(Plan::from_family_with_pi(fam, pi, b4, c4, kind, reason, strip, params.roll_gain));
            };
            let plan = Plan::from_family_with_pi(fam.clone(), pi, b4, c4, kind, reason, strip, params.roll_gain);
            let f = check.check(&plan, true);
            if f.feasible() {
                return Ok(with_feasibility(plan, f));
            }
            infeasible = Some((with_feasibility(plan, f), id));
            break;
        }
    }
    if let (Some(check), Some((first, level))) = (check, infeasible) {
        let mut admissible =
            |b4: f64, c4: f64| strip.contains(c4) && free(b4, c4, false, &mut refute).is_ok() && in_water(c4);
        let stage = FeasibleStage { check, family: &fam, pi, strip, params };
        return Ok(stage.search(first, level, &why_not_optimal, &mut admissible));
    }
    Err(SimError::NoSolution(format!(
        "{why_not_optimal}; no certified collision-free point inside the depth strip within {} contours \
         (J up to J* + {id:.4e} m³); a boundary point close to an obstacle with its velocity pointing into it \
         cannot be cleared by any (b4, c4)",
        params.max_rings
    )))
}
