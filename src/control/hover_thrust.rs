//! A hover-thrust estimator after PX4's `mc_hover_thrust_estimator`: a
//! one-state EKF on the normalised thrust that holds the vehicle in hover.
//!
//! Normalised thrust is the collective thrust over the airframe's maximum
//! (`VehicleParams::max_thrust_n`), so the estimate is what PX4 calls
//! `hover_thrust` and publishes as `hover_thrust_estimate`.
//!
//! - State: the hover thrust Th, a random walk: P grows by q² dt² per
//!   prediction (q: [`HoverThrustSettings::process_noise_per_s`]).
//! - Measurement: the vertical acceleration (up positive, m/s²) against the
//!   model a_z = g T / Th − g, T the thrust produced, projected on the vertical.
//! - Gate: a measurement whose normalised innovation squared exceeds
//!   gate² is not fused; when the low-passed signed test ratio stays above 0.2
//!   (measurements keep being rejected on one side), the variance is bumped
//!   by 1000 q² dt² so the filter recovers from a jump in the true hover thrust.
//! - Measurement noise R learnt from the residuals (Akhlaghi et al. 2017),
//!   clamped to [1, 400] (m/s²)², and scaled up at speed, where drag biases
//!   the model.
//! - The estimate is clamped to the nominal hover thrust ± the range setting;
//!   [`HoverThrustEstimator`] calls it valid once its variance stayed under
//!   0.001 for 2 s.
//!
//! Defaults are PX4's (`HTE_HT_NOISE`, `HTE_ACC_GATE`, `HTE_HT_ERR_INIT`,
//! `HTE_VXY_THR`, `HTE_VZ_THR`, `HTE_THR_RANGE`), and it runs at PX4's 50 Hz.

use serde::{Deserialize, Serialize};

use crate::model::GRAVITY_M_S2;

/// Settings of the estimator, PX4's parameters by their meaning.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HoverThrustSettings {
    /// Process noise of the hover thrust, 1σ (normalised thrust / s; `HTE_HT_NOISE`).
    pub process_noise_per_s: f64,
    /// Innovation gate (standard deviations; `HTE_ACC_GATE`).
    pub gate_sd: f64,
    /// Initial 1σ of the hover thrust (normalised thrust; `HTE_HT_ERR_INIT`).
    pub initial_std: f64,
    /// Horizontal speed above which R is scaled up (m/s; `HTE_VXY_THR`).
    pub speed_xy_threshold_m_s: f64,
    /// Vertical speed above which R is scaled up (m/s; `HTE_VZ_THR`).
    pub speed_z_threshold_m_s: f64,
    /// The estimate stays within the nominal hover thrust ± this (normalised; `HTE_THR_RANGE`).
    pub range: f64,
}

impl Default for HoverThrustSettings {
    fn default() -> Self {
        Self {
            process_noise_per_s: 0.0036,
            gate_sd: 3.0,
            initial_std: 0.1,
            speed_xy_threshold_m_s: 10.0,
            speed_z_threshold_m_s: 2.0,
            range: 0.2,
        }
    }
}

/// Time constant of the residual's low-pass (removes its bias), s.
const LPF_TIME_CONSTANT_S: f64 = 1.0;
/// Time constant of the measurement-noise learning, s.
const NOISE_LEARNING_TIME_CONSTANT_S: f64 = 2.0;
/// The learnt acceleration variance is kept in this band, (m/s²)².
const ACC_VAR_RANGE: (f64, f64) = (1.0, 400.0);
/// The acceleration variance the filter starts from, (m/s²)².
const ACC_VAR_INITIAL: f64 = 5.0;

/// The one-state EKF itself (PX4's `ZeroOrderHoverThrustEkf`).
#[derive(Clone, Debug, PartialEq)]
pub struct HoverThrustEkf {
    hover_thrust: f64,
    hover_thrust_min: f64,
    hover_thrust_max: f64,
    state_var: f64,
    process_var: f64,
    gate_sd: f64,
    acc_var: f64,
    acc_var_scale: f64,
    dt_s: f64,
    innov: f64,
    innov_var: f64,
    innov_test_ratio: f64,
    residual_lpf: f64,
    signed_innov_test_ratio_lpf: f64,
}

