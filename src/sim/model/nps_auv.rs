//! The NPS AUV II dynamics (6.4.6) of section 6.4.2, with the parameters of section 6.4.3.
//!
//! # State, frames and signs
//!
//! The state is `s = (x, y, z, φ, θ, ψ, u, v, w, p, q, r)` ([`STATE_NAMES`]): the position of the
//! centre of gravity in the world frame (z is depth, pointing down), the Z–Y–X Euler angles, and
//! the body velocities (surge `u`, sway `v`, heave `w`, body rates `p, q, r` = `ωx, ωy, ωz`). The
//! text calls the surge speed `v`; here it is `u` (index [`U`]) and `v` is the sway.
//!
//! The vehicle is simulated in the convention of (6.1.1)–(6.1.2) *as printed*, which is Fossen's \[14\]
//! (z down, body z down, **θ > 0 is nose up**, `ż = −u sin θ`): the rotation `R(θ̄)` printed in
//! section 6.4.1 has `−sin θ` in its third row, and the restoring terms `z_CB B cos θ sin φ`,
//! `z_CB B sin θ` of (6.4.6) restore exactly when `z_CB < 0` (centre of buoyancy above the centre
//! of gravity) in this convention. The planner of section 6.2 uses the opposite pitch sign
//! ([`crate::sim::model::auv_kinematics::PitchSign::NoseDown`]); the tracking controller maps it
//! (`crate::sim::control::auv_tracking`).
//!
//! # The model (6.4.6)
//!
//! Sway and heave are neglected (the text: "the sway velocity and heave velocity are always zero"),
//! so `v̇ = ẇ = 0` and a state with `v ≠ 0` or `w ≠ 0` is rejected. The kinematics are
//! `ṗ = R(θ̄)(u, v, w)ᵀ` (= (6.1.1) with `v = w = 0`) and (6.1.2). The dynamics are (6.4.6) with
//! `r_i = ρ/2 Lⁱ`, the stern planes `δs` and bow planes `δb` entering as `r3 u² (M_ds δs + 2 M_db δb)`.
//!
//! # Readings
//!
//! - **Surge drag.** (6.4.6) prints `(m − r3 X_v̇) v̇ = r2 X_vv v² + T` with `X_vv = 0.053`: that is
//!   Healey & Lienard's *sway* coefficient `X_vv = +5.3e−2`, and with `+` it pushes the vehicle
//!   forward (constant thrust then blows up in finite time; tested). We keep the magnitude and make
//!   it a drag: `r2 X_vv u|u|` with `X_vv = −0.053` (`u|u|` so that it opposes motion astern too).
//!   The controller cancels this term exactly, so the choice changes only the thrust it needs
//!   (18.6 kN at 5 m/s; Healey's own axial drag `C_d0 = 0.00385` would need 1.35 kN).
//! - **Coefficient names.** The text's `X_v̇, K_ωx, K_ω̇x, K_ωyωz, M_ω̇y, M_vωy, M_ωxωz, N_ωz, N_ωxωy,
//!   N_ω̇z, N_dωz` are Healey & Lienard's (1993, in Fossen \[14\]) `X_u̇, K_p, K_ṗ, K_qr, M_q̇, M_q, M_pr,
//!   N_r, N_pq, N_ṙ, N_δr`; every value the text lists matches theirs, and the list covers every
//!   coefficient of (6.4.6), so nothing had to be filled in.
//! - **Limits.** The text gives none; the planes and the rudder are limited to ±20° (the NPS AUV II's
//!   usual ±0.4 rad rounded down, as the brief says), and the thrust to `[thrust_min, thrust_max]`,
//!   by default ±40 kN (about twice the drag at 5 m/s, the plan's top speed).
//!
//! # Plain and fast paths
//!
//! [`NpsAuv::rhs_as_printed`] is (6.4.6) as the text prints it; [`NpsAuv::rhs`] evaluates it on
//! coefficients divided through once, at construction. [`NpsAuv::rk4_step`] takes how its stages
//! find the sines and cosines of their angles as a type: library calls at every stage
//! ([`LibraryTrig`]), or the step's start turned by each stage's small turn ([`RotatedTrig`], what
//! [`NpsAuv::step`] and every scene use). The `*_with_attitude` forms take the sines and cosines
//! of the state's angles from a caller that computed them anyway (the tracker, once per step).
//! Tests compare each fast path with its plain one.
//!
//! [`LibraryTrig`]: crate::sim::model::auv_kinematics::LibraryTrig

