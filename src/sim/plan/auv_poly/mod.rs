//! Section 6.2: real-time optimal collision-free polynomial trajectories for an AUV among seabed
//! hills.
//!
//! # The family (6.2.2)–(6.2.3)
//!
//! `x(t)` is the cubic fixed by `x, ẋ` at both ends; `y(x) = f2(x) + b4 f1(x)` and
//! `z(t) = f4(t) + c4 f3(t)`, where `f2`, `f4` are the cubic (Hermite) interpolants of the boundary
//! data `Y2 = (y0, tan ψ0, yf, tan ψf)` and `Y3 = (z0, ż0, zf, żf)`, and
//! `f1 = x⁴ − [1 x x² x³] B2⁻¹ A2 = (x − x0)²(x − xf)²`, `f3 = t⁴ − [1 t t² t³] B3⁻¹ A3 = (t − t0)²(t − tf)²`
//! (a monic quartic whose value and slope vanish at both ends). So no matrix is inverted; B1..B3
//! are nonsingular exactly when `x0 ≠ xf`, `t0 ≠ tf`. All coefficients are in absolute `t` and
//! `x`, as the text writes them (b4 multiplies `x⁴`, c4 multiplies `t⁴`).
//!
//! # Pitch sign
//!
//! (6.1.1) says `ż = −v sin θ`, but the planner's `Y3 = (z0, v0 sin θ0, zf, vf sin θf)`, (6.2.8)
//! `θ = arctan(ż/√(ẋ² + ẏ²))` and the controls (6.2.5) all use `ż = +v sin θ`. Only the latter
//! reproduces Table 6.1 (b4* = 3.21702e−6, c4* = −1.06164e−4), so `PitchSign::NoseDown`
//! (`ż = +v sin θ`, θ > 0 dives) is the default; `PitchSign::NoseUp` is (6.1.1) as printed
//! ([`crate::sim::model::auv_kinematics::PitchSign`]). The
//! same sign is used by the kinematics ([`crate::sim::model::auv_kinematics::kinematics`]), the
//! boundary data, [`Plan::pose`] and [`Plan::controls`], so the reference controls drive the
//! kinematics along the plan under either sign. (6.1.2) is used as printed under both.
//!
//! # The performance index (6.2.12)–(6.2.14)
//!
//! The p-integrals run over `x` as (6.2.12) says. For `y` they are polynomial integrals in `x`;
//! for `z`, a polynomial in `t`, they are taken as `∫ g(t) ẋ(t) dt` over `[t0, tf]` (the change of
//! variables `dx = ẋ dt`, valid because `x(t)` is increasing, which is checked). Both are exact
//! (power rule, [`crate::sim::math::poly::Poly::integral`]); `x_l = x(t)` on the initial straight line.
//!
//! # Collision criterion (6.2.9)
//!
//! Substituting the family into (6.1.3), `s > 0` reads
//! `f3 c4 < f1²/n² b4² + 2 f1 (f2 − yp)/n² b4 + (f2 − yp)²/n² + (x − xp)²/m² + zp − f4`.
//! The text prints `− (x − xp)²/m²`, which contradicts `s > 0` outside (it would let a path pass
//! through the hill's flanks); we use `+` (a path never enters a hill), and the printed sign is
//! available as [`AuvPlanParams::printed_sign`] for comparison only (its hills are then checked
//! at the samples only, as printed, not certified).
//!
//! # Certification (every returned plan)
//!
//! Candidates are first rejected cheaply at [`AuvPlanParams::samples`] uniform times (a sampled
//! violation is a real one). A candidate that passes is accepted only after a proof over the whole
//! of `[t0, tf]`: for each hill `s(t) > margin` wherever `x(t)` lies over the seabed ellipse's
//! x-range (section 6.2.2; outside it `s > d − z ≥ 0`), for each sphere `|p − c| > r + margin`.
//! The proof splits `[t0, tf]` into segments; on a segment of half-width `r` around `tc`,
//! `s(t) ≥ s(tc) − |ṡ(tc)| r − M2 r²/2` (Taylor with the Lagrange remainder), with `M2 ≥ |s̈|`
//! built from closed-form bounds of `|ẋ|, |ẍ|, |f1'|, |f1''|, |f2'|, |f2''|, |ḟ3|, |f̈3|, |ḟ4|, |f̈4|`
//! over the family (f1 = (u² − h²)²: `|f1'| ≤ 8h³/(3√3)`, `|f1''| ≤ 8h²`; the cubics at their
//! ends and vertices) and `|X| ≤ |X(tc)| + r max|Ẋ|` on the segment. Segments that fail are halved
//! (at most 36 times); a centre inside the margin refutes the candidate, and so does a segment
//! that cannot be decided. The depth `0 ≤ z ≤ d` is checked exactly: `z` is a quartic, its
//! extremes lie at the ends (the boundary depths) or at the roots of ż (a cubic, bracketed between
//! the roots of z̈ and solved by Newton's method kept inside the bracket). The proofs are exact up
//! to floating-point rounding of the values (the bounds carry a 1e-9 relative safety factor). Moving obstacles are taken at each time.
//!
//! # Speed
//!
//! Contours below a lower bound of `J − J*` over the points that satisfy every sampled row are
//! skipped: in `B = √p1 (b4 − b4*)`, `C = √p3 (c4 − c4*)` the contours are circles `B² + C² = iδ`
//! and each row is `C < a2 (B − B0)² + C0`; the bound is a grid bound of the lower envelope of the
//! rows, refined where it is weakest until no contour level is left between it and the true
//! minimum's estimate (`envelope_lower_bound`). On the contours that are searched, only the angles
//! whose `B` falls where the envelope's bound is below the contour's level are tried
//! (`Envelope::candidate_angles`). Skipping changes no result: the skipped contours and angles
//! hold no point that passes the rows (with the same 1e-6 relative allowance for rounding in the
//! bound). A candidate that fails the certification leaves where the check met its violation and
//! the deepest point of it as hints: the next candidates are first evaluated at the last six such
//! points, and refuted at once when inside the margin there (`certify_world_hinted`, `refutation`), which the full
//! certification would not clear either. The planner certifies from 4 initial segments
//! (collision reports use 16). A test checks that this search returns the plans of the plain one
//! (every angle of every contour, no hints) bit for bit on 300 random layouts.
//!
//! # Depth strip (6.2.10) and contour expansion (6.2.15)–(6.2.16)
//!
//! `0 ≤ f4 + c4 f3 ≤ d` with `f3 > 0` inside the interval gives `c4 ∈ [max(−f4/f3), min((d − f4)/f3)]`
//! over the samples; a boundary point outside `[0, d]`, or on the surface/seabed heading out, makes
//! it empty (an error). The search tries the optimum of (6.2.13), then the contours
//! `iδ = p1 (b4 − b4*)² + p3 (c4 − c4*)²`, `i = 1, 2, …`, at `α = 2πj/angle_steps`, and returns
//! the first point that is collision-free and inside the strip: [`PlanKind::Optimal`] when it is
//! the optimum, [`PlanKind::Suboptimal`] when it is the first collision-free point found,
//! [`PlanKind::DepthAdjusted`] when an earlier collision-free point lay outside the strip (Step 3
//! of section 6.2.4). After [`AuvPlanParams::doubling_rings`] contours the step doubles, so that
//! far detours are reached in few contours.
//!
//! # Theorem 10
//!
//! Its proof overlooks that near a boundary point the path's first-order motion is fixed by the
//! boundary data: a boundary point just outside a hill (s ≈ 0 there) whose velocity points into it
//! admits no collision-free `(b4, c4)` at all. With some room (`s > margin` by a few metres at both
//! ends, the property test uses 10 m) a plan is always found.
//!
//! # Plans the vehicle can fly (issue 18)
//!
//! [`plan_within`] takes a [`PlanCheck`] (the tracker's feedforward against the actuator limits).
//! When the first collision-free candidate inside the strip is one the vehicle cannot fly, a
//! second stage goes on outwards over contour levels growing geometrically, then halves the
//! bracket around the first level with a feasible candidate, and returns that candidate
//! ([`PlanKind::LimitAdjusted`]); with none within [`PlanCheck::max_levels`] levels, the first
//! collision-free one marked infeasible with its margin ([`Plan::feasibility`]). [`plan`] is the
//! text's search.
//!
//! # Where things are
//!
//! `boundary` (the boundary conditions), `family` (the family and its performance index),
//! `params` (the tuning), `fast_family` (the family on fixed arrays for the inner loops),
//! `constraints` (the sampled rows of (6.2.9) and the spheres', Fig. 6.4's regions),
//! `contour_angles` (the angles of (6.2.16)), `depth` (the
//! strip (6.2.10)), `certify` (the proof over the whole plan), `envelope` and `refutation` (the
//! search's pruning), `feasibility` (what the search asks of the actuators), `search` ([`plan`]), `trajectory` ([`Plan`]).

mod boundary;
mod certify;
mod constraints;
mod contour_angles;
mod depth;
mod envelope;
mod family;
mod fast_family;
mod feasibility;
mod params;
mod refutation;
mod search;
mod trajectory;

#[cfg(test)]
mod tests;

pub use boundary::Boundary;
pub use constraints::{hill_forbidden_boundary, sphere_forbidden_intervals};
pub use depth::{depth_strip, DepthStrip};
pub use family::{Family, PiCoefficients};
pub use feasibility::{Feasibility, PlanCheck};
pub use params::AuvPlanParams;
pub use search::{plan, plan_within};
pub use trajectory::{Collision, Plan, PlanKind};
