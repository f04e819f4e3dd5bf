//! Monte-Carlo robustness of a plan: the same waypoints flown under many
//! independent sensor-noise and wind seeds, and what the spread says about the
//! risk of a collision and the safety margin that would bound it.
//!
//! Flight `i` uses the noise seed `first_seed + i` and the wind seed
//! `first_seed + i` of the turbulence generator (two different generators),
//! and flights run in parallel (rayon) but are collected in index order, so
//! the figures do not depend on the number of threads.

use glam::DVec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use std::sync::atomic::{AtomicBool, Ordering};

use super::mission::{FlightConfig, check_waypoints, fly_mission};
use crate::error::{Error, Result};
use crate::model::VehicleParams;
use crate::planning::Map;
use crate::planning::path::planned_polyline;
use crate::stats::quantile;

/// Most flights accepted in one study.
pub const MAX_FLIGHTS: usize = 1_000_000;
/// The collision probability the suggested margin is sized for.
pub const TARGET_COLLISION_PROBABILITY: f64 = 0.01;

/// One flight's figures.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct FlightOutcome {
    /// Index of the flight (0-based).
    pub flight: usize,
    /// Sensor-noise seed.
    pub noise_seed: u64,
    /// Turbulence seed.
    pub wind_seed: u64,
    /// Smallest distance between the vehicle and an obstacle surface, UAV
    /// radius included (m); +inf (JSON null) on a map without obstacles.
    #[serde(with = "crate::serde_inf")]
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub min_clearance_m: f64,
    /// Which static shape it came closest to, on a map with cylinders,
    /// boxes or no-fly zones (`cylinder 0`, `box 1`, `no-fly 0`,
    /// `obstacle 2`); left out on a sphere-only map.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(with = "Option<String>"))]
    pub closest_shape: Option<crate::world::SolidId>,
    /// Its lowest height above the terrain (m), on a map with one (negative
    /// below it: a crash, or the sag at a pick-up on the ground); left out
    /// on a flat map.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_above_terrain_m: Option<f64>,
    /// Its clearance to the terrain aloft, UAV radius off (m), away from the
    /// touch-downs (`FlightReport::terrain_clearance_m`), on a map with one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain_clearance_m: Option<f64>,
    /// The flight touched an obstacle or the ground, or diverged.
    pub collided: bool,
    /// Mean tracking error (m).
    pub mean_error_m: f64,
    /// Largest tracking error (m).
    pub max_error_m: f64,
    /// Energy drawn (J).
    pub energy_j: f64,
    /// Mean wind speed met (m/s).
    pub wind_mean_m_s: f64,
    /// Highest wind speed met (m/s).
    pub wind_max_m_s: f64,
}

impl FlightOutcome {
    /// The figures of flight `flight` of a study on `map`, flown with
    /// noise and turbulence seed `seed`; a divergence counts as a collision.
    pub fn of(flight: usize, seed: u64, r: &super::FlightReport, map: &Map) -> Self {
        Self {
            min_above_terrain_m: map.ground.is_some().then_some(r.min_altitude_m),
            terrain_clearance_m: r.terrain_clearance_m,
            flight,
            noise_seed: seed,
            wind_seed: seed,
            min_clearance_m: r.min_clearance_m,
            closest_shape: r.closest_shape,
            collided: r.collided || r.diverged.is_some(),
            mean_error_m: r.mean_error_m,
            max_error_m: r.max_error_m,
            energy_j: r.energy_j,
            wind_mean_m_s: r.wind_mean_m_s,
            wind_max_m_s: r.wind_max_m_s,
        }
    }
}

/// Flies `waypoints_m` `flights` times, flight i with seeds `first_seed + i`;
/// `on_flight` is called after each flight (from any thread: a progress bar).
pub fn fly_many(
    vehicle: &VehicleParams,
    map: &Map,
    waypoints_m: &[DVec3],
    base: &FlightConfig,
    flights: usize,
    first_seed: u64,
    on_flight: &(dyn Fn() + Sync),
) -> Result<Vec<FlightOutcome>> {
    let never = AtomicBool::new(false);
    fly_many_until(vehicle, map, waypoints_m, base, flights, first_seed, &never, on_flight)
}

/// [`fly_many`], except that no flight starts once `stop` is set (Ctrl-C in
/// a caller): the ones in the air finish and the study ends with
/// [`Error::Interrupted`].
#[allow(clippy::too_many_arguments)]
pub fn fly_many_until(
    vehicle: &VehicleParams,
    map: &Map,
    waypoints_m: &[DVec3],
    base: &FlightConfig,
    flights: usize,
    first_seed: u64,
    stop: &AtomicBool,
    on_flight: &(dyn Fn() + Sync),
) -> Result<Vec<FlightOutcome>> {
    if !(1..=MAX_FLIGHTS).contains(&flights) {
        return Err(Error::invalid(
            "flights",
            format!("need 1..={MAX_FLIGHTS} flights, got {flights}"),
        ));
    }
    (0..flights)
        .into_par_iter()
        .map(|i| {
            if stop.load(Ordering::Relaxed) {
                return Err(Error::Interrupted);
            }
            let outcome = fly_one(vehicle, map, waypoints_m, base, i, first_seed);
            on_flight();
            outcome
        })
        .collect()
}

