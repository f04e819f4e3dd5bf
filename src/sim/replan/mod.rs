//! Replanning while flying: a receding-horizon replanner on board, in the
//! simulation's own time.
//!
//! The vehicle knows the map's static obstacles at take-off and senses the
//! moving or appearing ones in flight ([`tracker`]). At the check rate it
//! looks ahead along the committed reference over a horizon: a predicted
//! clearance under the safety margin, or an obstacle seen for the first
//! time, (or a period, as an option) triggers a replan. A replan starts at
//! a join point ahead on the committed reference, at t_join = t_now + lead,
//! with the position, velocity and acceleration the committed reference
//! has there (never the noisy state), and re-optimises the remaining free
//! waypoints ([`remainder`]) with the hold and release points and the
//! payload events where they were, warm-started from the committed plan and
//! from roadmap routes around the predicted obstacles, within an evaluation
//! budget. It costs a configured latency of simulated time; a plan that
//! would be ready after its join is late and discarded. A plan is adopted
//! at its join only if its remainder is predicted collision-free and, when
//! the committed one is still clear, better by the hysteresis margin; if
//! none is found clear, the vehicle brakes smoothly to a hover on its
//! reference (a stop) and retries.
//!
//! Every flight is bounded ([`bound`]): it ends by its mission-time limit,
//! a cap on replans a second, or a wall-clock watchdog on each replan,
//! and says which.
//!
//! The parts: [`tracker`] and [`turn`] (what the vehicle knows of the
//! obstacles and how it foresees them), [`remainder`] (a replan's objective), [`candidates`]
//! (the remainders a replan tries), [`safety`] (their predicted clearance,
//! the brake and the escape), [`replanner`] (the replanner's state and its
//! choice at each check), [`bound`] and [`stepped`] (the flight loop),
//! [`scenario`] and [`families`] (the seeded scenarios `bench replan` flies).
//!
//! Time is simulated and deterministic: the same scenario and seeds give
//! the same flight to the bit. The wall-clock time of each replan is read
//! through an injected clock and only reported.

pub mod bound;
pub mod candidates;
pub mod config;
pub mod families;
pub mod live;
mod orbits;
pub mod remainder;
pub mod replanner;
pub mod safety;
pub mod scenario;
pub mod stepped;
pub mod study;
pub mod tracker;
pub mod turn;
pub mod world;

use std::sync::atomic::{AtomicBool, Ordering};

use glam::DVec3;
use serde::Serialize;

pub use self::bound::FlightStop;
pub use self::config::ReplanConfig;
pub use self::safety::{RETRY_S, STOP_HOVER_S, join_jump, join_jump_pos_vel};
use self::stepped::ReplanSim;
use self::world::{FlightFeed, ObstacleMove, Unchanged};
use super::mission::{FlightConfig, FlightReport};
use super::reference::MissionReference;
use crate::error::Result;
use crate::model::VehicleParams;
use crate::planning::{Map, PlanningProblem};

/// One replan.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct ReplanEvent {
    /// When it was triggered (s, simulated).
    pub t_s: f64,
    /// Why: `clearance`, `new_obstacle`, `period` or `retry` (after a stop).
    pub trigger: String,
    /// Objective evaluations spent.
    pub evaluations: usize,
    /// Wall-clock time it took (ms).
    pub wall_ms: f64,
    /// Where the new reference starts (s).
    pub join_t_s: f64,
    /// Where the new reference starts (m).
    pub join_m: [f64; 3],
    /// It would have been ready after its join: discarded.
    pub late: bool,
    /// What became of it: `adopted`, `kept` (not better by the hysteresis
    /// margin), `stop` (nothing clear found: braking to a hover), `failed`
    /// (nothing clear found while stopped), `escape` (nothing clear found,
    /// but braking or hovering would be predicted to be hit worse: the
    /// remainder keeping the most clearance is flown) or `late`.
    pub outcome: String,
    /// Predicted clearance of the new remainder (m); +inf (null) with nothing predicted.
    #[serde(with = "crate::serde_inf")]
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub predicted_clearance_m: f64,
    /// Adopted: the largest step at the join between the committed and the
    /// new reference in position, velocity and acceleration (m, m/s, m/s^2);
    /// from a hover, in position and velocity (see `from_hover`).
    pub join_jump: f64,
    /// The join is in a hover (after a stop): the new reference leaves it
    /// at the acceleration limit, a step in the acceleration feed-forward
    /// as at every departure from a pause, which `join_jump` leaves out.
    pub from_hover: bool,
    /// The wall-clock watchdog stopped its optimisation early (the best
    /// point found by then was used).
    pub watchdog: bool,
}

/// A flight with replanning and what it measured.
#[derive(Clone, Debug)]
pub struct ReplanFlight {
    /// The flight's figures and telemetry; its clearance and collision are
    /// measured against the static and the moving obstacles alike.
    pub report: FlightReport,
    /// Every replan, in order.
    pub replans: Vec<ReplanEvent>,
    /// Times the vehicle braked to a hover.
    pub stops: usize,
    /// Exact clearance of the flown trajectory against the moving obstacles
    /// (their script), UAV radius included (m); +inf with none.
    pub moving_clearance_m: f64,
    /// Against the static ones (m).
    pub static_clearance_m: f64,
    /// The payload was picked up and released, without a collision.
    pub completed: bool,
    /// The reference as it ended (the committed one after the last replan).
    pub final_reference: MissionReference,
    /// The obstacles moved while flying (a live flight's drags), stamped
    /// with the steps they were made at.
    pub moves: Vec<ObstacleMove>,
    /// Why the flight was cut short by its bound, if it was.
    pub stopped_by: Option<FlightStop>,
}

