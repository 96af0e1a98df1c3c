//! The AUV kinematics (6.1.1)–(6.1.2) of section 6.1.1, written once for the planner of section
//! 6.2, the mission loop and the NPS AUV II of section 6.4: the configuration
//! `q = (x, y, z, φ, θ, ψ)` ([`AuvPose`]; z is depth, Z–Y–X Euler angles), the kinematic-level
//! controls `v, ω` ([`AuvControls`]), which sign the pitch enters `ż` with ([`PitchSign`]), the
//! sines and cosines of the Euler angles ([`Attitude`]) and how an integrator finds them at its
//! stages ([`StageTrig`]), and `q̇` ([`kinematics`]) with the one pitch guard of Assumption 3
//! ([`check_pitch`]).
//!
//! # Pitch sign
//!
//! (6.1.1) prints `ż = −v sin θ` (θ > 0 nose up, [`PitchSign::NoseUp`]): the NPS AUV II is
//! simulated in that convention. The planner's boundary data, (6.2.5) and (6.2.8) use
//! `ż = +v sin θ` ([`PitchSign::NoseDown`], its default; see `crate::sim::plan::auv_poly`).
//! [`plan_pitch`] converts a pitch between the two.

use std::fmt;
use std::ops::{Add, Mul, Sub};
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::sim::math::trig::{rotate, sin_cos2};
use crate::sim::SimError;

/// Pitch angles closer than this to `±π/2` are singular (Assumption 3, (6.1.2)), rad.
pub const PITCH_GUARD: f64 = 1e-6;

/// Which sign the pitch angle enters `ż` with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PitchSign {
    /// `ż = +v sin θ` (θ > 0 dives): the planner's Y3, (6.2.5) and (6.2.8) as printed; reproduces Table 6.1.
    #[default]
    NoseDown,
    /// `ż = −v sin θ` (θ > 0 climbs): (6.1.1) as printed.
    NoseUp,
}

impl PitchSign {
    /// Both signs.
    pub const ALL: [PitchSign; 2] = [PitchSign::NoseDown, PitchSign::NoseUp];

    /// `σ` in `ż = σ v sin θ`.
    #[inline]
    pub fn sigma(self) -> f64 {
        match self {
            PitchSign::NoseDown => 1.0,
            PitchSign::NoseUp => -1.0,
        }
    }

    /// The scene-file name.
    pub fn as_str(self) -> &'static str {
        match self {
            PitchSign::NoseDown => "nose_down",
            PitchSign::NoseUp => "nose_up",
        }
    }
}

impl fmt::Display for PitchSign {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for PitchSign {
    type Err = SimError;

    /// Parses the names of [`PitchSign::as_str`].
    fn from_str(s: &str) -> Result<Self, SimError> {
        PitchSign::ALL
            .into_iter()
            .find(|p| p.as_str() == s)
            .ok_or_else(|| SimError::invalid("pitch", "one of \"nose_down\", \"nose_up\"", format!("\"{s}\"")))
    }
}

/// The pitch `θ` of the NPS AUV II's convention ([`PitchSign::NoseUp`], (6.1.1) as printed) in
/// the convention `sign` of a plan; applied to a plan's pitch it converts back.
pub fn plan_pitch(theta: f64, sign: PitchSign) -> f64 {
    -sign.sigma() * theta
}

/// The configuration `q = (x, y, z, φ, θ, ψ)` of section 6.1.1 (z is depth; Z–Y–X Euler angles).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AuvPose {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Depth z, m.
    pub z: f64,
    /// Roll φ, rad.
    pub phi: f64,
    /// Pitch θ, rad (sign: [`PitchSign`]).
    pub theta: f64,
    /// Yaw ψ, rad.
    pub psi: f64,
}

impl AuvPose {
    /// `(x, y, z)`.
    pub fn position(&self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }

    /// `(x, y, z, φ, θ, ψ)`.
    pub fn to_array(&self) -> [f64; 6] {
        [self.x, self.y, self.z, self.phi, self.theta, self.psi]
    }

    /// From `(x, y, z, φ, θ, ψ)`.
    pub fn from_array(q: [f64; 6]) -> Self {
        AuvPose { x: q[0], y: q[1], z: q[2], phi: q[3], theta: q[4], psi: q[5] }
    }
}

/// The kinematic-level controls: speed `v` and body rates `ω` (section 6.1.1).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AuvControls {
    /// Longitudinal speed v, m/s.
    pub v: f64,
    /// Body rate about x, rad/s.
    pub wx: f64,
    /// Body rate about y, rad/s.
    pub wy: f64,
    /// Body rate about z, rad/s.
    pub wz: f64,
}