/// The exact clearance of the reference curve through `waypoints_m` (m),
/// which a study's flights lose clearance against: the waypoints are first
/// checked as a flight checks them.
pub fn planned_clearance_m(map: &Map, waypoints_m: &[DVec3], uav_radius_m: f64) -> Result<f64> {
    let waypoints = check_waypoints(map, waypoints_m)?;
    Ok(map.clearance_m(&planned_polyline(&waypoints), uav_radius_m))
}

/// Flight `i` of a study whose first seed is `first_seed` (what [`fly_many`]
/// runs for each index; the browser steps a study one flight at a time with it).
pub fn fly_one(
    vehicle: &VehicleParams,
    map: &Map,
    waypoints_m: &[DVec3],
    base: &FlightConfig,
    i: usize,
    first_seed: u64,
) -> Result<FlightOutcome> {
    let seed = first_seed.wrapping_add(i as u64);
    let cfg = FlightConfig {
        seed,
        wind_seed: seed,
        ..base.clone()
    };
    Ok(FlightOutcome::of(
        i,
        seed,
        &fly_mission(vehicle, map, waypoints_m, &cfg)?,
        map,
    ))
}

/// A proportion with its 95 % Wilson score interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Proportion {
    /// Events.
    pub count: usize,
    /// Trials.
    pub trials: usize,
    /// count / trials.
    pub estimate: f64,
    /// Lower end of the 95 % Wilson interval.
    pub ci95_lo: f64,
    /// Upper end.
    pub ci95_hi: f64,
}

impl Proportion {
    /// `count` of `trials` with the Wilson score interval (z = 1.959964).
    pub fn wilson(count: usize, trials: usize) -> Self {
        let n = trials.max(1) as f64;
        let p = count as f64 / n;
        let z = 1.959_963_984_540_054;
        let z2 = z * z;
        let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
        let half = z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
        Self {
            count,
            trials,
            estimate: p,
            // Exact ends where the interval touches them (no round-off residue).
            ci95_lo: if count == 0 { 0.0 } else { (centre - half).max(0.0) },
            ci95_hi: if count >= trials { 1.0 } else { (centre + half).min(1.0) },
        }
    }
}

/// Distribution figures of one quantity over the flights. In JSON a figure
/// is `null` when it is not finite: a clearance on a map without obstacles.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Spread {
    /// Smallest.
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub min: f64,
    /// 1st percentile.
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub p1: f64,
    /// 5th percentile.
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub p5: f64,
    /// Median.
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub median: f64,
    /// 95th percentile.
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub p95: f64,
    /// Largest.
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub max: f64,
    /// Mean.
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub mean: f64,
    /// Standard deviation (n - 1).
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub std: f64,
}

impl Spread {
    /// The figures of `v` (finite values only; NaN everywhere when none).
    pub fn of(v: impl IntoIterator<Item = f64>) -> Self {
        let v: Vec<f64> = v.into_iter().filter(|x| x.is_finite()).collect();
        let (mean, std) = crate::stats::mean_std(&v);
        let q = |p| if v.is_empty() { f64::NAN } else { quantile(&v, p) };
        Self {
            min: q(0.0),
            p1: q(0.01),
            p5: q(0.05),
            median: q(0.5),
            p95: q(0.95),
            max: q(1.0),
            mean,
            std,
        }
    }
}

/// What a robustness study found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Robustness {
    /// Flights flown.
    pub flights: usize,
    /// Clearance of the plan itself (m, the dense reference against the obstacles).
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub planned_clearance_m: f64,
    /// Minimum clearance per flight (m).
    pub min_clearance_m: Spread,
    /// Lowest height above the terrain per flight (m), on a map with one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_above_terrain_m: Option<Spread>,
    /// Terrain clearance aloft per flight (m), on a map with a terrain.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain_clearance_m: Option<Spread>,
    /// Flights that touched an obstacle or the ground, or diverged.
    pub collision: Proportion,
    /// Mean tracking error per flight (m).
    pub mean_error_m: Spread,
    /// Largest tracking error per flight (m).
    pub max_error_m: Spread,
    /// Energy per flight (J).
    pub energy_j: Spread,
    /// Mean wind speed per flight (m/s).
    pub wind_mean_m_s: Spread,
    /// How much clearance the flights lose against the plan: planned minus
    /// flown minimum clearance, its 99th percentile (m). A plan whose own
    /// clearance is at least this keeps P(collision) <= 1 % under the same
    /// wind and noise.
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub margin_needed_m: f64,
    /// A `safety_margin_m` for the planner's objective that asks for that
    /// clearance: the margin needed rounded up to the next centimetre.
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub suggested_safety_margin_m: f64,
}

