//! One team's formation flight through time: the state (poses, the leader's abscissa x^d, the
//! applied controls), one sampling period at a time. Each period samples the sensing graph and
//! the repulsion candidates and integrates (7.1.1) under the law, and x^d, with RK4 in equal
//! substeps whose length the law's turn rates bound.

use super::candidates::RepulsionCandidates;
use super::headings::{HeadingSines, HeadingUpdate};
use super::law::{plant_rate, CooperativeLaw, StageState};
use super::params::FormationParams;
use super::sensing::SensingGraph;
use super::trajectory::LeaderPath;
use crate::sim::budget::StepBudget;
use crate::sim::robust::actuator::LaggedInput;
use crate::sim::uav::{norm, Vec2};
use crate::sim::SimError;

/// Which poses the law is evaluated at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Poses {
    /// The current state (a substep's first stage).
    State,
    /// The current RK4 stage.
    Stage,
}

/// At most this many substeps per sampling period.
pub const MAX_SUBSTEPS: usize = 4096;

/// Formation flight state: UAVs, the virtual leader, and reusable work buffers.
#[derive(Debug, Clone)]
pub struct Formation {
    p: FormationParams,
    leader: LeaderPath,
    law: CooperativeLaw,
    graph: SensingGraph,
    candidates: RepulsionCandidates,
    headings: HeadingSines,
    /// `(x, y, θ)` per UAV.
    q: Vec<[f64; 3]>,
    /// Leader abscissa x^d (waypoint trajectory).
    xd: f64,
    t: f64,
    /// q̇ per UAV at each of the four RK4 stages.
    k: [Vec<[f64; 3]>; 4],
    /// `(x, y, θ)` per UAV at the current RK4 stage.
    stage_q: Vec<[f64; 3]>,
    /// (v, ω) applied at the start of the last step.
    vw: Vec<[f64; 2]>,
    /// The substeps taken (every RK4 pass, redone halves included), against the flight's budget.
    budget: StepBudget,
    /// ζ_i at the start of the last `delay + 1` periods, oldest first (late links only).
    history: std::collections::VecDeque<Vec<Vec2>>,
    /// (UAV, period) pairs whose law the limits clamped.
    limit_violations: u64,
    /// Sampling periods begun (the key of the sensing noise's draws).
    period: u64,
    /// Each UAV's (v, ω) through its actuators (issue 18; empty without `actuators`).
    lags: Vec<[LaggedInput; 2]>,
    /// The period's inputs are held (the actuators' outputs in `vw`) instead of the law
    /// evaluated at every stage.
    holding: bool,
}

impl Formation {
    /// A formation at t = 0 from validated parameters.
    pub fn new(p: &FormationParams) -> Result<Self, SimError> {
        Self::with_heading_update(p, HeadingUpdate::Rotated)
    }

