//! The vehicle: airframe constants, 6-DOF dynamics, rotors and the power model.
//!
//! Pure physics: no control, no planning, no rendering. World frame Z up,
//! body frame x forward / y left / z up (see [`dynamics`]).

pub mod dynamics;
pub mod params;
pub mod power;
pub mod rotors;
pub mod wind;

pub use dynamics::{Quadcopter, VehicleState};
pub use params::{GRAVITY_M_S2, MassProperties, VehicleParams};
pub use power::PowerModel;
pub use rotors::Wrench;
pub use wind::{WindConfig, WindField};
