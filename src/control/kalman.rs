//! Kalman filters that turn noisy sensor readings into the estimates the controllers use.
//!
//! The state is split into decoupled two-state filters, one per axis:
//! - translation, per world axis: [position, velocity], driven by the
//!   accelerometer (rotated to the world frame with the estimated attitude,
//!   gravity added back), corrected by position fixes;
//! - rotation, per body axis: [angle, rate], driven by the commanded angular
//!   acceleration (known input), corrected by gyro readings at every step and
//!   by attitude readings at the attitude-loop rate. The angle-rate coupling uses
//!   the small-angle approximation (Euler rates ~ body rates), which holds for
//!   the tilt limit used here; the attitude fixes bound its error.
//!
//! The three axes of a filter share one model, one process noise and one
//! measurement schedule, and a linear Kalman filter's covariance does not
//! depend on the measured values, so the three 2x2 covariances (nalgebra) are
//! always equal: [`Kf2x3`] keeps and propagates one, and one gain serves the
//! three axes. The result is the same, bit for bit, as three separate filters,
//! at a third of the covariance work in a loop that runs at 1 kHz.

use glam::DVec3;
use nalgebra::Matrix2;

/// Three linear two-state Kalman filters (one per axis) with scalar
/// measurements and a shared covariance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kf2x3 {
    /// First state of each axis (position or angle).
    pub x0: DVec3,
    /// Second state of each axis, the first one's derivative (velocity or rate).
    pub x1: DVec3,
    /// Estimate covariance of [x0, x1], the same for every axis.
    pub p: Matrix2<f64>,
}

impl Kf2x3 {
    /// Filters starting at `x0`, `x1` with diagonal covariance `var0`.
    pub fn new(x0: DVec3, x1: DVec3, var0: f64) -> Self {
        Self {
            x0,
            x1,
            p: Matrix2::identity() * var0,
        }
    }

    /// Prediction over `dt_s` for x' = [x1, u] with input `u` (per axis, the
    /// second state's derivative) and white-noise spectral density `q` on that
    /// derivative: x = F x + B u, P = F P F^T + Q with F = [1 dt; 0 1], B = [dt^2/2; dt].
    #[inline]
    pub fn predict(&mut self, dt_s: f64, u: DVec3, q: f64) {
        let dt = dt_s;
        let dt2 = dt * dt;
        self.x0 += dt * self.x1 + 0.5 * dt2 * u;
        self.x1 += dt * u;
        // F P F^T written out (P symmetric); Q of the continuous white-noise model.
        let (p00, p01, p11) = (self.p[(0, 0)], self.p[(0, 1)], self.p[(1, 1)]);
        let n00 = p00 + 2.0 * dt * p01 + dt2 * p11 + q * dt2 * dt * (1.0 / 3.0);
        let n01 = p01 + dt * p11 + q * dt2 * 0.5;
        let n11 = p11 + q * dt;
        self.p = Matrix2::new(n00, n01, n01, n11);
    }

    /// Scalar update per axis measuring state component `idx` (0 or 1, H = e_idx),
    /// with innovations z - x_idx and measurement variance `r`.
    #[inline]
    pub fn update(&mut self, idx: usize, innovation: DVec3, r: f64) {
        let s = self.p[(idx, idx)] + r;
        if !(s > 0.0 && s.is_finite()) {
            return;
        }
        let (ph0, ph1) = (self.p[(0, idx)], self.p[(1, idx)]);
        let (k0, k1) = (ph0 / s, ph1 / s);
        self.x0 += k0 * innovation;
        self.x1 += k1 * innovation;
        // P = (I - K H) P = P - K (H P); symmetric by construction for scalar H = e_idx.
        self.p[(0, 0)] -= k0 * ph0;
        self.p[(0, 1)] -= k0 * ph1;
        self.p[(1, 0)] -= k1 * ph0;
        self.p[(1, 1)] -= k1 * ph1;
    }
}