    /// [`Formation::new`] with the headings' sines moved on by `update` (the plain
    /// [`HeadingUpdate::Library`] path is the reference the scenes' rotation is tested against).
    pub fn with_heading_update(p: &FormationParams, update: HeadingUpdate) -> Result<Self, SimError> {
        p.validate()?;
        let n = p.starts.len();
        let leader = LeaderPath::new(p);
        let z = vec![[0.0; 3]; n];
        let mut f = Formation {
            p: p.clone(),
            xd: leader.start_abscissa(),
            leader,
            law: CooperativeLaw::new(p),
            graph: SensingGraph::new(p),
            candidates: RepulsionCandidates::new(n),
            headings: HeadingSines::new(&p.starts, update),
            q: p.starts.clone(),
            t: 0.0,
            k: [z.clone(), z.clone(), z.clone(), z.clone()],
            stage_q: z,
            vw: vec![[0.0; 2]; n],
            budget: StepBudget::with_limit(p.step_budget),
            history: Default::default(),
            limit_violations: 0,
            period: 0,
            lags: Vec::new(),
            holding: false,
        };
        f.sample_graph();
        f.law_rates(Poses::State, 0.0, f.xd, 0, true);
        if let Some(a) = p.actuators {
            // The actuators start settled on the law's first command.
            f.lags = f.vw.iter().map(|w| [LaggedInput::new(a.speed, w[0]), LaggedInput::new(a.turn, w[1])]).collect();
        }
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

    /// Which of S1–S3 holds this step (0..3, switching), `None` with range sensing.
    pub fn sensing_matrix(&self) -> Option<u8> {
        self.graph.matrix()
    }

    /// max_i ‖ζ_i‖ at the current state, miles.
    pub fn formation_error(&self) -> f64 {
        let fr = self.leader.frame(self.t, self.xd);
        let l = self.p.offset_l;
        let mut m: f64 = 0.0;
        for (q, d) in self.q.iter().zip(self.law.offsets()) {
            let phi = [q[0] + l * q[2].cos(), q[1] + l * q[2].sin()];
            let want = fr.slot(*d);
            m = m.max(norm([phi[0] - want[0], phi[1] - want[1]]));
        }
        m
    }

    /// Desired φ_i^d of each UAV (its slot) and the leader pose (x, y, heading of e1).
    pub fn slots(&self) -> (Vec<Vec2>, [f64; 3]) {
        let fr = self.leader.frame(self.t, self.xd);
        let s = self.law.offsets().iter().map(|d| fr.slot(*d)).collect();
        (s, [fr.o[0], fr.o[1], fr.e1[1].atan2(fr.e1[0])])
    }

    /// Current sensing edges (j, i): UAV i senses UAV j (0-based; the leader is not listed).
    pub fn edges(&self) -> Vec<(u32, u32)> {
        self.graph.edges()
    }

    /// The links lost in the current period, (j, i); j equal to the team's size is the leader.
    pub fn dropped_edges(&self) -> &[(u32, u32)] {
        self.graph.dropped()
    }

    /// (UAV, period) pairs whose (v, ω) the limits clamped so far, `None` without limits.
    pub fn limit_violations(&self) -> Option<u64> {
        self.p.limits.then_some(self.limit_violations)
    }

    /// Links lost so far, `None` with perfect links.
    pub fn links_dropped(&self) -> Option<u64> {
        self.graph.dropped_total()
    }

    /// With late links (`links.delay` = k > 0): records ζ_i = φ_i − φ_i^d of (7.3.3) at the
    /// period's start and hands the law the values measured k periods before (the oldest there is
    /// in the first k periods), which the consensus term (7.3.7) uses for the neighbours.
    fn delay_measurements(&mut self) {
        let Some(k) = self.p.links.map(|m| m.delay).filter(|&k| k > 0) else { return };
        let l = self.p.offset_l;
        let fr = self.leader.frame(self.t, self.xd);
        let mut z = if self.history.len() > k { self.history.pop_front().unwrap_or_default() } else { Vec::new() };
        z.clear();
        for ((q, &[s, c]), d) in self.q.iter().zip(self.headings.at_state()).zip(self.law.offsets()) {
            let want = fr.slot(*d);
            z.push([q[0] + l * c - want[0], q[1] + l * s - want[1]]);
        }
        self.history.push_back(z);
        self.law.set_delayed(self.history.front().map(Vec::as_slice));
    }

    /// Samples the sensing graph and the repulsion candidates at the current state.
    fn sample_graph(&mut self) {
        self.graph.sample(&self.q);
        // Repulsion candidates on φ: within l plus the farthest two UAVs can close in one step.
        let l = self.p.offset_l;
        let phi = self.q.iter().zip(self.headings.at_state()).map(|(q, &[s, c])| [q[0] + l * c, q[1] + l * s]);
        let vmax = self.vw.iter().map(|w| w[0].abs() + w[1].abs() * l).fold(0.0, f64::max);
        // Capped at 2l: a transient fast enough to exceed it is not resolved by dt anyway, and an
        // unbounded reach would turn the grid query into an all-pairs scan.
        let reach = self.p.elastic_range + (2.0 * vmax * self.p.dt).min(self.p.elastic_range);
        self.candidates.sample(phi, reach);
    }

    /// Writes q̇ of every UAV into `self.k[k]` and returns ẋ^d, at `poses`, time `t` and leader
    /// abscissa `xd`. With `applied` it also stores the law as the applied (v, ω).
    #[inline]
    fn law_rates(&mut self, poses: Poses, t: f64, xd: f64, k: usize, applied: bool) -> f64 {
        let (frame, xd_rate) = self.leader.frame_and_rate(t, xd);
        let (q, sc) = match poses {
            Poses::State => (&self.q, self.headings.at_state()),
            Poses::Stage => (&self.stage_q, self.headings.at_stage()),
        };
        if self.holding {
            // Held inputs (actuators on): the plant under the actuators' outputs.
            for ((r, (qi, sci)), w) in self.k[k].iter_mut().zip(q.iter().zip(sc)).zip(&self.vw) {
                *r = plant_rate(&self.p, *qi, *sci, w[0], w[1]);
            }
            return xd_rate;
        }
        let applied = if applied { Some(&mut self.vw[..]) } else { None };
        let stage = StageState { q, sc, t, frame };
        self.law.rates(&self.p, stage, &self.graph, &self.candidates, &mut self.k[k], applied);
        xd_rate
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
    ///
    /// With `actuators` (issue 18) the law is evaluated once at the period's start, its command
    /// passed through each input's lag and rate limit ([`LaggedInput`]) and the result held over
    /// the period, in substeps as above.
    pub fn step(&mut self) -> Result<(), SimError> {
        let dt = self.p.dt;
        self.period += 1;
        self.law.begin_period(self.period);
        self.headings.begin_period(&self.q);
        self.sample_graph();
        self.delay_measurements();
        let t_end = self.t + dt;
        let mut left = if self.lags.is_empty() {
            dt - self.substep(dt, true)?
        } else {
            self.holding = false;
            self.law_rates(Poses::State, self.t, self.xd, 0, true);
            for (w, lag) in self.vw.iter_mut().zip(&mut self.lags) {
                *w = [lag[0].step(w[0], dt), lag[1].step(w[1], dt)];
            }
            self.holding = true;
            dt
        };
        self.limit_violations += self.law.clamped() as u64;
        while left > 1e-9 * dt {
            left -= self.substep(left, false)?;
        }
        self.t = t_end;
        Ok(())
    }

    /// One RK4 substep from the current state, of at most `left` s; returns its length.
    /// `first`: the first substep of the period (its law is the applied (v, ω)).
    fn substep(&mut self, left: f64, first: bool) -> Result<f64, SimError> {
        let n = self.q.len();
        let (t, x0) = (self.t, self.xd);
        let mut xk = [0.0; 4];
        xk[0] = self.law_rates(Poses::State, t, x0, 0, first);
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
            self.budget.spend(1, t, "RK4 substeps of the formation flight (the law turns the UAVs too fast)")?;
            for (stage, h) in [(1usize, 0.5 * dt), (2, 0.5 * dt), (3, dt)] {
                let turns = self.headings.stage_turns();
                for i in 0..n {
                    let kp = self.k[stage - 1][i];
                    let dth = h * kp[2];
                    let q0 = self.q[i];
                    self.stage_q[i] = [q0[0] + h * kp[0], q0[1] + h * kp[1], q0[2] + dth];
                    turns[i] = dth;
                }
                self.headings.rotate_to_stage(&self.q);
                xk[stage] = self.law_rates(Poses::Stage, t + h, x0 + h * xk[stage - 1], stage, false);
            }
            let change = (0..n).fold(0.0f64, |m, i| m.max((self.k[3][i][2] - self.k[0][i][2]).abs())) * dt;
            if change <= 0.25 * max_turn || dt <= min_dt {
                break;
            }
            dt = (dt * 0.5).max(min_dt);
        }
        for i in 0..n {
            let qi = &mut self.q[i];
            let th0 = qi[2];
            for c in 0..3 {
                qi[c] += dt / 6.0 * (self.k[0][i][c] + 2.0 * self.k[1][i][c] + 2.0 * self.k[2][i][c] + self.k[3][i][c]);
            }
            if !(qi[0].is_finite() && qi[1].is_finite() && qi[2].is_finite()) {
                return Err(SimError::Diverged { t: t + dt, what: format!("UAV {} state", i + 1) });
            }
            // sin, cos of the new heading from the old ones (re-anchored at a period's start).
            let th1 = qi[2];
            self.headings.advance(i, th0, th1);
        }
        self.xd = self.leader.stop_at_last_waypoint(x0 + dt / 6.0 * (xk[0] + 2.0 * xk[1] + 2.0 * xk[2] + xk[3]));
        self.t = t + dt;
        Ok(dt)
    }
}
