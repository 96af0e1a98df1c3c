//! "What you see" for the robustness lab of chapter 8 (issue 18): the AUV in a current with noisy
//! fixes and its EKF, and the formation through lossy, late links, wind and noisy sensing. Each
//! is the ideal scene's explanation ([`super::fleet`]) with a caption of its own and the
//! imperfections' equations and notes added; a scene with every imperfection off keeps the ideal
//! text unchanged.

use super::{num, Equation, Explanation};
use crate::sim::robust::field::{FlowField, FlowKind};
use crate::sim::scenario::auv::Auv;
use crate::sim::uav::formation::params::FormationParams;

/// A flow field in a few words, with `unit` for speeds.
fn flow_words(f: &FlowField, unit: &str) -> String {
    let speed = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    match f.kind {
        FlowKind::Uniform => format!("a uniform flow of {} {unit}", num(speed(f.velocity))),
        FlowKind::Shear => format!(
            "a shear flow of {} {unit} at the surface dying out at {} m",
            num(speed(f.velocity)),
            num(f.shear_depth)
        ),
        FlowKind::Vortex => format!(
            "a vortex of {} {unit} peak swirl at radius {}, drifting at {} {unit}",
            num(f.swirl),
            num(f.radius),
            num(speed(f.velocity))
        ),
    }
}

/// The AUV tracking scene with its imperfections on (`ch8_auv_current_ekf`); `base` is the ideal
/// scene's explanation.
pub fn auv(a: &Auv, base: Explanation) -> Explanation {
    let im = &a.imperfections;
    let mut parts = vec!["The NPS AUV II tracks its plan as in section 6.4.3, but in a practical ocean.".to_string()];
    if let Some(c) = &im.current {
        parts.push(format!(
            "The water moves ({}, drawn as arrows): the dynamics feel the velocity relative to the water, \
             and the tracking law, which assumes still water, does not compensate it.",
            flow_words(c, "m/s")
        ));
    }
    if let Some(n) = &im.noise {
        parts.push(format!(
            "The vehicle knows its position only from acoustic fixes every {} s (σ = {} m) and a depth \
             sensor (σ = {} m); an extended Kalman filter blends them with the dynamics{}. The translucent \
             ellipsoid around the vehicle is the filter's 3σ region of the position: the truth should lie \
             inside it almost always, and the NEES plot stays between its χ² bounds when the filter is \
             consistent.",
            num(n.fix_period),
            num(n.fix_sigma),
            num(n.depth_sigma),
            if n.use_estimate { ", and the controller steers by the estimate" } else { "" }
        ));
    }
    if im.actuators.is_some() {
        parts.push("The propeller and the fins lag their commands and slew at a limited rate.".into());
    }
    if im.parameter_error.is_some() {
        parts.push("The plant's mass, inertia and coefficients differ from the controller's model.".into());
    }
    parts.push(
        "What to look for: the tracking error no longer goes to zero (section 6.4.2's proof needs the \
         true state and still water); it settles to a neighbourhood set by the noise and the current. \
         Compare the estimate's error with its 3σ band in the plots."
            .into(),
    );
    let mut e = base;
    e.caption = parts.join(" ");
    if let Some(n) = &im.noise {
        e.law.push(Equation::new(
            "estimate",
            format!(
                "x̂_{{k+1}} = f(x̂_k, u_k) + K_k (y_k − h(x̂_k)),  fixes σ = {} m every {} s",
                num(n.fix_sigma),
                num(n.fix_period)
            ),
            "EKF (issue 18)",
        ));
        e.law.push(Equation::new(
            "consistency",
            "NEES_k = (x_k − x̂_k)^T P_k^{−1} (x_k − x̂_k) within its χ^2 bounds on ≥ 95 % of steps",
            "Bar-Shalom 2001, 5.4",
        ));
    }
    if im.current.is_some() {
        e.model.push(Equation::new("in a current", "the dynamics (6.4.6) on v_r = v − v_c(x, t)", "Fossen 2011"));
    }
    e.notes = vec![
        "Drag the vortex's centre in the view and watch the error and the estimate respond.".into(),
        "Set noise.use_estimate = false to steer by the truth: the gap is the price of estimation.".into(),
    ];
    e
}

/// True when a formation group meets one of chapter 8's challenges: an imperfection, the aircraft
/// limits, or three or more moving obstacles.
pub fn formation_meets_chapter_8(g: &FormationParams) -> bool {
    g.links.is_some() || g.wind.is_some() || g.limits || g.moving_obstacles.len() >= 3 || !g.imperfections().is_ideal()
}

