//! Brockett's obstruction (section 2.4), drawn and explained: shown by the comparison scene
//! when it runs the static LQR of the linearisation (`scenes/ch4_brockett.toml`).
//!
//! Near the origin of the chained form every velocity a static input can produce is
//! u1 g1(x) + u2 g2(x); at x = 0 these span the plane of g1(0), g2(0). The direction
//! \[g1, g2\](0) is independent of them, and by continuity no input at any state near 0 gives a
//! velocity along it: the image of (x, u) ↦ Σ u_k g_k(x) contains no neighbourhood of 0, so
//! by Brockett's necessary condition \[9\] no continuous static feedback u(x) stabilises the
//! origin. The vectors are computed with the core's symbolic brackets
//! ([`crate::sim::math::lie::bracket`]) on the reordered chained form (4.1.1), the
//! coordinates the chain view draws.

use crate::sim::draw::{palette, DrawList, Label, Polyline, Rgba, Surface};
use crate::sim::math::expr::{eval_vec, Expr, ExprVec};
use crate::sim::math::lie::bracket;
use glam::DVec3;

/// The fields g1, g2 of the third-order reordered chained form (4.1.1):
/// g1 = (1, x3, 0), g2 = (0, 0, 1).
pub fn reordered_fields() -> [ExprVec; 2] {
    [vec![Expr::one(), Expr::Var(2), Expr::zero()], vec![Expr::zero(), Expr::zero(), Expr::one()]]
}

/// g1(0), g2(0) and \[g1, g2\](0) of (4.1.1), n = 3, as display vectors (x1, x2, x3).
pub fn directions_at_origin() -> [DVec3; 3] {
    let [g1, g2] = reordered_fields();
    let b = bracket(&g1, &g2);
    let at = |v: &[Expr]| {
        let e = eval_vec(v, &[0.0; 3]);
        DVec3::new(e[0], e[1], e[2])
    };
    [at(&g1), at(&g2), at(&b)]
}

/// Translucent blue of the reachable plane.
const PLANE: Rgba = [0.25, 0.5, 0.95, 0.16];

/// Draws, at the origin of the chain view with half-size `s`: the plane span{g1(0), g2(0)}
/// (what a static input can produce there), g1(0) and g2(0) as arrows, and the direction
/// \[g1, g2\](0) that no static input near 0 can produce, dashed red, each labelled.
pub fn draw_obstruction(s: f64, out: &mut DrawList) {
    let [g1, g2, b] = directions_at_origin();
    let (e1, e2) = (g1.normalize_or_zero() * s, g2.normalize_or_zero() * s);
    let corners = [-e1 - e2, e1 - e2, e1 + e2, -e1 + e2];
    out.surfaces.push(Surface::Mesh {
        positions: corners.iter().map(|c| c.to_array()).collect(),
        indices: vec![[0, 1, 2], [0, 2, 3]],
        color: PLANE,
    });
    let mut outline = corners.to_vec();
    outline.push(corners[0]);
    out.lines.push(Polyline { points: outline, color: [0.25, 0.5, 0.95, 0.7], width: 1.5, dashed: false });
    out.labels.push(Label {
        p_in_world: e2 * 1.1,
        text: "span{g₁, g₂}: what u(x) can give".into(),
        color: [0.15, 0.35, 0.8, 1.0],
    });
    let w = 3.0;
    out.arrow(DVec3::ZERO, g1.normalize_or_zero() * 0.7 * s, palette::BLUE, w, false, "g₁(0)");
    out.arrow(DVec3::ZERO, g2.normalize_or_zero() * 0.7 * s, palette::GREEN, w, false, "g₂(0)");
    // The missing direction is a line: both ways, labelled once.
    let b = b.normalize_or_zero() * 0.8 * s;
    out.arrow(DVec3::ZERO, -b, palette::RED, w, true, "±[g₁, g₂](0): no u(x) gives it");
    out.arrow(DVec3::ZERO, b, palette::RED, w, true, "");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bracket_leaves_the_plane_of_the_inputs() {
        let [g1, g2, b] = directions_at_origin();
        assert_eq!(g1, DVec3::X);
        assert_eq!(g2, DVec3::Z);
        // [g1, g2] = (∂g2/∂x) g1 − (∂g1/∂x) g2 = −(0, 1, 0): the x2 axis, off the plane.
        assert_eq!(b, DVec3::new(0.0, -1.0, 0.0));
        assert!(b.dot(g1.cross(g2)).abs() > 0.99);
    }

    #[test]
    fn the_drawing_has_the_plane_and_three_labelled_arrows() {
        let mut out = DrawList::default();
        draw_obstruction(1.0, &mut out);
        assert_eq!(out.arrows.len(), 4);
        assert!(out.arrows[2].dashed && out.arrows[3].dashed);
        assert!(out.labels.iter().any(|l| l.text.contains("[g₁, g₂](0)")));
        assert!(out.is_finite());
    }
}