impl HoverThrustEkf {
    /// A filter started at `nominal` (normalised), with `settings`.
    pub fn new(nominal: f64, settings: &HoverThrustSettings) -> Self {
        let hover_thrust_min = (nominal - settings.range).clamp(0.1, 0.8);
        let hover_thrust_max = (nominal + settings.range).clamp(0.2, 0.9);
        Self {
            hover_thrust: nominal.clamp(hover_thrust_min, hover_thrust_max),
            hover_thrust_min,
            hover_thrust_max,
            state_var: settings.initial_std * settings.initial_std,
            process_var: settings.process_noise_per_s * settings.process_noise_per_s,
            gate_sd: settings.gate_sd,
            acc_var: ACC_VAR_INITIAL,
            acc_var_scale: 1.0,
            dt_s: 0.02,
            innov: 0.0,
            innov_var: 0.0,
            innov_test_ratio: 0.0,
            residual_lpf: 0.0,
            signed_innov_test_ratio_lpf: 0.0,
        }
    }

    /// The state is constant: only its variance grows.
    pub fn predict(&mut self, dt_s: f64) {
        self.state_var += self.process_var * dt_s * dt_s;
        self.dt_s = dt_s;
    }

    /// Scales the measurement noise's standard deviation by `scale` (≥ 1 at speed).
    pub fn set_measurement_noise_scale(&mut self, scale: f64) {
        self.acc_var_scale = scale * scale;
    }

    /// Fuses a vertical acceleration (m/s², up positive) measured while the
    /// normalised vertical thrust was `thrust`.
    pub fn fuse_acc_z(&mut self, acc_z_m_s2: f64, thrust: f64) {
        let h = self.jacobian(thrust);
        let r = self.acc_var * self.acc_var_scale;
        let innov_var = (h * self.state_var * h + r).max(r);
        let innov = acc_z_m_s2 - self.predicted_acc_z(thrust);
        let gain = self.state_var * h / innov_var;
        let test_ratio = innov * innov / (self.gate_sd * self.gate_sd * innov_var);
        let mut residual = innov;
        if test_ratio < 1.0 {
            self.hover_thrust = (self.hover_thrust + gain * innov).clamp(self.hover_thrust_min, self.hover_thrust_max);
            self.state_var = ((1.0 - gain * h) * self.state_var).clamp(1e-10, 1.0);
            // The residual differs from the innovation: the state moved.
            residual = acc_z_m_s2 - self.predicted_acc_z(thrust);
        } else if self.signed_innov_test_ratio_lpf.abs() > 0.2 {
            // Measurements rejected for a while: the hover thrust jumped or the
            // filter diverges; inflate the variance to recover.
            self.state_var += 1e3 * self.process_var * self.dt_s * self.dt_s;
        }
        let alpha = self.dt_s / (LPF_TIME_CONSTANT_S + self.dt_s);
        self.residual_lpf = (1.0 - alpha) * self.residual_lpf + alpha * residual;
        let signed = (innov.signum() * test_ratio).clamp(-1.0, 1.0);
        self.signed_innov_test_ratio_lpf = (1.0 - alpha) * self.signed_innov_test_ratio_lpf + alpha * signed;
        let beta = self.dt_s / (NOISE_LEARNING_TIME_CONSTANT_S + self.dt_s);
        let unbiased = residual - self.residual_lpf;
        self.acc_var = ((1.0 - beta) * self.acc_var + beta * (unbiased * unbiased + h * self.state_var * h))
            .clamp(ACC_VAR_RANGE.0, ACC_VAR_RANGE.1);
        self.innov = innov;
        self.innov_var = innov_var;
        self.innov_test_ratio = test_ratio;
    }

