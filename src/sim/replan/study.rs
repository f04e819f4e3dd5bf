//! A Monte-Carlo study with replanning (`robust --replan`): the flights of
//! [`crate::sim::fly_many`], each with its own noise and turbulence seed,
//! flown by [`super::fly_replanning`] and measured against the static and
//! the moving obstacles alike.

use std::sync::atomic::{AtomicBool, Ordering};

use glam::DVec3;
use rayon::prelude::*;
use serde::Serialize;

use super::{ReplanConfig, fly_replanning};
use crate::error::{Error, Result};
use crate::model::VehicleParams;
use crate::planning::PlanningProblem;
use crate::sim::robust::MAX_FLIGHTS;
use crate::sim::{FlightConfig, FlightOutcome};

/// What replanning did over a study.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct ReplanStudy {
    /// Replanning was on (false: flown blind against the moving obstacles).
    pub enabled: bool,
    /// Flights that picked up and released the payload without a collision.
    pub completed: usize,
    /// Replans adopted, per flight (mean).
    pub adopted_per_flight: f64,
    /// Stops (brakes to a hover), all flights together.
    pub stops: usize,
    /// Late plans, all flights together.
    pub late: usize,
    /// Smallest clearance against the moving obstacles over the flights
    /// (m); +inf (null) without moving obstacles.
    #[serde(with = "crate::serde_inf")]
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub min_moving_clearance_m: f64,
}

/// Flies `flights` flights of `waypoints_m` with replanning `cfg`: flight
/// i with noise and turbulence seed `first_seed + i`, as `fly_many` does.
/// No flight starts once `stop` is set.
#[allow(clippy::too_many_arguments)]
pub fn fly_many_replanning(
    vehicle: &VehicleParams,
    problem: &PlanningProblem,
    waypoints_m: &[DVec3],
    base: &FlightConfig,
    cfg: &ReplanConfig,
    flights: usize,
    first_seed: u64,
    stop: &AtomicBool,
    on_flight: &(dyn Fn() + Sync),
) -> Result<(Vec<FlightOutcome>, ReplanStudy)> {
    if !(1..=MAX_FLIGHTS).contains(&flights) {
        return Err(Error::invalid(
            "flights",
            format!("need 1..={MAX_FLIGHTS} flights, got {flights}"),
        ));
    }
    let runs = (0..flights)
        .into_par_iter()
        .map(|i| {
            if stop.load(Ordering::Relaxed) {
                return Err(Error::Interrupted);
            }
            let seed = first_seed.wrapping_add(i as u64);
            let flight = FlightConfig {
                seed,
                wind_seed: seed,
                ..base.clone()
            };
            // Wall-clock time is not reported by a study.
            let f = fly_replanning(vehicle, problem, waypoints_m, &flight, cfg, &|| 0.0)?;
            on_flight();
            let outcome = FlightOutcome::of(i, seed, &f.report, problem.map());
            let late = f.replans.iter().filter(|e| e.late).count();
            Ok((outcome, f.completed, f.adopted(), f.stops, late, f.moving_clearance_m))
        })
        .collect::<Result<Vec<_>>>()?;
    let study = ReplanStudy {
        enabled: cfg.enabled(),
        completed: runs.iter().filter(|r| r.1).count(),
        adopted_per_flight: runs.iter().map(|r| r.2).sum::<usize>() as f64 / flights as f64,
        stops: runs.iter().map(|r| r.3).sum(),
        late: runs.iter().map(|r| r.4).sum(),
        min_moving_clearance_m: runs.iter().map(|r| r.5).fold(f64::INFINITY, f64::min),
    };
    Ok((runs.into_iter().map(|r| r.0).collect(), study))
}
