//! The dissertation's figures as data: a [`FigureSpec`] is a title over panels (a), (b), ...,
//! each a list of [`Series`] (a scene file, the `--set` overrides it is run with, a signal of its
//! run and a legend). [`default_figures`] are Figs. 4.1, 4.2, 5.2, 5.3, 6.4–6.9, 6.11 and
//! 7.7–7.11, then `fig_slip.png` (issue 17: sweeps of the physical car, [`Sweep`]).

/// The signal of a map series: `@map` draws the run at its end, `@map:F` at the fraction F of
/// the horizon (see [`Series::map`]).
pub const MAP_SIGNAL: &str = "@map";

/// The signal of a decision-plane series: `@plane:K` draws the scenario's diagram K (for the
/// chapter-6 missions, the (b4, c4) plane of plan K, Fig. 6.4; see [`Series::plane`]).
pub const PLANE_SIGNAL: &str = "@plane";

/// A parameter sweep: the scene run once per value, one number of its results per run.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The `--set` override run for each value, `$` standing for it (`speed_scale=$`).
    pub template: String,
    /// The values, in order along the horizontal axis.
    pub values: Vec<f64>,
    /// The number read from each run's `run --json` results: a key, or `key.sub` into an
    /// object (`final_error.car`).
    pub key: String,
    /// Label of the horizontal axis.
    pub x_label: String,
}

/// One line of a panel: a signal of a scene run with some overrides.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Scene file name, looked up in the scenes directory (`ch4_smooth.toml`).
    pub scene: String,
    /// `--set` overrides, e.g. `controller.u2="are"`.
    pub overrides: Vec<String>,
    /// Signal name in the run (`x1`, `sigma.u1`).
    pub signal: String,
    /// Legend entry.
    pub legend: String,
    /// For a sweep series ([`Series::sweep`]): what is swept; `signal` is then unused.
    pub sweep: Option<Sweep>,
}

impl Series {
    /// A sweep series: `scene` with `overrides` run once per value of `sweep`, the line through
    /// the results' `sweep.key` against the value. The panel draws it as a diagram; the sweep
    /// series of one panel share its horizontal axis.
    pub fn sweep(scene: &str, overrides: &[&str], sweep: Sweep, legend: &str) -> Self {
        Series { sweep: Some(sweep), ..Series::new(scene, overrides, "@sweep", legend) }
    }

    /// A map panel's series: the scene's draw list at the fraction `at` (0..=1) of its horizon
    /// (1: the end, with the full trails), seen from above.
    pub fn map(scene: &str, overrides: &[&str], at: f64, legend: &str) -> Self {
        let signal = if at >= 1.0 { MAP_SIGNAL.to_string() } else { format!("{MAP_SIGNAL}:{at}") };
        Series::new(scene, overrides, &signal, legend)
    }

    /// For a map series, the fraction of the horizon it is drawn at; `None` for a time series
    /// (and for a malformed `@map:` suffix, which [`super::resolve`] reports).
    pub fn map_time(&self) -> Option<f64> {
        let rest = self.signal.strip_prefix(MAP_SIGNAL)?;
        if rest.is_empty() {
            return Some(1.0);
        }
        rest.strip_prefix(':')?.parse::<f64>().ok().filter(|f| (0.0..=1.0).contains(f))
    }

    pub(crate) fn is_map(&self) -> bool {
        self.signal.starts_with(MAP_SIGNAL)
    }

    /// A decision-plane series: the scene's diagram `k` (plan k + 1 of a chapter-6 mission).
    pub fn plane(scene: &str, overrides: &[&str], k: usize) -> Self {
        Series::new(scene, overrides, &format!("{PLANE_SIGNAL}:{k}"), "")
    }

    /// For a decision-plane series, the diagram's index; `None` otherwise (and for a malformed
    /// suffix, which [`super::resolve`] reports).
    pub fn plane_index(&self) -> Option<usize> {
        self.signal.strip_prefix(PLANE_SIGNAL)?.strip_prefix(':')?.parse().ok()
    }