/// `[sin, cos]` of the Euler angles `(φ, θ, ψ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attitude {
    /// `[sin φ, cos φ]`.
    pub phi: [f64; 2],
    /// `[sin θ, cos θ]`.
    pub theta: [f64; 2],
    /// `[sin ψ, cos ψ]`.
    pub psi: [f64; 2],
}

impl Attitude {
    /// The sines and cosines of `(φ, θ, ψ)` (three library calls).
    #[inline]
    pub fn of_angles(phi: f64, theta: f64, psi: f64) -> Attitude {
        Attitude { phi: sin_cos2(phi), theta: sin_cos2(theta), psi: sin_cos2(psi) }
    }
}

/// How an integrator finds the sines and cosines of the Euler angles at a stage, `a + d`, from
/// those at the step's start, `a` (the attitude `start`), `d` being the stage's turn: the plain
/// [`LibraryTrig`] or the fast [`RotatedTrig`]. A type parameter, so the choice costs nothing
/// inside the step.
pub trait StageTrig {
    /// The attitude of the angles `angles + turns`, given `start`, the attitude of `angles`.
    fn stage(start: &Attitude, angles: [f64; 3], turns: [f64; 3]) -> Attitude;
}

/// The plain reference: library sine and cosine of each stage's angles (three calls a stage).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LibraryTrig;

impl StageTrig for LibraryTrig {
    #[inline]
    fn stage(_start: &Attitude, angles: [f64; 3], turns: [f64; 3]) -> Attitude {
        Attitude::of_angles(angles[0] + turns[0], angles[1] + turns[1], angles[2] + turns[2])
    }
}

/// The speed path: the start's sines and cosines turned by the stage's small turn
/// ([`crate::sim::math::trig::rotate`]: angle addition with Taylor polynomials of the turn), so an
/// RK4 step makes one library call per angle instead of four. Agrees with [`LibraryTrig`] to
/// 1e-15 (tested); turns beyond 0.1 rad fall back to the library.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RotatedTrig;

impl StageTrig for RotatedTrig {
    #[inline(always)]
    fn stage(start: &Attitude, angles: [f64; 3], turns: [f64; 3]) -> Attitude {
        Attitude {
            phi: rotate(start.phi, angles[0], turns[0]),
            theta: rotate(start.theta, angles[1], turns[1]),
            psi: rotate(start.psi, angles[2], turns[2]),
        }
    }
}

/// Ok while `|θ| < π/2 − PITCH_GUARD`; otherwise (and for NaN) [`SimError::Singular`]: (6.1.2)
/// divides by `cos θ` (Assumption 3).
#[inline]
pub fn check_pitch(theta: f64) -> Result<(), SimError> {
    if theta.abs() < std::f64::consts::FRAC_PI_2 - PITCH_GUARD {
        Ok(())
    } else {
        Err(SimError::Singular {
            what: "pitch θ = ±π/2 in (6.1.2) (Assumption 3)".into(), at: format!("θ = {theta}")
        })
    }
}

/// The kinematics (6.1.1)–(6.1.2) with `ż = σ v sin θ` (σ of `pitch`): `q̇` for
/// `q = (x, y, z, φ, θ, ψ)` under the controls `c`.
///
/// Errors with [`SimError::Singular`] when `|θ| ≥ π/2 − PITCH_GUARD` ([`check_pitch`]).
#[inline]
pub fn kinematics(q: &[f64; 6], c: &AuvControls, pitch: PitchSign) -> Result<[f64; 6], SimError> {
    kinematics_with_attitude(q, c, pitch, &Attitude::of_angles(q[3], q[4], q[5]))
}

/// [`kinematics`] with the sines and cosines of `q`'s angles given (`att`, computed once per step
/// by a caller that needs them elsewhere too).
#[inline]
pub fn kinematics_with_attitude(
    q: &[f64; 6],
    c: &AuvControls,
    pitch: PitchSign,
    att: &Attitude,
) -> Result<[f64; 6], SimError> {
    check_pitch(q[4])?;
    let [sf, cf] = att.phi;
    let [st, ct] = att.theta;
    let [sp, cp] = att.psi;
    let tt = st / ct;
    Ok([
        c.v * ct * cp,
        c.v * ct * sp,
        pitch.sigma() * c.v * st,
        c.wx + sf * tt * c.wy + cf * tt * c.wz,
        cf * c.wy - sf * c.wz,
        (sf * c.wy + cf * c.wz) / ct,
    ])
}

