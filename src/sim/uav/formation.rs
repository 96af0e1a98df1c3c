//! Section 7.3: cooperative formation control of unicycle UAVs.
//!
//! Per UAV i (7.3.1): φ_i = (x_i + L cos θ_i, y_i + L sin θ_i), φ̇_i = γ_i with
//! γ_i = [[cos θ, −L sin θ], [sin θ, L cos θ]] (v_i, ω_i). The desired point (7.3.2) is
//! φ_i^d = φ^d + d_i1 e1 + d_i2 e2 in the Frenet frame of the desired trajectory; (7.3.3) sets
//! ζ_i = φ_i − φ_i^d and γ_i = φ̇_i^d − ζ_i + u_i′, so ζ̇_i = −ζ_i + u_i′ (7.3.4). The cooperative
//! control with the virtual leader (η_0 ≡ 0) is (7.3.7):
//! u_i = Σ_j s_ij/(Σ_k s_ik) K_c (s_ij η_j), j, k = 0..q, and u_i′ adds the repulsion (7.3.9).
//!
//! Readings:
//! - **Sensing.** [`SensingMode::Switching`] draws S1, S2 or S3 of section 7.4.1 (6 UAVs) uniformly
//!   with a seeded generator at each sampling period; [`SensingMode::Range`] sets s_ij = 1 when
//!   UAV j is within `sensing_range` of UAV i, found through a uniform grid. Which UAVs sense the
//!   virtual leader (s_i0) is `leader_sensed_by`; the default is UAV 1 only, since row 1 of
//!   S1–S3 senses nobody else and every other UAV reaches UAV 1 through them.
//! - **Sampled graph.** The sensing graph and the repulsion neighbour candidates are taken at the
//!   start of each step (the sampling period is dt) and held through the RK4 stages.
//! - **Repulsion (7.3.9).** The printed ρ = α (l − ‖D‖)/(‖D‖ − (r_i + r_k)) is infinite at
//!   contact and negative inside; we cap it at `rho_max` (also for ‖D‖ ≤ contact). Because the
//!   law acts on φ_i, L ahead of the UAV, the contact distance uses r_i + r_k + 2L (and
//!   r_i + L + R_k for obstacles), so that keeping the φ's apart keeps the UAVs' envelopes apart.
//! - **Waypoint trajectory (7.3.8).** The printed ẏ^d = V_s/√(1 + (dx/dy)²) loses the sign of
//!   dy/dx; we use ẏ^d = (dy^d/dx^d) ẋ^d. ẋ^d carries the sign of x_n − x_1 and e1 (printed for
//!   increasing x) is flipped with it, e2 = e1 turned +90°. The leader stops at the last waypoint.
//! - **Circle (section 7.3.3).** e1 = (−sin ωt, cos ωt), e2 = (cos ωt, sin ωt) as printed (e2 is
//!   e1 turned −90° there).
//! - **Limits.** With `limits` on, v is clamped to [v_min, v_max] and |ω| to omega_max; off (the
//!   default) reproduces the text.

use super::grid::{SpatialGrid, SCAN_BELOW};
use super::mission::UavTrack;
use super::planner::MovingDisc;
use super::{Rng, Vec2};
use crate::sim::math::trig::{rotate, rotate_each, sin_cos2};
use crate::sim::params::{check_ranges, choose, ParamMeta, ParamVisitor, Tunable};
use crate::sim::run::Run;
use crate::sim::SimError;

/// The sensing matrices S1, S2, S3 of section 7.4.1: for row i, the UAV j (0-based) it senses
/// besides itself, or `usize::MAX` for none.
pub const SWITCHING_PARENTS: [[usize; 6]; 3] = [
    // S1: a chain, i senses i − 1.
    [usize::MAX, 0, 1, 2, 3, 4],
    // S2: a star, every UAV senses UAV 1.
    [usize::MAX, 0, 0, 0, 0, 0],
    // S3: rows 3–6 sense UAVs 2, 1, 2, 4.
    [usize::MAX, 0, 1, 0, 1, 3],
];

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
    /// graph held). See [`Formation::step`].
    pub max_turn: f64,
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
        for (r, name) in ["kc_11", "kc_21"].into_iter().enumerate() {
            let old = self.kc[r][0];
            v.real(ParamMeta::new(name, "", 0.0, 1.0, "K_c (7.3.6) row r: (k, 1 − k)"), &mut self.kc[r][0]);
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
            ParamMeta::positive("max_turn", "rad", 0.0, 1000.0, "largest turn per RK4 substep (1000: no substeps)"),
            &mut self.max_turn,
        );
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
                    return Err(SimError::Singular {
                        what: "waypoint x must be strictly monotone: g′(x_j) of (7.3.8) vanishes or y^d(x^d) is not a function".into(),
                        at: format!("waypoints.{k} = {:?}", w[k]),
                    });
                }
            }
        }
        if self.horizon / self.dt > 1e8 {
            return Err(SimError::invalid("horizon", "at most 1e8 steps", self.horizon));
        }
        Ok(())
    }
}

