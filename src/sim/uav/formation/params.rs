//! The parameters of formation flight (section 7.3): the team, its shape in the Frenet frame
//! (7.3.2), the desired trajectory (section 7.3.3, (7.3.8)), the cooperative law (7.3.6)–(7.3.7),
//! the repulsion (7.3.9), the limits and the substep bound; their panel entries and validation.

use crate::sim::params::{check_ranges, choose, ParamMeta, ParamVisitor, Tunable};
use crate::sim::robust::field::FlowField;
use crate::sim::robust::link::LinkModel;
use crate::sim::robust::uav::{UavActuators, UavImperfections, UavParameterError, UavSensingNoise};
use crate::sim::uav::planner::avoid::MovingDisc;
use crate::sim::uav::{check_map_point, Vec2};
use crate::sim::SimError;

/// How s_ij of (7.3.5) is set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SensingMode {
    /// Random switching among S1, S2, S3 (section 7.4.1); 6 UAVs.
    #[default]
    Switching,
    /// s_ij = 1 within `sensing_range` (uniform grid).
    Range,
}

/// Formation shape in the Frenet frame (7.3.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// Two columns: UAV i in row ⌊i/2⌋ (d1 = −row·s), d2 = ±s/2.
    TwoColumn,
    /// A wedge: row r holds r + 1 UAVs at d1 = −r s, d2 = (k − r/2) s.
    #[default]
    Triangle,
    /// The `offsets` list.
    Custom,
}

/// Desired trajectory of the Frenet frame (section 7.3.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrajectoryKind {
    /// φ^d = (x_c + R cos ωt, y_c + R sin ωt).
    Circle,
    /// Lagrange polynomial (7.3.8) through `waypoints`, flown at V_s.
    #[default]
    Waypoints,
}

/// Parameters of formation flight (section 7.3).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FormationParams {
    /// UAV starts `(x, y, θ)`, miles and rad.
    pub starts: Vec<[f64; 3]>,
    /// Formation shape.
    pub shape: Shape,
    /// Spacing s of the built-in shapes, miles.
    pub spacing: f64,
    /// Offsets (d_i1 along track, d_i2 across) for [`Shape::Custom`], miles.
    pub offsets: Vec<Vec2>,
    /// Desired trajectory.
    pub trajectory: TrajectoryKind,
    /// Circle centre (x_c, y_c), miles.
    pub circle_centre: Vec2,
    /// Circle radius R, miles.
    pub circle_radius: f64,
    /// Circling rate ω, rad/s.
    pub circle_rate: f64,
    /// Waypoints of (7.3.8), x strictly monotone, miles.
    pub waypoints: Vec<Vec2>,
    /// Cruise speed V_s of the Frenet frame, mi/s.
    pub cruise_speed: f64,
    /// Offset L of (7.3.1), miles.
    pub offset_l: f64,
    /// K_c of (7.3.6), row stochastic, row-major.
    pub kc: [[f64; 2]; 2],
    /// How s_ij is set.
    pub sensing: SensingMode,
    /// Range for [`SensingMode::Range`], miles.
    pub sensing_range: f64,
    /// UAVs (0-based) with s_i0 = 1 (they sense the virtual leader).
    pub leader_sensed_by: Vec<usize>,
    /// Seed of the switching.
    pub seed: u64,
    /// Step (= sampling period of the sensing switch), s. Not a scene key: scenes set it
    /// through `[sim] dt`.
    #[serde(skip)]
    pub dt: f64,
    /// Simulated time, s. Not a scene key (`[sim] duration`).
    #[serde(skip)]
    pub horizon: f64,
    /// Record every this many steps. Not a scene key (`[sim] record_every`).
    #[serde(skip)]
    pub record_every: usize,
    /// Most RK4 substeps of the whole flight ([`crate::sim::budget`]): a law that turns the UAVs
    /// so fast that the flight needs more is stopped with an error. Not a scene key.
    #[serde(skip)]
    pub step_budget: u64,
    /// UAV envelope radius r_i, miles.
    pub uav_radius: f64,
    /// Elastic coefficient α_i of (7.3.9), mi/s.
    pub alpha: f64,
    /// Elastic layer range l_i of (7.3.9), miles.
    pub elastic_range: f64,
    /// Cap on ρ of (7.3.9), mi/s.
    pub rho_max: f64,
    /// Static circular obstacles `(x, y, R)`, miles.
    pub obstacles: Vec<[f64; 3]>,
    /// Moving circular obstacles (Fig. 7.3): centre at t = 0, constant velocity, radius; they
    /// enter (7.3.9) as E_ik = φ_i − o_k(t) at each RK4 stage time.
    pub moving_obstacles: Vec<MovingDisc>,
    /// Clamp v and ω.
    pub limits: bool,
    /// Least speed when `limits`, mi/s.
    pub v_min: f64,
    /// Largest speed when `limits`, mi/s.
    pub v_max: f64,
    /// Largest |ω| when `limits`, rad/s.
    pub omega_max: f64,
    /// Largest heading change `|ω| h` of a UAV over one RK4 substep, rad (and a tenth of the
    /// largest heading relaxation `h |φ̇_i| / L`, and four times the change of `ω h` over the
    /// substep): a sampling period whose law turns a UAV faster is integrated in substeps (the
    /// graph held). See [`super::flight::Formation::step`].
    pub max_turn: f64,
    /// Lossy, late sensing links (issue 18, chapter 8's communication imperfectness): each link
    /// j → i, the leader's included, is lost in a sampling period with probability
    /// `drop_probability`, and what arrives was measured `delay` periods earlier; absent: the text's
    /// perfect links.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub links: Option<LinkModel>,
    /// Wind (issue 18): a velocity field in mi/s (z ignored) added to every UAV's ground velocity,
    /// which the law does not know of; absent: still air, the text.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wind: Option<FlowField>,
    /// Noisy range and bearing of what each UAV senses (issue 18,
    /// [`crate::sim::robust::uav`]); absent: exact sensing, the text.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise: Option<UavSensingNoise>,
    /// The plant's speed and turn loops differ from the law's model (issue 18); absent: exact.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub parameter_error: Option<UavParameterError>,
    /// Lags and rate limits of (v, ω) (issue 18): the law is then sampled at each period's start
    /// and its command held through the actuators over the period; absent: the text's continuous
    /// law, applied at once.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actuators: Option<UavActuators>,
}

