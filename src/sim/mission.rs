//! The mission runner: fly a reference with the full loop (plant, sensors,
//! filters, cascade) at a fixed step, switching the payload at the hold and
//! release times, and measure the figures of the paper's Table 5.
//!
//! The payload is attached when the reference arrives at the hold point and
//! detached when it arrives at the release point (deterministic events on the
//! reference clock). There is no ground-contact model: the hold point on the
//! ground (z = 0, or the map's terrain) is flown like any other point, and
//! the ground is a collision surface: a
//! vehicle more than [`GROUND_TOLERANCE_M`] below it while touching down, or
//! [`GROUND_TOLERANCE_AWAY_M`] anywhere else, has crashed, and the flight
//! ends there.
//!
//! A watchdog ends a flight that the loop has lost: a state that is not
//! finite, or a tracking error above [`MAX_TRACKING_ERROR_M`]. The report then
//! says `diverged`, with the time and the cause.

use std::sync::atomic::{AtomicBool, Ordering};

use glam::DVec3;

use super::reference::{MissionReference, ReferenceParams};
pub use super::report::{Divergence, FlightReport, ShapeClearance, TelemetryRow};
use crate::control::{ControllerGains, SensorNoise, Setpoint};
use crate::error::{Error, Result};
use crate::model::{VehicleParams, VehicleState, WindConfig};
use crate::planning::Map;
use crate::planning::path::{HOLD_INDEX, MISSION_WAYPOINTS};

/// How far below the ground (z = 0) the vehicle may dip while it touches
/// down, where its reference is within [`TOUCHDOWN_HEIGHT_M`] of the ground
/// (m). There is no contact model, so picking up the payload at a hold point
/// on the ground sags the simulated vehicle below z = 0 where a real one
/// would rest on the ground; measured on the paper's map-1 mission (noise
/// seed 1): 0.05 m empty, 0.15 m with 1 kg, 0.27 m with 2 kg, the largest
/// payload accepted.
pub const GROUND_TOLERANCE_M: f64 = 0.4;

/// Below this reference height the vehicle counts as touching down (m).
pub const TOUCHDOWN_HEIGHT_M: f64 = 0.5;

/// How far below the ground the vehicle may be anywhere else (m): sensor
/// noise and tracking error, no more.
pub const GROUND_TOLERANCE_AWAY_M: f64 = 0.05;

/// A tracking error beyond this ends the flight as diverged (m): no mission
/// the cascade holds comes near it (its errors are centimetres).
pub const MAX_TRACKING_ERROR_M: f64 = 10.0;

/// The longest mission the simulator flies (s); a longer one is refused
/// before anything is allocated for it.
pub const MAX_MISSION_S: f64 = 3600.0;

/// How to fly: step, noise, seed, reference limits and gains.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightConfig {
    /// Physics and inner-loop step (s); 1 ms = 1 kHz.
    pub dt_s: f64,
    /// Sensor noise.
    pub noise: SensorNoise,
    /// Seed of the sensor-noise generator.
    pub seed: u64,
    /// Reference speed profile and pauses.
    pub reference: ReferenceParams,
    /// Controller gains.
    pub gains: ControllerGains,
    /// Physics steps between recorded telemetry rows (10 -> 100 Hz).
    pub record_every: u32,
    /// The wind (calm by default).
    pub wind: WindConfig,
    /// Seed of the turbulence generator (apart from the sensor noise's `seed`).
    pub wind_seed: u64,
    /// PX4's hover-thrust estimator in the controller (off: `None`, the
    /// controller feeds the empty vehicle's weight forward, as it always did).
    pub hover_thrust: Option<crate::control::HoverThrustSettings>,
}

impl Default for FlightConfig {
    fn default() -> Self {
        Self {
            dt_s: 1e-3,
            noise: SensorNoise::DEFAULT,
            seed: 1,
            reference: ReferenceParams::default(),
            gains: ControllerGains::default(),
            record_every: 10,
            wind: WindConfig::calm(),
            wind_seed: 1,
            hover_thrust: None,
        }
    }
}