/// The Lagrange polynomial (7.3.8) in s = (x − x_1)/(x_n − x_1), expanded once.
#[derive(Debug, Clone, PartialEq)]
struct Lagrange {
    x1: f64,
    /// 1/(x_n − x_1) and its square.
    inv_scale: f64,
    inv_scale2: f64,
    coef: Vec<f64>,
}

impl Lagrange {
    fn new(w: &[Vec2]) -> Self {
        let x1 = w[0][0];
        let scale = w[w.len() - 1][0] - x1;
        let s: Vec<f64> = w.iter().map(|p| (p[0] - x1) / scale).collect();
        let n = w.len();
        let mut coef = vec![0.0; n];
        for j in 0..n {
            // y_j g(s)/((s − s_j) g′(s_j)) = y_j Π_{m≠j} (s − s_m)/(s_j − s_m), (7.3.8).
            let mut basis = vec![1.0];
            let mut denom = 1.0;
            for m in 0..n {
                if m == j {
                    continue;
                }
                let mut next = vec![0.0; basis.len() + 1];
                for (k, b) in basis.iter().enumerate() {
                    next[k + 1] += b;
                    next[k] -= b * s[m];
                }
                basis = next;
                denom *= s[j] - s[m];
            }
            for (k, b) in basis.iter().enumerate() {
                coef[k] += w[j][1] * b / denom;
            }
        }
        let inv_scale = 1.0 / scale;
        Lagrange { x1, inv_scale, inv_scale2: inv_scale * inv_scale, coef }
    }

    /// (y, dy/dx, d²y/dx²) at x.
    #[inline(always)]
    fn eval(&self, x: f64) -> (f64, f64, f64) {
        let s = (x - self.x1) * self.inv_scale;
        let (mut y, mut d1, mut d2) = (0.0, 0.0, 0.0);
        for &c in self.coef.iter().rev() {
            d2 = d2 * s + 2.0 * d1;
            d1 = d1 * s + y;
            y = y * s + c;
        }
        (y, d1 * self.inv_scale, d2 * self.inv_scale2)
    }
}

/// The Frenet frame at one instant: origin φ^d, its velocity, e1, e2 and their rates.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Frame {
    o: Vec2,
    od: Vec2,
    e1: Vec2,
    e2: Vec2,
    e1d: Vec2,
    e2d: Vec2,
}

/// One UAV's sensing neighbours and repulsion candidates, flattened (CSR).
#[derive(Debug, Clone, Default)]
struct Csr {
    start: Vec<u32>,
    idx: Vec<u32>,
}

impl Csr {
    fn clear(&mut self) {
        self.start.clear();
        self.start.push(0);
        self.idx.clear();
    }
    fn close_row(&mut self) {
        self.start.push(self.idx.len() as u32);
    }
    fn row(&self, i: usize) -> &[u32] {
        &self.idx[self.start[i] as usize..self.start[i + 1] as usize]
    }
}

/// Formation flight state: UAVs, the virtual leader, and reusable work buffers.
#[derive(Debug, Clone)]
pub struct Formation {
    p: FormationParams,
    offsets: Vec<Vec2>,
    lagrange: Option<Lagrange>,
    sigma: f64,
    /// `(x, y, θ)` per UAV.
    q: Vec<[f64; 3]>,
    /// Leader abscissa x^d (waypoint trajectory).
    xd: f64,
    t: f64,
    rng: Rng,
    senses_leader: Vec<bool>,
    nbr: Csr,
    rep: Csr,
    grid: SpatialGrid,
    pts: Vec<Vec2>,
    /// Which of S1–S3 holds this step (Switching), or `u8::MAX`.
    pub matrix: u8,
    // Stage buffers.
    zeta: Vec<Vec2>,
    phi: Vec<Vec2>,
    k: [Vec<[f64; 3]>; 4],
    stage_q: Vec<[f64; 3]>,
    /// Each UAV's heading change from the substep's start to the current stage.
    turns: Vec<f64>,
    /// [sin θ_i, cos θ_i] at the current state (carried by rotation, see [`HEADING_ANCHOR`]), and
    /// at the current RK4 stage.
    sc0: Vec<[f64; 2]>,
    sc_stage: Vec<[f64; 2]>,
    /// (v, ω) applied at the start of the last step.
    vw: Vec<[f64; 2]>,
    /// 1/(1 + |N_i| + s_i0) of (7.3.7) per UAV for the step's sensing graph.
    inv_count: Vec<f64>,
    /// Sampling periods stepped.
    periods: u64,
    /// Obstacles `(x, y, R)` at the current stage: the static ones (set once), then the moving
    /// ones at the stage's time.
    obstacles_now: Vec<[f64; 3]>,
}