impl Default for FormationParams {
    fn default() -> Self {
        FormationParams {
            starts: vec![
                [4.0, 26.0, 0.3],
                [6.0, 34.0, -0.2],
                [1.0, 30.0, 0.1],
                [8.0, 28.0, 0.5],
                [2.0, 35.0, -0.4],
                [7.0, 23.0, 0.2],
            ],
            shape: Shape::Triangle,
            spacing: 2.0,
            offsets: Vec::new(),
            trajectory: TrajectoryKind::Waypoints,
            circle_centre: [50.0, 40.0],
            circle_radius: 10.0,
            circle_rate: 0.01,
            waypoints: vec![[10.0, 30.0], [30.0, 45.0], [50.0, 40.0], [70.0, 25.0], [85.0, 15.0]],
            cruise_speed: 0.1,
            offset_l: 0.1,
            kc: [[0.0, 1.0], [1.0, 0.0]],
            sensing: SensingMode::Switching,
            sensing_range: 5.0,
            leader_sensed_by: vec![0],
            seed: 1,
            dt: 0.01,
            horizon: 60.0,
            record_every: 10,
            step_budget: crate::sim::budget::MAX_STEPS,
            uav_radius: 0.25,
            alpha: 0.5,
            elastic_range: 1.2,
            rho_max: 20.0,
            obstacles: Vec::new(),
            moving_obstacles: Vec::new(),
            limits: false,
            v_min: 0.0,
            v_max: 1.0,
            omega_max: 1.0,
            max_turn: 0.1,
            links: None,
            wind: None,
            noise: None,
            parameter_error: None,
            actuators: None,
        }
    }
}

/// How many UAVs of a team get a "senses the leader" switch in the panel.
pub const LEADER_FLAGS: usize = 16;

