//! The mission loop ([`run_mission_with`]): sense every `T_s`, replan only when a newly sensed
//! obstacle makes the current plan collide (Remark 6.3.1), step the follower, record.

use super::definition::AuvMission;
use super::follower::{Follower, KinematicFollower};
use super::params::AuvMissionParams;
use super::record::{metrics, MissionEvent, MissionPath, MissionResult, PlanRecord, SensedRecord};
use crate::sim::control::auv_tracking::ActuatorCheck;
use crate::sim::plan::auv_poly::{plan_within, Boundary, Collision, Plan, PlanCheck};
use crate::sim::world::ObstacleId;
use crate::sim::SimError;

/// Runs `mission` with the kinematic follower.
pub fn run_mission(mission: &AuvMission, params: &AuvMissionParams) -> Result<MissionResult, SimError> {
    run_mission_with(mission, params, &mut KinematicFollower::default())
}

/// Runs `mission` with `follower` (module docs).
pub fn run_mission_with(
    mission: &AuvMission,
    params: &AuvMissionParams,
    follower: &mut dyn Follower,
) -> Result<MissionResult, SimError> {
    params.validate()?;
    mission.validate()?;
    let t0 = mission.start.t;
    let check = follower.plan_check().filter(|c| c.settings().enabled).cloned();
    let judge = check.as_ref().map(|c| c as &dyn PlanCheck);
    let all = mission.obstacles();
    let p0 = mission.start.pose.position();
    let mut sensed: Vec<SensedRecord> = Vec::new();
    for &id in &all {
        let a_priori = mission.a_priori.contains(&id);
        if a_priori || mission.sensing_distance(id, p0, t0, params.sensing) <= params.sensing_range {
            sensed.push(SensedRecord { obstacle: id, t: t0, a_priori, forced_replan: None });
        }
    }
    let known: Vec<ObstacleId> = sensed.iter().map(|s| s.obstacle).collect();
    let (first, duration) = first_plan(mission, params, &known, check.as_ref())?;
    let tf = t0 + duration;
    let goal = Boundary { t: tf, ..mission.goal };
    let steps_per_sample = (params.sample_period / params.dt).round() as usize;
    let total_steps = (duration / params.dt).round() as usize;
    let dt = duration / total_steps as f64;
    let mut events = Vec::new();
    if let Some(f) = first.feasibility.filter(|f| !f.feasible()) {
        events.push(MissionEvent { t: t0, what: format!("the first plan is beyond the actuator limits: {f}") });
    }
    let mut plans = vec![PlanRecord {
        t: t0,
        b4: first.b4,
        c4: first.c4,
        kind: first.kind,
        reason: format!("first plan among {} known obstacle(s): {}", known.len(), first.reason),
        trigger: None,
        plan: first,
    }];
    let mut state = follower.reset(&mission.start)?;
    let mut path = MissionPath::default();
    let mut current = 0usize;
    for k in 0..=total_steps {
        let t = t0 + k as f64 * dt;
        if k > 0 && k < total_steps && k % steps_per_sample == 0 {
            // Section 6.2.2 / Remark 6.3.1: new obstacles, and a replan only if one forces it.
            let p = state.pose.position();
            let new: Vec<ObstacleId> = all
                .iter()
                .copied()
                .filter(|id| !sensed.iter().any(|s| s.obstacle == *id))
                .filter(|&id| mission.sensing_distance(id, p, t, params.sensing) <= params.sensing_range)
                .collect();
            let mut trigger = None;
            for &id in &new {
                sensed.push(SensedRecord { obstacle: id, t, a_priori: false, forced_replan: None });
                if trigger.is_none() {
                    let w = mission.known_world(&[id]);
                    if let Some(c) = plans[current].plan.collision(&w, params.plan.margin, t) {
                        trigger = Some((id, c));
                    }
                }
            }
            if let Some((id, c)) = trigger {
                let known: Vec<ObstacleId> = sensed.iter().map(|s| s.obstacle).collect();
                let here = Boundary { t, pose: state.pose, speed: state.speed };
                match plan_within(&here, &goal, &mission.known_world(&known), &params.plan, judge) {
                    Ok(p) => {
                        if let Some(f) = p.feasibility.filter(|f| !f.feasible()) {
                            events.push(MissionEvent {
                                t,
                                what: format!("the replan is beyond the actuator limits: {f}"),
                            });
                        }
                        let why = format!(
                            "{id} sensed at t = {t:.2} s: the current plan collides with it ({}); {}",
                            CollisionTime(c),
                            p.reason
                        );
                        if let Some(s) = sensed.iter_mut().find(|s| s.obstacle == id) {
                            s.forced_replan = Some(t);
                        }
                        plans.push(PlanRecord {
                            t,
                            b4: p.b4,
                            c4: p.c4,
                            kind: p.kind,
                            reason: why,
                            trigger: Some(id),
                            plan: p,
                        });
                        current = plans.len() - 1;
                    }
                    Err(e) => events.push(MissionEvent {
                        t,
                        what: format!("{id} forces a replan but it failed ({e}); keeping the current plan"),
                    }),
                }
            }
        }
        let reference = plans[current].plan.controls(t)?;
        path.push(t, state.pose, reference, current);
        if k < total_steps {
            state = follower.step(&plans[current].plan, t, dt)?;
        }
    }
    let metrics = metrics(&mission.world, &path, &goal);
    Ok(MissionResult { plans, sensed, events, path, metrics, duration })
}

/// The first plan among the `known` obstacles and its operation time: the scene's T, or with a
/// judge that allows longer ones ([`FeasibilityParams::max_duration`]) the first T in steps of
/// [`FeasibilityParams::duration_step`] with a feasible plan (else the scene's T and its plan).
///
/// [`FeasibilityParams::max_duration`]: crate::sim::control::auv_tracking::FeasibilityParams::max_duration
/// [`FeasibilityParams::duration_step`]: crate::sim::control::auv_tracking::FeasibilityParams::duration_step
fn first_plan(
    mission: &AuvMission,
    params: &AuvMissionParams,
    known: &[ObstacleId],
    check: Option<&ActuatorCheck>,
) -> Result<(Plan, f64), SimError> {
    let world = mission.known_world(known);
    let at = |duration: f64| {
        let goal = Boundary { t: mission.start.t + duration, ..mission.goal };
        plan_within(&mission.start, &goal, &world, &params.plan, check.map(|c| c as &dyn PlanCheck))
    };
    let first = at(params.duration)?;
    let Some(c) = check else { return Ok((first, params.duration)) };
    if first.feasibility.is_none_or(|f| f.feasible()) {
        return Ok((first, params.duration));
    }
    let s = c.settings();
    let mut k = 1.0;
    while params.duration + k * s.duration_step <= s.max_duration + 1e-9 {
        let duration = params.duration + k * s.duration_step;
        if let Ok(p) = at(duration) {
            if p.feasibility.is_some_and(|f| f.feasible()) {
                return Ok((p, duration));
            }
        }
        k += 1.0;
    }
    Ok((first, params.duration))
}

/// Formats when a [`Collision`] happens, for a reason string.
struct CollisionTime(Collision);

impl std::fmt::Display for CollisionTime {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let c = self.0;
        if c.certain {
            write!(f, "at t = {:.2} s", c.t)
        } else {
            write!(f, "not proved clear near t = {:.2} s", c.t)
        }
    }
}
