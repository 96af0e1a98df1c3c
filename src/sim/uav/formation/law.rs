//! The cooperative formation law of section 7.3 for one team, at one RK4 stage: the offset
//! point φ_i of (7.3.1), the error ζ_i = φ_i − φ_i^d of (7.3.3), the consensus term (7.3.7) over
//! the sensed neighbours, the repulsion (7.3.9) from the candidate UAVs and the obstacles, and
//! (7.3.1)'s matrix inverted to (v_i, ω_i); the unicycle (7.1.1) gives the rates.

use super::candidates::RepulsionCandidates;
use super::params::{shape_offsets, FormationParams, Shape};
use super::sensing::SensingGraph;
use super::trajectory::Frame;
use crate::sim::robust::uav::SensedError;
use crate::sim::uav::Vec2;

/// One RK4 stage's input to the law.
#[derive(Debug, Clone, Copy)]
pub struct StageState<'a> {
    /// `(x, y, θ)` per UAV.
    pub q: &'a [[f64; 3]],
    /// [sin θ_i, cos θ_i] per UAV.
    pub sc: &'a [[f64; 2]],
    /// Time, s (moving obstacles are placed at it).
    pub t: f64,
    /// The leader's Frenet frame at the stage.
    pub frame: Frame,
}

/// The law's offsets and work buffers for one team.
#[derive(Debug, Clone)]
pub struct CooperativeLaw {
    /// (d_i1, d_i2) of (7.3.2) per UAV, miles.
    offsets: Vec<Vec2>,
    /// Obstacles `(x, y, R)` at the current stage: the static ones (set once), then the moving
    /// ones at the stage's time.
    obstacles_now: Vec<[f64; 3]>,
    /// φ_i of (7.3.1) at the current stage.
    phi: Vec<Vec2>,
    /// ζ_i of (7.3.3) at the current stage.
    zeta: Vec<Vec2>,
    /// The neighbours' η_j = ζ_j as they arrive over late links (issue 18): measured some
    /// periods before; `None`: the current stage's (the text).
    delayed: Option<Vec<Vec2>>,
    /// How many UAVs' (v, ω) the limits clamped at the last evaluation that stored them.
    clamped: usize,
    /// The sampling period the sensing noise is drawn for (issue 18; unused without noise).
    period: u64,
}

impl CooperativeLaw {
    /// The law of validated parameters.
    pub fn new(p: &FormationParams) -> Self {
        let n = p.starts.len();
        let offsets = if p.shape == Shape::Custom { p.offsets.clone() } else { shape_offsets(p.shape, n, p.spacing) };
        CooperativeLaw {
            offsets,
            obstacles_now: p
                .obstacles
                .iter()
                .copied()
                .chain(p.moving_obstacles.iter().map(|m| [m.x, m.y, m.radius]))
                .collect(),
            phi: vec![[0.0; 2]; n],
            zeta: vec![[0.0; 2]; n],
            delayed: None,
            clamped: 0,
            period: 0,
        }
    }

    /// How many UAVs' (v, ω) `limits` clamped at the last evaluation that stored the applied
    /// controls (issue 18's `limit_violations`).
    pub fn clamped(&self) -> usize {
        self.clamped
    }

    /// The neighbours' ζ_j the consensus term (7.3.7) uses from now on: `Some` the late values
    /// that arrive (one per UAV), `None` the current stage's.
    pub fn set_delayed(&mut self, zeta: Option<&[Vec2]>) {
        match (zeta, &mut self.delayed) {
            (Some(z), Some(d)) => d.copy_from_slice(z),
            (Some(z), d) => *d = Some(z.to_vec()),
            (None, d) => *d = None,
        }
    }

    /// Starts sampling period `period`: the sensing noise's draws of this period hold from now on.
    pub fn begin_period(&mut self, period: u64) {
        self.period = period;
    }

