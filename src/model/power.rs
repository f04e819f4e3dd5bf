//! The power model (Eq. 21, 23): P_k = K_E w_k^3 per motor, and its use for
//! flight along a path without simulating it (the planner's energy term).

use glam::DVec3;

use super::params::{GRAVITY_M_S2, VehicleParams};

/// Precomputed constants of the power model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerModel {
    /// K_E (W s^3), see [`VehicleParams::power_coeff_w_s3`].
    pub power_coeff_w_s3: f64,
    thrust_coeff_n_s2: f64,
    drag_n_s_per_m: DVec3,
}

impl PowerModel {
    /// The model of an airframe.
    pub fn new(p: &VehicleParams) -> Self {
        Self {
            power_coeff_w_s3: p.power_coeff_w_s3(),
            thrust_coeff_n_s2: p.rotor.thrust_coeff_n_s2,
            drag_n_s_per_m: DVec3::from_array(p.drag.linear_n_s_per_m),
        }
    }

    /// Total electrical power at four motor speeds (W), Eq. 21 summed.
    pub fn motors_w(&self, motor_rad_s: &[f64; 4]) -> f64 {
        self.power_coeff_w_s3 * motor_rad_s.iter().map(|w| w * w * w).sum::<f64>()
    }

    /// Power to fly with velocity `vel_world_m_s` and acceleration
    /// `acc_world_m_s2` (W): the thrust that Eq. 3 needs, shared equally by the
    /// four motors (Eq. 19-20 with zero torque), each drawing K_E w^3.
    /// Attitude transients are neglected, which is what makes it cheap enough
    /// for an objective evaluated thousands of times.
    pub fn steady_flight_w(&self, mass_kg: f64, vel_world_m_s: DVec3, acc_world_m_s2: DVec3) -> f64 {
        let force =
            mass_kg * (acc_world_m_s2 + DVec3::new(0.0, 0.0, GRAVITY_M_S2)) + self.drag_n_s_per_m * vel_world_m_s;
        let w2 = force.length() / (4.0 * self.thrust_coeff_n_s2);
        4.0 * self.power_coeff_w_s3 * w2 * w2.sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_hover_equals_motor_power_at_hover_speed() {
        let p = VehicleParams::default();
        let m = PowerModel::new(&p);
        let w = p.hover_speed_rad_s(3.0);
        let a = m.steady_flight_w(3.0, DVec3::ZERO, DVec3::ZERO);
        assert!((a - m.motors_w(&[w; 4])).abs() < 1e-9 * a);
        // Heavier costs more, by (4/3)^1.5.
        let b = m.steady_flight_w(4.0, DVec3::ZERO, DVec3::ZERO);
        assert!((b / a - (4.0f64 / 3.0).powf(1.5)).abs() < 1e-12);
    }
}