    pub(crate) fn is_plane(&self) -> bool {
        self.signal.starts_with(PLANE_SIGNAL)
    }

    /// A series from string slices.
    pub fn new(scene: &str, overrides: &[&str], signal: &str, legend: &str) -> Self {
        Series {
            scene: scene.to_string(),
            overrides: overrides.iter().map(|s| s.to_string()).collect(),
            signal: signal.to_string(),
            legend: legend.to_string(),
            sweep: None,
        }
    }
}

/// One panel of a figure: a time plot of its series.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelSpec {
    /// Caption under the panel, after its letter: "(a) caption".
    pub caption: String,
    /// Label of the vertical axis (with unit).
    pub y_label: String,
    /// The lines, in legend order.
    pub series: Vec<Series>,
}

/// A figure: a title over a grid of panels, written to `file`.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureSpec {
    /// File name in the output directory (`fig4_1.png`).
    pub file: String,
    /// Title above the panels.
    pub title: String,
    /// Panels, lettered (a), (b), ... in order; two per row, an odd last one spans the row.
    pub panels: Vec<PanelSpec>,
}

/// The dissertation's figures: Fig. 2.1 and section 3.1's parking, chapters 4 and 5 (time
/// plots), chapter 6, chapter 7 (maps), then chapter 1 on physics (`fig_slip.png`, sweeps).
pub fn default_figures() -> Vec<FigureSpec> {
    let mut v = chapters_2_3_figures();
    v.extend(chapters_4_5_figures());
    v.extend(chapter_6_figures());
    v.extend(chapter_7_figures());
    v.extend(chapter_1_figures());
    v
}

/// Fig. 2.1 (the Lie-bracket motion of section 2.2: one cycle from above, with g1, g2, the
/// brackets and the prediction ε²[g1, g2] against the measured displacement) and section 3.1's
/// parking (the text has no figure for it: the three cars from above, then their sideways
/// shift, heading, steering angle and steering rate).
pub fn chapters_2_3_figures() -> Vec<FigureSpec> {
    let lie = "ch2_lie_bracket.toml";
    let one = "lie_bracket.repeat=false";
    let park = "ch3_parallel_parking.toml";
    let panel = |caption: &str, y_label: &str, series: Vec<Series>| PanelSpec {
        caption: caption.to_string(),
        y_label: y_label.to_string(),
        series,
    };
    let per = |signal: &str| -> Vec<Series> {
        ["sinusoids", "piecewise_constant", "polynomial"]
            .iter()
            .map(|m| Series::new(park, &[], &format!("{m}.{signal}"), &m.replace('_', " ")))
            .collect()
    };
    vec![
        FigureSpec {
            file: "fig2_1.png".into(),
            title: "Fig. 2.1 Lie bracket motion effects: g1, g2, −g1, −g2 for ε = 0.5 s each".into(),
            panels: vec![
                panel(
                    "during the second leg (g2): the fields at the state, the active one thick",
                    "",
                    vec![Series::map(lie, &[one], 0.095, "")],
                ),
                panel(
                    "after the cycle: ε²[g1, g2] (2.2.1) dashed beside the measured net displacement",
                    "",
                    vec![Series::map(lie, &[one], 1.0, "")],
                ),
                panel(
                    "the unicycle's state over the cycle",
                    "x, y (m), θ (rad)",
                    vec![
                        Series::new(lie, &[one, "sim.duration=2.0"], "unicycle.x", "x"),
                        Series::new(lie, &[one, "sim.duration=2.0"], "unicycle.y", "y"),
                        Series::new(lie, &[one, "sim.duration=2.0"], "unicycle.theta", "θ"),
                    ],
                ),
                panel(
                    "the car's heading and steering over the cycle: it turns on the spot",
                    "θ, φ (rad)",
                    vec![
                        Series::new(lie, &[one, "sim.duration=2.0"], "car.theta", "θ"),
                        Series::new(lie, &[one, "sim.duration=2.0"], "car.phi", "φ"),
                    ],
                ),
            ],
        },
        FigureSpec {
            file: "fig3_parking.png".into(),
            title: "Section 3.1 Parallel parking by sinusoids, piecewise-constant and polynomial inputs".into(),
            panels: vec![
                panel(
                    "the three cars from above, with their start and goal outlines",
                    "",
                    vec![Series::map(park, &[], 1.0, "")],
                ),
                panel("sideways shift y", "y (m)", per("y")),
                panel("heading θ", "θ (rad)", per("theta")),
                panel("steering angle φ", "φ (rad)", per("phi")),
                panel("steering rate v2", "v2 (rad/s)", per("v2")),
            ],
        },
    ]
}