/// Measurement and process noise used by the filters (standard deviations).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilterTuning {
    /// Position fix noise (m).
    pub pos_std_m: f64,
    /// Attitude reading noise (rad).
    pub att_std_rad: f64,
    /// Gyro noise (rad/s).
    pub gyro_std_rad_s: f64,
    /// Translational process noise: spectral density of the acceleration
    /// input's error (accelerometer noise, attitude error) (m^2/s^3).
    pub accel_psd: f64,
    /// Rotational process noise: angular-acceleration spectral density (rad^2/s^3).
    pub ang_accel_psd: f64,
}

/// Smallest measurement variance, so a noise-free sensor does not divide by zero.
const MIN_VAR: f64 = 1e-12;

/// Position and velocity estimate in the world frame.
#[derive(Clone, Debug)]
pub struct TranslationFilter {
    axes: Kf2x3,
}

impl TranslationFilter {
    /// Starts at a known position, at rest.
    pub fn new(pos_world_m: DVec3) -> Self {
        Self {
            axes: Kf2x3::new(pos_world_m, DVec3::ZERO, 1e-4),
        }
    }

    /// Time update over `dt_s` with the measured world acceleration (m/s^2).
    pub fn predict(&mut self, t: &FilterTuning, acc_world_m_s2: DVec3, dt_s: f64) {
        self.axes.predict(dt_s, acc_world_m_s2, t.accel_psd);
    }

    /// Correction with a position fix.
    pub fn update_position(&mut self, t: &FilterTuning, pos_world_m: DVec3) {
        let r = (t.pos_std_m * t.pos_std_m).max(MIN_VAR);
        self.axes.update(0, pos_world_m - self.axes.x0, r);
    }

    /// Estimated position (m).
    pub fn pos_world_m(&self) -> DVec3 {
        self.axes.x0
    }

    /// Estimated velocity (m/s).
    pub fn vel_world_m_s(&self) -> DVec3 {
        self.axes.x1
    }
}

/// Attitude (roll, pitch, yaw) and body-rate estimate.
#[derive(Clone, Debug)]
pub struct RotationFilter {
    axes: Kf2x3,
}

impl RotationFilter {
    /// Starts level and still at yaw `yaw_rad`.
    pub fn new(yaw_rad: f64) -> Self {
        Self {
            axes: Kf2x3::new(DVec3::new(0.0, 0.0, yaw_rad), DVec3::ZERO, 1e-4),
        }
    }

    /// Time update over `dt_s` with the commanded angular acceleration (rad/s^2).
    pub fn predict(&mut self, t: &FilterTuning, ang_accel_cmd_rad_s2: DVec3, dt_s: f64) {
        self.axes.predict(dt_s, ang_accel_cmd_rad_s2, t.ang_accel_psd);
    }

    /// Correction with a gyro reading (rad/s).
    pub fn update_gyro(&mut self, t: &FilterTuning, rates_body_rad_s: DVec3) {
        let r = (t.gyro_std_rad_s * t.gyro_std_rad_s).max(MIN_VAR);
        self.axes.update(1, rates_body_rad_s - self.axes.x1, r);
    }

    /// Correction with an attitude reading (roll, pitch, yaw in rad).
    pub fn update_attitude(&mut self, t: &FilterTuning, euler_rad: DVec3) {
        let r = (t.att_std_rad * t.att_std_rad).max(MIN_VAR);
        let d = euler_rad - self.axes.x0;
        let innovation = DVec3::new(wrap_angle(d.x), wrap_angle(d.y), wrap_angle(d.z));
        self.axes.update(0, innovation, r);
        self.axes.x0.z = wrap_angle(self.axes.x0.z);
    }

    /// Estimated roll, pitch, yaw (rad).
    pub fn euler_rad(&self) -> DVec3 {
        self.axes.x0
    }

    /// Estimated body rates (rad/s).
    pub fn rates_body_rad_s(&self) -> DVec3 {
        self.axes.x1
    }
}

