//! Airframe parameters: the one place where physical constants live.
//!
//! Values are read from `assets/quadcopter.toml` (embedded at compile time, or a
//! user file) and validated; everything derived from them (mass and inertia per
//! Eq. 5, hover speed, thrust-to-weight, the energy coefficient of Eq. 21, the
//! collision radius) is computed here and nowhere else.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Standard gravity (m/s^2).
pub const GRAVITY_M_S2: f64 = 9.80665;

/// The default airframe file, embedded so the binary and the web build need no files.
pub const DEFAULT_VEHICLE_TOML: &str = include_str!("../../assets/quadcopter.toml");

/// Mass properties (Eq. 5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassParams {
    /// Central body mass m_c (kg).
    pub center_kg: f64,
    /// Radius of the central sphere R (m).
    pub center_radius_m: f64,
    /// One motor's mass m_m (kg).
    pub motor_kg: f64,
    /// Arm length l, centre to rotor axis (m).
    pub arm_length_m: f64,
    /// Payload mass m_l picked up at the hold point (kg).
    pub payload_kg: f64,
}

/// Rotor and motor constants (Eq. 4, 6).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorParams {
    /// Propeller radius dl (m).
    pub propeller_radius_m: f64,
    /// Thrust coefficient K_T: thrust = K_T w^2 (N s^2).
    pub thrust_coeff_n_s2: f64,
    /// Drag-torque coefficient K_d: torque = K_d w^2 (N m s^2).
    pub drag_torque_coeff_nm_s2: f64,
    /// Rotor inertia J_r about its spin axis (kg m^2).
    pub rotor_inertia_kg_m2: f64,
    /// Motor speed limit w_max (rad/s).
    pub max_speed_rad_s: f64,
    /// First-order motor lag time constant (s).
    pub motor_time_constant_s: f64,
}

/// Linear translational drag (Eq. 3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DragParams {
    /// K_dx, K_dy, K_dz in the world frame (N s/m).
    pub linear_n_s_per_m: [f64; 3],
}

/// Power and battery model (Eq. 21, 23, 53).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnergyParams {
    /// Air density rho (kg/m^3).
    pub air_density_kg_m3: f64,
    /// Rotor figure of merit (0, 1].
    pub figure_of_merit: f64,
    /// Motor + ESC efficiency (0, 1].
    pub motor_efficiency: f64,
    /// Usable battery energy E_b (J).
    pub battery_energy_j: f64,
}

/// Every constant of the airframe. Build with [`VehicleParams::from_toml`] or
/// [`VehicleParams::default`]; both validate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleParams {
    /// Mass properties.
    pub mass: MassParams,
    /// Rotor constants.
    pub rotor: RotorParams,
    /// Translational drag.
    pub drag: DragParams,
    /// Power model and battery.
    pub energy: EnergyParams,
}

/// Mass and inertia of the vehicle in one payload state (Eq. 5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    /// Total mass m (kg).
    pub mass_kg: f64,
    /// Diagonal inertia J_x, J_y, J_z in the body frame (kg m^2).
    pub inertia_kg_m2: DVec3,
}

impl Default for VehicleParams {
    fn default() -> Self {
        // The embedded file is checked by a unit test; failing here is a build defect.
        Self::from_toml(DEFAULT_VEHICLE_TOML).expect("embedded assets/quadcopter.toml is valid")
    }
}

impl VehicleParams {
    /// Parses and validates a vehicle TOML document.
    pub fn from_toml(text: &str) -> Result<Self> {
        let params: Self = toml::from_str(text).map_err(|e| Error::Parse {
            what: "vehicle parameters".into(),
            message: e.to_string(),
        })?;
        params.validate()?;
        Ok(params)
    }

    /// Reads, parses and validates a vehicle TOML file.
    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let text = crate::fsio::read_text(path).map_err(|e| Error::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml(&text).map_err(|e| e.in_file(path))
    }

    /// Returns a copy with another payload mass, validated (thrust-to-weight).
    pub fn with_payload_kg(&self, payload_kg: f64) -> Result<Self> {
        let mut p = self.clone();
        p.mass.payload_kg = payload_kg;
        p.validate()?;
        Ok(p)
    }