/// `fig_slip.png` (issue 17): where the no-slip model of (1.2.2) breaks. Section 3.1's parking
/// played open loop on the physical car: its final error beside its kinematic ghost's, against
/// the ground's μ and against the speed scale of the manoeuvre (on dry ground, μ = 0.9).
pub fn chapter_1_figures() -> Vec<FigureSpec> {
    let scene = "ch1_car_physics_parking.toml";
    let one_lane = "lanes=[{label=\"car\",mu=0.9}]";
    let pair = |template: &str, values: &[f64], x_label: &str, base: &[&str]| {
        let sweep = |key: &str| Sweep {
            template: template.to_string(),
            values: values.to_vec(),
            key: key.to_string(),
            x_label: x_label.to_string(),
        };
        vec![
            Series::sweep(scene, base, sweep("final_error.car"), "physical car"),
            Series::sweep(scene, base, sweep("final_error_kinematic.car"), "kinematic ghost (1.2.2)"),
        ]
    };
    vec![FigureSpec {
        file: "fig_slip.png".into(),
        title: "Where the no-slip model breaks: the parking of section 3.1 on rigid-body physics".into(),
        panels: vec![
            PanelSpec {
                caption: "final parking error against the friction coefficient μ (shipped speed)".into(),
                y_label: "final error ‖q(T) − q_goal‖".into(),
                series: pair("lanes=[{label=\"car\",mu=$}]", &[0.05, 0.1, 0.2, 0.35, 0.5, 0.7, 0.9, 1.2], "μ", &[]),
            },
            PanelSpec {
                caption: "final parking error against the speed scale (dry, μ = 0.9)".into(),
                y_label: "final error ‖q(T) − q_goal‖".into(),
                series: pair("speed_scale=$", &[1.0, 1.5, 2.0, 2.5, 3.0, 4.0], "speed scale", &[one_lane]),
            },
        ],
    }]
}