use serde::{Deserialize, Serialize};

use crate::sim::model::auv_kinematics::{check_pitch, Attitude, RotatedTrig, StageTrig, PITCH_GUARD};
use crate::sim::params::{check_ranges, ParamMeta, ParamVisitor, Tunable};
use crate::sim::SimError;

/// Index of x (m) in the state.
pub const X: usize = 0;
/// Index of y (m).
pub const Y: usize = 1;
/// Index of the depth z (m).
pub const Z: usize = 2;
/// Index of the roll φ (rad).
pub const PHI: usize = 3;
/// Index of the pitch θ (rad, > 0 nose up).
pub const THETA: usize = 4;
/// Index of the yaw ψ (rad).
pub const PSI: usize = 5;
/// Index of the surge speed u (the text's v), m/s.
pub const U: usize = 6;
/// Index of the sway speed v (held at 0 by (6.4.6)), m/s.
pub const V: usize = 7;
/// Index of the heave speed w (held at 0 by (6.4.6)), m/s.
pub const W: usize = 8;
/// Index of the roll rate p = ωx, rad/s.
pub const P: usize = 9;
/// Index of the pitch rate q = ωy, rad/s.
pub const Q: usize = 10;
/// Index of the yaw rate r = ωz, rad/s.
pub const R: usize = 11;
/// Dimension of the state.
pub const STATE_DIM: usize = 12;
/// The state's names, in order.
pub const STATE_NAMES: [&str; STATE_DIM] = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"];

/// The state `(x, y, z, φ, θ, ψ, u, v, w, p, q, r)`.
pub type AuvState = [f64; STATE_DIM];

/// The parameters of (6.4.6): section 6.4.3's NPS AUV II values and the actuator limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NpsAuvParams {
    /// Mass m, kg (5454.54).
    pub mass: f64,
    /// Roll inertia I_x, N m s² (2038).
    pub ix: f64,
    /// Pitch inertia I_y, N m s² (13587).
    pub iy: f64,
    /// Yaw inertia I_z, N m s² (13587).
    pub iz: f64,
    /// Buoyancy B, N (53.4 kN).
    pub buoyancy: f64,
    /// Water density ρ, kg/m³ (1000).
    pub rho: f64,
    /// Length L, m (5.3); `r_i = ρ/2 Lⁱ`.
    pub length: f64,
    /// Added mass X_v̇ (Healey's X_u̇), dimensionless (−0.0076).
    pub x_vdot: f64,
    /// Surge drag X_vv, dimensionless; enters as `r2 X_vv u|u|` (−0.053: the text's 0.053 made a drag).
    pub x_vv: f64,
    /// Roll damping K_ωx (K_p), dimensionless (−0.011).
    pub k_wx: f64,
    /// Added roll inertia K_ω̇x (K_ṗ), dimensionless (−0.001).
    pub k_wx_dot: f64,
    /// Cross term K_ωyωz (K_qr), dimensionless (0.017).
    pub k_wywz: f64,
    /// Added pitch inertia M_ω̇y (M_q̇), dimensionless (−0.017).
    pub m_wy_dot: f64,
    /// Pitch damping M_vωy (M_q), dimensionless (−0.068).
    pub m_vwy: f64,
    /// Stern-plane moment M_ds (M_δs), dimensionless (−0.041).
    pub m_ds: f64,
    /// Bow-plane moment M_db (M_δb/2, per plane), dimensionless (0.0035).
    pub m_db: f64,
    /// Cross term M_ωxωz (M_pr), dimensionless (0.005).
    pub m_wxwz: f64,
    /// Vertical position z_CB of the centre of buoyancy in the body frame, m (0; < 0 is above the CG and restoring).
    pub z_cb: f64,
    /// Yaw damping N_ωz (N_r), dimensionless (−0.016).
    pub n_wz: f64,
    /// Cross term N_ωxωy (N_pq), dimensionless (−0.021).
    pub n_wxwy: f64,
    /// Added yaw inertia N_ω̇z (N_ṙ), dimensionless (−0.0034).
    pub n_wz_dot: f64,
    /// Rudder moment N_dr (the text's N_dωz, Healey's N_δr), dimensionless (−0.013).
    pub n_dr: f64,
    /// Largest thrust T, N (the text gives none: 40 kN).
    pub thrust_max: f64,
    /// Smallest thrust T (astern), N (−40 kN; 0 for a propeller that cannot reverse).
    pub thrust_min: f64,
    /// Largest deflection of the rudder, stern and bow planes, rad (20°).
    pub fin_max: f64,
}