    fn jacobian(&self, thrust: f64) -> f64 {
        -GRAVITY_M_S2 * thrust / (self.hover_thrust * self.hover_thrust)
    }

    fn predicted_acc_z(&self, thrust: f64) -> f64 {
        GRAVITY_M_S2 * thrust / self.hover_thrust - GRAVITY_M_S2
    }

    /// The hover-thrust estimate (normalised).
    pub fn hover_thrust(&self) -> f64 {
        self.hover_thrust
    }

    /// Its variance (normalised thrust²).
    pub fn hover_thrust_var(&self) -> f64 {
        self.state_var
    }

    /// The last innovation (m/s²).
    pub fn innovation(&self) -> f64 {
        self.innov
    }

    /// The last innovation's variance ((m/s²)²).
    pub fn innovation_var(&self) -> f64 {
        self.innov_var
    }

    /// The last normalised innovation squared over the gate² (< 1: fused).
    pub fn innovation_test_ratio(&self) -> f64 {
        self.innov_test_ratio
    }

    /// The learnt acceleration noise variance ((m/s²)²).
    pub fn accel_noise_var(&self) -> f64 {
        self.acc_var
    }
}

/// Variance under which the estimate may become valid (normalised thrust²).
const VALID_VAR: f64 = 0.001;
/// How long the variance must stay under [`VALID_VAR`] (s).
const VALID_AFTER_S: f64 = 2.0;

/// The EKF as PX4's module runs it: the speed-dependent noise scale and the
/// validity hysteresis.
#[derive(Clone, Debug, PartialEq)]
pub struct HoverThrustEstimator {
    settings: HoverThrustSettings,
    ekf: HoverThrustEkf,
    valid: bool,
    /// How long the validity condition has held (s).
    valid_for_s: f64,
}

impl HoverThrustEstimator {
    /// An estimator started at `nominal` (normalised hover thrust).
    pub fn new(nominal: f64, settings: HoverThrustSettings) -> Self {
        Self {
            settings,
            ekf: HoverThrustEkf::new(nominal, &settings),
            valid: false,
            valid_for_s: 0.0,
        }
    }

    /// One 50 Hz update in the air: `acc_z_m_s2` the vertical acceleration (up
    /// positive), `thrust` the normalised thrust produced projected on the
    /// vertical, `speed_xy_m_s` and `speed_z_m_s` the speeds that scale the noise.
    pub fn update(&mut self, dt_s: f64, acc_z_m_s2: f64, thrust: f64, speed_xy_m_s: f64, speed_z_m_s: f64) {
        if !(dt_s > 0.001 && dt_s < 1.0 && acc_z_m_s2.is_finite() && thrust.is_finite()) {
            return;
        }
        self.ekf.predict(dt_s);
        let s = &self.settings;
        let coeff_z = (speed_z_m_s.abs() - s.speed_z_threshold_m_s + 1.0).max(1.0);
        let coeff_xy = (speed_xy_m_s - s.speed_xy_threshold_m_s + 1.0).max(1.0);
        self.ekf.set_measurement_noise_scale(coeff_xy.max(coeff_z));
        self.ekf.fuse_acc_z(acc_z_m_s2, thrust);
        let condition =
            self.ekf.hover_thrust_var() < VALID_VAR && (self.valid || self.ekf.innovation_test_ratio() < 1.0);
        if condition {
            self.valid_for_s += dt_s;
        } else {
            self.valid_for_s = 0.0;
            self.valid = false;
        }
        if self.valid_for_s >= VALID_AFTER_S - 1e-9 {
            self.valid = true;
        }
    }

    /// Whether the estimate may be used.
    pub fn is_valid(&self) -> bool {
        self.valid
    }

    /// The filter, for its estimate and statistics.
    pub fn ekf(&self) -> &HoverThrustEkf {
        &self.ekf
    }
}

#[cfg(test)]
#[path = "hover_thrust_tests.rs"]
mod tests;
