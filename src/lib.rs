//! quadplan: plan and fly a quadcopter's payload hold-and-release mission
//! through spherical obstacles (after Belge, Altan and Hacioglu, Electronics
//! 2022), done with honest physics and exact collision checks.
//!
//! # The three main uses
//!
//! Minimise any function with one of the optimisers (the paper's PSO, GWO,
//! HHO and hybrid HHO-GWO, or the recommended cooperative CMA-ES), at a
//! budget of `agents * (iterations + 1)` evaluations, the same seed giving
//! the same run on any thread count:
//!
//! ```
//! use quadplan::optim::{Algorithm, OptimizerConfig, SearchSpace, minimize};
//!
//! let space = SearchSpace::uniform(5, -10.0, 10.0)?;
//! let sphere = |x: &[f64]| x.iter().map(|v| (v - 1.0).powi(2)).sum::<f64>();
//! let config = OptimizerConfig::new(Algorithm::Cmaes).agents(20).iterations(200).seed(7);
//! let state = minimize(&sphere, space, config)?;
//! assert!(state.best_fitness < 1e-6);
//! assert_eq!(state.evaluations, 20 * 201);
//! # Ok::<(), quadplan::Error>(())
//! ```
//!
//! Plan the mission on one of the paper's maps (or `Map::load` a file):
//!
//! ```
//! use quadplan::model::VehicleParams;
//! use quadplan::optim::{Algorithm, OptimizerConfig};
//! use quadplan::planning::{Map, ObjectiveWeights, PlanningProblem, plan};
//!
//! let vehicle = VehicleParams::default();
//! let map = Map::builtin(1, vehicle.uav_radius_m())?;
//! let problem = PlanningProblem::new(map, &vehicle, 1.0, ObjectiveWeights::default())?;
//! let config = OptimizerConfig::new(Algorithm::Cmaes).iterations(100).seed(1);
//! let plan = plan(&problem, config, None)?.summary;
//! assert!(plan.collision_free, "exact clearance {} m", plan.min_clearance_m);
//! assert_eq!(plan.waypoints_m[4], problem.map().mission.hold_m);
//! # Ok::<(), quadplan::Error>(())
//! ```
//!
//! Fly a plan: the 6-DOF vehicle with the payload picked up at the hold
//! point, its cascaded controller on noisy sensors, at 1 kHz:
//!
//! ```
//! # use quadplan::model::VehicleParams;
//! # use quadplan::planning::Map;
//! use quadplan::sim::{FlightConfig, fly_mission};
//!
//! # let vehicle = VehicleParams::default();
//! # let map = Map::builtin(1, vehicle.uav_radius_m())?;
//! // The paper's own hybrid waypoints, stored in the map.
//! let waypoints = &map.paper_result("hho-gwo").expect("map 1 has them").waypoints_m;
//! let flight = fly_mission(&vehicle, &map, waypoints, &FlightConfig::default())?;
//! assert!(flight.mean_error_m < 0.1);
//! assert!(flight.hold_time_s < flight.release_time_s);
//! println!("{:.1} s, {:.1} kJ, clearance {:.3} m", flight.mission_time_s, flight.energy_j / 1e3, flight.min_clearance_m);
//! # Ok::<(), quadplan::Error>(())
//! ```
//!
//! # Modules
//!
//! The pure core, with no GPU or UI dependency:
//! - [`model`]: airframe constants, 6-DOF dynamics (RK4), rotors, power, wind.
//! - [`control`]: cascaded PID, mixer, sensors, Kalman filters.
//! - [`optim`]: PSO, GWO, HHO, the hybrid and CMA-ES, generic and steppable.
//! - [`world`]: the static shapes (spheres, cylinders, boxes) and every exact distance to them (parry3d).
//! - [`planning`]: maps, the reference curve, the objective, roadmaps.
//! - [`sim`]: the timed reference, the mission runner and its figures, robustness studies.
//! - [`autopilot`]: MAVLink missions (QGC `.plan`, `QGC WPL 110`), PX4 ULog flight logs.
//! - [`geo`]: a map's place on Earth, local east-north-up <-> WGS84.
//! - [`experiment`]: sweeps: specs, jobs, shards, records, aggregation.
//! - [`scene`]: the camera and plain draw data built from maps, plans and flights.
//! - [`stats`], [`ranking`], [`ticks`]: summaries and tests across seeds and maps, plot ticks.
//! - `fsio`: the one file reader (a byte-order mark dropped) and, native
//!   only, the one file writer, atomic for regular files.
//!
//! Shells (behind features): `render` (wgpu renderer, off-screen PNGs),
//! `app` (the eframe window, built on `render`), `report` (plots) and
//! `schema` (JSON Schemas of the command line's outputs).
//!
//! Conventions: SI units, suffixed in names (`_m`, `_s`, `_rad`, `_n`);
//! world frame Z up; body frame x forward, y left, z up.

#![warn(missing_docs)]

#[cfg(feature = "app")]
pub mod app;
pub mod autopilot;
pub mod control;
pub mod error;
pub mod experiment;
pub mod fsio;
pub mod geo;
pub mod model;
pub mod optim;
pub mod planning;
pub mod ranking;
#[cfg(feature = "render")]
pub mod render;
pub mod scene;
pub mod serde_inf;
pub mod sim;
pub mod stats;
pub mod ticks;
pub mod world;

pub use error::{Error, Result};
