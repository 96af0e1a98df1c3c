//! What a mission is ([`AuvMission`]): the boundary conditions, the whole (unknown) world and the
//! obstacles known before the start; the published scenarios of sections 6.3.1 and 6.3.2 as
//! constructors.

use serde::{Deserialize, Serialize};

use super::params::{AuvMissionParams, SensingReading};
use crate::sim::plan::auv_poly::Boundary;
use crate::sim::world::{Hill, ObstacleId, World};
use crate::sim::SimError;

/// A mission: boundary conditions, the (unknown) world and what is known before the start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AuvMission {
    /// Start (t0, pose, speed).
    pub start: Boundary,
    /// Goal pose and speed (its time is `start.t + duration`).
    pub goal: Boundary,
    /// The world, all obstacles (the AUV knows only what it has sensed).
    pub world: World,
    /// Obstacles known before the start.
    pub a_priori: Vec<ObstacleId>,
}

impl Default for AuvMission {
    fn default() -> Self {
        AuvMission::single_obstacle()
    }
}

impl AuvMission {
    /// Section 6.3.1, Table 6.1: one hill (50, 50, 36), m = 4, n = 2 in a 100 m deep column.
    pub fn single_obstacle() -> AuvMission {
        AuvMission {
            start: Boundary::table_6_1_start(),
            goal: Boundary::table_6_1_goal(),
            world: World { depth: 100.0, hills: vec![Hill::new(50.0, 50.0, 36.0, 4.0, 2.0)], spheres: vec![] },
            a_priori: vec![],
        }
    }

    /// The parameters of Table 6.1 (T = 40 s, T_s = 1 s, R_s = 20 m).
    pub fn single_obstacle_params() -> AuvMissionParams {
        AuvMissionParams::default()
    }

    /// Section 6.3.2, Tables 6.2–6.3: four hills; the start at (10, 10, 80); obstacle 1 known at the start.
    pub fn multiple_obstacles() -> AuvMission {
        let mut start = Boundary::table_6_1_start();
        start.pose.z = 80.0;
        AuvMission {
            start,
            goal: Boundary::table_6_1_goal(),
            world: World {
                depth: 100.0,
                hills: vec![
                    Hill::new(20.0, 30.0, 64.0, 3.0, 2.0),
                    Hill::new(64.0, 30.0, 75.0, 4.0, 2.0),
                    Hill::new(44.0, 74.0, 51.0, 4.0, 2.0),
                    Hill::new(90.0, 60.0, 36.0, 2.0, 1.5),
                ],
                spheres: vec![],
            },
            a_priori: vec![ObstacleId::Hill(0)],
        }
    }

    /// The parameters of Table 6.2 (T = 40 s, T_s = 1 s, R_s = 10 m).
    pub fn multiple_obstacles_params() -> AuvMissionParams {
        AuvMissionParams { sensing_range: 10.0, ..AuvMissionParams::default() }
    }

    /// All obstacle ids of the world.
    pub fn obstacles(&self) -> Vec<ObstacleId> {
        (0..self.world.hills.len())
            .map(ObstacleId::Hill)
            .chain((0..self.world.spheres.len()).map(ObstacleId::Sphere))
            .collect()
    }

    /// The world restricted to `ids`.
    pub fn known_world(&self, ids: &[ObstacleId]) -> World {
        let mut w = World { depth: self.world.depth, hills: vec![], spheres: vec![] };
        for id in ids {
            match *id {
                ObstacleId::Hill(i) => w.hills.extend(self.world.hills.get(i).copied()),
                ObstacleId::Sphere(i) => w.spheres.extend(self.world.spheres.get(i).copied()),
            }
        }
        w
    }

    /// Distance from `p` to obstacle `id` at time `t` under `reading` (module docs), m.
    pub fn sensing_distance(&self, id: ObstacleId, p: [f64; 3], t: f64, reading: SensingReading) -> f64 {
        match id {
            ObstacleId::Hill(i) => {
                let h = self.world.hills[i].at(t);
                match reading {
                    SensingReading::Surface => h.distance(p, self.world.depth),
                    SensingReading::Peak => {
                        let d = [p[0] - h.xp, p[1] - h.yp, p[2] - h.zp];
                        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
                    }
                }
            }
            ObstacleId::Sphere(i) => self.world.spheres[i].at(t).distance(p),
        }
    }

    /// Checks the world and that every a priori id exists.
    pub fn validate(&self) -> Result<(), SimError> {
        self.world.validate()?;
        for (k, id) in self.a_priori.iter().enumerate() {
            let ok = match *id {
                ObstacleId::Hill(i) => i < self.world.hills.len(),
                ObstacleId::Sphere(i) => i < self.world.spheres.len(),
            };
            if !ok {
                return Err(SimError::invalid(&format!("a_priori.{k}"), "an obstacle of the world", id));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_a_priori_obstacle_must_exist() {
        let mut m = AuvMission::single_obstacle();
        assert!(m.validate().is_ok());
        m.a_priori.push(ObstacleId::Sphere(3));
        assert!(matches!(m.validate(), Err(SimError::InvalidParameter { name, .. }) if name == "a_priori.0"));
    }
}