impl ReplanFlight {
    /// Replans adopted, escapes included (stops not counted).
    pub fn adopted(&self) -> usize {
        self.replans
            .iter()
            .filter(|e| e.outcome == "adopted" || e.outcome == "escape")
            .count()
    }

    /// The largest step at an adopted join or stop (m, m/s, m/s^2).
    pub fn max_join_jump(&self) -> f64 {
        self.replans.iter().map(|e| e.join_jump).fold(0.0, f64::max)
    }
}

/// Flies the mission through `waypoints_m` on `map` with replanning: the
/// map's moving obstacles are sensed and avoided as described in the module
/// docs. `clock_ms` reads the wall clock (ms) for the replans' timing only.
pub fn fly_replanning(
    vehicle: &VehicleParams,
    problem: &PlanningProblem,
    waypoints_m: &[DVec3],
    flight: &FlightConfig,
    cfg: &ReplanConfig,
    clock_ms: &dyn Fn() -> f64,
) -> Result<ReplanFlight> {
    fly_replanning_until(
        vehicle,
        problem,
        waypoints_m,
        flight,
        cfg,
        clock_ms,
        &AtomicBool::new(false),
    )
}

/// [`fly_replanning`] in a world that `feed` changes as it flies (obstacles
/// moved: see [`world`]); `feed` sees the flight so far at every step.
pub fn fly_replanning_fed(
    vehicle: &VehicleParams,
    problem: &PlanningProblem,
    waypoints_m: &[DVec3],
    flight: &FlightConfig,
    cfg: &ReplanConfig,
    clock_ms: &dyn Fn() -> f64,
    feed: &mut dyn FlightFeed,
) -> Result<ReplanFlight> {
    let mut sim = ReplanSim::new(vehicle, problem, waypoints_m, flight, cfg, Box::new(clock_ms))?;
    while sim.step(feed) {}
    Ok(sim.finish())
}

/// [`fly_replanning`] that ends with [`crate::Error::Interrupted`] soon
/// after `stop` is raised (Ctrl-C in a caller): it is checked at every
/// step, and a replan under way ends its search as its watchdog would.
pub fn fly_replanning_until(
    vehicle: &VehicleParams,
    problem: &PlanningProblem,
    waypoints_m: &[DVec3],
    flight: &FlightConfig,
    cfg: &ReplanConfig,
    clock_ms: &dyn Fn() -> f64,
    stop: &AtomicBool,
) -> Result<ReplanFlight> {
    // Past the stop the clock reads +inf: the watchdog ends a search at once.
    let clock = move || {
        if stop.load(Ordering::Relaxed) {
            f64::INFINITY
        } else {
            clock_ms()
        }
    };
    let mut sim = ReplanSim::new(vehicle, problem, waypoints_m, flight, cfg, Box::new(clock))?;
    while sim.step(&mut Unchanged) {
        if stop.load(Ordering::Relaxed) {
            return Err(crate::Error::Interrupted);
        }
    }
    Ok(sim.finish())
}

/// What a flight with replanning leaves to draw: its replans, the
/// reference it ended with, and the sensing range it flew with.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplanTrace {
    /// Every replan, in order.
    pub replans: Vec<ReplanEvent>,
    /// The final committed reference, sampled every 0.1 s (m).
    pub reference_m: Vec<DVec3>,
    /// The sensing range flown with (m).
    pub sensing_range_m: f64,
    /// Stops (brakes to a hover).
    pub stops: usize,
    /// The predicted tube of each tracked obstacle, as last published by a
    /// live flight (none for a finished one).
    pub tubes: Vec<remainder::PredictedTube>,
}

impl ReplanFlight {
    /// The trace to draw of this flight, flown with `cfg`.
    pub fn trace(&self, cfg: &ReplanConfig) -> ReplanTrace {
        ReplanTrace {
            replans: self.replans.clone(),
            reference_m: sample_reference(&self.final_reference),
            sensing_range_m: cfg.sensing_range_m,
            stops: self.stops,
            tubes: Vec::new(),
        }
    }
}

/// `r` sampled every 0.1 s, its end included (m): to draw.
pub fn sample_reference(r: &MissionReference) -> Vec<DVec3> {
    let mut cursor = 0;
    let n = (r.duration_s() / 0.1).ceil() as usize;
    (0..=n)
        .map(|k| r.position_with_cursor((k as f64 * 0.1).min(r.duration_s()), &mut cursor))
        .collect()
}

/// Flies `waypoints_m` on `map` as the app and the screenshots do: a map
/// with moving obstacles is flown with the default replanner (and its
/// trace returned), any other with [`super::fly_mission`].
pub fn fly_plan(
    vehicle: &VehicleParams,
    map: &Map,
    waypoints_m: &[DVec3],
    flight: &FlightConfig,
    clock_ms: &dyn Fn() -> f64,
) -> Result<(FlightReport, Option<ReplanTrace>)> {
    if map.moving_obstacles.is_empty() {
        return Ok((super::fly_mission(vehicle, map, waypoints_m, flight)?, None));
    }
    let problem = PlanningProblem::new(
        map.clone(),
        vehicle,
        flight.reference.cruise_speed_m_s,
        crate::planning::ObjectiveWeights::default(),
    )?;
    let cfg = ReplanConfig::default();
    let f = fly_replanning(vehicle, &problem, waypoints_m, flight, &cfg, clock_ms)?;
    let trace = f.trace(&cfg);
    Ok((f.report, Some(trace)))
}