impl Default for NpsAuvParams {
    /// Section 6.4.3's values; drag sign and limits as the module docs explain.
    fn default() -> Self {
        NpsAuvParams {
            mass: 5454.54,
            ix: 2038.0,
            iy: 13587.0,
            iz: 13587.0,
            buoyancy: 53.4e3,
            rho: 1000.0,
            length: 5.3,
            x_vdot: -0.0076,
            x_vv: -0.053,
            k_wx: -0.011,
            k_wx_dot: -0.001,
            k_wywz: 0.017,
            m_wy_dot: -0.017,
            m_vwy: -0.068,
            m_ds: -0.041,
            m_db: 0.0035,
            m_wxwz: 0.005,
            z_cb: 0.0,
            n_wz: -0.016,
            n_wxwy: -0.021,
            n_wz_dot: -0.0034,
            n_dr: -0.013,
            thrust_max: 40e3,
            thrust_min: -40e3,
            fin_max: 20f64.to_radians(),
        }
    }
}

impl Tunable for NpsAuvParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        let coef = |name: &'static str, help: &'static str| ParamMeta::new(name, "", -1.0, 1.0, help);
        let neg = |name: &'static str, help: &'static str| ParamMeta::new(name, "", -1.0, 0.0, help);
        v.real(ParamMeta::positive("mass", "kg", 0.0, 1e7, "mass m of (6.4.6)"), &mut self.mass);
        v.real(ParamMeta::positive("ix", "N m s²", 0.0, 1e8, "roll inertia I_x"), &mut self.ix);
        v.real(ParamMeta::positive("iy", "N m s²", 0.0, 1e8, "pitch inertia I_y"), &mut self.iy);
        v.real(ParamMeta::positive("iz", "N m s²", 0.0, 1e8, "yaw inertia I_z"), &mut self.iz);
        v.real(ParamMeta::new("buoyancy", "N", 0.0, 1e8, "buoyancy B (acts through z_CB)"), &mut self.buoyancy);
        v.real(ParamMeta::positive("rho", "kg/m³", 0.0, 1e4, "water density ρ"), &mut self.rho);
        v.real(ParamMeta::positive("length", "m", 0.0, 100.0, "length L; r_i = ρ/2 L^i"), &mut self.length);
        v.real(neg("x_vdot", "added mass X_v̇ (≤ 0)"), &mut self.x_vdot);
        v.real(neg("x_vv", "surge drag X_vv in r2 X_vv u|u| (≤ 0: a drag)"), &mut self.x_vv);
        v.real(neg("k_wx", "roll damping K_ωx (≤ 0)"), &mut self.k_wx);
        v.real(neg("k_wx_dot", "added roll inertia K_ω̇x (≤ 0)"), &mut self.k_wx_dot);
        v.real(coef("k_wywz", "cross term K_ωyωz"), &mut self.k_wywz);
        v.real(neg("m_wy_dot", "added pitch inertia M_ω̇y (≤ 0)"), &mut self.m_wy_dot);
        v.real(neg("m_vwy", "pitch damping M_vωy (≤ 0)"), &mut self.m_vwy);
        v.real(coef("m_ds", "stern-plane moment M_ds"), &mut self.m_ds);
        v.real(coef("m_db", "bow-plane moment M_db (per plane)"), &mut self.m_db);
        v.real(coef("m_wxwz", "cross term M_ωxωz"), &mut self.m_wxwz);
        v.real(
            ParamMeta::new("z_cb", "m", -10.0, 10.0, "z of the centre of buoyancy (< 0: above the CG)"),
            &mut self.z_cb,
        );
        v.real(neg("n_wz", "yaw damping N_ωz (≤ 0)"), &mut self.n_wz);
        v.real(coef("n_wxwy", "cross term N_ωxωy"), &mut self.n_wxwy);
        v.real(neg("n_wz_dot", "added yaw inertia N_ω̇z (≤ 0)"), &mut self.n_wz_dot);
        v.real(coef("n_dr", "rudder moment N_dr"), &mut self.n_dr);
        v.real(ParamMeta::positive("thrust_max", "N", 0.0, 1e7, "largest thrust T"), &mut self.thrust_max);
        v.real(ParamMeta::new("thrust_min", "N", -1e7, 0.0, "smallest thrust T (astern)"), &mut self.thrust_min);
        v.real(
            ParamMeta::positive("fin_max", "rad", 0.0, std::f64::consts::FRAC_PI_2, "rudder and plane limit"),
            &mut self.fin_max,
        );
    }
}