impl Formation {
    /// A formation at t = 0 from validated parameters.
    pub fn new(p: &FormationParams) -> Result<Self, SimError> {
        p.validate()?;
        let n = p.starts.len();
        let offsets = if p.shape == Shape::Custom { p.offsets.clone() } else { shape_offsets(p.shape, n, p.spacing) };
        let (lagrange, sigma, xd) = match p.trajectory {
            TrajectoryKind::Waypoints => {
                let w = &p.waypoints;
                (Some(Lagrange::new(w)), (w[w.len() - 1][0] - w[0][0]).signum(), w[0][0])
            }
            TrajectoryKind::Circle => (None, 1.0, 0.0),
        };
        let mut senses_leader = vec![false; n];
        for &i in &p.leader_sensed_by {
            senses_leader[i] = true;
        }
        let z = vec![[0.0; 3]; n];
        let mut f = Formation {
            p: p.clone(),
            offsets,
            lagrange,
            sigma,
            q: p.starts.clone(),
            xd,
            t: 0.0,
            rng: Rng::new(p.seed),
            senses_leader,
            nbr: Csr::default(),
            rep: Csr::default(),
            grid: SpatialGrid::new(1.0),
            pts: Vec::with_capacity(n),
            matrix: u8::MAX,
            zeta: vec![[0.0; 2]; n],
            phi: vec![[0.0; 2]; n],
            k: [z.clone(), z.clone(), z.clone(), z.clone()],
            stage_q: z,
            turns: vec![0.0; n],
            sc0: p.starts.iter().map(|q| sin_cos2(q[2])).collect(),
            sc_stage: vec![[0.0; 2]; n],
            vw: vec![[0.0; 2]; n],
            inv_count: vec![1.0; n],
            periods: 0,
            obstacles_now: p
                .obstacles
                .iter()
                .copied()
                .chain(p.moving_obstacles.iter().map(|m| [m.x, m.y, m.radius]))
                .collect(),
        };
        f.sample_graph();
        let (q, sc, xd) = (f.q.clone(), f.sc0.clone(), f.xd);
        f.eval(&q, &sc, xd, 0.0, 0, true);
        Ok(f)
    }

    /// Time, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// `(x, y, θ)` per UAV.
    pub fn poses(&self) -> &[[f64; 3]] {
        &self.q
    }

    /// (v, ω) per UAV applied in the last step (at t = 0: the law at the start).
    pub fn controls(&self) -> &[[f64; 2]] {
        &self.vw
    }

    /// max_i ‖ζ_i‖ at the current state, miles.
    pub fn formation_error(&self) -> f64 {
        let fr = self.frame(self.t, self.xd);
        let l = self.p.offset_l;
        let mut m: f64 = 0.0;
        for (i, q) in self.q.iter().enumerate() {
            let d = self.offsets[i];
            let phi = [q[0] + l * q[2].cos(), q[1] + l * q[2].sin()];
            let want = [fr.o[0] + d[0] * fr.e1[0] + d[1] * fr.e2[0], fr.o[1] + d[0] * fr.e1[1] + d[1] * fr.e2[1]];
            m = m.max(super::norm([phi[0] - want[0], phi[1] - want[1]]));
        }
        m
    }

    /// Desired φ_i^d of each UAV (its slot) and the leader pose (x, y, heading of e1).
    pub fn slots(&self) -> (Vec<Vec2>, [f64; 3]) {
        let fr = self.frame(self.t, self.xd);
        let s = self
            .offsets
            .iter()
            .map(|d| [fr.o[0] + d[0] * fr.e1[0] + d[1] * fr.e2[0], fr.o[1] + d[0] * fr.e1[1] + d[1] * fr.e2[1]])
            .collect();
        (s, [fr.o[0], fr.o[1], fr.e1[1].atan2(fr.e1[0])])
    }