/// Figs. 6.5–6.9 (the missions of section 6.3) and 6.11 (tracking on the NPS AUV II, section
/// 6.4.3): the travelled path over the hills seen from above, and time plots.
pub fn chapter_6_figures() -> Vec<FigureSpec> {
    let single = "ch6_auv_single_obstacle.toml";
    let multi = "ch6_auv_multi_obstacle.toml";
    let tracking = "ch6_auv_tracking.toml";
    let panel = |caption: &str, y_label: &str, series: Vec<Series>| PanelSpec {
        caption: caption.to_string(),
        y_label: y_label.to_string(),
        series,
    };
    let lines = |scene: &str, names: &[(&str, &str)]| -> Vec<Series> {
        names.iter().map(|(sig, legend)| Series::new(scene, &[], sig, legend)).collect()
    };
    let one = |file: &str, title: &str, caption: &str, y: &str, names: &[(&str, &str)]| FigureSpec {
        file: file.to_string(),
        title: title.to_string(),
        panels: vec![panel(caption, y, lines(single, names))],
    };
    vec![
        FigureSpec {
            file: "fig6_4.png".into(),
            title: "Fig. 6.4 Solution of (b4, c4) (Table 6.1)".into(),
            panels: vec![
                panel("the first plan: the optimum, no hill known yet", "", vec![Series::plane(single, &[], 0)]),
                panel(
                    "the replan once the hill is sensed: the optimum collides, the first free contour point",
                    "",
                    vec![Series::plane(single, &[], 1)],
                ),
            ],
        },
        FigureSpec {
            file: "fig6_5.png".into(),
            title: "Fig. 6.5 The optimal collision-free trajectory (Table 6.1)".into(),
            panels: vec![
                panel(
                    "the water column: first plan (faded) through the hill, travelled path (solid)",
                    "",
                    vec![Series::map(single, &[], 1.0, "")],
                ),
                panel("depth", "z [m]", lines(single, &[("z", "z")])),
                panel("s (6.1.3) of the hill: positive outside", "s [m]", lines(single, &[("hill1.s", "hill 1")])),
            ],
        },
        one("fig6_6.png", "Fig. 6.6 The linear velocity", "linear velocity v (6.2.4)", "v [m/s]", &[("v", "v")]),
        one(
            "fig6_7.png",
            "Fig. 6.7 Angular velocities",
            "angular velocities (6.2.5)",
            "ω [rad/s]",
            &[("wx", "ωx"), ("wy", "ωy"), ("wz", "ωz")],
        ),
        one(
            "fig6_8.png",
            "Fig. 6.8 Orientation angles",
            "roll φ, pitch θ, yaw ψ",
            "rad",
            &[("phi", "φ"), ("theta", "θ"), ("psi", "ψ")],
        ),
        FigureSpec {
            file: "fig6_9.png".into(),
            title: "Fig. 6.9 The trajectory avoids obstacles (Tables 6.2, 6.3)".into(),
            panels: vec![
                panel(
                    "the water column: four hills, hill 1 known at the start",
                    "",
                    vec![Series::map(multi, &[], 1.0, "")],
                ),
                panel(
                    "s (6.1.3) per hill: positive outside",
                    "s [m]",
                    lines(
                        multi,
                        &[("hill1.s", "hill 1"), ("hill2.s", "hill 2"), ("hill3.s", "hill 3"), ("hill4.s", "hill 4")],
                    ),
                ),
            ],
        },
        FigureSpec {
            file: "fig6_11.png".into(),
            title: "Fig. 6.11 Trajectory tracking on the NPS AUV II (section 6.4.3)".into(),
            panels: vec![
                panel("tracking error |x_d − x|", "m", lines(tracking, &[("error", "error")])),
                panel(
                    "position and plan",
                    "m",
                    lines(
                        tracking,
                        &[("x", "x"), ("x_d", "x_d"), ("y", "y"), ("y_d", "y_d"), ("z", "z"), ("z_d", "z_d")],
                    ),
                ),
                panel("orientation", "rad", lines(tracking, &[("phi", "φ"), ("theta", "θ"), ("psi", "ψ")])),
                panel("surge speed u", "m/s", lines(tracking, &[("v", "u")])),
                panel("thrust T", "N", lines(tracking, &[("T", "T")])),
                panel(
                    "rudder δr, planes δs = −δb (±20°)",
                    "rad",
                    lines(tracking, &[("delta_r", "δr"), ("delta_s", "δs"), ("delta_b", "δb")]),
                ),
            ],
        },
    ]
}