impl NpsAuvParams {
    /// Checks every field against its range, and that the planes and the rudder act at all.
    pub fn validate(&self) -> Result<(), SimError> {
        let mut copy = *self;
        if let Some((name, expected, got)) = check_ranges(&mut copy).into_iter().next() {
            return Err(SimError::invalid(&name, &expected, got));
        }
        if self.m_ds - 2.0 * self.m_db == 0.0 {
            return Err(SimError::invalid(
                "m_ds",
                "M_ds − 2 M_db ≠ 0 (with δb = −δs the planes must produce a pitch moment)",
                format!("M_ds = {}, M_db = {}", self.m_ds, self.m_db),
            ));
        }
        if self.n_dr == 0.0 {
            return Err(SimError::invalid("n_dr", "N_dr ≠ 0 (the rudder must produce a yaw moment)", 0.0));
        }
        Ok(())
    }
}

/// The four inputs of section 6.4.2: thrust and the three control surfaces.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Actuators {
    /// Surge thrust T, N.
    pub thrust: f64,
    /// Rudder δr, rad.
    pub rudder: f64,
    /// Stern planes δs, rad.
    pub stern: f64,
    /// Bow planes δb, rad (the controller sets δb = −δs, section 6.4.2).
    pub bow: f64,
}

/// Which inputs were at their limits (per sample).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Saturation {
    /// The commanded thrust reached `thrust_min` or `thrust_max`.
    pub thrust: bool,
    /// The commanded rudder reached ±`fin_max`.
    pub rudder: bool,
    /// The commanded stern planes reached ±`fin_max`.
    pub stern: bool,
    /// The commanded bow planes reached ±`fin_max`.
    pub bow: bool,
}

impl Saturation {
    /// True when any input is at its limit.
    pub fn any(&self) -> bool {
        self.thrust || self.rudder || self.stern || self.bow
    }
}

/// The NPS AUV II: parameters and the constants of (6.4.6) derived from them once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NpsAuv {
    params: NpsAuvParams,
    /// `r_i = ρ/2 Lⁱ`, index i = 0..5 (r_0 unused).
    r: [f64; 6],
    /// `m − r3 X_v̇`, `I_x − r5 K_ω̇x`, `I_y − r5 M_ω̇y`, `I_z − r5 N_ω̇z`: the left-hand sides of (6.4.6).
    inertia: [f64; 4],
    /// (6.4.6) divided through by its left-hand side, term by term.
    c: Coefficients,
}