    /// The error of what UAV `i` senses of `target` this period (`None`: exact sensing).
    #[inline]
    fn sensed(&self, p: &FormationParams, i: usize, target: usize) -> Option<SensedError> {
        p.noise.as_ref().map(|n| n.error(self.period, i, target))
    }

    /// (d_i1, d_i2) of (7.3.2) per UAV, miles.
    pub fn offsets(&self) -> &[Vec2] {
        &self.offsets
    }

    /// Writes q̇ = (v cos θ, v sin θ, ω) of every UAV under the law into `rates` at stage `s`,
    /// the sensing graph and the repulsion candidates held. With `applied` it also stores the
    /// law's (v, ω) there.
    #[inline]
    pub fn rates(
        &mut self,
        p: &FormationParams,
        s: StageState<'_>,
        graph: &SensingGraph,
        candidates: &RepulsionCandidates,
        rates: &mut [[f64; 3]],
        mut applied: Option<&mut [[f64; 2]]>,
    ) {
        let l = p.offset_l;
        let (q, sc, fr) = (s.q, s.sc, &s.frame);
        let n = q.len();
        if applied.is_some() {
            self.clamped = 0;
        }
        for i in 0..n {
            let [s, c] = sc[i];
            // (7.3.1): φ_i = (x_i + L cos θ_i, y_i + L sin θ_i).
            self.phi[i] = [q[i][0] + l * c, q[i][1] + l * s];
            // (7.3.2): φ_i^d = φ^d + d_i1 e1 + d_i2 e2; (7.3.3): ζ_i = φ_i − φ_i^d.
            let want = fr.slot(self.offsets[i]);
            self.zeta[i] = [self.phi[i][0] - want[0], self.phi[i][1] - want[1]];
        }
        let contact_uav = 2.0 * (p.uav_radius + l);
        let kc = p.kc;
        let inv_l = 1.0 / l;
        // Pairs at d² ≥ l² are outside the elastic range and skipped before the root: √(fl(l²)) = l
        // exactly (binary floating point), so this drops only pairs that `d < l` would drop.
        let l2 = p.elastic_range * p.elastic_range;
        for (o, m) in self.obstacles_now[p.obstacles.len()..].iter_mut().zip(&p.moving_obstacles) {
            let c = m.at(s.t);
            *o = [c[0], c[1], m.radius];
        }
        for i in 0..n {
            // (7.3.7): u_i = Σ_j s_ij/(Σ_k s_ik) K_c (s_ij η_j), η_j = ζ_j (C_i = I), η_0 = 0.
            let mut sum = self.zeta[i];
            for &j in graph.neighbours(i) {
                let mut z = match &self.delayed {
                    Some(d) => d[j as usize],
                    None => self.zeta[j as usize],
                };
                // Sensed (issue 18): η_j off by the error of the sensed φ_j − φ_i.
                if let Some(e) = self.sensed(p, i, j as usize) {
                    let (pi, pj) = (self.phi[i], self.phi[j as usize]);
                    let true_rel = [pj[0] - pi[0], pj[1] - pi[1]];
                    let seen = e.apply(true_rel);
                    z[0] += seen[0] - true_rel[0];
                    z[1] += seen[1] - true_rel[1];
                }
                sum[0] += z[0];
                sum[1] += z[1];
            }
            let inv_count = graph.inv_count(i);
            let avg = [sum[0] * inv_count, sum[1] * inv_count];
            let mut u = [kc[0][0] * avg[0] + kc[0][1] * avg[1], kc[1][0] * avg[0] + kc[1][1] * avg[1]];
            // (7.3.9): u_i′ = u_i + Σ ρ1(‖D_ik‖) D_ik/‖D_ik‖ + Σ ρ2(‖E_ik‖) E_ik/‖E_ik‖, ρ capped.
            for &k in candidates.row(i) {
                let mut dv = [self.phi[i][0] - self.phi[k as usize][0], self.phi[i][1] - self.phi[k as usize][1]];
                if let Some(e) = self.sensed(p, i, k as usize) {
                    dv = e.apply(dv);
                }
                let d2 = dv[0] * dv[0] + dv[1] * dv[1];
                if d2 >= l2 {
                    continue;
                }
                let d = d2.sqrt();
                if d < p.elastic_range && d > 1e-12 {
                    let r = repulsion(p, d, contact_uav) / d;
                    u[0] += r * dv[0];
                    u[1] += r * dv[1];
                }
            }
            for (ko, o) in self.obstacles_now.iter().enumerate() {
                // (7.3.9): E_ik = φ_i − o_k, ρ2 with contact r_i + L + R_k (see the readings).
                let mut ev = [self.phi[i][0] - o[0], self.phi[i][1] - o[1]];
                if let Some(e) = self.sensed(p, i, n + ko) {
                    ev = e.apply(ev);
                }
                let d2 = ev[0] * ev[0] + ev[1] * ev[1];
                if d2 >= l2 {
                    continue;
                }
                let d = d2.sqrt();
                if d < p.elastic_range && d > 1e-12 {
                    let r = repulsion(p, d, p.uav_radius + l + o[2]) / d;
                    u[0] += r * ev[0];
                    u[1] += r * ev[1];
                }
            }
            // φ̇_i^d = φ̇^d + d_i1 ė1 + d_i2 ė2; (7.3.3): γ_i = φ̇_i^d − ζ_i + u_i′.
            let slot_rate = fr.slot_rate(self.offsets[i]);
            let g = [slot_rate[0] - self.zeta[i][0] + u[0], slot_rate[1] - self.zeta[i][1] + u[1]];
            // Inverse of (7.3.1)'s matrix: v = cos θ γ1 + sin θ γ2, ω = (−sin θ γ1 + cos θ γ2)/L.
            let [s, c] = sc[i];
            let mut v = c * g[0] + s * g[1];
            let mut w = (-s * g[0] + c * g[1]) * inv_l;
            let mut clamped = false;
            if p.limits {
                let (v0, w0) = (v, w);
                v = v.clamp(p.v_min, p.v_max);
                w = w.clamp(-p.omega_max, p.omega_max);
                clamped = v != v0 || w != w0;
            }
            if let Some(vw) = applied.as_deref_mut() {
                vw[i] = [v, w];
                self.clamped += usize::from(clamped);
            }
            rates[i] = plant_rate(p, q[i], sc[i], v, w);
        }
    }
}