impl Tunable for FormationParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        choose(
            v,
            ParamMeta::new("shape", "", 0.0, 0.0, "formation shape"),
            &[("two_column", Shape::TwoColumn), ("triangle", Shape::Triangle), ("custom", Shape::Custom)],
            &mut self.shape,
        );
        v.real(ParamMeta::positive("spacing", "mi", 0.0, 1000.0, "spacing of the built-in shapes"), &mut self.spacing);
        choose(
            v,
            ParamMeta::new("trajectory", "", 0.0, 0.0, "desired trajectory"),
            &[("circle", TrajectoryKind::Circle), ("waypoints", TrajectoryKind::Waypoints)],
            &mut self.trajectory,
        );
        v.real(ParamMeta::positive("circle_radius", "mi", 0.0, 1e4, "circle radius R"), &mut self.circle_radius);
        v.real(ParamMeta::new("circle_rate", "rad/s", -10.0, 10.0, "circling rate ω"), &mut self.circle_rate);
        v.real(ParamMeta::new("cruise_speed", "mi/s", 0.0, 100.0, "cruise speed V_s"), &mut self.cruise_speed);
        v.real(ParamMeta::positive("offset_l", "mi", 0.0, 100.0, "offset L of (7.3.1)"), &mut self.offset_l);
        choose(
            v,
            ParamMeta::new("sensing", "", 0.0, 0.0, "how s_ij is set"),
            &[("switching", SensingMode::Switching), ("range", SensingMode::Range)],
            &mut self.sensing,
        );
        v.real(
            ParamMeta::positive("sensing_range", "mi", 0.0, 1e4, "sensing range (range mode)"),
            &mut self.sensing_range,
        );
        // s_i0 of (7.3.7): which UAVs sense the virtual leader, one switch per UAV (the first
        // `LEADER_FLAGS` of a large team; the rest keep their scene setting).
        for i in 0..self.starts.len().min(LEADER_FLAGS) {
            let was = self.leader_sensed_by.contains(&i);
            let mut on = was;
            v.flag(
                ParamMeta::new(
                    &format!("leader_sensed_by.{i}"),
                    "",
                    0.0,
                    0.0,
                    "s_i0 = 1 of (7.3.7): senses the virtual leader",
                )
                .labelled(&format!("UAV {} senses the leader", i + 1)),
                &mut on,
            );
            if on && !was {
                self.leader_sensed_by.push(i);
                self.leader_sensed_by.sort_unstable();
            } else if was && !on {
                self.leader_sensed_by.retain(|&j| j != i);
            }
        }
        // K_c of (7.3.6): the first column is tuned, the second follows (rows sum to 1). Only a
        // changed entry rewrites its row, so a range check never hides a non-stochastic K_c.
        // Named by their scene paths (`kc.0.0`), shown as kc_11 and kc_21.
        for (r, (name, label)) in [("kc.0.0", "kc_11"), ("kc.1.0", "kc_21")].into_iter().enumerate() {
            let old = self.kc[r][0];
            let meta = ParamMeta::new(name, "", 0.0, 1.0, "K_c (7.3.6) row r: (k, 1 − k)").labelled(label);
            v.real(meta, &mut self.kc[r][0]);
            if self.kc[r][0] != old {
                self.kc[r][1] = 1.0 - self.kc[r][0];
            }
        }
        v.real(ParamMeta::positive("uav_radius", "mi", 0.0, 100.0, "envelope radius r_i"), &mut self.uav_radius);
        v.real(ParamMeta::new("alpha", "mi/s", 0.0, 1e4, "elastic coefficient α of (7.3.9)"), &mut self.alpha);
        v.real(
            ParamMeta::positive("elastic_range", "mi", 0.0, 1e4, "elastic layer l of (7.3.9)"),
            &mut self.elastic_range,
        );
        v.real(ParamMeta::positive("rho_max", "mi/s", 0.0, 1e6, "cap on ρ of (7.3.9)"), &mut self.rho_max);
        v.flag(ParamMeta::new("limits", "", 0.0, 0.0, "clamp v and ω"), &mut self.limits);
        v.real(ParamMeta::new("v_min", "mi/s", -100.0, 100.0, "least speed (limits on)"), &mut self.v_min);
        v.real(ParamMeta::new("v_max", "mi/s", -100.0, 100.0, "largest speed (limits on)"), &mut self.v_max);
        v.real(ParamMeta::positive("omega_max", "rad/s", 0.0, 1e3, "largest |ω| (limits on)"), &mut self.omega_max);
        v.real(
            ParamMeta::new("max_turn", "rad", 1e-3, 1000.0, "largest turn per RK4 substep (1000: no substeps)"),
            &mut self.max_turn,
        );
        if let Some(l) = &mut self.links {
            v.begin_group("links");
            l.visit(v);
            v.end_group();
        }
        if let Some(w) = &mut self.wind {
            v.begin_group("wind");
            w.visit(v);
            v.end_group();
        }
        if let Some(n) = &mut self.noise {
            v.begin_group("noise");
            n.visit(v);
            v.end_group();
        }
        if let Some(e) = &mut self.parameter_error {
            v.begin_group("parameter_error");
            e.visit(v);
            v.end_group();
        }
        if let Some(a) = &mut self.actuators {
            for (name, d) in [("actuators.speed", &mut a.speed), ("actuators.turn", &mut a.turn)] {
                v.begin_group(name);
                d.visit(v);
                v.end_group();
            }
        }
    }
}