/// The right-hand side coefficients of (6.4.6), each divided by its row's effective inertia.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Coefficients {
    u_drag: f64,
    u_thrust: f64,
    p_qr: f64,
    p_up: f64,
    p_restore: f64,
    q_pr: f64,
    q_uq: f64,
    q_stern: f64,
    q_bow: f64,
    q_restore: f64,
    r_pq: f64,
    r_ur: f64,
    r_rudder: f64,
}

impl NpsAuv {
    /// The vehicle with validated parameters; errors name the offending field.
    pub fn new(params: NpsAuvParams) -> Result<NpsAuv, SimError> {
        params.validate()?;
        let p = &params;
        let mut r = [0.0; 6];
        for (i, ri) in r.iter_mut().enumerate().skip(1) {
            *ri = 0.5 * p.rho * p.length.powi(i as i32); // r_i = ρ/2 L^i (section 6.4.2)
        }
        // Left-hand sides of (6.4.6).
        let inertia =
            [p.mass - r[3] * p.x_vdot, p.ix - r[5] * p.k_wx_dot, p.iy - r[5] * p.m_wy_dot, p.iz - r[5] * p.n_wz_dot];
        let [mu, mp, mq, mr] = inertia;
        let b = p.z_cb * p.buoyancy;
        let c = Coefficients {
            u_drag: r[2] * p.x_vv / mu,
            u_thrust: 1.0 / mu,
            p_qr: r[5] * p.k_wywz / mp,
            p_up: r[4] * p.k_wx / mp,
            p_restore: b / mp,
            q_pr: (r[5] * p.m_wxwz + p.iz - p.ix) / mq,
            q_uq: r[4] * p.m_vwy / mq,
            q_stern: r[3] * p.m_ds / mq,
            q_bow: 2.0 * r[3] * p.m_db / mq,
            q_restore: b / mq,
            r_pq: (r[5] * p.n_wxwy + p.ix - p.iy) / mr,
            r_ur: r[4] * p.n_wz / mr,
            r_rudder: r[3] * p.n_dr / mr,
        };
        Ok(NpsAuv { params, r, inertia, c })
    }

    /// The parameters.
    pub fn params(&self) -> &NpsAuvParams {
        &self.params
    }

    /// `r_i = ρ/2 Lⁱ` for i = 1..5 (section 6.4.2); `r(0)` is 0.
    pub fn r(&self, i: usize) -> f64 {
        self.r.get(i).copied().unwrap_or(0.0)
    }

    /// The effective inertias `(m − r3 X_v̇, I_x − r5 K_ω̇x, I_y − r5 M_ω̇y, I_z − r5 N_ω̇z)` of (6.4.6).
    pub fn effective_inertia(&self) -> [f64; 4] {
        self.inertia
    }

    /// A state at `pose = (x, y, z, φ, θ, ψ)` moving straight ahead at surge speed `u`.
    pub fn state(pose: [f64; 6], u: f64) -> AuvState {
        let mut s = [0.0; STATE_DIM];
        s[..6].copy_from_slice(&pose);
        s[U] = u;
        s
    }

    /// The sines and cosines of `s`'s Euler angles (three library calls).
    #[inline]
    pub fn attitude(s: &AuvState) -> Attitude {
        Attitude::of_angles(s[PHI], s[THETA], s[PSI])
    }

    /// Checks that `s` is finite, off the pitch singularity and has no sway/heave; names the field.
    pub fn check_state(s: &AuvState) -> Result<(), SimError> {
        if let Some(i) = s.iter().position(|x| !x.is_finite()) {
            return Err(SimError::invalid(&format!("state.{}", STATE_NAMES[i]), "a finite number", s[i]));
        }
        check_pitch(s[THETA])?;
        for i in [V, W] {
            if s[i] != 0.0 {
                return Err(SimError::invalid(
                    &format!("state.{}", STATE_NAMES[i]),
                    "0 ((6.4.6) neglects sway and heave: the vehicle is nonholonomic)",
                    s[i],
                ));
            }
        }
        Ok(())
    }

