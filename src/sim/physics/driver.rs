//! The driver: the controllers' inputs (v₁, v₂) of (1.2.2), or (v, ω) of (1.2.1), turned into
//! motor targets.
//!
//! Car: φ̇ = v₂ is integrated into a commanded steering angle φ_c (clamped to ±`max_steer`), and
//! the two knuckles get the Ackermann angles of φ_c (the bicycle reading of (1.2.2): one virtual
//! front wheel at the front-axle midpoint, so that the instantaneous centre of rotation lies on
//! the rear axle at R = l / tan φ from its midpoint):
//! tan φ_L = l tan φ / (l − (w/2) tan φ), tan φ_R = l tan φ / (l + (w/2) tan φ) for track w.
//! The rear wheels turn at the speeds of their own circles about that centre (an electronic
//! differential): ω_{L,R} = v₁ (1 ∓ (w/2) tan φ / l) / r, so that the driven axle does not
//! scrub when the model's no-slip constraints hold.
//!
//! Differential drive (1.2.1): ω_{L,R} = (v ∓ ω b/2) / r for wheel separation b.

use super::car::CarTargets;

/// The knuckle angles (left, right) of virtual steering angle φ for wheelbase `l` and `track`.
pub fn ackermann(phi: f64, l: f64, track: f64) -> [f64; 2] {
    let t = phi.tan();
    let h = track / 2.0;
    [(l * t / (l - h * t)).atan(), (l * t / (l + h * t)).atan()]
}

/// The virtual steering angle of knuckle angles (left, right): each inverted,
/// tan φ = l tan φ_L / (l + (w/2) tan φ_L) = l tan φ_R / (l − (w/2) tan φ_R), and the two averaged.
pub fn virtual_steer(knuckles: [f64; 2], l: f64, track: f64) -> f64 {
    let h = track / 2.0;
    let (tl, tr) = (knuckles[0].tan(), knuckles[1].tan());
    let from_left = (l * tl / (l + h * tl)).atan();
    let from_right = (l * tr / (l - h * tr)).atan();
    0.5 * (from_left + from_right)
}

/// Rear-wheel spin rates (left, right), rad/s, for rear-axle speed `v1` at steering angle `phi`.
pub fn rear_spin(v1: f64, phi: f64, l: f64, track: f64, radius: f64) -> [f64; 2] {
    let k = track / 2.0 * phi.tan() / l;
    [v1 * (1.0 - k) / radius, v1 * (1.0 + k) / radius]
}

/// Wheel spin rates (left, right), rad/s, of a differential drive for (v, ω) of (1.2.1).
pub fn diff_drive_spin(v: f64, omega: f64, separation: f64, radius: f64) -> [f64; 2] {
    [(v - omega * separation / 2.0) / radius, (v + omega * separation / 2.0) / radius]
}

/// The car's driver: integrates v₂ into the commanded steering angle; the knuckles get its
/// Ackermann angles and their rates over the step (a feed-forward, so the position motors track
/// a steering ramp without lag).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarDriver {
    /// The commanded virtual steering angle φ_c, rad.
    pub phi: f64,
    /// Its bound, rad.
    pub max_steer: f64,
    /// Wheelbase l, m.
    pub wheelbase: f64,
    /// Track w, m.
    pub track: f64,
    /// Wheel radius r, m.
    pub radius: f64,
}

impl CarDriver {
    /// The targets for inputs (v₁, v₂) held over the next step of `dt` s: φ_c advances by
    /// v₂ dt first (clamped), the wheels follow the new φ_c.
    pub fn targets(&mut self, v1: f64, v2: f64, dt: f64) -> CarTargets {
        let before = ackermann(self.phi, self.wheelbase, self.track);
        self.phi = (self.phi + v2 * dt).clamp(-self.max_steer, self.max_steer);
        let steer = ackermann(self.phi, self.wheelbase, self.track);
        CarTargets {
            rear_spin: rear_spin(v1, self.phi, self.wheelbase, self.track, self.radius),
            steer,
            steer_rate: [(steer[0] - before[0]) / dt, (steer[1] - before[1]) / dt],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ackermann_angles_invert_to_the_virtual_angle() {
        for phi in [-0.8, -0.2, 0.0, 0.1, 0.7] {
            let k = ackermann(phi, 2.5, 1.5);
            assert!((virtual_steer(k, 2.5, 1.5) - phi).abs() < 1e-12, "{phi}");
            // Turning left the left (inner) wheel steers more.
            if phi > 0.0 {
                assert!(k[0] > phi && k[1] < phi);
            }
        }
        // Both wheels' normals meet on the rear axle: y = l / tan φ_i ± w/2 agree.
        let (l, w, phi) = (2.5_f64, 1.5_f64, 0.4_f64);
        let k = ackermann(phi, l, w);
        let centre = l / phi.tan();
        assert!((l / k[0].tan() + w / 2.0 - centre).abs() < 1e-12);
        assert!((l / k[1].tan() - w / 2.0 - centre).abs() < 1e-12);
    }

    #[test]
    fn rear_wheels_roll_on_their_circles() {
        let (l, w, r, phi, v) = (2.5_f64, 1.5_f64, 0.3_f64, 0.3_f64, 2.0_f64);
        let s = rear_spin(v, phi, l, w, r);
        let radius = l / phi.tan();
        // Angular rate of the chassis v tan φ / l, times each wheel's radius of turn.
        let yaw_rate = v * phi.tan() / l;
        assert!((s[0] * r - yaw_rate * (radius - w / 2.0)).abs() < 1e-12);
        assert!((s[1] * r - yaw_rate * (radius + w / 2.0)).abs() < 1e-12);
        let d = diff_drive_spin(1.0, 2.0, 0.5, 0.1);
        assert_eq!(d, [5.0, 15.0]);
    }
}
