//! A PID term with integrator clamping and conditional integration (anti-windup).

use serde::{Deserialize, Serialize};

/// Gains and limits of one PID loop. Units depend on the loop (documented at its use).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PidGains {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain (per second).
    pub ki: f64,
    /// Derivative gain (seconds).
    pub kd: f64,
    /// Bound on |ki * integral|, the integrator's share of the output.
    pub i_limit: f64,
    /// Bound on |output|.
    pub out_limit: f64,
    /// The integrator runs only while |error| <= this (integral separation:
    /// a large step is handled by P and D, so the integrator cannot wind up
    /// during the transient and overshoot).
    pub i_zone: f64,
}

/// State of one PID loop.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pid {
    /// The integrator's contribution ki * integral of the error, kept as a
    /// term (no division by ki per step, and bumpless when ki changes).
    i_term: f64,
}

impl Pid {
    /// Output for `error` and its time derivative `error_rate`, integrating over `dt_s`.
    ///
    /// The derivative is passed in (from the state estimate) rather than
    /// differenced, so a setpoint step gives no derivative kick and noise is not
    /// amplified. The integrator is clamped to `i_limit` and frozen while the
    /// output saturates in the direction the error would push it.
    #[inline(always)]
    pub fn update(&mut self, g: &PidGains, error: f64, error_rate: f64, dt_s: f64) -> f64 {
        let pd = g.kp * error + g.kd * error_rate;
        let unclamped = pd + self.i_term;
        let saturating = unclamped.abs() >= g.out_limit && unclamped.signum() == error.signum();
        if !saturating && g.ki > 0.0 && error.abs() <= g.i_zone {
            self.i_term = (self.i_term + g.ki * error * dt_s).clamp(-g.i_limit, g.i_limit);
        }
        (pd + self.i_term).clamp(-g.out_limit, g.out_limit)
    }

    /// The integrator's current contribution to the output.
    pub fn integral_term(&self) -> f64 {
        self.i_term
    }

    /// Moves the integrator's contribution by `delta`, within its limit: how
    /// a change of feed-forward elsewhere in the loop is absorbed without a
    /// jump in the output.
    pub fn shift_integral(&mut self, g: &PidGains, delta: f64) {
        self.i_term = (self.i_term + delta).clamp(-g.i_limit, g.i_limit);
    }

    /// Clears the integrator.
    pub fn reset(&mut self) {
        self.i_term = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrator_is_clamped() {
        let g = PidGains {
            kp: 0.0,
            ki: 1.0,
            kd: 0.0,
            i_limit: 2.0,
            out_limit: 10.0,
            i_zone: f64::INFINITY,
        };
        let mut pid = Pid::default();
        for _ in 0..1000 {
            pid.update(&g, 1.0, 0.0, 0.1);
        }
        assert!((pid.integral_term() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn output_is_clamped_and_integrator_freezes() {
        let g = PidGains {
            kp: 100.0,
            ki: 1.0,
            kd: 0.0,
            i_limit: 50.0,
            out_limit: 1.0,
            i_zone: f64::INFINITY,
        };
        let mut pid = Pid::default();
        let out = pid.update(&g, 1.0, 0.0, 1.0);
        assert_eq!(out, 1.0);
        assert_eq!(pid.integral_term(), 0.0);
    }
}

#[cfg(test)]
mod zone_tests {
    use super::*;

    #[test]
    fn integrator_waits_for_the_zone() {
        let g = PidGains {
            kp: 1.0,
            ki: 1.0,
            kd: 0.0,
            i_limit: 10.0,
            out_limit: 100.0,
            i_zone: 0.5,
        };
        let mut pid = Pid::default();
        pid.update(&g, 1.0, 0.0, 1.0);
        assert_eq!(pid.integral_term(), 0.0);
        pid.update(&g, 0.4, 0.0, 1.0);
        assert!((pid.integral_term() - 0.4).abs() < 1e-12);
    }
}