/// q̇ of (7.1.1) for a UAV at `q` (its heading's [sin, cos] `sc`) given the law's (v, ω): the
/// plant's loops scale them (issue 18's `parameter_error`) and the wind carries the UAV (the
/// air-relative speed is the law's v).
#[inline(always)]
pub fn plant_rate(p: &FormationParams, q: [f64; 3], sc: [f64; 2], v: f64, w: f64) -> [f64; 3] {
    let [s, c] = sc;
    let (v, w) = match &p.parameter_error {
        Some(e) => (v * (1.0 + e.speed_gain), w * (1.0 + e.turn_gain)),
        None => (v, w),
    };
    let mut r = [v * c, v * s, w];
    if let Some(f) = &p.wind {
        let a = f.velocity([q[0], q[1], 0.0]);
        r[0] += a[0];
        r[1] += a[1];
    }
    r
}

/// ρ of (7.3.9) at distance `d` with contact distance `contact`: α (l − d)/(d − contact) inside
/// the elastic range l, capped at `rho_max` (also at and inside contact), 0 beyond l.
#[inline(always)]
fn repulsion(p: &FormationParams, d: f64, contact: f64) -> f64 {
    if d >= p.elastic_range {
        0.0
    } else if d <= contact {
        p.rho_max
    } else {
        (p.alpha * (p.elastic_range - d) / (d - contact)).min(p.rho_max)
    }
}
