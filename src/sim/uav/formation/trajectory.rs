//! The virtual leader of section 7.3.3 and its Frenet frame: a circle, or the Lagrange
//! polynomial (7.3.8) through the waypoints flown at V_s along x^d. The frame (origin φ^d, e1,
//! e2 and their rates) places each UAV's slot φ_i^d = φ^d + d_i1 e1 + d_i2 e2 (7.3.2).

use super::params::{FormationParams, TrajectoryKind};
use crate::sim::uav::Vec2;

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
    /// The polynomial through the waypoints `w` (x strictly monotone, at least two).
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
pub struct Frame {
    /// Origin φ^d, miles.
    pub o: Vec2,
    /// φ̇^d, mi/s.
    pub od: Vec2,
    /// Unit tangent e1.
    pub e1: Vec2,
    /// Unit normal e2.
    pub e2: Vec2,
    /// ė1, 1/s.
    pub e1d: Vec2,
    /// ė2, 1/s.
    pub e2d: Vec2,
}

impl Frame {
    /// The slot φ^d + d_1 e1 + d_2 e2 of offset `d` (7.3.2).
    #[inline(always)]
    pub fn slot(&self, d: Vec2) -> Vec2 {
        [self.o[0] + d[0] * self.e1[0] + d[1] * self.e2[0], self.o[1] + d[0] * self.e1[1] + d[1] * self.e2[1]]
    }

    /// The slot's velocity φ̇^d + d_1 ė1 + d_2 ė2 of offset `d`.
    #[inline(always)]
    pub fn slot_rate(&self, d: Vec2) -> Vec2 {
        [self.od[0] + d[0] * self.e1d[0] + d[1] * self.e2d[0], self.od[1] + d[0] * self.e1d[1] + d[1] * self.e2d[1]]
    }
}

/// The shape of the leader's path.
#[derive(Debug, Clone, PartialEq)]
enum PathShape {
    /// φ^d = (x_c + R cos ωt, y_c + R sin ωt).
    Circle { centre: Vec2, radius: f64, rate: f64 },
    /// (7.3.8) through the waypoints; `sigma` the sign of x_n − x_1, `last_x` = x_n.
    Waypoints { lagrange: Lagrange, sigma: f64, last_x: f64, cruise_speed: f64 },
}

/// The virtual leader's path: its Frenet frame at (t, x^d) and the rate ẋ^d of its abscissa.
#[derive(Debug, Clone, PartialEq)]
pub struct LeaderPath {
    shape: PathShape,
}

impl LeaderPath {
    /// The path of validated parameters.
    pub fn new(p: &FormationParams) -> Self {
        let shape = match p.trajectory {
            TrajectoryKind::Waypoints => {
                let w = &p.waypoints;
                PathShape::Waypoints {
                    lagrange: Lagrange::new(w),
                    sigma: (w[w.len() - 1][0] - w[0][0]).signum(),
                    last_x: w[w.len() - 1][0],
                    cruise_speed: p.cruise_speed,
                }
            }
            TrajectoryKind::Circle => {
                PathShape::Circle { centre: p.circle_centre, radius: p.circle_radius, rate: p.circle_rate }
            }
        };
        LeaderPath { shape }
    }

    /// x^d at t = 0: the first waypoint's x (0 for the circle, which does not use it).
    pub fn start_abscissa(&self) -> f64 {
        match &self.shape {
            PathShape::Waypoints { lagrange, .. } => lagrange.x1,
            PathShape::Circle { .. } => 0.0,
        }
    }

    /// x^d held at the last waypoint once the leader has passed it (the leader stops there).
    #[inline]
    pub fn stop_at_last_waypoint(&self, xd: f64) -> f64 {
        match self.shape {
            PathShape::Waypoints { sigma, last_x, .. } if (xd - last_x) * sigma > 0.0 => last_x,
            _ => xd,
        }
    }

    /// The Frenet frame at time t (circle) or leader abscissa xd (waypoints).
    pub fn frame(&self, t: f64, xd: f64) -> Frame {
        self.frame_and_rate(t, xd).0
    }