/// Built-in formation offsets (d_i1, d_i2) for `n` UAVs.
pub fn shape_offsets(shape: Shape, n: usize, s: f64) -> Vec<Vec2> {
    match shape {
        Shape::TwoColumn => {
            (0..n).map(|i| [-((i / 2) as f64) * s, if i % 2 == 0 { 0.5 * s } else { -0.5 * s }]).collect()
        }
        Shape::Triangle | Shape::Custom => {
            let mut out = Vec::with_capacity(n);
            let mut r = 0usize;
            while out.len() < n {
                for k in 0..=r {
                    if out.len() < n {
                        out.push([-(r as f64) * s, (k as f64 - 0.5 * r as f64) * s]);
                    }
                }
                r += 1;
            }
            out
        }
    }
}

impl FormationParams {
    /// The sensing noise, loop gains and input lags that are on (issue 18).
    pub fn imperfections(&self) -> UavImperfections<'_> {
        UavImperfections {
            noise: self.noise.as_ref(),
            parameter_error: self.parameter_error.as_ref(),
            actuators: self.actuators.as_ref(),
        }
    }

    /// Checks ranges, lists and the relations the law needs.
    pub fn validate(&self) -> Result<(), SimError> {
        if let Some((name, expected, got)) = check_ranges(&mut self.clone()).into_iter().next() {
            return Err(SimError::invalid(&name, &expected, got));
        }
        // dt, horizon and record_every are not visited (scenes set them through `[sim]`).
        if !(self.dt.is_finite() && self.dt > 0.0 && self.dt <= 10.0) {
            return Err(SimError::invalid("dt", "a step in (0, 10] s", self.dt));
        }
        if !(self.horizon.is_finite() && self.horizon >= self.dt && self.horizon <= 1e6) {
            return Err(SimError::invalid("horizon", "a horizon in [dt, 1e6] s", self.horizon));
        }
        if self.record_every == 0 {
            return Err(SimError::invalid("record_every", "at least 1 step per sample", 0));
        }
        let n = self.starts.len();
        if n == 0 {
            return Err(SimError::invalid("starts", "at least one UAV", "none"));
        }
        for (i, s) in self.starts.iter().enumerate() {
            if s.iter().any(|v| !v.is_finite()) {
                return Err(SimError::invalid(&format!("starts.{i}"), "finite (x, y, θ)", format!("{s:?}")));
            }
            check_map_point(&format!("starts.{i}"), [s[0], s[1]])?;
        }
        if self.trajectory == TrajectoryKind::Circle {
            check_map_point("circle_centre", self.circle_centre)?;
        }
        for (k, w) in self.waypoints.iter().enumerate() {
            check_map_point(&format!("waypoints.{k}"), *w)?;
        }
        if self.sensing == SensingMode::Range && self.sensing_range < self.elastic_range {
            return Err(SimError::invalid(
                "sensing_range",
                &format!(
                    "a range at least the elastic range l = {} mi of (7.3.9) (a UAV must sense the neighbours it is pushed off)",
                    self.elastic_range
                ),
                self.sensing_range,
            ));
        }
        if self.sensing == SensingMode::Switching && n != 6 {
            return Err(SimError::invalid(
                "starts",
                "6 UAVs for the switching matrices S1–S3 (or sensing = \"range\")",
                n,
            ));
        }
        if self.shape == Shape::Custom && self.offsets.len() != n {
            return Err(SimError::invalid("offsets", &format!("one offset per UAV ({n})"), self.offsets.len()));
        }
        if self.offsets.iter().flatten().any(|v| !v.is_finite()) {
            return Err(SimError::invalid("offsets", "finite offsets", format!("{:?}", self.offsets)));
        }
        for row in self.kc {
            if row.iter().any(|v| !(*v >= 0.0 && v.is_finite())) || (row[0] + row[1] - 1.0).abs() > 1e-9 {
                return Err(SimError::invalid(
                    "kc",
                    "a non-negative row-stochastic 2 × 2 matrix (7.3.6)",
                    format!("{:?}", self.kc),
                ));
            }
        }
        if let Some(&i) = self.leader_sensed_by.iter().find(|&&i| i >= n) {
            return Err(SimError::invalid("leader_sensed_by", &format!("UAV indices below {n}"), i));
        }
        let contact = 2.0 * (self.uav_radius + self.offset_l);
        if self.elastic_range <= contact {
            return Err(SimError::invalid(
                "elastic_range",
                &format!("l > 2(r + L) = {contact} (7.3.9 needs l > r_i + r_k, on φ that is 2(r + L))"),
                self.elastic_range,
            ));
        }
        for (k, o) in self.obstacles.iter().enumerate() {
            if o.iter().any(|v| !v.is_finite()) || o[2] <= 0.0 {
                return Err(SimError::invalid(
                    &format!("obstacles.{k}"),
                    "finite (x, y, R) with R > 0",
                    format!("{o:?}"),
                ));
            }
            check_map_point(&format!("obstacles.{k}"), [o[0], o[1]])?;
            self.check_clear_of_starts(&format!("obstacles.{k}"), [o[0], o[1]], o[2])?;
            if self.elastic_range <= self.uav_radius + self.offset_l + o[2] {
                return Err(SimError::invalid(
                    "elastic_range",
                    &format!("l > r + L + R_{k} (7.3.9)"),
                    self.elastic_range,
                ));
            }
        }
        for (k, o) in self.moving_obstacles.iter().enumerate() {
            let vals = [o.x, o.y, o.vx, o.vy, o.radius];
            if vals.iter().any(|v| !v.is_finite()) || o.radius <= 0.0 {
                return Err(SimError::invalid(
                    &format!("moving_obstacles.{k}"),
                    "finite x, y, vx, vy and radius > 0",
                    format!("{o:?}"),
                ));
            }
            check_map_point(&format!("moving_obstacles.{k}"), [o.x, o.y])?;
            self.check_clear_of_starts(&format!("moving_obstacles.{k}"), [o.x, o.y], o.radius)?;
            if self.elastic_range <= self.uav_radius + self.offset_l + o.radius {
                return Err(SimError::invalid(
                    "elastic_range",
                    &format!("l > r + L + R of moving obstacle {k} (7.3.9)"),
                    self.elastic_range,
                ));
            }
        }
        if self.limits && self.v_min > self.v_max {
            return Err(SimError::invalid("v_min", &format!("v_min ≤ v_max = {}", self.v_max), self.v_min));
        }
        if self.trajectory == TrajectoryKind::Waypoints {
            let w = &self.waypoints;
            if w.len() < 2 || w.iter().flatten().any(|v| !v.is_finite()) {
                return Err(SimError::invalid("waypoints", "at least 2 finite waypoints", w.len()));
            }
            if w.len() > 16 {
                return Err(SimError::invalid(
                    "waypoints",
                    "at most 16 waypoints (Lagrange polynomial (7.3.8))",
                    w.len(),
                ));
            }
            let sgn = (w[1][0] - w[0][0]).signum();
            for k in 1..w.len() {
                if (w[k][0] - w[k - 1][0]) * sgn <= 1e-9 {
                    return Err(SimError::invalid(
                        &format!("waypoints.{k}"),
                        "waypoints with strictly monotone x (else g′(x_j) of (7.3.8) vanishes or y^d(x^d) is not a function)",
                        format!("{:?}", w[k]),
                    ));
                }
            }
        }
        crate::sim::budget::check_horizon("dt", "horizon", self.dt, self.horizon)?;
        Ok(())
    }

    /// An obstacle (disc of radius `r` at `c`, its place at t = 0) that overlaps a UAV's
    /// envelope at its start, as an error naming `field`: (7.3.9) pushes a UAV off an obstacle it
    /// approaches, it cannot start a flight inside one.
    fn check_clear_of_starts(&self, field: &str, c: Vec2, r: f64) -> Result<(), SimError> {
        for (i, s) in self.starts.iter().enumerate() {
            let d = ((s[0] - c[0]).powi(2) + (s[1] - c[1]).powi(2)).sqrt();
            if d < r + self.uav_radius {
                return Err(SimError::invalid(
                    field,
                    &format!(
                        "a disc clear of every UAV's start: UAV {} starts {:.3} mi from its centre, within R + r = {} mi",
                        i + 1,
                        d,
                        r + self.uav_radius
                    ),
                    format!("({}, {}) with R = {r}", c[0], c[1]),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The panel's switches for s_i0 of (7.3.7): one per UAV, toggling one edits
    /// `leader_sensed_by` and nothing else.
    #[test]
    fn leader_switches_edit_leader_sensed_by() {
        use crate::sim::params::{ParamMeta, ParamVisitor};
        struct Toggle(Vec<String>, Vec<(String, bool)>);
        impl ParamVisitor for Toggle {
            fn real(&mut self, _: ParamMeta<'_>, _: &mut f64) {}
            fn integer(&mut self, _: ParamMeta<'_>, _: &mut usize) {}
            fn choice(&mut self, _: ParamMeta<'_>, _: &[&str], _: &mut String) {}
            fn flag(&mut self, meta: ParamMeta<'_>, value: &mut bool) {
                if let Some(name) = meta.name.strip_prefix("leader_sensed_by.") {
                    self.0.push(format!("{name}={value}"));
                    if let Some((_, to)) = self.1.iter().find(|(n, _)| n == name) {
                        *value = *to;
                    }
                }
            }
        }
        let mut p = FormationParams::default();
        assert_eq!(p.leader_sensed_by, vec![0]);
        let mut t = Toggle(Vec::new(), vec![("3".into(), true), ("0".into(), false)]);
        p.visit(&mut t);
        assert_eq!(t.0, ["0=true", "1=false", "2=false", "3=false", "4=false", "5=false"]);
        assert_eq!(p.leader_sensed_by, vec![3]);
        assert_eq!(p, FormationParams { leader_sensed_by: vec![3], ..FormationParams::default() });
        // Nobody senses the leader: allowed (the team then only keeps its shape).
        p.visit(&mut Toggle(Vec::new(), vec![("3".into(), false)]));
        assert!(p.leader_sensed_by.is_empty());
        assert!(p.validate().is_ok());
    }

    #[test]
    fn bad_formation_parameters_are_named() {
        let e = |p: FormationParams| match p.validate() {
            Err(SimError::InvalidParameter { name, .. }) => name,
            Err(SimError::Singular { .. }) => "singular".into(),
            other => panic!("{other:?}"),
        };
        assert_eq!(e(FormationParams { offset_l: 0.0, ..Default::default() }), "offset_l");
        assert_eq!(e(FormationParams { kc: [[0.5, 0.6], [1.0, 0.0]], ..Default::default() }), "kc");
        assert_eq!(e(FormationParams { starts: vec![[0.0; 3]; 5], ..Default::default() }), "starts");
        assert_eq!(e(FormationParams { elastic_range: 0.5, ..Default::default() }), "elastic_range");
        assert_eq!(e(FormationParams { leader_sensed_by: vec![6], ..Default::default() }), "leader_sensed_by");
        let w = vec![[0.0, 0.0], [5.0, 1.0], [5.0, 2.0]];
        assert_eq!(e(FormationParams { waypoints: w, ..Default::default() }), "waypoints.2");
        // Points off the map, a hair-thin substep bound, obstacles on a start, range sensing that
        // does not reach the repulsion's range (issue 16).
        let mut far = FormationParams::default();
        far.starts[2] = [1e300, 1e300, 0.0];
        assert_eq!(e(far), "starts.2");
        let circle =
            FormationParams { trajectory: TrajectoryKind::Circle, circle_centre: [2e5, 0.0], ..Default::default() };
        assert_eq!(e(circle), "circle_centre");
        assert_eq!(e(FormationParams { max_turn: 1e-9, ..Default::default() }), "max_turn");
        let start = FormationParams::default().starts[4];
        let on_start = MovingDisc { x: start[0] + 0.5, y: start[1], vx: 0.1, vy: 0.0, radius: 0.5 };
        let p = FormationParams { moving_obstacles: vec![on_start], elastic_range: 2.0, ..Default::default() };
        assert_eq!(e(p), "moving_obstacles.0");
        let p = FormationParams { obstacles: vec![[start[0], start[1] - 0.6, 0.4]], ..Default::default() };
        assert_eq!(e(p), "obstacles.0");
        let six = FormationParams::default().starts;
        let p = FormationParams { sensing: SensingMode::Range, sensing_range: 1.0, starts: six, ..Default::default() };
        assert_eq!(e(p), "sensing_range");
    }
}
