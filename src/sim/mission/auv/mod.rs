//! Sections 6.2.2 and 6.3: the real-time mission loop of an AUV in an unknown water column.
//!
//! The AUV starts with the optimal plan (section 6.2.4) among the obstacles it knows a priori or
//! senses at the start (a sensing sphere of radius `R_s` about its centre, section 6.1.2). It
//! follows the plan's reference controls (6.2.4)–(6.2.5) at a fixed step `dt`; every sampling
//! period `T_s` it looks for newly sensed obstacles and, as Remark 6.3.1 says, replans from its
//! current state only when one of them makes the rest of the current plan collide (the certified
//! check of [`Plan::collision`](crate::sim::plan::auv_poly::Plan::collision)). Every plan, every sensing event and the travelled path are
//! recorded, with the metrics of [`MissionMetrics`].
//!
//! # Sensing reading
//!
//! "Sensed" means that the Euclidean distance from the AUV's centre to the obstacle is at most
//! `R_s`: for a hill the distance to its surface ([`Hill::distance`], exact outside the hill down
//! to the seabed), for a sphere the distance to its surface. The text does not say which distance
//! it uses; [`SensingReading::Peak`] (the distance to the hill's peak) is the alternative, see the
//! scenario tests for which reproduces the published detection times.
//!
//! # Followers
//!
//! The vehicle that follows the reference is a [`Follower`]: [`KinematicFollower`] integrates the
//! kinematics (6.1.1)–(6.1.2) under the reference controls with RK4 (it follows the plan to
//! rounding); [`TrackerFollower`] flies the NPS AUV II dynamics under the torque-level tracker of
//! section 6.4 ([`crate::sim::control::auv_tracking`]). Replans start from the follower's state,
//! not from the plan.
//!
//! The mission loop sits above both sides it joins: it imports the planner (`plan`) and the
//! tracker (`control`); neither imports it.
//!
//! # Assumption violations
//!
//! An invalid first plan (x_f ≤ x_0, |ψ| ≥ π/2, a boundary point inside an obstacle, an empty
//! depth strip) is an error of [`run_mission`]. A replan that fails (the vehicle's state violates
//! Assumption 2 or 3, or the strip is empty) is recorded as a [`MissionEvent`] and the vehicle keeps
//! its current plan; nothing turns into NaN.
//!
//! [`Hill::distance`]: crate::sim::world::Hill::distance

mod definition;
mod follower;
mod params;
mod record;
mod run;
mod tracker_follower;

pub use definition::AuvMission;
pub use follower::{Follower, FollowerState, KinematicFollower};
pub use params::{AuvMissionParams, SensingReading};
pub use record::{MissionEvent, MissionMetrics, MissionPath, MissionResult, PlanRecord, SensedRecord};
pub use run::{run_mission, run_mission_with};
pub use tracker_follower::TrackerFollower;