    /// Clamps a command to the actuator limits; which inputs were at a limit.
    ///
    /// A non-finite command is passed through (the caller reports it).
    pub fn saturate(&self, cmd: &Actuators) -> (Actuators, Saturation) {
        let p = &self.params;
        let fin = |x: f64| x.clamp(-p.fin_max, p.fin_max);
        let at_fin = |x: f64| x.abs() >= p.fin_max;
        (
            Actuators {
                thrust: cmd.thrust.clamp(p.thrust_min, p.thrust_max),
                rudder: fin(cmd.rudder),
                stern: fin(cmd.stern),
                bow: fin(cmd.bow),
            },
            Saturation {
                thrust: cmd.thrust >= p.thrust_max || cmd.thrust <= p.thrust_min,
                rudder: at_fin(cmd.rudder),
                stern: at_fin(cmd.stern),
                bow: at_fin(cmd.bow),
            },
        )
    }

    /// `ṡ` of (6.1.1)–(6.1.2) and (6.4.6) for inputs `a` (taken as given: saturate first), as the
    /// text prints them: library sines and cosines, the rotation `R(θ̄)` of section 6.4.1, each row
    /// of (6.4.6) divided by its left-hand side where it is used.
    ///
    /// The plain reference of [`NpsAuv::rhs`], which divides through once, at construction, and
    /// shares the trigonometry among the rows; the two agree to rounding (tested). Near
    /// `θ = ±π/2` the `1/cos θ` of (6.1.2) uses `max(cos θ, sin PITCH_GUARD)`, as there.
    pub fn rhs_as_printed(&self, s: &AuvState, a: &Actuators) -> AuvState {
        let p = &self.params;
        let r = |i: usize| self.r[i];
        let [mu, mp, mq, mr] = self.inertia;
        let (phi, theta, psi) = (s[PHI], s[THETA], s[PSI]);
        let nu = [s[U], s[V], s[W]];
        let (u, wx, wy, wz) = (s[U], s[P], s[Q], s[R]);
        // ṗ = R(θ̄) ν, section 6.4.1.
        let rot = [
            [
                psi.cos() * theta.cos(),
                psi.cos() * theta.sin() * phi.sin() - psi.sin() * phi.cos(),
                psi.cos() * theta.sin() * phi.cos() + psi.sin() * phi.sin(),
            ],
            [
                psi.sin() * theta.cos(),
                psi.sin() * theta.sin() * phi.sin() + psi.cos() * phi.cos(),
                psi.sin() * theta.sin() * phi.cos() - psi.cos() * phi.sin(),
            ],
            [-theta.sin(), theta.cos() * phi.sin(), theta.cos() * phi.cos()],
        ];
        let pos: [f64; 3] = std::array::from_fn(|i| rot[i][0] * nu[0] + rot[i][1] * nu[1] + rot[i][2] * nu[2]);
        // (6.1.2).
        let sec = 1.0 / theta.cos().max(PITCH_GUARD.sin());
        let phid = wx + phi.sin() * theta.sin() * sec * wy + phi.cos() * theta.sin() * sec * wz;
        let thetad = phi.cos() * wy - phi.sin() * wz;
        let psid = (phi.sin() * wy + phi.cos() * wz) * sec;
        // (6.4.6) (the surge drag as r2 X_vv u|u|, see the module docs).
        let b = p.z_cb * p.buoyancy;
        let ud = (r(2) * p.x_vv * u * u.abs() + a.thrust) / mu;
        let pd = (r(5) * p.k_wywz * wy * wz + r(4) * p.k_wx * u * wx + b * theta.cos() * phi.sin()) / mp;
        let qd = ((r(5) * p.m_wxwz + p.iz - p.ix) * wx * wz
            + r(4) * p.m_vwy * u * wy
            + r(3) * u * u * (p.m_ds * a.stern + 2.0 * p.m_db * a.bow)
            + b * theta.sin())
            / mq;
        let rd =
            ((r(5) * p.n_wxwy + p.ix - p.iy) * wx * wy + r(4) * p.n_wz * u * wz + r(3) * u * u * p.n_dr * a.rudder)
                / mr;
        [pos[0], pos[1], pos[2], phid, thetad, psid, ud, 0.0, 0.0, pd, qd, rd]
    }

