//! Kalman filters that turn noisy sensor readings into the estimates the controllers use.
//!
//! The state is split into decoupled two-state filters (nalgebra 2x2 matrices),
//! which keeps a 1 kHz filter cheap:
//! - translation, per world axis: [position, velocity], driven by the
//!   accelerometer (rotated to the world frame with the estimated attitude,
//!   gravity added back), corrected by position fixes;
//! - rotation, per body axis: [angle, rate], driven by the commanded angular
//!   acceleration (known input), corrected by gyro readings at every step and
//!   by attitude readings at the attitude-loop rate. The angle-rate coupling uses
//!   the small-angle approximation (Euler rates ~ body rates), which holds for
//!   the tilt limit used here; the attitude fixes bound its error.

use glam::DVec3;
use nalgebra::{Matrix2, Vector2};

/// One linear two-state Kalman filter with scalar measurements.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kf2 {
    /// State estimate.
    pub x: Vector2<f64>,
    /// Estimate covariance.
    pub p: Matrix2<f64>,
}

impl Kf2 {
    /// Filter starting at `x0` with diagonal covariance `var0`.
    pub fn new(x0: [f64; 2], var0: f64) -> Self {
        Self {
            x: Vector2::new(x0[0], x0[1]),
            p: Matrix2::identity() * var0,
        }
    }

    /// Prediction over `dt_s` for x' = [x1, u] with input `u` (second-state
    /// derivative) and white-noise spectral density `q` on that derivative:
    /// x = F x + B u, P = F P F^T + Q with F = [1 dt; 0 1], B = [dt^2/2; dt].
    #[inline]
    pub fn predict(&mut self, dt_s: f64, u: f64, q: f64) {
        let dt = dt_s;
        let dt2 = dt * dt;
        self.x[0] += dt * self.x[1] + 0.5 * dt2 * u;
        self.x[1] += dt * u;
        // F P F^T written out (P symmetric); Q of the continuous white-noise model.
        let (p00, p01, p11) = (self.p[(0, 0)], self.p[(0, 1)], self.p[(1, 1)]);
        let n00 = p00 + 2.0 * dt * p01 + dt2 * p11 + q * dt2 * dt * (1.0 / 3.0);
        let n01 = p01 + dt * p11 + q * dt2 * 0.5;
        let n11 = p11 + q * dt;
        self.p = Matrix2::new(n00, n01, n01, n11);
    }

    /// Scalar update measuring state component `idx` (H = e_idx), with
    /// innovation z - x[idx] and measurement variance `r`.
    #[inline]
    pub fn update(&mut self, idx: usize, innovation: f64, r: f64) {
        let s = self.p[(idx, idx)] + r;
        if !(s > 0.0 && s.is_finite()) {
            return;
        }
        let ph: Vector2<f64> = self.p.column(idx).into_owned();
        let k = ph / s;
        self.x += k * innovation;
        // P = (I - K H) P = P - K (H P); symmetric by construction for scalar H = e_idx.
        self.p -= k * ph.transpose();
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
    axes: [Kf2; 3],
}

impl TranslationFilter {
    /// Starts at a known position, at rest.
    pub fn new(pos_world_m: DVec3) -> Self {
        Self {
            axes: std::array::from_fn(|i| Kf2::new([pos_world_m[i], 0.0], 1e-4)),
        }
    }

    /// Time update over `dt_s` with the measured world acceleration (m/s^2).
    pub fn predict(&mut self, t: &FilterTuning, acc_world_m_s2: DVec3, dt_s: f64) {
        for (i, kf) in self.axes.iter_mut().enumerate() {
            kf.predict(dt_s, acc_world_m_s2[i], t.accel_psd);
        }
    }

    /// Correction with a position fix.
    pub fn update_position(&mut self, t: &FilterTuning, pos_world_m: DVec3) {
        let r = (t.pos_std_m * t.pos_std_m).max(MIN_VAR);
        for (i, kf) in self.axes.iter_mut().enumerate() {
            let innovation = pos_world_m[i] - kf.x[0];
            kf.update(0, innovation, r);
        }
    }

    /// Estimated position (m).
    pub fn pos_world_m(&self) -> DVec3 {
        DVec3::new(self.axes[0].x[0], self.axes[1].x[0], self.axes[2].x[0])
    }

    /// Estimated velocity (m/s).
    pub fn vel_world_m_s(&self) -> DVec3 {
        DVec3::new(self.axes[0].x[1], self.axes[1].x[1], self.axes[2].x[1])
    }
}

/// Attitude (roll, pitch, yaw) and body-rate estimate.
#[derive(Clone, Debug)]
pub struct RotationFilter {
    axes: [Kf2; 3],
}

impl RotationFilter {
    /// Starts level and still at yaw `yaw_rad`.
    pub fn new(yaw_rad: f64) -> Self {
        Self {
            axes: [
                Kf2::new([0.0, 0.0], 1e-4),
                Kf2::new([0.0, 0.0], 1e-4),
                Kf2::new([yaw_rad, 0.0], 1e-4),
            ],
        }
    }

    /// Time update over `dt_s` with the commanded angular acceleration (rad/s^2).
    pub fn predict(&mut self, t: &FilterTuning, ang_accel_cmd_rad_s2: DVec3, dt_s: f64) {
        for (i, kf) in self.axes.iter_mut().enumerate() {
            kf.predict(dt_s, ang_accel_cmd_rad_s2[i], t.ang_accel_psd);
        }
    }

    /// Correction with a gyro reading (rad/s).
    pub fn update_gyro(&mut self, t: &FilterTuning, rates_body_rad_s: DVec3) {
        let r = (t.gyro_std_rad_s * t.gyro_std_rad_s).max(MIN_VAR);
        for (i, kf) in self.axes.iter_mut().enumerate() {
            let innovation = rates_body_rad_s[i] - kf.x[1];
            kf.update(1, innovation, r);
        }
    }

    /// Correction with an attitude reading (roll, pitch, yaw in rad).
    pub fn update_attitude(&mut self, t: &FilterTuning, euler_rad: DVec3) {
        let r = (t.att_std_rad * t.att_std_rad).max(MIN_VAR);
        for (i, kf) in self.axes.iter_mut().enumerate() {
            let innovation = wrap_angle(euler_rad[i] - kf.x[0]);
            kf.update(0, innovation, r);
        }
        self.axes[2].x[0] = wrap_angle(self.axes[2].x[0]);
    }

    /// Estimated roll, pitch, yaw (rad).
    pub fn euler_rad(&self) -> DVec3 {
        DVec3::new(self.axes[0].x[0], self.axes[1].x[0], self.axes[2].x[0])
    }

    /// Estimated body rates (rad/s).
    pub fn rates_body_rad_s(&self) -> DVec3 {
        DVec3::new(self.axes[0].x[1], self.axes[1].x[1], self.axes[2].x[1])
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

    #[test]
    fn wrap_angle_is_in_range() {
        for a in [-10.0, -3.2, 0.0, 3.2, 10.0] {
            let w = wrap_angle(a);
            assert!((-std::f64::consts::PI..std::f64::consts::PI).contains(&w));
            assert!(((a - w) / std::f64::consts::TAU).fract().abs() < 1e-9);
        }
    }
}