/// Figs. 7.7–7.11: map pictures of the chapter-7 scenes, one map panel each.
pub fn chapter_7_figures() -> Vec<FigureSpec> {
    let map = |file: &str, title: &str, scene: &str, set: &[&str], at: f64, caption: &str| FigureSpec {
        file: file.to_string(),
        title: title.to_string(),
        panels: vec![PanelSpec {
            caption: caption.to_string(),
            y_label: String::new(),
            series: vec![Series::map(scene, set, at, "")],
        }],
    };
    let search = "ch7_uav_search.toml";
    vec![
        map(
            "fig7_7.png",
            "Fig. 7.7 Waypoints for each UAV",
            search,
            &["view.show_route=true"],
            0.0,
            "cover circles (R_s = 10 mi) by owner (Voronoi), counter-clockwise routes from the starts of Table 7.2",
        ),
        map(
            "fig7_8.png",
            "Fig. 7.8 UAVs in searching",
            search,
            &[],
            1.0,
            "paths flown with the planner of section 7.2 around the obstacles of Table 7.3; found targets in red",
        ),
        map(
            "fig7_9.png",
            "Fig. 7.9 UAVs traveling through waypoints with a two-column formation",
            "ch7_uav_formation_two_column.toml",
            &["view.snapshots=5"],
            1.0,
            "control (7.3.7) with switching sensing S1–S3, trajectory (7.3.8) dashed",
        ),
        map(
            "fig7_10.png",
            "Fig. 7.10 UAVs traveling through waypoints with a triangular formation",
            "ch7_uav_formation_triangle.toml",
            &["view.snapshots=5"],
            1.0,
            "control (7.3.7) with switching sensing S1–S3, trajectory (7.3.8) dashed",
        ),
        map(
            "fig7_11.png",
            "Fig. 7.11 UAVs patrolling in triangular formations",
            "ch7_uav_patrol.toml",
            &["view.snapshots=3"],
            1.0,
            "two groups of three on circles about their targets (section 7.3.3)",
        ),
    ]
}