    /// `ṡ` of (6.1.1)–(6.1.2) and (6.4.6) for inputs `a` (taken as given: saturate first), on the
    /// coefficients divided through at construction ([`NpsAuv::rhs_as_printed`] is the plain
    /// form).
    ///
    /// Allocation-free. Near `θ = ±π/2` the `1/cos θ` of (6.1.2) uses `max(cos θ, sin PITCH_GUARD)`
    /// so that the value stays finite; [`NpsAuv::check_state`] reports the singularity.
    #[inline]
    pub fn rhs(&self, s: &AuvState, a: &Actuators) -> AuvState {
        self.rhs_with_attitude(s, &NpsAuv::attitude(s), a)
    }

    /// [`NpsAuv::rhs`] with the sines and cosines of the state's angles given (`att`).
    #[inline]
    pub fn rhs_with_attitude(&self, s: &AuvState, att: &Attitude, a: &Actuators) -> AuvState {
        let c = &self.c;
        let [sf, cf] = att.phi;
        let [st, ct] = att.theta;
        let [sp, cp] = att.psi;
        let ct_safe = ct.max(PITCH_GUARD.sin());
        let (u, v, w) = (s[U], s[V], s[W]);
        let (p, q, r) = (s[P], s[Q], s[R]);
        // ṗ = R(θ̄) ν with the rotation of section 6.4.1; with v = w = 0 this is (6.1.1) as printed.
        let sfst = sf * st;
        let cfst = cf * st;
        let xd = cp * ct * u + (cp * sfst - sp * cf) * v + (cp * cfst + sp * sf) * w;
        let yd = sp * ct * u + (sp * sfst + cp * cf) * v + (sp * cfst - cp * sf) * w;
        let zd = -st * u + ct * sf * v + ct * cf * w;
        // (6.1.2).
        let tt = st / ct_safe;
        let phid = p + sf * tt * q + cf * tt * r;
        let thetad = cf * q - sf * r;
        let psid = (sf * q + cf * r) / ct_safe;
        // (6.4.6), each row divided by its left-hand side (drag as u|u|, see the module docs).
        let ud = c.u_drag * u * u.abs() + c.u_thrust * a.thrust;
        let pd = c.p_qr * q * r + c.p_up * u * p + c.p_restore * ct * sf;
        let u2 = u * u;
        let qd = c.q_pr * p * r + c.q_uq * u * q + u2 * (c.q_stern * a.stern + c.q_bow * a.bow) + c.q_restore * st;
        let rd = c.r_pq * p * q + c.r_ur * u * r + u2 * c.r_rudder * a.rudder;
        [xd, yd, zd, phid, thetad, psid, ud, 0.0, 0.0, pd, qd, rd]
    }

    /// One classical RK4 step of [`NpsAuv::rhs`] over `dt` with the inputs held, in place (the
    /// stages' sines and cosines by [`RotatedTrig`]).
    #[inline]
    pub fn step(&self, s: &mut AuvState, a: &Actuators, dt: f64) {
        let att = NpsAuv::attitude(s);
        self.step_with_attitude(s, &att, a, dt);
    }

    /// [`NpsAuv::step`] with the sines and cosines of the state's angles given (`att`: a
    /// controller that needed them at the same state shares them).
    #[inline]
    pub fn step_with_attitude(&self, s: &mut AuvState, att: &Attitude, a: &Actuators, dt: f64) {
        self.rk4_step::<RotatedTrig>(s, att, a, dt);
    }