impl Robustness {
    /// Summarises `outcomes` of a plan whose own clearance is `planned_clearance_m`.
    pub fn of(outcomes: &[FlightOutcome], planned_clearance_m: f64) -> Self {
        Self::pooled(&[(planned_clearance_m, outcomes)])
    }

    /// Summarises the flights of several plans together (a report pools the
    /// plans of every seed): each group is a plan's own clearance and its
    /// flights; the clearance lost is taken against each flight's own plan.
    /// `planned_clearance_m` is then the median of the plans' clearances.
    pub fn pooled(groups: &[(f64, &[FlightOutcome])]) -> Self {
        let all: Vec<&FlightOutcome> = groups.iter().flat_map(|(_, o)| o.iter()).collect();
        let n = all.len();
        let collided = all.iter().filter(|o| o.collided).count();
        let loss: Vec<f64> = groups
            .iter()
            .flat_map(|(planned, o)| o.iter().map(move |o| planned - o.min_clearance_m))
            .filter(|v| v.is_finite())
            .collect();
        let margin_needed_m = if loss.is_empty() {
            f64::NAN
        } else {
            quantile(&loss, 1.0 - TARGET_COLLISION_PROBABILITY).max(0.0)
        };
        let planned: Vec<f64> = groups.iter().map(|g| g.0).filter(|v| v.is_finite()).collect();
        Self {
            flights: n,
            planned_clearance_m: if planned.is_empty() {
                f64::NAN
            } else {
                quantile(&planned, 0.5)
            },
            min_clearance_m: Spread::of(all.iter().map(|o| o.min_clearance_m)),
            min_above_terrain_m: spread_where_all(&all, |o| o.min_above_terrain_m),
            terrain_clearance_m: spread_where_all(&all, |o| o.terrain_clearance_m),
            collision: Proportion::wilson(collided, n),
            mean_error_m: Spread::of(all.iter().map(|o| o.mean_error_m)),
            max_error_m: Spread::of(all.iter().map(|o| o.max_error_m)),
            energy_j: Spread::of(all.iter().map(|o| o.energy_j)),
            wind_mean_m_s: Spread::of(all.iter().map(|o| o.wind_mean_m_s)),
            margin_needed_m,
            suggested_safety_margin_m: (margin_needed_m * 100.0).ceil() / 100.0,
        }
    }
}

/// The spread of `figure` over the flights where every one has it (a
/// figure of maps with a terrain); `None` otherwise or without flights.
fn spread_where_all(all: &[&FlightOutcome], figure: impl Fn(&FlightOutcome) -> Option<f64>) -> Option<Spread> {
    let values: Option<Vec<f64>> = all.iter().map(|o| figure(o)).collect();
    values.filter(|v| !v.is_empty()).map(Spread::of)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_interval_matches_published_values() {
        // Newcombe (1998), Statistics in Medicine 17:857, table I: 81/263 -> 0.2553 .. 0.3662;
        // 0/10 -> 0 .. 0.2775 (method 3, the Wilson score interval without continuity correction).
        let p = Proportion::wilson(81, 263);
        assert!(
            (p.ci95_lo - 0.2553).abs() < 5e-5 && (p.ci95_hi - 0.3662).abs() < 5e-5,
            "{p:?}"
        );
        let z = Proportion::wilson(0, 10);
        assert_eq!(z.ci95_lo, 0.0);
        assert!((z.ci95_hi - 0.2775).abs() < 5e-5, "{z:?}");
    }

    #[test]
    fn margin_needed_is_the_99th_percentile_of_the_clearance_lost() {
        let outcomes: Vec<FlightOutcome> = (0..101)
            .map(|i| FlightOutcome {
                closest_shape: None,
                min_above_terrain_m: None,
                terrain_clearance_m: None,
                flight: i,
                noise_seed: 0,
                wind_seed: 0,
                min_clearance_m: 0.5 - 0.001 * i as f64,
                collided: false,
                mean_error_m: 0.1,
                max_error_m: 0.2,
                energy_j: 1.0,
                wind_mean_m_s: 0.0,
                wind_max_m_s: 0.0,
            })
            .collect();
        let r = Robustness::of(&outcomes, 0.5);
        // Losses 0, 0.001, ..., 0.1: the 99th percentile is 0.099.
        assert!((r.margin_needed_m - 0.099).abs() < 1e-12, "{}", r.margin_needed_m);
        assert_eq!(r.suggested_safety_margin_m, 0.1);
        assert_eq!(r.collision.count, 0);
        assert!((r.min_clearance_m.min - 0.4).abs() < 1e-12);
    }
}