/// Figs. 4.1, 4.2, 5.2 and 5.3: time plots.
pub fn chapters_4_5_figures() -> Vec<FigureSpec> {
    let smooth = "ch4_smooth.toml";
    let are = "controller.u2=\"are\"";
    let dre = "controller.u2=\"dre\"";
    let states = |scene: &str, set: &[&str], prefix: &str| -> Vec<Series> {
        (1..=3)
            .map(|i| {
                let name = format!("{prefix}x{i}");
                let legend = if prefix.is_empty() { format!("x{i}") } else { name.clone() };
                Series::new(scene, set, &name, &legend)
            })
            .collect()
    };
    let inputs = |scene: &str, set: &[&str], prefix: &str| -> Vec<Series> {
        (1..=2)
            .map(|i| {
                let name = format!("{prefix}u{i}");
                let legend = if prefix.is_empty() { format!("u{i}") } else { name.clone() };
                Series::new(scene, set, &name, &legend)
            })
            .collect()
    };
    let panel = |caption: &str, y_label: &str, series: Vec<Series>| PanelSpec {
        caption: caption.to_string(),
        y_label: y_label.to_string(),
        series,
    };
    let compare = "ch4_compare.toml";
    // Fig. 4.2 as the text draws it: (0, 0, 1) in each law's own coordinates.
    let literal: &[&str] = &["initial_state_reading=\"literal\""];
    let saturated = |file: &str, title: &str, scene: &str| FigureSpec {
        file: file.to_string(),
        title: title.to_string(),
        panels: vec![
            panel("states", "x", states(scene, &[], "")),
            panel("saturated inputs", "u", inputs(scene, &[], "")),
        ],
    };
    vec![
        FigureSpec {
            file: "fig4_1.png".into(),
            title: "Fig. 4.1 Smooth pure-feedback stabiliser, x(0) = (0, 0, 1)".into(),
            panels: vec![
                panel("states, u2 from the algebraic Riccati equation", "x", states(smooth, &[are], "")),
                panel("states, u2 from the differential Riccati equation", "x", states(smooth, &[dre], "")),
                panel("inputs, algebraic Riccati equation", "u", inputs(smooth, &[are], "")),
                panel("inputs, differential Riccati equation", "u", inputs(smooth, &[dre], "")),
                panel(
                    "model difference",
                    "‖F‖",
                    vec![
                        Series::new(smooth, &[are], "model_difference", "u2′ (4.2.15): ‖F_t‖"),
                        Series::new(smooth, &[dre], "model_difference", "u2 (4.2.8): ‖F_t − F̂_t‖"),
                    ],
                ),
            ],
        },
        FigureSpec {
            file: "fig4_2.png".into(),
            title: "Fig. 4.2 Other controls from the same initial state".into(),
            panels: vec![
                panel("σ-process: states", "x", states(compare, literal, "sigma.")),
                panel("σ-process: inputs", "u", inputs(compare, literal, "sigma.")),
                panel(
                    "Pomet and ρ-exponential: states",
                    "x",
                    states(compare, literal, "pomet.")
                        .into_iter()
                        .chain(states(compare, literal, "rho_exp."))
                        .collect(),
                ),
                panel(
                    "Pomet and ρ-exponential: inputs",
                    "u",
                    inputs(compare, literal, "pomet.")
                        .into_iter()
                        .chain(inputs(compare, literal, "rho_exp."))
                        .collect(),
                ),
            ],
        },
        saturated("fig5_2.png", "Fig. 5.2 Saturated control, t1 ≤ t_d", "ch5_saturated_case1.toml"),
        saturated("fig5_3.png", "Fig. 5.3 Saturated control, t1 > t_d", "ch5_saturated_case2.toml"),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_figures_are_well_formed() {
        let figs = default_figures();
        let files: Vec<&str> = figs.iter().map(|f| f.file.as_str()).collect();
        assert_eq!(
            files,
            [
                "fig2_1.png",
                "fig3_parking.png",
                "fig4_1.png",
                "fig4_2.png",
                "fig5_2.png",
                "fig5_3.png",
                "fig6_4.png",
                "fig6_5.png",
                "fig6_6.png",
                "fig6_7.png",
                "fig6_8.png",
                "fig6_9.png",
                "fig6_11.png",
                "fig7_7.png",
                "fig7_8.png",
                "fig7_9.png",
                "fig7_10.png",
                "fig7_11.png",
                "fig_slip.png"
            ]
        );
        let slip = &figs[figs.len() - 1];
        assert!(slip
            .panels
            .iter()
            .flat_map(|p| &p.series)
            .all(|s| s.sweep.as_ref().is_some_and(|w| w.template.contains('$'))));
        let by_file = |f: &str| figs.iter().find(|s| s.file == f).unwrap();
        assert_eq!(by_file("fig2_1.png").panels[0].series[0].map_time(), Some(0.095));
        assert_eq!(by_file("fig7_7.png").panels[0].series[0].map_time(), Some(0.0));
        assert_eq!(by_file("fig7_8.png").panels[0].series[0].map_time(), Some(1.0));
        assert_eq!(by_file("fig6_5.png").panels[0].series[0].map_time(), Some(1.0));
        assert_eq!(Series::new("a", &[], "@map:2", "").map_time(), None);
        assert_eq!(Series::new("a", &[], "x1", "").map_time(), None);
        assert_eq!(by_file("fig6_4.png").panels[1].series[0].plane_index(), Some(1));
        assert_eq!(Series::new("a", &[], "@plane:x", "").plane_index(), None);
        let (f41, f42) = (by_file("fig4_1.png"), by_file("fig4_2.png"));
        assert_eq!(f41.panels.len(), 5);
        assert_eq!(f41.panels[0].series[0].overrides, ["controller.u2=\"are\""]);
        assert_eq!(f42.panels[2].series.len(), 6);
        assert_eq!(f42.panels[3].series[3].signal, "rho_exp.u2");
        // Fig. 4.2 keeps the text's literal reading of x(0) (the scene's default is mapped).
        assert_eq!(f42.panels[0].series[0].overrides, ["initial_state_reading=\"literal\""]);
        assert!(figs.iter().all(|f| f.panels.iter().all(|p| !p.series.is_empty())));
    }
}
