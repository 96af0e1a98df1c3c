//! The chapter-6 scene's plots.

use super::{Auv, ObstacleSpec};
use crate::sim::scenario::PlotSpec;

impl Auv {
    /// The (b4, c4) plane of Fig. 6.4 for the plan followed at the time cursor.
    fn plane_plot(&self) -> PlotSpec {
        PlotSpec::diagrams(
            "Decision plane (b4, c4) of the plan followed (Fig. 6.4)",
            "c4",
            std::sync::Arc::clone(&self.planes),
        )
    }

    /// The scene's plots: the tracked vehicle's (Fig. 6.11, and with noise its filter's), or the
    /// kinematic mission's (Figs. 6.6–6.9); Fig. 6.4's plane in both.
    pub(super) fn plot_specs(&self) -> Vec<PlotSpec> {
        let n_hills = self.obstacles.iter().filter(|o| matches!(o, ObstacleSpec::Hill(_))).count();
        let hills: Vec<String> = (0..n_hills).map(|i| format!("hill{}.s", i + 1)).collect();
        let hills: Vec<&str> = hills.iter().map(String::as_str).collect();
        if self.tracking.is_some() {
            let mut plots = Vec::new();
            if self.imperfections.noise.is_some() {
                plots.push(PlotSpec::time(
                    "Navigation error (EKF estimate − truth) in x, y with ±3σ",
                    "m",
                    &["err_x", "3sigma_x", "-3sigma_x", "err_y", "3sigma_y", "-3sigma_y"],
                ));
                plots.push(PlotSpec::time(
                    "Navigation error in depth z and speed u with ±3σ",
                    "m, m/s",
                    &["err_z", "3sigma_z", "-3sigma_z", "err_u", "3sigma_u", "-3sigma_u"],
                ));
                plots.push(PlotSpec::time("Estimated current (cx_hat, cy_hat)", "m/s", &["cx_hat", "cy_hat"]));
                plots.push(PlotSpec::time("NEES (6 dof; 95 % of χ²: 1.24..14.4)", "", &["nees"]));
            }
            return plots
                .into_iter()
                .chain([
                    PlotSpec::time("Position and plan (Fig. 6.11 b–d)", "m", &["x", "x_d", "y", "y_d", "z", "z_d"]),
                    PlotSpec::time("Tracking error |x_d − x| (Fig. 6.11 a)", "m", &["error"]),
                    PlotSpec::time("Orientation (Fig. 6.11 e–g)", "rad", &["phi", "theta", "psi"]),
                    PlotSpec::time("Thrust T (Fig. 6.11 h)", "N", &["T"]),
                    PlotSpec::time(
                        "Rudder δr, planes δs = −δb (Fig. 6.11 i–k)",
                        "rad",
                        &["delta_r", "delta_s", "delta_b"],
                    ),
                    PlotSpec::time("Surge, sway, heave", "m/s", &["v", "sway", "heave"]),
                    PlotSpec::time("Body rates p, q, r", "rad/s", &["wx", "wy", "wz"]),
                    self.plane_plot(),
                ])
                .collect();
        }
        let mut plots = vec![
            PlotSpec::time("Linear velocity v (Fig. 6.6)", "m/s", &["v"]),
            PlotSpec::time("Angular velocities (Fig. 6.7)", "rad/s", &["wx", "wy", "wz"]),
            PlotSpec::time("Orientation (Fig. 6.8)", "rad", &["phi", "theta", "psi"]),
            PlotSpec::time("Depth z", "m", &["z"]),
        ];
        // (Without hills, or without any obstacle, these would be empty frames.)
        if !hills.is_empty() {
            plots.push(PlotSpec::time("s (6.1.3) per hill: > 0 outside (Fig. 6.9)", "m", &hills));
        }
        if !self.obstacles.is_empty() {
            plots.push(PlotSpec::time("Clearance to the nearest obstacle", "m", &["clearance"]));
        }
        plots.push(self.plane_plot());
        plots
    }
}
