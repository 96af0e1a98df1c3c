//! The kinematic ghost: the ideal model of section 1.2 integrated with the very inputs the
//! physical vehicle receives, so that the distance between the two is the model's error.
//!
//! Inputs are held over each step (what the driver hands the motors) and the ghost takes one
//! RK4 step of the model per physics step.

use crate::sim::math::ode::Rk4;
use crate::sim::model::car::{Car, Drive};
use crate::sim::model::unicycle::Unicycle;
use crate::sim::model::ControlAffine;

/// The rear-drive car (1.2.2) as a ghost.
#[derive(Debug, Clone)]
pub struct CarGhost {
    /// (x, y, θ, φ).
    pub q: [f64; 4],
    car: Car,
    rk: Rk4,
}

impl CarGhost {
    /// A ghost at `q0` with wheelbase `l` (> 0, checked by the caller).
    pub fn new(q0: [f64; 4], l: f64) -> Self {
        CarGhost { q: q0, car: Car { wheelbase: l, drive: Drive::Rear }, rk: Rk4::new(4) }
    }

    /// One step of `dt` with (v₁, v₂) held.
    pub fn step(&mut self, v: [f64; 2], dt: f64) {
        let car = self.car;
        let mut f = |_t: f64, q: &[f64], dq: &mut [f64]| car.rhs(q, &v, dq);
        self.rk.step(&mut f, 0.0, &mut self.q, dt);
    }
}

/// The unicycle (1.2.1) as a ghost.
#[derive(Debug, Clone)]
pub struct UnicycleGhost {
    /// (x, y, θ).
    pub q: [f64; 3],
    rk: Rk4,
}

impl UnicycleGhost {
    /// A ghost at `q0`.
    pub fn new(q0: [f64; 3]) -> Self {
        UnicycleGhost { q: q0, rk: Rk4::new(3) }
    }

    /// One step of `dt` with (v, ω) held.
    pub fn step(&mut self, v: [f64; 2], dt: f64) {
        let mut f = |_t: f64, q: &[f64], dq: &mut [f64]| Unicycle.rhs(q, &v, dq);
        self.rk.step(&mut f, 0.0, &mut self.q, dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ghost_on_a_circle_comes_back() {
        // v = 1, φ = atan(l/R): a circle of radius R, one lap in 2πR s.
        let (l, radius) = (2.0_f64, 5.0_f64);
        let phi = (l / radius).atan();
        let mut g = CarGhost::new([0.0, 0.0, 0.0, phi], l);
        let dt = 1e-3;
        let steps = (2.0 * std::f64::consts::PI * radius / dt).round() as usize;
        for _ in 0..steps {
            g.step([1.0, 0.0], dt);
        }
        assert!(g.q[0].abs() < 1e-3 && g.q[1].abs() < 1e-3, "{:?}", g.q);
        let mut u = UnicycleGhost::new([0.0, 0.0, 0.0]);
        for _ in 0..1000 {
            u.step([1.0, 0.0], dt);
        }
        assert!((u.q[0] - 1.0).abs() < 1e-12);
    }
}