    /// Current sensing edges (j, i): UAV i senses UAV j (0-based; the leader is not listed).
    pub fn edges(&self) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for i in 0..self.q.len() {
            for &j in self.nbr.row(i) {
                out.push((j, i as u32));
            }
        }
        out
    }

    /// Leader ẋ^d of (7.3.8) with the sign reading (0 past the last waypoint), from
    /// `inv_n = 1/√(1 + y′(xd)²)` there.
    fn xd_rate_from_inv_norm(&self, xd: f64, inv_n: f64) -> f64 {
        let last = self.p.waypoints[self.p.waypoints.len() - 1][0];
        if (xd - last) * self.sigma >= 0.0 {
            return 0.0;
        }
        self.sigma * self.p.cruise_speed * inv_n
    }

    /// The Frenet frame at time t (circle) or leader abscissa xd (waypoints).
    fn frame(&self, t: f64, xd: f64) -> Frame {
        self.frame_and_rate(t, xd).0
    }

    /// [`Formation::frame`] and the leader's ẋ^d (0 for the circle) together: (7.3.8) is
    /// evaluated once.
    #[inline(always)]
    fn frame_and_rate(&self, t: f64, xd: f64) -> (Frame, f64) {
        match &self.lagrange {
            None => {
                // Section 7.3.3: φ^d = (x_c + R cos ωt, y_c + R sin ωt).
                let (w, r, c) = (self.p.circle_rate, self.p.circle_radius, self.p.circle_centre);
                let (s, co) = (w * t).sin_cos();
                let e1 = [-s, co];
                let e2 = [co, s];
                let frame = Frame {
                    o: [c[0] + r * co, c[1] + r * s],
                    od: [r * w * e1[0], r * w * e1[1]],
                    e1,
                    e2,
                    e1d: [-w * e2[0], -w * e2[1]],
                    e2d: [w * e1[0], w * e1[1]],
                };
                (frame, 0.0)
            }
            Some(lg) => {
                // (7.3.8) and its Frenet frame; e1 along the motion, e2 = e1 turned +90°.
                let (y, y1, y2) = lg.eval(xd);
                let n2 = 1.0 + y1 * y1;
                let inv_n = 1.0 / n2.sqrt();
                let e1 = [self.sigma * inv_n, self.sigma * y1 * inv_n];
                let e2 = [-e1[1], e1[0]];
                let xr = self.xd_rate_from_inv_norm(xd, inv_n);
                let kappa = xr * y2 / n2;
                let frame = Frame {
                    o: [xd, y],
                    od: [xr, y1 * xr],
                    e1,
                    e2,
                    e1d: [kappa * e2[0], kappa * e2[1]],
                    e2d: [-kappa * e1[0], -kappa * e1[1]],
                };
                (frame, xr)
            }
        }
    }

    /// Samples the sensing graph and the repulsion candidates at the current state.
    fn sample_graph(&mut self) {
        let n = self.q.len();
        self.nbr.clear();
        match self.p.sensing {
            SensingMode::Switching => {
                let m = self.rng.below(3);
                self.matrix = m as u8;
                for i in 0..n {
                    let j = SWITCHING_PARENTS[m][i];
                    if j != usize::MAX {
                        self.nbr.idx.push(j as u32);
                    }
                    self.nbr.close_row();
                }
            }
            SensingMode::Range => {
                self.matrix = u8::MAX;
                self.pts.clear();
                self.pts.extend(self.q.iter().map(|q| [q[0], q[1]]));
                self.grid.rebuild(&self.pts, self.p.sensing_range.max(self.p.elastic_range));
                for i in 0..n {
                    let nbr = &mut self.nbr;
                    self.grid.for_each_within(self.pts[i], self.p.sensing_range, i, |j, _| nbr.idx.push(j as u32));
                    let s = self.nbr.start[i] as usize;
                    self.nbr.idx[s..].sort_unstable();
                    self.nbr.close_row();
                }
            }
        }
        for i in 0..n {
            let count = 1.0 + self.nbr.row(i).len() as f64 + if self.senses_leader[i] { 1.0 } else { 0.0 };
            self.inv_count[i] = 1.0 / count;
        }
        // Repulsion candidates on φ: within l plus the farthest two UAVs can close in one step.
        let l = self.p.offset_l;
        self.pts.clear();
        self.pts.extend(self.q.iter().zip(&self.sc0).map(|(q, &[s, c])| [q[0] + l * c, q[1] + l * s]));
        let vmax = self.vw.iter().map(|w| w[0].abs() + w[1].abs() * l).fold(0.0, f64::max);
        // Capped at 2l: a transient fast enough to exceed it is not resolved by dt anyway, and an
        // unbounded reach would turn the grid query into an all-pairs scan.
        let reach = self.p.elastic_range + (2.0 * vmax * self.p.dt).min(self.p.elastic_range);
        self.rep.clear();
        if n < SCAN_BELOW {
            // A small team: each pair once, rows in index order (as the grid's scan gives them).
            let r2 = reach * reach;
            let mut rows = [0u32; SCAN_BELOW];
            for i in 0..n {
                for j in i + 1..n {
                    if super::dist2(self.pts[j], self.pts[i]) <= r2 {
                        rows[i] |= 1 << j;
                        rows[j] |= 1 << i;
                    }
                }
            }
            for mut bits in rows.into_iter().take(n) {
                while bits != 0 {
                    self.rep.idx.push(bits.trailing_zeros());
                    bits &= bits - 1;
                }
                self.rep.close_row();
            }
            return;
        }
        self.grid.rebuild(&self.pts, reach);
        for i in 0..n {
            let rep = &mut self.rep;
            self.grid.for_each_within(self.pts[i], reach, i, |j, _| rep.idx.push(j as u32));
            self.rep.close_row();
        }
    }

    /// Writes q̇ of every UAV into `self.k[stage]` and returns ẋ^d, at stage state `(q, xd, t)`
    /// with `sc[i]` = [sin θ_i, cos θ_i]. With `applied` it also stores the law as the applied (v, ω).
    fn eval(&mut self, q: &[[f64; 3]], sc: &[[f64; 2]], xd: f64, t: f64, stage: usize, applied: bool) -> f64 {
        let p = &self.p;
        let l = p.offset_l;
        let (fr, xdr) = self.frame_and_rate(t, xd);
        let n = q.len();
        for i in 0..n {
            let [s, c] = sc[i];
            // (7.3.1): φ_i = (x_i + L cos θ_i, y_i + L sin θ_i).
            self.phi[i] = [q[i][0] + l * c, q[i][1] + l * s];
            let d = self.offsets[i];
            // (7.3.2): φ_i^d = φ^d + d_i1 e1 + d_i2 e2; (7.3.3): ζ_i = φ_i − φ_i^d.
            let want = [fr.o[0] + d[0] * fr.e1[0] + d[1] * fr.e2[0], fr.o[1] + d[0] * fr.e1[1] + d[1] * fr.e2[1]];
            self.zeta[i] = [self.phi[i][0] - want[0], self.phi[i][1] - want[1]];
        }
        let contact_uav = 2.0 * (p.uav_radius + l);
        let kc = p.kc;
        let inv_l = 1.0 / l;
        // Pairs at d² ≥ l² are outside the elastic range and skipped before the root: √(fl(l²)) = l
        // exactly (binary floating point), so this drops only pairs that `d < l` would drop.
        let l2 = p.elastic_range * p.elastic_range;
        for (o, m) in self.obstacles_now[p.obstacles.len()..].iter_mut().zip(&p.moving_obstacles) {
            let c = m.at(t);
            *o = [c[0], c[1], m.radius];
        }
        for i in 0..n {
            // (7.3.7): u_i = Σ_j s_ij/(Σ_k s_ik) K_c (s_ij η_j), η_j = ζ_j (C_i = I), η_0 = 0.
            let row = self.nbr.row(i);
            let mut sum = self.zeta[i];
            for &j in row {
                let z = self.zeta[j as usize];
                sum[0] += z[0];
                sum[1] += z[1];
            }
            let avg = [sum[0] * self.inv_count[i], sum[1] * self.inv_count[i]];
            let mut u = [kc[0][0] * avg[0] + kc[0][1] * avg[1], kc[1][0] * avg[0] + kc[1][1] * avg[1]];
            // (7.3.9): u_i′ = u_i + Σ ρ1(‖D_ik‖) D_ik/‖D_ik‖ + Σ ρ2(‖E_ik‖) E_ik/‖E_ik‖, ρ capped.
            let rho = |d: f64, contact: f64| -> f64 {
                if d >= p.elastic_range {
                    0.0
                } else if d <= contact {
                    p.rho_max
                } else {
                    (p.alpha * (p.elastic_range - d) / (d - contact)).min(p.rho_max)
                }
            };
            for &k in self.rep.row(i) {
                let dv = [self.phi[i][0] - self.phi[k as usize][0], self.phi[i][1] - self.phi[k as usize][1]];
                let d2 = dv[0] * dv[0] + dv[1] * dv[1];
                if d2 >= l2 {
                    continue;
                }
                let d = d2.sqrt();
                if d < p.elastic_range && d > 1e-12 {
                    let r = rho(d, contact_uav) / d;
                    u[0] += r * dv[0];
                    u[1] += r * dv[1];
                }
            }
            for o in &self.obstacles_now {
                // (7.3.9): E_ik = φ_i − o_k, ρ2 with contact r_i + L + R_k (see the readings).
                let ev = [self.phi[i][0] - o[0], self.phi[i][1] - o[1]];
                let d2 = ev[0] * ev[0] + ev[1] * ev[1];
                if d2 >= l2 {
                    continue;
                }
                let d = d2.sqrt();
                if d < p.elastic_range && d > 1e-12 {
                    let r = rho(d, p.uav_radius + l + o[2]) / d;
                    u[0] += r * ev[0];
                    u[1] += r * ev[1];
                }
            }
            // φ̇_i^d = φ̇^d + d_i1 ė1 + d_i2 ė2; (7.3.3): γ_i = φ̇_i^d − ζ_i + u_i′.
            let d = self.offsets[i];
            let g = [
                fr.od[0] + d[0] * fr.e1d[0] + d[1] * fr.e2d[0] - self.zeta[i][0] + u[0],
                fr.od[1] + d[0] * fr.e1d[1] + d[1] * fr.e2d[1] - self.zeta[i][1] + u[1],
            ];
            // Inverse of (7.3.1)'s matrix: v = cos θ γ1 + sin θ γ2, ω = (−sin θ γ1 + cos θ γ2)/L.
            let [s, c] = sc[i];
            let mut v = c * g[0] + s * g[1];
            let mut w = (-s * g[0] + c * g[1]) * inv_l;
            if p.limits {
                v = v.clamp(p.v_min, p.v_max);
                w = w.clamp(-p.omega_max, p.omega_max);
            }
            if applied {
                self.vw[i] = [v, w];
            }
            // (7.1.1).
            self.k[stage][i] = [v * c, v * s, w];
        }
        xdr
    }

    /// One sampling period dt: sample the sensing graph, then integrate (7.1.1) under the law and
    /// x^d with RK4 over the period, the graph held.
    ///
    /// The law's ω = (…)/L turns a UAV far from its slot fast (tens of rad/s at the start of the
    /// Fig. 7.9–7.11 runs, with L = 0.1), and one RK4 step of dt would not resolve that turn (a
    /// mile off in the first seconds, tested): what is left of the period is split into equal
    /// substeps by the bounds of [`FormationParams::max_turn`] at the rates at each substep's
    /// start, and a substep whose turn rate changes too much within it is halved (one substep for
    /// the whole period once the formation flies).
    pub fn step(&mut self) -> Result<(), SimError> {
        let dt = self.p.dt;
        if self.periods % HEADING_ANCHOR == 0 {
            self.headings_now();
        }
        self.periods += 1;
        self.sample_graph();
        let t_end = self.t + dt;
        let mut left = dt - self.substep(dt, true)?;
        while left > 1e-9 * dt {
            left -= self.substep(left, false)?;
        }
        self.t = t_end;
        Ok(())
    }

    /// `sc0` ← [sin θ_i, cos θ_i] of the current state.
    fn headings_now(&mut self) {
        self.sc0.clear();
        self.sc0.extend(self.q.iter().map(|q| sin_cos2(q[2])));
    }

    /// One RK4 substep from the current state, of at most `left` s; returns its length.
    /// `first`: the first substep of the period (its law is the applied (v, ω)).
    fn substep(&mut self, left: f64, first: bool) -> Result<f64, SimError> {
        let n = self.q.len();
        let q0 = std::mem::take(&mut self.q);
        let sc0 = std::mem::take(&mut self.sc0);
        let (t, x0) = (self.t, self.xd);
        let mut xk = [0.0; 4];
        let mut sq = std::mem::take(&mut self.stage_q);
        let mut sc = std::mem::take(&mut self.sc_stage);
        let mut turns = std::mem::take(&mut self.turns);
        xk[0] = self.eval(&q0, &sc0, x0, t, 0, first);
        // Equal substeps over what is left of the period, none turning a UAV more than max_turn
        // (|ω| h) nor relaxing its heading by more than 10 max_turn (h |φ̇_i| / L, the rate at
        // which θ_i settles onto the law's direction: the stiff part of (7.3.1) inverted), at the
        // law's rates here. The second bound resolves the start, where UAVs far from their slots
        // fly fast along a heading that is nearly right.
        let (l, max_turn) = (self.p.offset_l, self.p.max_turn);
        // (The largest relaxation rate is taken from the largest |φ̇|²: √, /L and ×0.1 are
        // monotone, so this is the largest of the per-UAV rates exactly.)
        let (omega, phi2) = self.k[0].iter().fold((0.0f64, 0.0f64), |(w, p2), k| {
            (w.max(k[2].abs()), p2.max(k[0] * k[0] + k[1] * k[1] + l * l * k[2] * k[2]))
        });
        let rate = omega.max(0.1 * (phi2.sqrt() / l));
        let turn = rate * left;
        let min_dt = left / MAX_SUBSTEPS as f64;
        let mut dt = if turn <= max_turn { left } else { (left / (turn / max_turn).ceil()).max(min_dt) };
        // A substep over which a UAV's turn rate changes by more than max_turn/4 (ω from its
        // first and last stages, times h) is redone at half the length: a repulsion (7.3.9) that
        // sets in within the substep, which the rates at its start do not show.
        loop {
            for (stage, h) in [(1usize, 0.5 * dt), (2, 0.5 * dt), (3, dt)] {
                for i in 0..n {
                    let kp = self.k[stage - 1][i];
                    let dth = h * kp[2];
                    sq[i] = [q0[i][0] + h * kp[0], q0[i][1] + h * kp[1], q0[i][2] + dth];
                    turns[i] = dth;
                }
                // sin, cos of θ_i + hθ̇ by the angle-addition formulas from the step's start.
                rotate_each(&sc0, |i| q0[i][2], &turns, &mut sc);
                xk[stage] = self.eval(&sq, &sc, x0 + h * xk[stage - 1], t + h, stage, false);
            }
            let change = (0..n).fold(0.0f64, |m, i| m.max((self.k[3][i][2] - self.k[0][i][2]).abs())) * dt;
            if change <= 0.25 * max_turn || dt <= min_dt {
                break;
            }
            dt = (dt * 0.5).max(min_dt);
        }
        self.sc_stage = sc;
        self.turns = turns;
        let (mut q1, mut sc1) = (q0, sc0);
        for (i, (qi, sci)) in q1.iter_mut().zip(&mut sc1).enumerate() {
            let th0 = qi[2];
            for c in 0..3 {
                qi[c] += dt / 6.0 * (self.k[0][i][c] + 2.0 * self.k[1][i][c] + 2.0 * self.k[2][i][c] + self.k[3][i][c]);
            }
            if !(qi[0].is_finite() && qi[1].is_finite() && qi[2].is_finite()) {
                return Err(SimError::Diverged { t: t + dt, what: format!("UAV {} state", i + 1) });
            }
            // sin, cos of the new heading by rotating the old ones through θ1 − θ0 (the library
            // past 0.1 rad); `step` re-anchors them on the library every HEADING_ANCHOR periods.
            *sci = rotate(*sci, th0, qi[2] - th0);
        }
        self.q = q1;
        self.sc0 = sc1;
        self.stage_q = sq;
        self.xd = x0 + dt / 6.0 * (xk[0] + 2.0 * xk[1] + 2.0 * xk[2] + xk[3]);
        if let Some(last) = self.p.waypoints.last().filter(|_| self.lagrange.is_some()) {
            if (self.xd - last[0]) * self.sigma > 0.0 {
                self.xd = last[0];
            }
        }
        self.t = t + dt;
        Ok(dt)
    }
}

