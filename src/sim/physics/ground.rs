//! The ground the vehicles of chapter 1 roll on: a plane with a Coulomb friction coefficient μ,
//! tilted by a slope, with rectangular patches of other friction (wet, ice) on it.
//!
//! The physics runs in the *ground frame*: the ground is the plane z = 0 and a slope tilts
//! gravity instead of the plane, g = 9.81 (sin α d, −cos α) with d the downhill direction (the
//! azimuth `slope_direction` in the plane), so every planar pose (x, y, θ) of section 1.2 is read
//! in the plane's own coordinates. [`Ground::display_from_ground`] turns the ground frame into the
//! display frame (the plane tilted down along d by α, gravity straight down): a rotation about
//! ẑ × d by α, which takes d to d cos α − ẑ sin α and g to (0, 0, −9.81).

use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::SimError;

/// Standard gravity, m/s².
pub const GRAVITY: f64 = 9.81;

/// Largest slope accepted, rad (86°): at 90° the plane is a wall.
pub const MAX_SLOPE: f64 = 1.5;

/// A rectangle of the ground (axis-aligned in the ground frame) with its own friction
/// coefficient: a wet or icy patch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrictionPatch {
    /// Centre (x, y) in the ground frame, m.
    pub center: [f64; 2],
    /// Half the side lengths along x and y, m.
    pub half_size: [f64; 2],
    /// Coulomb friction coefficient μ on the patch (0.05 ice, 0.5 wet asphalt, 0.9 dry).
    pub mu: f64,
}

impl Default for FrictionPatch {
    fn default() -> Self {
        FrictionPatch { center: [0.0, 0.0], half_size: [1.5, 1.5], mu: 0.05 }
    }
}

impl FrictionPatch {
    /// True when the ground point (x, y) lies on the patch (edges included).
    pub fn contains(&self, x: f64, y: f64) -> bool {
        (x - self.center[0]).abs() <= self.half_size[0] && (y - self.center[1]).abs() <= self.half_size[1]
    }
}

/// The ground (`[ground]` of a scene): base friction, slope, patches.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Ground {
    /// Coulomb friction coefficient μ of the ground outside the patches (0.05–1.2).
    pub mu: f64,
    /// Slope angle α of the plane, rad (0 = level; below 1.5).
    pub slope: f64,
    /// Azimuth of the downhill direction in the plane, rad (−π/2: downhill towards −y).
    pub slope_direction: f64,
    /// Patches of other friction; where patches overlap, the last one listed holds.
    pub patches: Vec<FrictionPatch>,
}

impl Default for Ground {
    fn default() -> Self {
        Ground { mu: 0.9, slope: 0.0, slope_direction: -std::f64::consts::FRAC_PI_2, patches: Vec::new() }
    }
}

impl Ground {
    /// The friction coefficient at ground point (x, y): the last patch containing it, else μ.
    pub fn mu_at(&self, x: f64, y: f64) -> f64 {
        self.patches.iter().rev().find(|p| p.contains(x, y)).map_or(self.mu, |p| p.mu)
    }

    /// The unit downhill direction d in the ground plane.
    pub fn downhill(&self) -> DVec3 {
        DVec3::new(self.slope_direction.cos(), self.slope_direction.sin(), 0.0)
    }

    /// Gravity in the ground frame: 9.81 (sin α d − cos α ẑ), m/s².
    pub fn gravity(&self) -> DVec3 {
        GRAVITY * (self.slope.sin() * self.downhill() - self.slope.cos() * DVec3::Z)
    }

    /// The rotation from the ground frame to the display frame (module docs).
    pub fn display_from_ground(&self) -> DQuat {
        let axis = DVec3::Z.cross(self.downhill());
        DQuat::from_axis_angle(axis, self.slope)
    }

    /// Checks every field: μ ≥ 0 everywhere, the slope below [`MAX_SLOPE`], patches of positive
    /// size. `prefix` names the table in errors (`ground`).
    pub fn check(&self, prefix: &str) -> Result<(), SimError> {
        let mut copy = self.clone();
        if let Some((name, expected, got)) = crate::sim::params::check_ranges(&mut copy).into_iter().next() {
            return Err(SimError::invalid(&format!("{prefix}.{name}"), &expected, got));
        }
        Ok(())
    }
}

impl Tunable for Ground {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(
            ParamMeta::new("mu", "", 0.0, 2.0, "Coulomb friction μ of the ground (0.05 ice … 1.2)").labelled("μ"),
            &mut self.mu,
        );
        v.real(
            ParamMeta::new("slope", "rad", 0.0, MAX_SLOPE, "slope angle α of the ground plane").labelled("slope α"),
            &mut self.slope,
        );
        v.real(
            ParamMeta::new("slope_direction", "rad", -7.0, 7.0, "azimuth of the downhill direction")
                .labelled("downhill azimuth"),
            &mut self.slope_direction,
        );
        for (i, p) in self.patches.iter_mut().enumerate() {
            let group = format!("patches.{i}");
            v.begin_group(&group);
            v.real(
                ParamMeta::new("mu", "", 0.0, 2.0, "Coulomb friction μ on the patch").labelled("patch μ"),
                &mut p.mu,
            );
            v.real(ParamMeta::new("center.0", "m", -1e4, 1e4, "patch centre x").labelled("patch x"), &mut p.center[0]);
            v.real(ParamMeta::new("center.1", "m", -1e4, 1e4, "patch centre y").labelled("patch y"), &mut p.center[1]);
            v.real(
                ParamMeta::positive("half_size.0", "m", 0.0, 1e4, "half length along x").labelled("patch half x"),
                &mut p.half_size[0],
            );
            v.real(
                ParamMeta::positive("half_size.1", "m", 0.0, 1e4, "half width along y").labelled("patch half y"),
                &mut p.half_size[1],
            );
            v.end_group();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_display_rotation_sends_gravity_down_and_downhill_down() {
        for (slope, dir) in [(0.3, -1.2), (0.0, 0.4), (1.2, 2.5)] {
            let g = Ground { slope, slope_direction: dir, ..Ground::default() };
            let r = g.display_from_ground();
            let down = r * g.gravity();
            assert!((down - DVec3::new(0.0, 0.0, -GRAVITY)).length() < 1e-12, "{down}");
            let d = r * g.downhill();
            assert!((d.z + slope.sin()).abs() < 1e-12, "{d}");
        }
    }

    #[test]
    fn the_last_patch_holds_and_mu_is_checked() {
        let mut g = Ground::default();
        g.patches.push(FrictionPatch { center: [0.0, 0.0], half_size: [2.0, 2.0], mu: 0.5 });
        g.patches.push(FrictionPatch { center: [1.0, 0.0], half_size: [0.5, 0.5], mu: 0.05 });
        assert_eq!(g.mu_at(1.2, 0.1), 0.05);
        assert_eq!(g.mu_at(-1.0, 0.0), 0.5);
        assert_eq!(g.mu_at(5.0, 0.0), 0.9);
        g.patches[1].mu = -0.1;
        let e = g.check("ground").unwrap_err().to_string();
        assert!(e.contains("ground.patches.1.mu"), "{e}");
        let steep = Ground { slope: 1.6, ..Ground::default() };
        assert!(steep.check("ground").unwrap_err().to_string().contains("ground.slope"));
    }
}
