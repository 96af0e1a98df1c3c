//! The actuators that realise the law's torques: the partial linearisation (6.4.7) inverted
//! exactly ([`actuators_for_torques`], module docs of `auv_tracking`), and the inputs that keep the
//! vehicle exactly on a reference ([`feedforward`]).

use super::law::{backstepping_torques, kinematic_control};
use super::params::TrackingParams;
use super::reference::ReferenceSample;
use crate::sim::model::auv_kinematics::Attitude;
use crate::sim::model::nps_auv::{Actuators, AuvState, NpsAuv, P, Q, R, U};
use crate::sim::SimError;

/// The actuators that realise the torques `tau = (τ_v, τ_y, τ_z)` at state `s`: the partial
/// linearisation (6.4.7) inverted exactly (module docs), `δb = −δs`, `v²` floored at `speed_floor²`.
pub fn actuators_for_torques(auv: &NpsAuv, speed_floor: f64, s: &AuvState, tau: [f64; 3]) -> Actuators {
    actuators_for_torques_with_attitude(auv, speed_floor, s, tau, &NpsAuv::attitude(s))
}

/// [`actuators_for_torques`] with the sines and cosines of `s`'s angles given (`att`; (6.4.7) uses
/// `sin θ`).
pub(super) fn actuators_for_torques_with_attitude(
    auv: &NpsAuv,
    speed_floor: f64,
    s: &AuvState,
    tau: [f64; 3],
    att: &Attitude,
) -> Actuators {
    let pr = auv.params();
    let [mu, _, mq, mr] = auv.effective_inertia();
    let (r2, r3, r4, r5) = (auv.r(2), auv.r(3), auv.r(4), auv.r(5));
    let (u, p, q, r) = (s[U], s[P], s[Q], s[R]);
    let u2 = (u * u).max(speed_floor * speed_floor);
    let thrust = -r2 * pr.x_vv * u * u.abs() + mu * tau[0];
    let stern = (mq * tau[1]
        - (r5 * pr.m_wxwz + pr.iz - pr.ix) * p * r
        - r4 * pr.m_vwy * u * q
        - pr.z_cb * pr.buoyancy * att.theta[0])
        / (r3 * u2 * (pr.m_ds - 2.0 * pr.m_db));
    let rudder = (mr * tau[2] - (r5 * pr.n_wxwy + pr.ix - pr.iy) * p * q - r4 * pr.n_wz * u * r) / (r3 * u2 * pr.n_dr);
    Actuators { thrust, rudder, stern, bow: -stern }
}

/// The inputs that keep the vehicle exactly on the reference: (6.4.5), (6.4.8) and (6.4.7) at the
/// reference's own state (zero errors), before the limits. Where they exceed the limits, the
/// reference cannot be followed exactly.
pub fn feedforward(auv: &NpsAuv, params: &TrackingParams, r: &ReferenceSample) -> Result<Actuators, SimError> {
    let q = [r.position[0], r.position[1], r.position[2], r.angles[0], r.angles[1], r.angles[2]];
    let mut s = NpsAuv::state(q, r.speed);
    s[P..=R].copy_from_slice(&r.body_rates);
    let kc = kinematic_control(params, &q, r.speed, r.body_rates, r)?;
    Ok(actuators_for_torques(auv, params.speed_floor, &s, backstepping_torques(auv, params, &s, &kc)))
}
