//! Section 6.4: torque-level tracking of the planned 3D trajectories by the NPS AUV II.
//!
//! # The two steps
//!
//! 1. The kinematic law (6.4.5) on the error model (6.4.4) gives the speed `u1 = v_d` and body
//!    rates `u2 = ω̄_d` that would drive the kinematic errors to zero (`x̄_e = Rᵀ(θ̄)(x̄_d − x̄)`,
//!    `θ̄_e = θ̄_d − θ̄`, Lyapunov function `V = ½|x̄_e|² + k̄ᵀ f(θ̄_e)`).
//! 2. The backstepping law (6.4.8) makes the dynamic model track them: `τ_v = v̇_d − h1 v_e + τ′_v`,
//!    `τ_y = ω̇ʸ_d − h2 ωʸ_e + τ′_y`, `τ_z = ω̇ᶻ_d − h3 ωᶻ_e + τ′_z` with the supplemental terms of
//!    section 6.4.2, mapped to `T, δs = −δb, δr` through the partial linearisation (6.4.7).
//!
//! `v̇_d, ω̄̇_d` are the time derivatives of (6.4.5) along the motion. They are computed exactly by
//! forward-mode differentiation ([`Dual`] numbers): every quantity of (6.4.5) carries its
//! time derivative, seeded with the vehicle's kinematic rates (6.1.1)–(6.1.2) and the reference's
//! rates ([`ReferenceSample`]).
//!
//! # Readings
//!
//! - **Pitch sign.** The vehicle is simulated in the convention of (6.1.1) as printed (θ > 0 nose
//!   up, `ż = −v sin θ`; see [`crate::sim::model::nps_auv`]), in which `R(θ̄)` and the proof of
//!   (6.4.5) are written. A [`Plan`] of section 6.2 is followed as a *path*: its position and
//!   derivatives are used as they are, and the reference attitude is rebuilt from them in the
//!   vehicle's convention, `ψ_d = atan2(ẏ, ẋ)`, `θ_d = atan2(−ż, √(ẋ² + ẏ²))` (= `−σ θ_plan`, the
//!   plan's (6.2.8) with its [`PitchSign`] undone), `φ_d` = the plan's roll (6.2.6). So the
//!   reference is the plan's pose with θ negated for [`PitchSign::NoseDown`] and unchanged for
//!   [`PitchSign::NoseUp`] (tested). [`plan_pitch`] converts a recorded θ back to the plan's sign.
//! - **(6.4.3) and `u2`.** With a feasible reference `S2(θ̄_d) u2d = θ̄̇_d`, so (6.4.5) is
//!   `u2 = S2⁻¹(θ̄)(θ̄̇_d + q + p)` exactly; `S2⁻¹` has no singularity (it is the matrix of
//!   [`crate::sim::plan::auv_poly::Plan::controls`]), only `S2` does.
//! - **(6.4.7) as printed is garbled**: δs appears on both sides and the factor `1/(r3 v²)(M_ds − 2M_db)`
//!   multiplies instead of dividing. We use the exact inverse of (6.4.6) with `δb = −δs`:
//!   `δs = [I′_y τ_y − (r5 M_ωxωz + I_z − I_x) ωx ωz − r4 M_vωy v ωy − z_CB B sin θ] / (r3 v² (M_ds − 2 M_db))`,
//!   `δr = [I′_z τ_z − (r5 N_ωxωy + I_x − I_y) ωx ωy − r4 N_ωz v ωz] / (r3 v² N_dr)`,
//!   `T = −r2 X_vv v|v| + (m − r3 X_v̇) τ_v`.
//! - **Low speed.** The planes and the rudder act through `v²`, so (6.4.7) divides by `v²`. Below
//!   [`TrackingParams::speed_floor`] the division uses the floor instead: the surfaces are commanded
//!   as if the vehicle moved at the floor speed (then clipped at their limits); at rest they do
//!   nothing, as in the model.
//! - **γ** is not given in section 6.4.3 ("chosen appropriately"); the default is 0.5 (see
//!   [`TrackingParams`]). The other gains are the text's, `k1 = k2 = k3 = 1`, `h1 = h2 = h3 = 5`.
//! - **The weight of the position error.** `V = ½|x̄_e|² + k̄ᵀf(θ̄_e)` adds m² to a pure number, so
//!   it carries an implicit weight of 1 m⁻². We make it `1/ℓ²` ([`TrackingParams::position_scale`])
//!   and let the position pull saturate at a radius L ([`TrackingParams::position_saturation`],
//!   a Huber-shaped V); both leave the proof of (6.4.5) and (6.4.8) intact (x̄_e enters only as
//!   `∂V/∂x̄_e`). [`TrackingParams::printed`] is the text's law (ℓ = 1 m, L = ∞): it tracks from
//!   1 cm but, under ±20° planes, swings into a growing bang-bang oscillation from 10 cm and pitches
//!   the 6.4.3 vehicle through θ = −π/2 (tested); the defaults ℓ = 7 m, L = 10 m track the scene.
//! - **One attitude per step.** [`Tracker::step`] evaluates the sines and cosines of the state's
//!   angles once ([`Attitude`]) and hands them to (6.4.5), (6.4.8), (6.4.7) and the RK4 step of
//!   the vehicle; [`kinematic_control`], [`backstepping_torques`] and [`actuators_for_torques`],
//!   the plain forms a reader should start from, compute their own and give the same bits
//!   (tested).
//! - **Sampling.** The controller is evaluated once per step and its (saturated) output held over
//!   the RK4 step, as a digital controller at `1/dt` would.
//! - **Roll** is not actuated ((6.4.6) has no roll input); its error is only bounded ((6.4.9)).
//!
//! # Where things are
//!
//! `params` ([`TrackingParams`]), `reference` (what is tracked), `law` ((6.4.5) and (6.4.8)),
//! `actuators` ((6.4.7) inverted), `feasibility` (the planner's judge of a plan against the
//! limits, issue 18), `tracker` ([`Tracker`], [`simulate_tracking`]).
//!
//! [`Attitude`]: crate::sim::model::auv_kinematics::Attitude
//! [`Dual`]: crate::sim::math::dual::Dual
//! [`Plan`]: crate::sim::plan::auv_poly::Plan
//! [`PitchSign`]: crate::sim::model::auv_kinematics::PitchSign
//! [`PitchSign::NoseDown`]: crate::sim::model::auv_kinematics::PitchSign::NoseDown
//! [`PitchSign::NoseUp`]: crate::sim::model::auv_kinematics::PitchSign::NoseUp
//! [`plan_pitch`]: crate::sim::model::auv_kinematics::plan_pitch

mod actuators;
mod feasibility;
mod law;
mod params;
mod reference;
mod tracker;

#[cfg(test)]
mod tests;

pub use actuators::{actuators_for_torques, feedforward};
pub use feasibility::{ActuatorCheck, FeasibilityParams};
pub use law::{backstepping_torques, kinematic_control, KinematicCommand};
pub use params::TrackingParams;
pub use reference::{reference_from_path, AuvReference, ReferenceSample, Schedule};
pub use tracker::{
    scene_6_4_3, simulate_tracking, Tracker, TrackerWorld, TrackingRun, TrackingSample, TrackingSummary,
};