/// `S2⁻¹(θ̄) a` for the matrix `S2` of (6.1.2) (`θ̄̇ = S2(θ̄) ω`), from the sines and cosines of
/// φ and θ: `[a0 − sθ a2, cφ a1 + cθ sφ a2, −sφ a1 + cθ cφ a2]`. Generic so that it also carries
/// time derivatives ([`crate::sim::math::dual::Dual`]).
#[inline]
pub fn s2_inv<T: Copy + Add<Output = T> + Sub<Output = T> + Mul<Output = T>>(
    sf: T,
    cf: T,
    st: T,
    ct: T,
    a: [T; 3],
) -> [T; 3] {
    [a[0] - st * a[2], cf * a[1] + ct * sf * a[2], ct * cf * a[2] - sf * a[1]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn the_pitch_sign_decides_the_sign_of_the_depth_rate() {
        let q = [1.0, 2.0, 30.0, 0.2, 0.3, -0.4];
        let c = AuvControls { v: 2.0, wx: 0.1, wy: -0.05, wz: 0.02 };
        let down = kinematics(&q, &c, PitchSign::NoseDown).unwrap();
        let up = kinematics(&q, &c, PitchSign::NoseUp).unwrap();
        assert_eq!(down[2], 2.0 * 0.3f64.sin());
        assert_eq!(up[2], -down[2]);
        for i in [0, 1, 3, 4, 5] {
            assert_eq!(down[i], up[i], "component {i}");
        }
        // (6.1.1): the speed along the body x axis; (6.1.2): S2 S2⁻¹ = 1 on the body rates.
        assert!((down[0].hypot(down[1]).hypot(down[2]) - 2.0).abs() < 1e-14);
        let [sf, cf] = sin_cos2(q[3]);
        let [st, ct] = sin_cos2(q[4]);
        let w = s2_inv(sf, cf, st, ct, [down[3], down[4], down[5]]);
        for (got, want) in w.iter().zip([c.wx, c.wy, c.wz]) {
            assert!((got - want).abs() < 1e-15, "{w:?}");
        }
    }

    #[test]
    fn the_given_attitude_is_the_attitude_of_the_angles() {
        let q = [0.0, 0.0, 0.0, 0.7, -1.1, 2.9];
        let c = AuvControls { v: 1.5, wx: 0.3, wy: 0.2, wz: -0.1 };
        let att = Attitude::of_angles(q[3], q[4], q[5]);
        assert_eq!(att.theta, [q[4].sin(), q[4].cos()]);
        for pitch in PitchSign::ALL {
            assert_eq!(kinematics_with_attitude(&q, &c, pitch, &att).unwrap(), kinematics(&q, &c, pitch).unwrap());
        }
    }

    #[test]
    fn pitch_at_the_guard_is_singular() {
        let c = AuvControls { v: 1.0, ..AuvControls::default() };
        for theta in [FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2 - 0.5 * PITCH_GUARD, f64::NAN] {
            for pitch in PitchSign::ALL {
                let r = kinematics(&[0.0, 0.0, 0.0, 0.0, theta, 0.0], &c, pitch);
                assert!(matches!(r, Err(SimError::Singular { .. })), "θ = {theta}: {r:?}");
            }
        }
        assert!(check_pitch(FRAC_PI_2 - 2.0 * PITCH_GUARD).is_ok());
    }

    /// The rotated stage attitude is the library's to within 1e-15 for the turns of an RK4 stage
    /// (|d| ≤ 0.1), and the library's own bits beyond.
    #[test]
    fn rotated_stages_agree_with_library_stages() {
        let mut rng = crate::sim::math::rng::Rng::new(0xA77);
        let mut worst: f64 = 0.0;
        for k in 0..20_000 {
            let angles: [f64; 3] = std::array::from_fn(|_| rng.uniform(-3.0, 3.0));
            let reach = if k % 10 == 0 { 0.5 } else { 0.1 };
            let turns: [f64; 3] = std::array::from_fn(|_| rng.uniform(-reach, reach));
            let start = Attitude::of_angles(angles[0], angles[1], angles[2]);
            let fast = RotatedTrig::stage(&start, angles, turns);
            let plain = LibraryTrig::stage(&start, angles, turns);
            for (f, p, d) in
                [(fast.phi, plain.phi, turns[0]), (fast.theta, plain.theta, turns[1]), (fast.psi, plain.psi, turns[2])]
            {
                if d.abs() > 0.1 {
                    assert_eq!(f, p, "turn {d}");
                } else {
                    worst = worst.max((f[0] - p[0]).abs()).max((f[1] - p[1]).abs());
                }
            }
        }
        assert!(worst > 0.0 && worst < 1e-15, "{worst:e}");
    }

    #[test]
    fn plan_pitch_converts_between_the_conventions() {
        assert_eq!(plan_pitch(0.3, PitchSign::NoseDown), -0.3);
        assert_eq!(plan_pitch(0.3, PitchSign::NoseUp), 0.3);
        assert_eq!(plan_pitch(plan_pitch(0.3, PitchSign::NoseDown), PitchSign::NoseDown), 0.3);
        assert!("nose_up".parse::<PitchSign>().is_ok() && "up".parse::<PitchSign>().is_err());
        assert_eq!(PitchSign::NoseDown.to_string(), "nose_down");
    }
}