    /// Checks every field: finite, positive where it must be, within the
    /// physical ranges the simulation and the controller are built for
    /// (motor lag against the 1 kHz step, rotor inertia against the body's,
    /// centre body within the arms, payload up to [`MAX_PAYLOAD_FRACTION`] of
    /// the empty mass), and a thrust-to-weight ratio above 1.2 with the
    /// payload on board.
    pub fn validate(&self) -> Result<()> {
        let m = &self.mass;
        let r = &self.rotor;
        let e = &self.energy;
        positive("mass.center_kg", m.center_kg)?;
        positive("mass.center_radius_m", m.center_radius_m)?;
        positive("mass.motor_kg", m.motor_kg)?;
        positive("mass.arm_length_m", m.arm_length_m)?;
        non_negative("mass.payload_kg", m.payload_kg)?;
        positive("rotor.propeller_radius_m", r.propeller_radius_m)?;
        positive("rotor.thrust_coeff_n_s2", r.thrust_coeff_n_s2)?;
        positive("rotor.drag_torque_coeff_nm_s2", r.drag_torque_coeff_nm_s2)?;
        non_negative("rotor.rotor_inertia_kg_m2", r.rotor_inertia_kg_m2)?;
        positive("rotor.max_speed_rad_s", r.max_speed_rad_s)?;
        positive("rotor.motor_time_constant_s", r.motor_time_constant_s)?;
        for (i, k) in self.drag.linear_n_s_per_m.iter().enumerate() {
            non_negative(&format!("drag.linear_n_s_per_m[{i}]"), *k)?;
        }
        // The power model divides by these: floors keep every figure finite.
        at_least("rotor.propeller_radius_m", r.propeller_radius_m, 0.01)?;
        at_least("energy.air_density_kg_m3", e.air_density_kg_m3, 0.01)?;
        fraction("energy.figure_of_merit", e.figure_of_merit)?;
        at_least("energy.figure_of_merit", e.figure_of_merit, 0.01)?;
        fraction("energy.motor_efficiency", e.motor_efficiency)?;
        at_least("energy.motor_efficiency", e.motor_efficiency, 0.01)?;
        at_least("energy.battery_energy_j", e.battery_energy_j, 1.0)?;
        if 2.0 * r.propeller_radius_m > std::f64::consts::SQRT_2 * m.arm_length_m {
            return Err(Error::invalid(
                "rotor.propeller_radius_m",
                format!(
                    "adjacent propellers overlap: diameter {:.3} m exceeds the motor spacing {:.3} m",
                    2.0 * r.propeller_radius_m,
                    std::f64::consts::SQRT_2 * m.arm_length_m
                ),
            ));
        }
        in_range(
            "rotor.motor_time_constant_s",
            r.motor_time_constant_s,
            MOTOR_TIME_CONSTANT_RANGE_S,
            "the motor lag must be at least five 1 ms physics steps and faster than the 30 rad/s rate loop",
        )?;
        if m.center_radius_m > m.arm_length_m {
            return Err(Error::invalid(
                "mass.center_radius_m",
                format!(
                    "the centre body ({} m) must fit inside the arms ({} m)",
                    m.center_radius_m, m.arm_length_m
                ),
            ));
        }
        let body = self.mass_properties(false).inertia_kg_m2;
        let smallest = body.min_element();
        if r.rotor_inertia_kg_m2 > MAX_ROTOR_INERTIA_FRACTION * smallest {
            return Err(Error::invalid(
                "rotor.rotor_inertia_kg_m2",
                format!(
                    "{} kg m^2 is more than {} of the body's smallest inertia {smallest:.4} kg m^2",
                    r.rotor_inertia_kg_m2, MAX_ROTOR_INERTIA_FRACTION
                ),
            ));
        }
        let twr = self.thrust_to_weight(true);
        if twr < MIN_THRUST_TO_WEIGHT {
            return Err(Error::invalid(
                "mass.payload_kg",
                format!(
                    "thrust-to-weight with the payload is {twr:.2}, below {MIN_THRUST_TO_WEIGHT}: \
                     the vehicle could not hover and manoeuvre"
                ),
            ));
        }
        let empty_kg = self.mass_properties(false).mass_kg;
        if m.payload_kg > MAX_PAYLOAD_FRACTION * empty_kg + 1e-12 {
            return Err(Error::invalid(
                "mass.payload_kg",
                format!(
                    "{} kg is more than the controller holds: at most {MAX_PAYLOAD_FRACTION:.4} of the empty mass, \
                     {:.3} kg (its altitude integrator absorbs the payload; tested to this limit)",
                    m.payload_kg,
                    MAX_PAYLOAD_FRACTION * empty_kg
                ),
            ));
        }
        Ok(())
    }

    /// Mass properties without (false) or with (true) the payload, per Eq. 5:
    /// J_x = J_y = 2 (m_c + m_l) R^2 / 5 + 2 l^2 m_m, J_z = 2 (m_c + m_l) R^2 / 5 + 4 l^2 m_m.
    pub fn mass_properties(&self, with_payload: bool) -> MassProperties {
        let m = &self.mass;
        let payload = if with_payload { m.payload_kg } else { 0.0 };
        let sphere = 2.0 * (m.center_kg + payload) * m.center_radius_m.powi(2) / 5.0;
        let arm2 = m.arm_length_m.powi(2) * m.motor_kg;
        MassProperties {
            mass_kg: 4.0 * m.motor_kg + m.center_kg + payload,
            inertia_kg_m2: DVec3::new(sphere + 2.0 * arm2, sphere + 2.0 * arm2, sphere + 4.0 * arm2),
        }
    }

