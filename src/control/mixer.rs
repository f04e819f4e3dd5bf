//! Motor mixing (inverse of Eq. 6, the paper's Eq. 19-20) with saturation priorities.
//!
//! When the demanded wrench does not fit in [0, w_max^2] per motor, authority is
//! given up in this order: yaw torque first, then collective thrust (shifted so
//! roll and pitch fit), and only last roll/pitch (scaled). Attitude control is
//! what keeps a quadcopter upright, so it is the last to go.

use glam::DVec3;

use crate::model::rotors::RotorCoefficients;
use crate::model::{VehicleParams, Wrench};

/// Motor speed commands from the mixer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MixOutput {
    /// Commanded motor speeds in [0, w_max] (rad/s).
    pub motor_rad_s: [f64; 4],
    /// True when the demanded wrench had to be modified to fit the motor
    /// limits (the flight controller also sets it while its altitude loop
    /// sits at an output or integrator limit).
    pub saturated: bool,
    /// The wrench these commands produce once the motors reach them.
    pub achieved: Wrench,
}

/// The mixer of one airframe: the inverse of Eq. 6 with its constants (and
/// reciprocals) computed once, since the rate loop calls it at 1 kHz.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mixer {
    rotors: RotorCoefficients,
    /// 1 / (2 l K_T): squared-speed difference per N m of roll/pitch torque.
    inv_2lkt: f64,
    /// 1 / (4 K_d): squared-speed share per N m of yaw torque.
    inv_4kd: f64,
    /// 4 K_T: collective thrust per squared speed of all four motors.
    four_kt: f64,
    /// w_max^2 (rad^2/s^2).
    w2_max: f64,
}

impl Mixer {
    /// The mixer of an airframe (its reciprocals from Eq. 6's coefficients).
    pub fn new(p: &VehicleParams) -> Self {
        let rotors = RotorCoefficients::new(p);
        Self {
            inv_2lkt: (2.0 * rotors.arm_thrust_nm_s2).recip(),
            inv_4kd: (4.0 * rotors.drag_torque_nm_s2).recip(),
            four_kt: 4.0 * rotors.thrust_n_s2,
            w2_max: p.rotor.max_speed_rad_s.powi(2),
            rotors,
        }
    }

    /// Converts a demanded thrust and body torque into four motor speeds.
    pub fn mix(&self, demand: &Wrench) -> MixOutput {
        let (inv_2lkt, w2_max) = (self.inv_2lkt, self.w2_max);
        let tau: DVec3 = demand.torque_body_nm;
        // Roll/pitch, yaw and collective parts, in squared-speed units.
        let rp = [-tau.y * inv_2lkt, tau.x * inv_2lkt, tau.y * inv_2lkt, -tau.x * inv_2lkt];
        let yaw_share = tau.z * self.inv_4kd;
        let yaw = [yaw_share, -yaw_share, yaw_share, -yaw_share];
        let collective = demand.thrust_n.max(0.0) / self.four_kt;
        let mut saturated = demand.thrust_n < 0.0;

        // The common case, every motor in range as demanded: the wrench is met
        // exactly and the priorities below have nothing to give up (they would
        // produce these same squared speeds, summed in the same order).
        let direct: [f64; 4] = std::array::from_fn(|i| collective + (rp[i] + yaw[i]));
        if !saturated && direct.iter().all(|w2| (0.0..=w2_max).contains(w2)) {
            return self.output(direct, false);
        }

        // Plain comparisons, cheaper than f64::min/max, which also order NaNs
        // (a NaN demand is NaN output either way).
        let range = |d: &[f64; 4]| {
            let (mut lo, mut hi) = (d[0], d[0]);
            for &v in &d[1..] {
                if v < lo {
                    lo = v;
                }
                if v > hi {
                    hi = v;
                }
            }
            (lo, hi)
        };

        // Roll/pitch alone wider than the motor range: scale them down, drop yaw.
        let (lo, hi) = range(&rp);
        let mut diff = rp;
        let mut yaw_scale = 1.0;
        if hi - lo > w2_max {
            let k = w2_max / (hi - lo);
            diff = rp.map(|d| d * k);
            yaw_scale = 0.0;
            saturated = true;
        } else {
            let with_yaw: [f64; 4] = std::array::from_fn(|i| rp[i] + yaw[i]);
            let (ylo, yhi) = range(&with_yaw);
            if yhi - ylo > w2_max {
                // Largest yaw share that fits; the spread is convex in the share, bisect it.
                let (mut a, mut b) = (0.0, 1.0);
                for _ in 0..30 {
                    let m = 0.5 * (a + b);
                    let d: [f64; 4] = std::array::from_fn(|i| rp[i] + m * yaw[i]);
                    let (l2, h2) = range(&d);
                    if h2 - l2 > w2_max { b = m } else { a = m }
                }
                yaw_scale = a;
                saturated = true;
            }
        }
        for i in 0..4 {
            diff[i] += yaw_scale * yaw[i];
        }
        // Shift the collective so every motor fits in [0, w_max^2].
        let (lo, hi) = range(&diff);
        let c = collective.clamp(-lo, (w2_max - hi).max(-lo));
        if (c - collective).abs() > 1e-9 * w2_max {
            saturated = true;
        }
        let w2: [f64; 4] = std::array::from_fn(|i| (c + diff[i]).clamp(0.0, w2_max));
        self.output(w2, saturated)
    }

    /// The commands for squared motor speeds `w2` (in [0, w_max^2]) and the wrench they produce.
    #[inline(always)]
    fn output(&self, w2: [f64; 4], saturated: bool) -> MixOutput {
        MixOutput {
            motor_rad_s: w2.map(f64::sqrt),
            saturated,
            achieved: self.rotors.wrench_from_squared(&w2),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::rotors::wrench_from_speeds;

    #[test]
    fn mixing_inverts_eq6_when_unsaturated() {
        let p = VehicleParams::default();
        let demand = Wrench {
            thrust_n: 30.0,
            torque_body_nm: DVec3::new(0.3, -0.2, 0.05),
        };
        let out = Mixer::new(&p).mix(&demand);
        assert!(!out.saturated);
        let back = wrench_from_speeds(&p, &out.motor_rad_s);
        assert!((back.torque_body_nm - out.achieved.torque_body_nm).length() < 1e-9);
        assert!((back.thrust_n - 30.0).abs() < 1e-9);
        assert!((back.torque_body_nm - demand.torque_body_nm).length() < 1e-9);
    }

    #[test]
    fn saturation_keeps_roll_pitch_and_drops_yaw() {
        let p = VehicleParams::default();
        let demand = Wrench {
            thrust_n: 40.0,
            torque_body_nm: DVec3::new(1.0, 0.0, 3.0),
        };
        let out = Mixer::new(&p).mix(&demand);
        assert!(out.saturated);
        let back = wrench_from_speeds(&p, &out.motor_rad_s);
        assert!((back.torque_body_nm.x - 1.0).abs() < 1e-6, "{back:?}");
        assert!(back.torque_body_nm.z < 3.0);
        assert!(
            out.motor_rad_s
                .iter()
                .all(|w| *w >= 0.0 && *w <= p.rotor.max_speed_rad_s)
        );
    }
}