    /// [`LeaderPath::frame`] and the leader's ẋ^d (0 for the circle) together: (7.3.8) is
    /// evaluated once.
    #[inline(always)]
    pub fn frame_and_rate(&self, t: f64, xd: f64) -> (Frame, f64) {
        match &self.shape {
            &PathShape::Circle { centre: c, radius: r, rate: w } => {
                // Section 7.3.3: φ^d = (x_c + R cos ωt, y_c + R sin ωt).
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
            PathShape::Waypoints { lagrange: lg, sigma, .. } => {
                // (7.3.8) and its Frenet frame; e1 along the motion, e2 = e1 turned +90°.
                let sigma = *sigma;
                let (y, y1, y2) = lg.eval(xd);
                let n2 = 1.0 + y1 * y1;
                let inv_n = 1.0 / n2.sqrt();
                let e1 = [sigma * inv_n, sigma * y1 * inv_n];
                let e2 = [-e1[1], e1[0]];
                let xr = self.rate_from_inv_norm(xd, inv_n);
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

    /// The plain path to the leader's ẋ^d of (7.3.8) at `xd` (0 past the last waypoint and for
    /// the circle), on its own: [`LeaderPath::frame_and_rate`] gives the same bits without
    /// evaluating the polynomial twice.
    pub fn abscissa_rate(&self, xd: f64) -> f64 {
        match &self.shape {
            PathShape::Circle { .. } => 0.0,
            PathShape::Waypoints { lagrange, .. } => {
                let y1 = lagrange.eval(xd).1;
                let inv_n = 1.0 / (1.0 + y1 * y1).sqrt();
                self.rate_from_inv_norm(xd, inv_n)
            }
        }
    }

    /// Leader ẋ^d of (7.3.8) with the sign reading (0 past the last waypoint), from
    /// `inv_n = 1/√(1 + y′(xd)²)` there (0 for the circle).
    #[inline(always)]
    fn rate_from_inv_norm(&self, xd: f64, inv_n: f64) -> f64 {
        match self.shape {
            PathShape::Waypoints { sigma, last_x, cruise_speed, .. } => {
                if (xd - last_x) * sigma >= 0.0 {
                    return 0.0;
                }
                sigma * cruise_speed * inv_n
            }
            PathShape::Circle { .. } => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    /// The frame and ẋ^d together are the frame and the plain ẋ^d apart, bit for bit, along the
    /// waypoints (both directions, past the end too) and round the circle.
    #[test]
    fn frame_and_rate_is_the_frame_and_the_plain_rate() {
        let backwards: Vec<Vec2> = FormationParams::default().waypoints.iter().rev().copied().collect();
        for (traj, waypoints) in [
            (TrajectoryKind::Waypoints, FormationParams::default().waypoints),
            (TrajectoryKind::Waypoints, backwards),
            (TrajectoryKind::Circle, FormationParams::default().waypoints),
        ] {
            let path = LeaderPath::new(&FormationParams { trajectory: traj, waypoints, ..Default::default() });
            let mut stopped = 0;
            for k in 0..=400 {
                let (t, xd) = (0.37 * k as f64, 0.25 * k as f64);
                let (frame, rate) = path.frame_and_rate(t, xd);
                assert_eq!(frame, path.frame(t, xd), "{traj:?} at {xd}");
                assert_eq!(rate.to_bits(), path.abscissa_rate(xd).to_bits(), "{traj:?} at {xd}");
                stopped += usize::from(rate == 0.0);
            }
            assert!(stopped > 0, "{traj:?}: past the last waypoint (or the circle) the leader's x^d stops");
        }
    }

    #[test]
    fn frame_rates_match_finite_differences() {
        for traj in [TrajectoryKind::Circle, TrajectoryKind::Waypoints] {
            let p = FormationParams { trajectory: traj, ..Default::default() };
            let f = LeaderPath::new(&p);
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
}