/// The formation with its imperfections on (`ch8_uav_formation_lossy_wind`); `base` is the ideal
/// scene's explanation.
pub fn formation(g: &FormationParams, base: Explanation) -> Explanation {
    let opening = if g.links.is_some() || g.wind.is_some() || !g.imperfections().is_ideal() {
        "The UAVs fly the formation of section 7.3, but through imperfect sensing and air."
    } else if g.limits {
        "The UAVs fly the formation of section 7.3 and its collision avoidance, but as real aircraft."
    } else {
        "The UAVs fly the formation of section 7.3 and its collision avoidance (7.3.9) into a crowd of \
         moving obstacles."
    };
    let mut parts = vec![opening.to_string()];
    if let Some(l) = &g.links {
        parts.push(format!(
            "Each sampling period every sensing link (and the link to the virtual leader) is lost with \
             probability {}, and what arrives was measured {} periods earlier; the lost links are drawn \
             dashed red.",
            num(l.drop_probability),
            l.delay
        ));
    }
    if let Some(w) = &g.wind {
        parts.push(format!(
            "A wind ({}) carries every UAV; the law flies air-relative and does not know of it, so \
             (7.3.4) becomes ζ_i' = −ζ_i + u_i' + w and the error settles to an offset instead of zero.",
            flow_words(w, "mi/s")
        ));
    }
    let im = g.imperfections();
    if let Some(n) = im.noise {
        parts.push(format!(
            "Each UAV senses its neighbours and the obstacles by range and bearing with errors \
             (σ = {} mi, {}°), which bend both the consensus (7.3.7) and the repulsion (7.3.9): the error \
             falls to a floor the noise sets instead of to zero.",
            num(n.range_sigma),
            num(n.bearing_sigma.to_degrees())
        ));
    }
    if let Some(p) = im.parameter_error {
        parts.push(format!(
            "The UAVs' speed and turn loops are {} % and {} % off the law's model.",
            num(100.0 * p.speed_gain),
            num(100.0 * p.turn_gain)
        ));
    }
    if let Some(a) = im.actuators {
        parts.push(format!(
            "The law's (v, ω) are sampled each period and reach the UAV through a lag (τ = {} s and {} s) \
             and a rate limit: with L = {} the law's ω is stiff, and a lag it does not know of makes the \
             UAVs weave about their slots.",
            num(a.speed.tau),
            num(a.turn.tau),
            num(g.offset_l)
        ));
    }
    if g.limits {
        parts.push(format!(
            "The UAVs fly as aircraft do (chapter 8, challenge 1): never slower than {} mi/s nor faster \
             than {} mi/s, never backward, and never turning faster than {} rad/s (a turn radius of {} mi \
             at the least speed). The law of (7.3.7) and the repulsion (7.3.9) ask for more when they \
             meet an obstacle: a UAV told to stop or back away keeps flying, one told to swerve turns at \
             the limit, so the elastic layer no longer guarantees the envelopes stay apart.",
            num(g.v_min),
            num(g.v_max),
            num(g.omega_max),
            num(if g.omega_max > 0.0 { g.v_min.max(0.0) / g.omega_max } else { f64::INFINITY })
        ));
    }
    let movers = g.moving_obstacles.len();
    if movers >= 3 {
        parts.push(format!(
            "{movers} obstacles move in at once (challenge 3): each UAV sums their repulsions (7.3.9), \
             and where two push it opposite ways, or push it into a neighbour, the sum is small while \
             both are close."
        ));
    }
    let look = if g.limits || movers >= 3 {
        let switch = if g.limits {
            "Switch groups.team.limits off to see the text's law keep them apart."
        } else {
            "Switch groups.team.limits on (the aircraft limits) to see where it fails."
        };
        format!(
            "What to look for: the least-separation and clearance plots. Where the avoidance fails, a \
             red ring marks the place and the moment (\"avoidance fails\" among the quantities and in the \
             JSON): two envelopes overlap (separation below 2r) or one reaches into an obstacle \
             (clearance below 0). {switch}"
        )
    } else {
        "What to look for: the formation-error plot no longer falls to zero but to a floor; where a UAV \
         hears nobody in a period its error integrates the wind, so the floor rises with the drop \
         probability. The delay alone changes little: each UAV's own loop is stable whatever its \
         neighbours report."
            .to_string()
    };
    parts.push(look);
    let mut e = base;
    e.caption = parts.join(" ");
    if g.wind.is_some() {
        e.model.push(Equation::new("with wind", "x' = v cos θ + w_x,  y' = v sin θ + w_y,  θ' = ω", "(7.1.1) + w"));
    }
    if g.limits {
        e.law.push(Equation::new(
            "limits",
            format!(
                "v ← clamp(v, {}, {}),  ω ← clamp(ω, −{}, {})",
                num(g.v_min),
                num(g.v_max),
                num(g.omega_max),
                num(g.omega_max)
            ),
            "chapter 8, challenge 1",
        ));
    }
    if let Some(l) = &g.links {
        e.law.push(Equation::new(
            "lossy links",
            format!(
                "s_{{ij}}(t) = 0 with probability {} per period;  η_j(t − {} dt)",
                num(l.drop_probability),
                l.delay
            ),
            "(7.3.7)",
        ));
    }
    e.notes = if g.limits || movers >= 3 {
        vec![
            "Lower groups.team.omega_max or raise v_min and watch the least separation fall.".into(),
            "Drag a waypoint: the leader's trajectory and the whole formation follow.".into(),
        ]
    } else {
        vec![
            "Raise links.drop_probability or the wind and watch the error floor rise.".into(),
            "Drag a waypoint: the leader's trajectory and the whole formation follow.".into(),
        ]
    };
    e
}
