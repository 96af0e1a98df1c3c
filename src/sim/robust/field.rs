//! Ocean currents and wind as steady velocity fields ([`FlowField`]): uniform, sheared with depth,
//! or a vortex.
//!
//! For the AUV the current enters as Fossen writes it (*Handbook of Marine Craft Hydrodynamics
//! and Motion Control*, 2011, §10.3, "irrotational constant current"): the hydrodynamic forces act
//! on the velocity relative to the water `ν_r = ν − ν_c`, and the kinematics carry the vehicle with
//! the water, `η̇ = J(η) ν_r + V_c`. With the text's neglect of sway and heave (`v_r = w_r = 0`)
//! the NPS AUV II's state speed is its speed through the water and the current is added to the
//! position rate ([`crate::sim::model::nps_auv::NpsAuv::step_in_current`]). A sheared or
//! rotating field is taken as locally constant over the hull (Fossen's assumption; its gradients
//! over 5.3 m are small beside the hull's own damping). For a UAV the wind is added to the ground
//! velocity the same way (the air-relative speed is what the speed limits bound).

use serde::{Deserialize, Serialize};

use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};

/// A steady velocity field (world frame; for the AUV z points down).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FlowField {
    /// `"uniform"`, `"shear"` or `"vortex"`.
    pub kind: FlowKind,
    /// Uniform: the velocity everywhere; shear: the velocity at the surface (z = 0), falling
    /// linearly to zero at `shear_depth`; vortex: added to the vortex's swirl (its drift), m/s
    /// (AUV) or map units per second (UAV).
    pub velocity: [f64; 3],
    /// Shear: the depth where the current has died out, m (below it, none).
    pub shear_depth: f64,
    /// Vortex: its centre (x, y).
    pub center: [f64; 2],
    /// Vortex: the largest swirl speed, reached at `radius` (a Lamb–Oseen vortex,
    /// `v_θ(r) = v_max (1 + 1/(2α)) (rc/r)(1 − e^{−α r²/rc²})` with α = 1.256), counter-clockwise
    /// seen from above the x–y plane for a positive value.
    pub swirl: f64,
    /// Vortex: the core radius rc where the swirl peaks.
    pub radius: f64,
}

/// The shape of a [`FlowField`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FlowKind {
    /// The same velocity everywhere.
    #[default]
    Uniform,
    /// Strongest at the surface, none below a depth.
    Shear,
    /// A Lamb–Oseen vortex about a vertical axis, plus a drift.
    Vortex,
}

/// α of the Lamb–Oseen vortex: `1 + 2α = e^α` puts the peak swirl at r = rc.
const LAMB_OSEEN_ALPHA: f64 = 1.256_431_208_626_17;

impl Default for FlowField {
    fn default() -> Self {
        FlowField {
            kind: FlowKind::Uniform,
            velocity: [0.5, 0.0, 0.0],
            shear_depth: 100.0,
            center: [50.0, 50.0],
            swirl: 0.5,
            radius: 20.0,
        }
    }
}

impl FlowField {
    /// The velocity at `p` (x, y, z; z is ignored by the uniform field and the vortex).
    pub fn velocity(&self, p: [f64; 3]) -> [f64; 3] {
        match self.kind {
            FlowKind::Uniform => self.velocity,
            FlowKind::Shear => {
                let f = if self.shear_depth > 0.0 { (1.0 - p[2] / self.shear_depth).clamp(0.0, 1.0) } else { 0.0 };
                self.velocity.map(|v| v * f)
            }
            FlowKind::Vortex => {
                let (dx, dy) = (p[0] - self.center[0], p[1] - self.center[1]);
                let r2 = dx * dx + dy * dy;
                let rc = self.radius.max(1e-9);
                let a = LAMB_OSEEN_ALPHA;
                // v_θ / r, finite at the axis (→ v_max (1 + 1/(2α)) α / rc there).
                let x = a * r2 / (rc * rc);
                let g = if x < 1e-8 { a / (rc * rc) } else { -(-x).exp_m1() / r2 };
                let w = self.swirl * (1.0 + 0.5 / a) * rc * g;
                [self.velocity[0] - w * dy, self.velocity[1] + w * dx, self.velocity[2]]
            }
        }
    }