/// Checks a waypoint list against the map: nine finite points inside the
/// map's bounds grown by [`WAYPOINT_MARGIN_M`](crate::planning::map::WAYPOINT_MARGIN_M),
/// with 1, 5 and 9 at the map's start, hold and release.
pub fn check_waypoints(map: &Map, waypoints_m: &[DVec3]) -> Result<[DVec3; MISSION_WAYPOINTS]> {
    if waypoints_m.len() != MISSION_WAYPOINTS {
        return Err(Error::invalid(
            "waypoints",
            format!(
                "expected {MISSION_WAYPOINTS} points [x, y, z], got {}",
                waypoints_m.len()
            ),
        ));
    }
    for (i, w) in waypoints_m.iter().enumerate() {
        map.check_waypoint(&format!("waypoints[{i}]"), *w)?;
    }
    let fixed = [
        (0, map.mission.start_m, "start"),
        (HOLD_INDEX, map.mission.hold_m, "hold"),
        (MISSION_WAYPOINTS - 1, map.mission.release_m, "release"),
    ];
    for (i, p, name) in fixed {
        if waypoints_m[i].distance(p) > 1e-6 {
            return Err(Error::invalid(
                format!("waypoints[{i}]"),
                format!(
                    "waypoint {} must be the map's {name} point {p:?}, got {:?}",
                    i + 1,
                    waypoints_m[i]
                ),
            ));
        }
    }
    Ok(std::array::from_fn(|i| waypoints_m[i]))
}

/// Flies the mission through `waypoints_m` on `map` and measures it.
/// `params` carries the payload mass.
pub fn fly_mission(
    params: &VehicleParams,
    map: &Map,
    waypoints_m: &[DVec3],
    cfg: &FlightConfig,
) -> Result<FlightReport> {
    fly_mission_until(params, map, waypoints_m, cfg, &AtomicBool::new(false))
}

/// [`fly_mission`] that ends with [`Error::Interrupted`] soon after `stop`
/// is raised (Ctrl-C in a caller: it is checked at every step).
pub fn fly_mission_until(
    params: &VehicleParams,
    map: &Map,
    waypoints_m: &[DVec3],
    cfg: &FlightConfig,
    stop: &AtomicBool,
) -> Result<FlightReport> {
    let wps = check_waypoints(map, waypoints_m)?;
    check_flight(params, cfg)?;
    let reference = MissionReference::new(map.takeoff_m(), &wps, &cfg.reference)?;
    fly_measured(params, map, &reference, cfg, stop)
}

/// The airframe, the sensor noise and the step, checked.
fn check_flight(params: &VehicleParams, cfg: &FlightConfig) -> Result<()> {
    params.validate()?;
    cfg.noise.validate()?;
    if !(cfg.dt_s.is_finite() && cfg.dt_s > 0.0 && cfg.dt_s <= 0.01) {
        return Err(Error::invalid(
            "dt_s",
            format!("must be in (0, 0.01] s, got {}", cfg.dt_s),
        ));
    }
    Ok(())
}

/// Flies a timed mission reference on `map` (the payload picked up and
/// released at the reference's own times) and measures it, clearance
/// included: what [`fly_mission`] does once its reference is built, and what
/// a mission from an autopilot's items flies.
pub fn fly_mission_reference(
    params: &VehicleParams,
    map: &Map,
    reference: &MissionReference,
    cfg: &FlightConfig,
) -> Result<FlightReport> {
    check_flight(params, cfg)?;
    fly_measured(params, map, reference, cfg, &AtomicBool::new(false))
}