    /// One classical RK4 step of [`NpsAuv::rhs`] from `s` (whose attitude is `att`) over `dt` with
    /// the inputs held, in place. The stages' angles move by `h φ̇, h θ̇, h ψ̇`; `T` finds their
    /// sines and cosines: [`LibraryTrig`] (the plain reference: library calls at every stage) or
    /// [`RotatedTrig`] (the speed path every scene uses; the two agree to rounding, tested).
    ///
    /// [`LibraryTrig`]: crate::sim::model::auv_kinematics::LibraryTrig
    #[inline]
    pub fn rk4_step<T: StageTrig>(&self, s: &mut AuvState, att: &Attitude, a: &Actuators, dt: f64) {
        let angles = [s[PHI], s[THETA], s[PSI]];
        let turns = |h: f64, k: &AuvState| [h * k[PHI], h * k[THETA], h * k[PSI]];
        let k1 = self.rhs_with_attitude(s, att, a);
        let k2 = self.rhs_with_attitude(&axpy(s, 0.5 * dt, &k1), &T::stage(att, angles, turns(0.5 * dt, &k1)), a);
        let k3 = self.rhs_with_attitude(&axpy(s, 0.5 * dt, &k2), &T::stage(att, angles, turns(0.5 * dt, &k2)), a);
        let k4 = self.rhs_with_attitude(&axpy(s, dt, &k3), &T::stage(att, angles, turns(dt, &k3)), a);
        for i in 0..STATE_DIM {
            s[i] += dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
    }

    /// [`NpsAuv::step_with_attitude`] in a current (issue 18): the state's surge speed is the speed
    /// through the water and each RK4 stage's position rate gains the current at the stage's
    /// position, `η̇ = J(η) ν_r + V_c` (Fossen's relative-velocity form; `current` maps a position
    /// (m, z down) to the water's velocity there, m/s). With a zero current it is the step
    /// without, to rounding.
    pub fn step_in_current(
        &self,
        s: &mut AuvState,
        att: &Attitude,
        a: &Actuators,
        dt: f64,
        current: impl Fn([f64; 3]) -> [f64; 3],
    ) {
        let with_current = |x: &AuvState, mut k: AuvState| {
            let c = current([x[X], x[Y], x[Z]]);
            k[X] += c[0];
            k[Y] += c[1];
            k[Z] += c[2];
            k
        };
        let angles = [s[PHI], s[THETA], s[PSI]];
        let turns = |h: f64, k: &AuvState| [h * k[PHI], h * k[THETA], h * k[PSI]];
        let stage = |x: &AuvState, t: &Attitude| with_current(x, self.rhs_with_attitude(x, t, a));
        let k1 = stage(s, att);
        let x2 = axpy(s, 0.5 * dt, &k1);
        let k2 = stage(&x2, &RotatedTrig::stage(att, angles, turns(0.5 * dt, &k1)));
        let x3 = axpy(s, 0.5 * dt, &k2);
        let k3 = stage(&x3, &RotatedTrig::stage(att, angles, turns(0.5 * dt, &k2)));
        let x4 = axpy(s, dt, &k3);
        let k4 = stage(&x4, &RotatedTrig::stage(att, angles, turns(dt, &k3)));
        for i in 0..STATE_DIM {
            s[i] += dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
    }

    /// Kinetic energy with added mass, `½ (m − r3 X_v̇) u² + ½ Σ I′ ω²`, J (an energy-like check of (6.4.6)).
    pub fn kinetic_energy(&self, s: &AuvState) -> f64 {
        let [mu, mp, mq, mr] = self.inertia;
        0.5 * (mu * s[U] * s[U] + mp * s[P] * s[P] + mq * s[Q] * s[Q] + mr * s[R] * s[R])
    }

    /// Potential of the restoring moments of (6.4.6), `z_CB B cos θ cos φ`, J (0 with the text's z_CB = 0).
    pub fn restoring_potential(&self, s: &AuvState) -> f64 {
        self.params.z_cb * self.params.buoyancy * s[THETA].cos() * s[PHI].cos()
    }
}

#[inline]
fn axpy(x: &AuvState, a: f64, y: &AuvState) -> AuvState {
    let mut out = *x;
    for i in 0..STATE_DIM {
        out[i] += a * y[i];
    }
    out
}

#[cfg(test)]
mod tests;
