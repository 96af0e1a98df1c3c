//! "What you see" for the chapter-6 AUV missions and the chapter-7 UAV teams.

use super::{num, Equation, Explanation};
use crate::sim::scenario::auv::Auv;
use crate::sim::scenario::uav::formation::UavFormation;
use crate::sim::scenario::uav::search::UavSearch;

/// The explanation of an AUV mission (and of the tracking scene when it tracks).
pub fn auv(a: &Auv) -> Explanation {
    let base = ideal_auv(a);
    if a.tracking.is_some() && !a.imperfections.is_ideal() {
        return super::robust::auv(a, base);
    }
    base
}

/// The explanation of an AUV mission in the text's ideal world.
fn ideal_auv(a: &Auv) -> Explanation {
    let m = &a.mission;
    let mut law = vec![
        Equation::new(
            "the plan",
            "y = y(x; b_4, c_4),  z = z(x; b_4, c_4): polynomials of the family (6.2.2)–(6.2.3)",
            "(6.2.2)",
        ),
        Equation::new("the choice", "(b_4, c_4) minimising the path's energy J on the contour (6.2.16)", "(6.2.13)"),
        Equation::new(
            "replanning",
            format!(
                "sense every {} s within R_s = {} m; replan when a sensed hill makes the plan collide",
                num(m.sample_period),
                num(m.sensing_range)
            ),
            "Remark 6.3.1",
        ),
    ];
    if a.tracking.is_some() {
        law.push(Equation::new("kinematic tracking", "v, ω from the error model (6.4.4)", "(6.4.5)"));
        law.push(Equation::new("torque level", "T, δ_r, δ_s by backstepping on the NPS AUV II", "(6.4.8)"));
    }
    Explanation {
        caption: format!(
            "An underwater vehicle crosses a {} m deep water column from its start to its goal. It \
             plans a smooth polynomial path through the whole column at once and re-plans only when its \
             sonar (range R_s = {} m) finds a seabed hill that the current plan would hit. The planes \
             plot (Fig. 6.4) shows where the plan lives: every admissible plan is a point (b_4, c_4), the \
             hills forbid regions of that plane, and the planner takes the best point outside them. \
             Depth is drawn downwards; drag a hill to see the plan change.",
            num(a.depth),
            num(m.sensing_range)
        ),
        model: vec![Equation::new(
            "AUV kinematics",
            "x' = v cos θ cos ψ,  y' = v cos θ sin ψ,  z' = −v sin θ,  (φ', θ', ψ')^T = S_2 (ω_x, ω_y, ω_z)^T",
            "(6.1.1)–(6.1.2)",
        )],
        law,
        notes: vec!["Add or remove a hill in the Edit panel; the plans list says why each was made.".into()],
    }
}

/// The explanation of the coverage search.
pub fn search(s: &UavSearch) -> Explanation {
    Explanation {
        caption: format!(
            "{} UAVs search a region cooperatively. The region is covered by hexagonally packed circles \
             of the sensor's footprint; each circle goes to the nearest UAV (a Voronoi partition) and \
             each UAV visits its circles counter-clockwise, flying the collision-free paths of section \
             7.2 around the polygonal obstacles. Coverage grows as the circles are visited; targets \
             found are marked.",
            s.uav_count
        ),
        model: vec![Equation::new("UAV", "x' = v cos θ,  y' = v sin θ,  θ' = ω", "(1.2.1)")],
        law: vec![
            Equation::new("paths", "y = a_0 + a_1 x + … + a_4 x^4 between waypoints, a_4 free", "(7.2.1)–(7.2.2)"),
            Equation::new("avoidance", "a_4 outside the intervals the obstacles forbid", "(7.2.7)"),
        ],
        notes: vec!["Drag a target or a polygon: the tours are planned again.".into()],
    }
}

/// The explanation of a formation flight.
pub fn formation(f: &UavFormation) -> Explanation {
    let base = ideal_formation(f);
    match f.groups.iter().find(|(_, g)| super::robust::formation_meets_chapter_8(g)) {
        Some((_, g)) => super::robust::formation(g, base),
        None => base,
    }
}

/// The explanation of a formation flight in the text's still air with perfect links.
fn ideal_formation(f: &UavFormation) -> Explanation {
    let (kc, l) = f.groups.first().map_or(([[0.0; 2]; 2], 0.0), |(_, g)| (g.kc, g.offset_l));
    Explanation {
        caption: format!(
            "{} UAVs fly in formation. A point at distance L = {} ahead of each UAV is feedback-linearised, \
             so it moves like a free particle; each UAV steers it towards its slot relative to the \
             neighbours it currently senses (the sensing graph switches, S_1–S_3), and an elastic \
             repulsion keeps them apart. The formation error falls as the slots are reached.",
            f.team_size(),
            num(l)
        ),
        model: vec![
            Equation::new("UAV", "x' = v cos θ,  y' = v sin θ,  θ' = ω", "(1.2.1)"),
            Equation::new("feedback-linearised point L ahead", "φ_i' = γ_i", "(7.3.1)"),
            Equation::new("its error", "ζ_i = φ_i − φ_i^d,  γ_i = φ_i^{d}' − φ_i + φ_i^d + u_i", "(7.3.3)"),
        ],
        law: vec![
            Equation::new(
                "cooperative control",
                format!(
                    "u_i = Σ_j s_{{ij}}(t) / Σ_k s_{{ik}}(t) · K_c [s_{{ij}}(t) η_j],  K_c = [[{}, {}], [{}, {}]]",
                    num(kc[0][0]),
                    num(kc[0][1]),
                    num(kc[1][0]),
                    num(kc[1][1])
                ),
                "(7.3.7)",
            ),
            Equation::new(
                "repulsion",
                "u_i' = u_i + Σ_k ρ_1(‖D_{ik}‖) D_{ik} / ‖D_{ik}‖ + Σ_k ρ_2(‖E_{ik}‖) E_{ik} / ‖E_{ik}‖",
                "(7.3.9)",
            ),
        ],
        notes: vec!["Drag a waypoint: the leader's trajectory and the whole formation follow.".into()],
    }
}
