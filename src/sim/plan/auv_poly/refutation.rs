//! Refutation hints: where recent candidates failed the certification. A candidate inside an
//! obstacle's margin at one of those points is refuted at once, and the hinted obstacles are
//! certified first ([`certify_world_hinted`]). Pruning only: the plain search (no hints) returns
//! the same plans, bit for bit (tested in `auv_poly`'s tests).

use super::certify::{certify_hill, certify_sphere, hill_consts, value_at, Candidate, Verdict};
use super::fast_family::FastFamily;
use crate::sim::world::{ObstacleId, World};

/// How many recent certification failure points [`certify_world_hinted`] keeps (two per failure).
const REFUTATION_HINTS: usize = 6;

/// The obstacles and times at which the last few candidates failed the certification, most recent
/// first, with their hills' [`hill_consts`].
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Refutations {
    items: [Option<(ObstacleId, f64)>; REFUTATION_HINTS],
    consts: [(f64, f64, f64); REFUTATION_HINTS],
}

impl Refutations {
    pub(super) fn push(&mut self, id: ObstacleId, t: f64, consts: (f64, f64, f64)) {
        self.items.rotate_right(1);
        self.consts.rotate_right(1);
        (self.items[0], self.consts[0]) = (Some((id, t)), consts);
    }
}

/// [`certify_world`], trying first the obstacles and times at which recent candidates failed
/// (`hints`, updated on every failure). A candidate whose certification value `g` is ≤ 0 at one of
/// them is refuted at once: the segment that holds that time can never be proved clear (its
/// Taylor bound is at most `g` there, and its x-range test cannot skip it because the point is
/// inside the range), so the full certification would not return clear either. Otherwise the
/// hinted obstacles are certified first, then the others. Only which failure is reported can
/// differ from [`certify_world`]'s; the contour search discards it. `try_hints` off skips the
/// refutation (the caller has tried it).
#[allow(clippy::too_many_arguments)]
pub(super) fn certify_world_hinted(
    f: &FastFamily,
    b4: f64,
    c4: f64,
    world: &World,
    margin: f64,
    from: f64,
    hills: bool,
    segments: usize,
    hints: &mut Refutations,
    try_hints: bool,
) -> Option<(ObstacleId, Verdict)> {
    let c = Candidate::new(f, b4, c4);
    let known = |id: ObstacleId| match id {
        ObstacleId::Hill(k) => hills && k < world.hills.len(),
        ObstacleId::Sphere(k) => k < world.spheres.len(),
    };
    if let Some((id, t)) = try_hints.then(|| refutation(f, &c, world, margin, from, hills, hints)).flatten() {
        return Some((id, Verdict::Hit(t)));
    }
    let check = |id: ObstacleId| {
        let v = match id {
            ObstacleId::Hill(k) => certify_hill(f, &c, &world.hills[k], world.depth, margin, from, f.tf, segments),
            ObstacleId::Sphere(k) => certify_sphere(f, &c, &world.spheres[k], margin, from, f.tf, segments),
        };
        match v {
            Verdict::Clear => None,
            Verdict::Hit(t) | Verdict::Undecided(t) => Some((id, t, v)),
        }
    };
    // The hinted obstacles first (each once, most recent first), then the others in order.
    let hinted_before = |i: usize, id: ObstacleId| hints.items[..i].iter().flatten().any(|h| h.0 == id);
    let hinted = hints.items.iter().enumerate().filter_map(|(i, h)| h.map(|(id, _)| (i, id)));
    let hinted = hinted.filter(|&(i, id)| known(id) && !hinted_before(i, id)).map(|(_, id)| id);
    let hill_ids = (0..world.hills.len()).filter(|_| hills).map(ObstacleId::Hill);
    let rest = hill_ids.chain((0..world.spheres.len()).map(ObstacleId::Sphere));
    let found = hinted.chain(rest.filter(|&id| !hinted_before(REFUTATION_HINTS, id))).find_map(check);
    found.map(|(id, t, v)| {
        let consts = match id {
            ObstacleId::Hill(k) => hill_consts(&world.hills[k], world.depth, from, f.tf),
            ObstacleId::Sphere(_) => (0.0, 0.0, 0.0),
        };
        // Both where the search met the violation and where it is deepest: a neighbouring
        // candidate's (narrower or shifted) violation tends to hold one of them.
        let deepest = deepest_violation(f, &c, world, margin, from, id, t, consts);
        if deepest != t {
            hints.push(id, t, consts);
        }
        hints.push(id, deepest, consts);
        (id, v)
    })
}

/// The first of `hints` at which candidate `c` is inside its obstacle's margin (`g ≤ 0`): a proof
/// that [`certify_world_hinted`] would not clear it (see there).
#[inline]
pub(super) fn refutation(
    f: &FastFamily,
    c: &Candidate,
    world: &World,
    margin: f64,
    from: f64,
    hills: bool,
    hints: &Refutations,
) -> Option<(ObstacleId, f64)> {
    hints.items.iter().zip(&hints.consts).find_map(|(item, &consts)| {
        let (id, t) = (*item)?;
        let known = match id {
            ObstacleId::Hill(k) => hills && k < world.hills.len(),
            ObstacleId::Sphere(k) => k < world.spheres.len(),
        };
        if !known || t < from || t > f.tf {
            return None;
        }
        let g = value_at(f, c, world, margin, id, t, consts);
        matches!(g, Some(g) if g.is_nan() || g <= 0.0).then_some((id, t))
    })
}

/// Where near `t` the candidate is deepest inside obstacle `id` (the smallest certification value
/// `g`), walking from `t` in steps of `(tf − t0)/1024` while `g` falls (at most 16 steps): a
/// refutation hint there outlasts one at the edge of the violation, where the left-first
/// certification meets it.
#[allow(clippy::too_many_arguments)]
fn deepest_violation(
    f: &FastFamily,
    c: &Candidate,
    world: &World,
    margin: f64,
    from: f64,
    id: ObstacleId,
    t: f64,
    consts: (f64, f64, f64),
) -> f64 {
    let g = |t: f64| value_at(f, c, world, margin, id, t, consts).unwrap_or(f64::INFINITY);
    let h = (f.tf - f.t0) / 1024.0;
    let (mut best, mut g_best) = (t, g(t));
    if !g_best.is_finite() {
        return t;
    }
    for dir in [1.0, -1.0] {
        for _ in 0..16 {
            let next = (best + dir * h).clamp(from, f.tf);
            let g_next = g(next);
            if g_next.is_nan() || g_next >= g_best {
                break;
            }
            (best, g_best) = (next, g_next);
        }
    }
    best
}
