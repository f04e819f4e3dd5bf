//! Simulated sensors: true state plus seeded Gaussian noise.

use glam::DVec3;
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

use crate::model::{Quadcopter, VehicleState};

/// Noise standard deviations of the simulated sensors. Zero turns a sensor's noise off.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SensorNoise {
    /// Position fix (RTK GNSS / motion capture class), per axis (m).
    pub pos_std_m: f64,
    /// Attitude reading (AHRS), per angle (rad).
    pub att_std_rad: f64,
    /// Gyro, per axis (rad/s).
    pub gyro_std_rad_s: f64,
    /// Accelerometer, per axis (m/s^2).
    pub accel_std_m_s2: f64,
}

impl SensorNoise {
    /// Default noise: 5 cm position, 0.3 degree attitude, 0.6 degree/s gyro, 0.05 m/s^2 accelerometer.
    pub const DEFAULT: Self = Self {
        pos_std_m: 0.05,
        att_std_rad: 0.005,
        gyro_std_rad_s: 0.01,
        accel_std_m_s2: 0.05,
    };
    /// Perfect sensors.
    pub const NONE: Self = Self {
        pos_std_m: 0.0,
        att_std_rad: 0.0,
        gyro_std_rad_s: 0.0,
        accel_std_m_s2: 0.0,
    };

    /// Rejects negative or non-finite values, naming the field.
    pub fn validate(&self) -> crate::Result<()> {
        for (name, v) in [
            ("noise.pos_std_m", self.pos_std_m),
            ("noise.att_std_rad", self.att_std_rad),
            ("noise.gyro_std_rad_s", self.gyro_std_rad_s),
            ("noise.accel_std_m_s2", self.accel_std_m_s2),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(crate::Error::invalid(
                    name,
                    format!("must be a finite number >= 0, got {v}"),
                ));
            }
        }
        Ok(())
    }
}

impl Default for SensorNoise {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The generator of sensor noise: xoshiro256++ (Blackman and Vigna), a small,
/// fast generator with good statistical quality, specified exactly so a seed
/// gives the same flight everywhere. The flight draws about 4700 Gaussian
/// numbers per simulated second, and a cryptographic generator (ChaCha, which
/// the optimisers use) cost a tenth of the whole 1 kHz loop.
pub type SensorRng = Xoshiro256PlusPlus;

/// Draws noisy readings of the true state from an injected, seeded generator.
#[derive(Clone, Debug)]
pub struct Sensors {
    noise: SensorNoise,
    rng: SensorRng,
}

impl Sensors {
    /// Sensors with the given noise, drawing from `rng`.
    pub fn new(noise: SensorNoise, rng: SensorRng) -> Self {
        Self { noise, rng }
    }

    /// The configured noise.
    pub fn noise(&self) -> &SensorNoise {
        &self.noise
    }

    fn gauss3(&mut self, std: f64) -> DVec3 {
        if std == 0.0 {
            return DVec3::ZERO;
        }
        let mut draw = || -> f64 { StandardNormal.sample(&mut self.rng) };
        DVec3::new(draw(), draw(), draw()) * std
    }

    /// Position fix in the world frame (m).
    pub fn position(&mut self, s: &VehicleState) -> DVec3 {
        s.pos_world_m + self.gauss3(self.noise.pos_std_m)
    }

    /// Roll, pitch, yaw reading (rad).
    pub fn attitude(&mut self, s: &VehicleState) -> DVec3 {
        s.euler_rad() + self.gauss3(self.noise.att_std_rad)
    }

    /// Accelerometer reading: specific force in the body frame (m/s^2).
    pub fn accelerometer(&mut self, quad: &Quadcopter, s: &VehicleState) -> DVec3 {
        quad.specific_force_body_m_s2(s) + self.gauss3(self.noise.accel_std_m_s2)
    }

    /// Gyro reading of body rates (rad/s).
    pub fn gyro(&mut self, s: &VehicleState) -> DVec3 {
        s.rates_body_rad_s + self.gauss3(self.noise.gyro_std_rad_s)
    }
}
