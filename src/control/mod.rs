//! Flight control: cascaded PID loops, motor mixing, sensors and Kalman filters.
//!
//! Takes plain state and setpoints, returns motor commands. Knows nothing of
//! planning or rendering.

pub mod cascade;
pub mod hover_thrust;
pub mod kalman;
pub mod mixer;
pub mod pid;
pub mod sensors;

pub use cascade::{ControllerGains, FlightController, HoverThrustReading, Setpoint};
pub use hover_thrust::{HoverThrustEkf, HoverThrustEstimator, HoverThrustSettings};
pub use mixer::MixOutput;
pub use sensors::{SensorNoise, SensorRng, Sensors};