    /// Maximum total thrust, all four motors at w_max (N).
    pub fn max_thrust_n(&self) -> f64 {
        4.0 * self.rotor.thrust_coeff_n_s2 * self.rotor.max_speed_rad_s.powi(2)
    }

    /// Maximum thrust over weight, with or without the payload.
    pub fn thrust_to_weight(&self, with_payload: bool) -> f64 {
        self.max_thrust_n() / (self.mass_properties(with_payload).mass_kg * GRAVITY_M_S2)
    }

    /// Motor speed at which four motors carry `mass_kg` (rad/s).
    pub fn hover_speed_rad_s(&self, mass_kg: f64) -> f64 {
        (mass_kg * GRAVITY_M_S2 / (4.0 * self.rotor.thrust_coeff_n_s2)).sqrt()
    }

    /// K_E of Eq. 21/23, from momentum theory: P_k = K_E w_k^3 (W s^3).
    pub fn power_coeff_w_s3(&self) -> f64 {
        let disc_area_m2 = std::f64::consts::PI * self.rotor.propeller_radius_m.powi(2);
        self.rotor.thrust_coeff_n_s2.powf(1.5)
            / ((2.0 * self.energy.air_density_kg_m3 * disc_area_m2).sqrt()
                * self.energy.figure_of_merit
                * self.energy.motor_efficiency)
    }

    /// Collision radius of the airframe: arm length plus propeller radius (m).
    ///
    /// The paper's Eq. 25 writes r_uav = 2 (l + dl), the tip-to-tip span; the
    /// sphere that encloses the rotors has radius l + dl, which is what a
    /// clearance check needs.
    pub fn uav_radius_m(&self) -> f64 {
        self.mass.arm_length_m + self.rotor.propeller_radius_m
    }
}

/// The heaviest payload accepted, as a fraction of the empty mass (2 kg on the
/// default 3 kg airframe). The controller knows only the empty mass and its
/// altitude integrator absorbs the payload; the map-1 mission keeps its
/// largest tracking error below 0.5 m up to this fraction (tests/flight.rs).
pub const MAX_PAYLOAD_FRACTION: f64 = 2.0 / 3.0;

/// Accepted motor time constants (s): at least five 1 ms steps, at most 0.1 s.
pub const MOTOR_TIME_CONSTANT_RANGE_S: (f64, f64) = (0.005, 0.1);

/// The rotor's inertia may be at most this fraction of the body's smallest.
pub const MAX_ROTOR_INERTIA_FRACTION: f64 = 0.01;

/// The lowest thrust-to-weight ratio we accept (with payload).
pub const MIN_THRUST_TO_WEIGHT: f64 = 1.2;

fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(field, format!("must be a finite number > 0, got {v}")))
    }
}

fn non_negative(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(field, format!("must be a finite number >= 0, got {v}")))
    }
}

fn in_range(field: &str, v: f64, (lo, hi): (f64, f64), why: &str) -> Result<()> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            format!("must be in [{lo}, {hi}], got {v}: {why}"),
        ))
    }
}

fn at_least(field: &str, v: f64, min: f64) -> Result<()> {
    if v.is_finite() && v >= min {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            format!("must be a finite number >= {min}, got {v:?}"),
        ))
    }
}

fn fraction(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 && v <= 1.0 {
        Ok(())
    } else {
        Err(Error::invalid(field, format!("must be in (0, 1], got {v}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_params_meet_the_brief() {
        let p = VehicleParams::default();
        assert!((p.mass_properties(false).mass_kg - 3.0).abs() < 1e-12);
        assert!((p.mass_properties(true).mass_kg - 4.0).abs() < 1e-12);
        assert!(p.thrust_to_weight(true) >= 1.6);
        assert!(p.uav_radius_m() >= 0.3);
        let j0 = p.mass_properties(false).inertia_kg_m2;
        let j1 = p.mass_properties(true).inertia_kg_m2;
        assert!(j1.x > j0.x && j1.z > j0.z && j0.z > j0.x);
    }

    #[test]
    fn negative_mass_names_the_field() {
        let text = DEFAULT_VEHICLE_TOML.replace("center_kg = 2.6", "center_kg = -2.6");
        let err = VehicleParams::from_toml(&text).unwrap_err().to_string();
        assert!(err.contains("mass.center_kg"), "{err}");
    }

    #[test]
    fn heavy_payload_is_rejected() {
        let err = VehicleParams::default().with_payload_kg(5.0).unwrap_err().to_string();
        assert!(err.contains("thrust-to-weight"), "{err}");
    }

    #[test]
    fn unknown_field_is_a_parse_error() {
        let text = format!("{DEFAULT_VEHICLE_TOML}\n[extra]\nx = 1\n");
        assert!(VehicleParams::from_toml(&text).is_err());
    }
}