/// Flies `reference` (the payload at its own times), stopping with
/// [`Error::Interrupted`] once `stop` is raised, and measures its clearance.
fn fly_measured(
    params: &VehicleParams,
    map: &Map,
    reference: &MissionReference,
    cfg: &FlightConfig,
    stop: &AtomicBool,
) -> Result<FlightReport> {
    let duration_s = reference.duration_s();
    if duration_s.is_nan() || duration_s > MAX_MISSION_S {
        return Err(Error::invalid(
            "waypoints",
            format!("the mission would last {duration_s:.0} s, more than the simulator's limit of {MAX_MISSION_S} s"),
        ));
    }
    let payload = |t: f64| reference.payload_at(t);
    let mut sim = super::stepper::FlightSim::new(params, reference, cfg).with_ground(map.ground.clone());
    let observe = |_: f64, _: &VehicleState, _: &FlightReport| {};
    while sim.step(reference, payload, observe) {
        if stop.load(Ordering::Relaxed) {
            return Err(Error::Interrupted);
        }
    }
    let mut report = sim.finish();
    let path: Vec<DVec3> = report.telemetry.iter().map(|r| r.pos_m).collect();
    let (clearance_m, by_shape) = map.clearance_by_shape(&path, params.uav_radius_m());
    report.set_clearance(clearance_m);
    report.terrain_clearance_m = terrain_clearance_aloft_m(map, &path, params.uav_radius_m());
    report.set_shape_clearances(by_shape);
    Ok(report)
}

/// On a map with a terrain: the lowest height of `path` above it less
/// `uav_radius_m` (m), away from the stops on the ground (farther than
/// [`crate::world::LANDING_RADIUS_M`] from the take-off and from each
/// mission stop within [`TOUCHDOWN_HEIGHT_M`] of the ground).
pub fn terrain_clearance_aloft_m(map: &Map, path: &[DVec3], uav_radius_m: f64) -> Option<f64> {
    let mut stops = map.stops_on_ground_xy(TOUCHDOWN_HEIGHT_M);
    stops.push(map.takeoff_m().truncate());
    (map.ground.as_ref()).map(|t| t.lowest_above_away_m(path, &stops) - uav_radius_m)
}

/// Payload state requested at a given time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PayloadEvent {
    /// Not yet picked up.
    None,
    /// Held.
    Held,
    /// Released.
    Released,
}

/// Anything that gives a setpoint for a time and lasts a known duration.
pub trait Reference {
    /// Setpoint at `t_s`; `cursor` is the caller's scratch for forward walks.
    fn sample(&self, t_s: f64, cursor: &mut usize) -> Setpoint;
    /// Only the position of [`Self::sample`]; override where it is cheaper.
    fn position(&self, t_s: f64, cursor: &mut usize) -> glam::DVec3 {
        self.sample(t_s, cursor).pos_world_m
    }
    /// Length of the run (s).
    fn duration_s(&self) -> f64;
}

impl Reference for MissionReference {
    fn sample(&self, t_s: f64, cursor: &mut usize) -> Setpoint {
        self.sample_with_cursor(t_s, cursor)
    }
    fn position(&self, t_s: f64, cursor: &mut usize) -> DVec3 {
        self.position_with_cursor(t_s, cursor)
    }
    fn duration_s(&self) -> f64 {
        MissionReference::duration_s(self)
    }
}

/// Flies any reference from rest at its first point (motors at hover speed),
/// with `payload(t)` deciding when the payload is on board. Clearance is left
/// at +inf (no map); [`fly_mission`] fills it in.
pub fn fly_reference(
    params: &VehicleParams,
    reference: &impl Reference,
    cfg: &FlightConfig,
    payload: impl Fn(f64) -> PayloadEvent,
) -> FlightReport {
    fly_reference_observed(params, reference, cfg, payload, |_, _, _| {})
}

/// [`fly_reference`], with `observe(t, state, so_far)` called at the start
/// of every step with the true state (and the figures and telemetry so
/// far, for a live view): what an onboard replanner senses with, and
/// where it may change a reference with interior mutability (see
/// `sim::replan`). The reference is sampled after it.
pub fn fly_reference_observed(
    params: &VehicleParams,
    reference: &impl Reference,
    cfg: &FlightConfig,
    payload: impl Fn(f64) -> PayloadEvent,
    mut observe: impl FnMut(f64, &VehicleState, &FlightReport),
) -> FlightReport {
    let mut sim = super::stepper::FlightSim::new(params, reference, cfg);
    while sim.step(reference, &payload, &mut observe) {}
    sim.finish()
}
