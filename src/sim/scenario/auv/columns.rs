//! The chapter-6 run's columns: the path (`t,x,y,z,phi,theta,psi,v,wx,wy,wz`), the clearance
//! and each hill's s of (6.1.3), and with tracking the reference, the NPS AUV II's inputs, sway,
//! heave and the position error.

use crate::sim::control::auv_tracking::TrackingSample;
use crate::sim::mission::auv::{AuvMission, MissionResult};
use crate::sim::model::nps_auv;
use crate::sim::run::Signal;

/// The columns of a mission's run `r` (`samples`: the tracker's, one a step, or none).
pub(super) fn mission_columns(mission: &AuvMission, r: &MissionResult, samples: &[TrackingSample]) -> Vec<Signal> {
    let p = &r.path;
    let col = |f: &dyn Fn(usize) -> f64| (0..p.t.len()).map(f).collect::<Vec<f64>>();
    let mut cols: Vec<Signal> = vec![
        Signal::new("x", "state", col(&|k| p.pose[k].x)),
        Signal::new("y", "state", col(&|k| p.pose[k].y)),
        Signal::new("z", "state", col(&|k| p.pose[k].z)),
        Signal::new("phi", "state", col(&|k| p.pose[k].phi)),
        Signal::new("theta", "state", col(&|k| p.pose[k].theta)),
        Signal::new("psi", "state", col(&|k| p.pose[k].psi)),
        Signal::new("v", "input", col(&|k| p.controls[k].v)),
        Signal::new("wx", "input", col(&|k| p.controls[k].wx)),
        Signal::new("wy", "input", col(&|k| p.controls[k].wy)),
        Signal::new("wz", "input", col(&|k| p.controls[k].wz)),
    ];
    let w = &mission.world;
    if !w.hills.is_empty() || !w.spheres.is_empty() {
        cols.push(Signal::new("clearance", "world", col(&|k| w.clearance(p.pose[k].position(), p.t[k]))));
    }
    for (i, h) in w.hills.iter().enumerate() {
        cols.push(Signal::new(format!("hill{}.s", i + 1), "world", col(&|k| h.at(p.t[k]).s(p.pose[k].position()))));
    }
    if !samples.is_empty() {
        // Sample k is the tracker at t_k (its inputs hold over [t_k, t_k+1)); the final row
        // repeats the last sample's inputs, speed and rates (1 dt before the end).
        let at = |k: usize| &samples[k.min(samples.len() - 1)];
        // The plan's position at each row, evaluated once for x_d, y_d, z_d and the error.
        let desired: Vec<[f64; 3]> = (0..p.t.len()).map(|k| r.plans[p.plan_index[k]].plan.position(p.t[k])).collect();
        for (i, name) in ["x_d", "y_d", "z_d"].iter().enumerate() {
            cols.push(Signal::new(*name, "reference", col(&|k| desired[k][i])));
        }
        type Input = fn(&TrackingSample) -> f64;
        let inputs: [(&str, Input); 4] = [
            ("T", |s| s.inputs.thrust),
            ("delta_r", |s| s.inputs.rudder),
            ("delta_s", |s| s.inputs.stern),
            ("delta_b", |s| s.inputs.bow),
        ];
        for (name, f) in inputs {
            cols.push(Signal::new(name, "input", col(&|k| f(at(k)))));
        }
        // The vehicle's own speed and rates replace the plan's reference controls in v, wx,
        // wy, wz (surge u and body rates p, q, r); sway and heave follow.
        for (name, i) in [("v", nps_auv::U), ("wx", nps_auv::P), ("wy", nps_auv::Q), ("wz", nps_auv::R)] {
            if let Some(c) = cols.iter_mut().find(|c| c.name == name) {
                c.values = col(&|k| at(k).state[i]);
            }
        }
        for (name, i) in [("sway", nps_auv::V), ("heave", nps_auv::W)] {
            cols.push(Signal::new(name, "state", col(&|k| at(k).state[i])));
        }
        cols.push(Signal::new(
            "error",
            "tracking",
            col(&|k| {
                let d = desired[k];
                let q = p.pose[k].position();
                ((d[0] - q[0]).powi(2) + (d[1] - q[1]).powi(2) + (d[2] - q[2]).powi(2)).sqrt()
            }),
        ));
    }
    cols
}