/// [sin θ, cos θ] are carried from substep to substep by rotation (a few ulp a step) and
/// recomputed by the library every this many sampling periods, so that rounding cannot build up.
const HEADING_ANCHOR: u64 = 16;

/// At most this many substeps per sampling period.
pub const MAX_SUBSTEPS: usize = 4096;

/// {initial, final, max} of max_i ‖ζ_i‖ over a run, miles.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ErrorStats {
    /// At t = 0.
    pub initial: f64,
    /// At the end.
    pub final_: f64,
    /// Largest over the recorded samples.
    pub max: f64,
}

/// Scalar results of a formation run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FormationMetrics {
    /// max_i ‖ζ_i‖.
    pub formation_error: ErrorStats,
    /// Envelope radius r, miles.
    pub uav_radius: f64,
    /// Least distance between two UAV positions (x, y) over every step, miles.
    pub min_separation: f64,
    /// Least ‖(x, y) − o_k(t)‖ − R_k − r over every step, static and moving obstacles, miles
    /// (∞ without obstacles).
    pub min_obstacle_clearance: f64,
}

/// A recorded formation flight.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FormationRun {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// One track per UAV; v, ω are the law at the start of the step that ended at the sample
    /// (at t = 0: the law at the start).
    pub uavs: Vec<UavTrack>,
    /// φ_i^d per UAV per sample (the slots), miles.
    pub slots: Vec<Vec<Vec2>>,
    /// Virtual leader (x, y, heading) per sample.
    pub leader: Vec<[f64; 3]>,
    /// Sensing matrix index (0..3 = S1..S3) of the step that ended at the sample, `u8::MAX` in
    /// range mode.
    pub matrix: Vec<u8>,
    /// Sensing edges (j, i) per sample: i senses j.
    pub edges: Vec<Vec<(u32, u32)>>,
    /// max_i ‖ζ_i‖ per sample, miles.
    pub error: Vec<f64>,
    /// Least distance between two UAV positions per sample, miles (∞ for one UAV).
    pub separation: Vec<f64>,
    /// Least ‖(x, y) − o_k(t)‖ − R_k − r over UAVs and obstacles (static and moving) per
    /// sample, miles (∞ without obstacles).
    pub clearance: Vec<f64>,
    /// Results.
    pub metrics: FormationMetrics,
}