    /// The field with its drawn position moved to `to` (x, y): the vortex's centre; the
    /// uniform and shear fields have no position and are unchanged.
    pub fn moved_to(&mut self, to: [f64; 2]) -> bool {
        if self.kind == FlowKind::Vortex && to.iter().all(|v| v.is_finite()) {
            self.center = to;
            true
        } else {
            false
        }
    }

    /// The field with its velocity (the uniform or surface velocity, or the vortex's drift) set
    /// so that the arrow drawn from `from` with length `scale` per unit speed ends at `to`.
    pub fn aimed_at(&mut self, from: [f64; 2], to: [f64; 2], scale: f64) -> bool {
        let v = [(to[0] - from[0]) / scale, (to[1] - from[1]) / scale];
        if !(scale > 0.0 && v.iter().all(|x| x.is_finite())) {
            return false;
        }
        self.velocity[0] = v[0];
        self.velocity[1] = v[1];
        true
    }

    /// The largest speed of the field anywhere (for the arrows' scale).
    pub fn peak_speed(&self) -> f64 {
        let n = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        match self.kind {
            FlowKind::Uniform | FlowKind::Shear => n(self.velocity),
            FlowKind::Vortex => n(self.velocity) + self.swirl.abs(),
        }
    }
}

impl Tunable for FlowField {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        crate::sim::params::choose(
            v,
            ParamMeta::new("kind", "", 0.0, 0.0, "uniform, shear with depth, or a vortex"),
            &[("uniform", FlowKind::Uniform), ("shear", FlowKind::Shear), ("vortex", FlowKind::Vortex)],
            &mut self.kind,
        );
        for (k, n) in ["velocity.0", "velocity.1", "velocity.2"].iter().enumerate() {
            v.real(
                ParamMeta::new(n, "/s", -100.0, 100.0, "velocity (uniform, surface, or drift)"),
                &mut self.velocity[k],
            );
        }
        v.real(ParamMeta::new("shear_depth", "m", 0.0, 1e5, "shear: depth where it dies out"), &mut self.shear_depth);
        v.real(ParamMeta::new("center.0", "", -1e5, 1e5, "vortex centre x"), &mut self.center[0]);
        v.real(ParamMeta::new("center.1", "", -1e5, 1e5, "vortex centre y"), &mut self.center[1]);
        v.real(ParamMeta::new("swirl", "/s", -100.0, 100.0, "vortex: peak swirl speed"), &mut self.swirl);
        v.real(ParamMeta::positive("radius", "", 0.0, 1e5, "vortex: core radius of the peak swirl"), &mut self.radius);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fields_have_their_shapes() {
        let u = FlowField { kind: FlowKind::Uniform, velocity: [0.3, -0.1, 0.0], ..Default::default() };
        assert_eq!(u.velocity([1.0, 2.0, 50.0]), [0.3, -0.1, 0.0]);
        let s = FlowField { kind: FlowKind::Shear, velocity: [1.0, 0.0, 0.0], shear_depth: 50.0, ..Default::default() };
        assert_eq!(s.velocity([0.0, 0.0, 0.0])[0], 1.0);
        assert!((s.velocity([0.0, 0.0, 25.0])[0] - 0.5).abs() < 1e-15);
        assert_eq!(s.velocity([0.0, 0.0, 80.0])[0], 0.0);
        let v = FlowField {
            kind: FlowKind::Vortex,
            velocity: [0.0; 3],
            center: [10.0, 0.0],
            swirl: 2.0,
            radius: 5.0,
            ..Default::default()
        };
        // Peak swirl at r = rc, counter-clockwise, tangential; calm at the axis and far away.
        let at = v.velocity([15.0, 0.0, 0.0]);
        assert!(at[0].abs() < 1e-12 && (at[1] - 2.0).abs() < 1e-3, "{at:?}");
        for r in [2.0, 4.0, 6.0, 10.0] {
            assert!(v.velocity([10.0 + r, 0.0, 0.0])[1] < at[1] + 1e-12, "peak at rc");
        }
        assert_eq!(v.velocity([10.0, 0.0, 0.0]), [0.0, 0.0, 0.0]);
        assert!(v.velocity([1e3, 0.0, 0.0])[1] < 0.02);
    }
}