/// Wraps an angle to [-pi, pi).
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if (-PI..PI).contains(&a) {
        return a; // the common case, without a floating-point remainder
    }
    (a + PI).rem_euclid(TAU) - PI
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_measurement_converges() {
        let t = FilterTuning {
            pos_std_m: 0.1,
            att_std_rad: 0.01,
            gyro_std_rad_s: 0.01,
            accel_psd: 1.0,
            ang_accel_psd: 1.0,
        };
        let mut f = TranslationFilter::new(DVec3::ZERO);
        for _ in 0..500 {
            f.predict(&t, DVec3::ZERO, 0.02);
            f.update_position(&t, DVec3::new(1.0, 2.0, 3.0));
        }
        assert!((f.pos_world_m() - DVec3::new(1.0, 2.0, 3.0)).length() < 1e-3);
        assert!(f.vel_world_m_s().length() < 1e-3);
    }

    /// The shared-covariance filter against three textbook filters written
    /// with nalgebra's general matrix products (x = F x + B u,
    /// P = F P F^T + Q, K = P H^T / (H P H^T + r)), each with its own covariance.
    #[test]
    fn shared_covariance_matches_three_textbook_filters() {
        use nalgebra::{Matrix1x2, Vector2};
        let (dt, q, r): (f64, f64, f64) = (0.004, 2.0, 0.01);
        let f = Matrix2::new(1.0, dt, 0.0, 1.0);
        let b = Vector2::new(0.5 * dt * dt, dt);
        let qm = Matrix2::new(q * dt.powi(3) / 3.0, q * dt * dt / 2.0, q * dt * dt / 2.0, q * dt);
        let start = DVec3::new(1.0, -2.0, 0.5);
        let mut shared = Kf2x3::new(start, DVec3::ZERO, 1e-4);
        let mut x: [Vector2<f64>; 3] = std::array::from_fn(|i| Vector2::new(start[i], 0.0));
        let mut p = [Matrix2::identity() * 1e-4; 3];
        for k in 0..400 {
            let u = DVec3::new((k as f64 * 0.1).sin(), 0.3, -(k as f64 * 0.05).cos());
            shared.predict(dt, u, q);
            let idx = k % 2;
            let z = DVec3::new(0.01 * k as f64, (k as f64 * 0.2).cos(), -1.0);
            let measured = if idx == 0 { shared.x0 } else { shared.x1 };
            shared.update(idx, z - measured, r);
            let h = if idx == 0 {
                Matrix1x2::new(1.0, 0.0)
            } else {
                Matrix1x2::new(0.0, 1.0)
            };
            for i in 0..3 {
                x[i] = f * x[i] + b * u[i];
                p[i] = f * p[i] * f.transpose() + qm;
                let innovation_var = (h * p[i] * h.transpose())[(0, 0)] + r;
                let gain = p[i] * h.transpose() / innovation_var;
                x[i] += gain * (z[i] - (h * x[i])[(0, 0)]);
                p[i] = (Matrix2::identity() - gain * h) * p[i];
            }
        }
        for i in 0..3 {
            assert!(
                (shared.x0[i] - x[i][0]).abs() < 1e-9,
                "axis {i}: {} vs {}",
                shared.x0[i],
                x[i][0]
            );
            assert!(
                (shared.x1[i] - x[i][1]).abs() < 1e-9,
                "axis {i}: {} vs {}",
                shared.x1[i],
                x[i][1]
            );
            assert!(
                (shared.p - p[i]).abs().max() < 1e-12,
                "axis {i}: {:?} vs {:?}",
                shared.p,
                p[i]
            );
        }
    }

    #[test]
    fn wrap_angle_is_in_range() {
        for a in [-10.0, -3.2, 0.0, 3.2, 10.0] {
            let w = wrap_angle(a);
            assert!((-std::f64::consts::PI..std::f64::consts::PI).contains(&w));
            assert!(((a - w) / std::f64::consts::TAU).fract().abs() < 1e-9);
        }
    }
}