impl FormationRun {
    /// Named signals `uav<i>.x|y|theta|v|omega`, and `formation.error`.
    pub fn to_run(&self) -> Run {
        let mut cols = Vec::new();
        for (i, u) in self.uavs.iter().enumerate() {
            for (n, v) in [("x", &u.x), ("y", &u.y), ("theta", &u.theta), ("v", &u.v), ("omega", &u.omega)] {
                let group = if n == "v" || n == "omega" { "input" } else { "state" };
                cols.push((format!("uav{}.{n}", i + 1), group.to_string(), v.clone()));
            }
        }
        cols.push(("formation.error".into(), "error".into(), self.error.clone()));
        Run::from_columns(self.t.clone(), cols)
    }
}

/// Least pairwise distance of the UAV positions, through the grid (pairs within `cap` only).
fn min_pair_distance(grid: &mut SpatialGrid, pts: &[Vec2], cap: f64) -> f64 {
    if pts.len() < SCAN_BELOW {
        // A small team: each pair once (the grid would scan all points from each); the least
        // pair within the cap is the least pair, if it is within the cap.
        let m = super::min_pair_dist2(pts);
        return if m <= cap * cap { m.sqrt() } else { f64::INFINITY };
    }
    let mut m = f64::INFINITY;
    grid.rebuild(pts, cap);
    for (i, p) in pts.iter().enumerate() {
        grid.for_each_within(*p, cap, i, |_, d2| m = m.min(d2));
    }
    // √ is monotone and correctly rounded: the root of the least square is the least distance.
    m.sqrt()
}

