//! Rotor geometry and the motor-speed -> force/torque map (Eq. 6).
//!
//! Plus configuration in the body frame (x forward, y left, z up):
//! motor 1 at +x, 2 at +y, 3 at -x, 4 at -y. Motors 1 and 3 spin clockwise
//! seen from above (spin vector -z), 2 and 4 counter-clockwise (+z), so the
//! reaction torque of 1 and 3 is +z. Derived from r x F for each rotor, which
//! fixes the signs that Eq. 6 prints for a z-down frame:
//!   thrust   = K_T (w1^2 + w2^2 + w3^2 + w4^2)
//!   tau_x    = l K_T (w2^2 - w4^2)
//!   tau_y    = l K_T (w3^2 - w1^2)
//!   tau_z    = K_d (w1^2 - w2^2 + w3^2 - w4^2)

use glam::DVec3;

use super::params::VehicleParams;

/// Collective thrust along body z and torque about the body axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench {
    /// Total thrust u_1 along +z body (N).
    pub thrust_n: f64,
    /// Torque (u_2, u_3, u_4) about body x, y, z (N m).
    pub torque_body_nm: DVec3,
}

/// The coefficients of Eq. 6, gathered once from the parameters for loops
/// that evaluate it thousands of times per simulated second.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotorCoefficients {
    /// K_T: thrust per squared motor speed (N s^2).
    pub thrust_n_s2: f64,
    /// l K_T: roll/pitch torque per squared motor speed (N m s^2).
    pub arm_thrust_nm_s2: f64,
    /// K_d: yaw torque per squared motor speed (N m s^2).
    pub drag_torque_nm_s2: f64,
}

impl RotorCoefficients {
    /// The coefficients of an airframe.
    pub fn new(p: &VehicleParams) -> Self {
        Self {
            thrust_n_s2: p.rotor.thrust_coeff_n_s2,
            arm_thrust_nm_s2: p.mass.arm_length_m * p.rotor.thrust_coeff_n_s2,
            drag_torque_nm_s2: p.rotor.drag_torque_coeff_nm_s2,
        }
    }

    /// Thrust and torque from the four squared motor speeds (rad^2/s^2), Eq. 6.
    #[inline(always)]
    pub fn wrench_from_squared(&self, w2: &[f64; 4]) -> Wrench {
        Wrench {
            thrust_n: self.thrust_n_s2 * (w2[0] + w2[1] + w2[2] + w2[3]),
            torque_body_nm: DVec3::new(
                self.arm_thrust_nm_s2 * (w2[1] - w2[3]),
                self.arm_thrust_nm_s2 * (w2[2] - w2[0]),
                self.drag_torque_nm_s2 * (w2[0] - w2[1] + w2[2] - w2[3]),
            ),
        }
    }
}

/// Thrust and torque produced by four motor speeds (Eq. 6, body FLU frame).
pub fn wrench_from_speeds(p: &VehicleParams, speeds_rad_s: &[f64; 4]) -> Wrench {
    RotorCoefficients::new(p).wrench_from_squared(&speeds_rad_s.map(|w| w * w))
}

/// Net rotor spin w1 - w2 + w3 - w4 (rad/s) that drives the gyroscopic torque (Eq. 4).
pub fn net_rotor_speed_rad_s(speeds_rad_s: &[f64; 4]) -> f64 {
    speeds_rad_s[0] - speeds_rad_s[1] + speeds_rad_s[2] - speeds_rad_s[3]
}

/// Rotor positions in the body frame (m), for drawing.
pub fn rotor_positions_body_m(p: &VehicleParams) -> [DVec3; 4] {
    let l = p.mass.arm_length_m;
    [
        DVec3::new(l, 0.0, 0.0),
        DVec3::new(0.0, l, 0.0),
        DVec3::new(-l, 0.0, 0.0),
        DVec3::new(0.0, -l, 0.0),
    ]
}
