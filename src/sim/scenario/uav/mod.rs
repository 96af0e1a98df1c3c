//! Chapter 7 in the app: the search mission of section 7.4 (`uav_search`) and cooperative
//! formation flight of section 7.3 (`uav_formation`), drawn on the map (z up, miles).
//!
//! **Outputs.** Both record `t`, then `uav<i>.x, uav<i>.y, uav<i>.theta, uav<i>.v, uav<i>.omega`
//! for i = 1..q (CSV columns in that order), then scenario signals:
//! - `uav_search`: `search.min_separation` (least distance between two UAVs, miles),
//!   `search.waypoints_visited`, `search.targets_found` (counts up to the sample).
//!   `results()`: `coverage_fraction`, `waypoints_visited`, `waypoints_total`, `targets_found`,
//!   `targets` (position, time, finder), `uav_radius`, `min_separation`,
//!   `min_obstacle_clearance` (least signed distance of a UAV centre to a polygon of Table 7.3
//!   minus r; > 0 means no envelope touched a polygon; null without polygons), `cover_circles`.
//! - `uav_formation`: `formation.error` (max over all UAVs of ‖ζ_i‖ of (7.3.3), miles),
//!   `formation.min_separation` (least distance between two UAVs at the sample, over every
//!   group), and `formation.min_obstacle_clearance` when the scene has obstacles.
//!   `results()`: `formation_error` = `{initial, final, max}` (max over groups of each group's
//!   statistics), `uav_radius`, `min_separation` (least over every integration step within a
//!   group and over the recorded samples across groups), `min_obstacle_clearance` (null without
//!   obstacles), `groups` (each group's metrics).
//!
//! **Readings.** The `[sim]` table gives the step, the horizon and `record_every` for the whole
//! scene; the core's own `dt`/`horizon`/`record_every` are not scene keys. Several formation
//! groups (Fig. 7.11: two groups patrolling) are independent formations (`[groups.<name>]`, UAVs
//! numbered through the groups in name order) sharing the time grid; they do not sense each
//! other, and their mutual separation is measured at the recorded samples only.
//!
//! **Handles.** Search: targets and polygons (dragged by their vertex mean). Formation: the
//! waypoints of (7.3.8), the circle centres of section 7.3.3 (the patrolled targets), static
//! obstacles, the start of each moving obstacle and the scene's targets. A drag re-simulates the
//! whole horizon. Measured in a debug build on the shared 2-core machine (release not measured):
//! the search of Tables 7.1–7.3 (3000 s at dt = 1 s) loads and simulates in 1.5 s, a six-UAV
//! formation re-simulates 200 s at dt = 0.05 s in 0.1 s (the 900 s scenes ≈ 0.45 s).
//!
//! - [`search`]: the `uav_search` scenario (section 7.4).
//! - [`formation`]: the `uav_formation` scenario (section 7.3), one or more groups.
//! - [`map`]: what both draw on the map (region, polygons, discs, markers, aircraft, trails) and
//!   the UAV colours; [`map::MapView`] says what is shown.
//! - [`settings`]: the `[sim]` table both share and the scene paths of core errors.
//! - [`outputs`]: the run columns and per-UAV plots both record.
//! - [`results`]: what `run --json` reports for each.

pub mod formation;
pub mod map;
pub mod outputs;
pub mod results;
pub mod search;
pub mod settings;
mod verify;