/// Flies the formation over the horizon at fixed dt and records every `record_every` steps.
pub fn run_formation(p: &FormationParams) -> Result<FormationRun, SimError> {
    let mut f = Formation::new(p)?;
    let n = p.starts.len();
    let steps = (p.horizon / p.dt).round() as usize;
    let mut run = FormationRun {
        t: Vec::new(),
        uavs: vec![UavTrack::default(); n],
        slots: Vec::new(),
        leader: Vec::new(),
        matrix: Vec::new(),
        edges: Vec::new(),
        error: Vec::new(),
        separation: Vec::new(),
        clearance: Vec::new(),
        metrics: FormationMetrics {
            formation_error: ErrorStats { initial: 0.0, final_: 0.0, max: 0.0 },
            uav_radius: p.uav_radius,
            min_separation: f64::INFINITY,
            min_obstacle_clearance: f64::INFINITY,
        },
    };
    let mut grid = SpatialGrid::new(1.0);
    let mut pts = Vec::with_capacity(n);
    let cap = 4.0 * p.elastic_range.max(p.uav_radius);
    // (separation, clearance) at the current state; the minima over steps go into the metrics.
    let mut check = |f: &Formation, m: &mut FormationMetrics| -> (f64, f64) {
        pts.clear();
        pts.extend(f.poses().iter().map(|q| [q[0], q[1]]));
        let sep = min_pair_distance(&mut grid, &pts, cap);
        m.min_separation = m.min_separation.min(sep);
        let t = f.time();
        let moving = p.moving_obstacles.iter().map(|d| {
            let c = d.at(t);
            [c[0], c[1], d.radius]
        });
        let mut clear = f64::INFINITY;
        for o in p.obstacles.iter().copied().chain(moving) {
            // The nearest UAV by squared distance; √ and the subtractions are monotone (and
            // correctly rounded), so this is the least of the per-UAV clearances exactly.
            let d2 = pts.iter().fold(f64::INFINITY, |m, q| m.min((q[0] - o[0]).powi(2) + (q[1] - o[1]).powi(2)));
            clear = clear.min(d2.sqrt() - o[2] - p.uav_radius);
        }
        m.min_obstacle_clearance = m.min_obstacle_clearance.min(clear);
        (sep, clear)
    };
    let record = |f: &Formation, run: &mut FormationRun, (sep, clear): (f64, f64)| {
        run.separation.push(sep);
        run.clearance.push(clear);
        run.t.push(f.time());
        for (i, (q, w)) in f.poses().iter().zip(f.controls()).enumerate() {
            let u = &mut run.uavs[i];
            u.x.push(q[0]);
            u.y.push(q[1]);
            u.theta.push(q[2]);
            u.v.push(w[0]);
            u.omega.push(w[1]);
        }
        let (slots, leader) = f.slots();
        run.slots.push(slots);
        run.leader.push(leader);
        run.matrix.push(f.matrix);
        run.edges.push(f.edges());
        let e = f.formation_error();
        run.error.push(e);
        run.metrics.formation_error.max = run.metrics.formation_error.max.max(e);
    };
    let now = check(&f, &mut run.metrics);
    run.metrics.formation_error.initial = f.formation_error();
    record(&f, &mut run, now);
    for k in 1..=steps {
        f.step()?;
        let now = check(&f, &mut run.metrics);
        if k % p.record_every == 0 || k == steps {
            record(&f, &mut run, now);
        }
    }
    run.metrics.formation_error.final_ = f.formation_error();
    Ok(run)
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
    fn lagrange_interpolates_7_3_8() {
        let w = [[10.0, 30.0], [30.0, 45.0], [50.0, 40.0], [70.0, 25.0], [85.0, 15.0]];
        let lg = Lagrange::new(&w);
        for p in w {
            assert!((lg.eval(p[0]).0 - p[1]).abs() < 1e-9);
        }
        // Derivatives against central differences.
        let x = 41.3;
        let h = 1e-4;
        let d1 = (lg.eval(x + h).0 - lg.eval(x - h).0) / (2.0 * h);
        let d2 = (lg.eval(x + h).1 - lg.eval(x - h).1) / (2.0 * h);
        assert!((lg.eval(x).1 - d1).abs() < 1e-6 && (lg.eval(x).2 - d2).abs() < 1e-6);
    }

    #[test]
    fn frame_rates_match_finite_differences() {
        for traj in [TrajectoryKind::Circle, TrajectoryKind::Waypoints] {
            let p = FormationParams { trajectory: traj, ..Default::default() };
            let f = Formation::new(&p).unwrap();
            let (t, xd, h) = (3.0, 27.0, 1e-5);
            // The leader's ẋ^d of (7.3.8) (0 for the circle).
            let r = f.frame_and_rate(t, xd).1;
            let a = f.frame(t - h, xd - h * r);
            let b = f.frame(t + h, xd + h * r);
            let c = f.frame(t, xd);
            for k in 0..2 {
                assert!(((b.o[k] - a.o[k]) / (2.0 * h) - c.od[k]).abs() < 1e-6, "{traj:?} od");
                assert!(((b.e1[k] - a.e1[k]) / (2.0 * h) - c.e1d[k]).abs() < 1e-6, "{traj:?} e1d");
                assert!(((b.e2[k] - a.e2[k]) / (2.0 * h) - c.e2d[k]).abs() < 1e-6, "{traj:?} e2d");
            }
            let speed = c.od[0].hypot(c.od[1]);
            let want = if traj == TrajectoryKind::Circle { p.circle_radius * p.circle_rate } else { p.cruise_speed };
            assert!((speed - want).abs() < 1e-12);
        }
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
        assert_eq!(e(FormationParams { waypoints: w, ..Default::default() }), "singular");
    }
}
