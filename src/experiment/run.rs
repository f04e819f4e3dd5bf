//! Running jobs: the loaded maps of a spec (and their moved copies for the
//! translation test, or their SPSO-family benchmark models), one job planned
//! and flown into its [`Record`], and a parallel run of many jobs that hands
//! each record on as it completes.

use std::sync::atomic::{AtomicBool, Ordering};

use glam::DVec3;
use rayon::prelude::*;

use super::record::{FlightFigures, Record};
use super::{Job, Spec, SpecObjective};
use crate::error::{Error, Result};
use crate::model::{VehicleParams, WindConfig};
use crate::optim::{Objective, OptimizerConfig, Run};
use crate::planning::spso::SpsoModel;
use crate::planning::{PlanningProblem, plan};
use crate::sim::{FlightConfig, fly_many, fly_mission};

/// The planning problems of a spec: per map its label, the map as it is, and
/// one moved copy per translation.
#[derive(Debug)]
pub struct Problems {
    maps: Vec<(String, PlanningProblem, Vec<PlanningProblem>)>,
    /// Under the spso objective, each map's benchmark model.
    benchmarks: Vec<SpsoModel>,
}

impl Problems {
    /// `maps` are the spec's maps in order, labelled, already loaded.
    pub fn new(spec: &Spec, maps: Vec<(String, PlanningProblem)>) -> Result<Self> {
        if maps.len() != spec.maps.len() {
            return Err(Error::invalid(
                "spec.maps",
                format!("{} maps named, {} loaded", spec.maps.len(), maps.len()),
            ));
        }
        let maps = maps
            .into_iter()
            .map(|(label, problem)| {
                let moved = spec
                    .translations_m
                    .iter()
                    .map(|t| problem.translated(DVec3::from_array(*t)))
                    .collect::<Result<Vec<_>>>()?;
                Ok((label, problem, moved))
            })
            .collect::<Result<Vec<_>>>()?;
        let benchmarks = match spec.objective {
            SpecObjective::Paper => Vec::new(),
            SpecObjective::Spso => maps
                .iter()
                .map(|(label, p, _)| {
                    SpsoModel::from_map(p.map())
                        .map_err(|e| Error::invalid(format!("spec.maps ({label})"), e.to_string()))
                })
                .collect::<Result<_>>()?,
        };
        Ok(Self { maps, benchmarks })
    }

    /// The label and the problem of map `i` as it is.
    pub fn map(&self, i: usize) -> (&str, &PlanningProblem) {
        let (label, problem, _) = &self.maps[i];
        (label, problem)
    }

    /// Every map as it is, with its label.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &PlanningProblem)> {
        self.maps.iter().map(|(l, p, _)| (l.as_str(), p))
    }

    /// The problem a job plans on.
    fn of(&self, job: &Job) -> (&str, &PlanningProblem) {
        let (label, problem, moved) = &self.maps[job.map];
        (label, job.translation.map_or(problem, |t| &moved[t]))
    }
}

/// Plans `job` on one thread and, as the spec says, flies the plan once and
/// again under wind. `clock_ms` reads the wall clock (ms) around the
/// planning, injected so the core reads none; without it the record has no
/// planning time (and is the same on every run).
pub fn run_job(
    spec: &Spec,
    problems: &Problems,
    vehicle: &VehicleParams,
    job: &Job,
    clock_ms: Option<&(dyn Fn() -> f64 + Sync)>,
) -> Result<Record> {
    let (label, problem) = problems.of(job);
    let config = OptimizerConfig::new(job.algo)
        .agents(spec.agents)
        .iterations(spec.iterations)
        .seed(job.seed)
        .parallel(false);
    if spec.objective == SpecObjective::Spso {
        return benchmark_job(spec, &problems.benchmarks[job.map], label, job, config, clock_ms);
    }
    let t0 = clock_ms.map(|c| c());
    let out = plan(problem, config, None)?;
    let plan_ms = clock_ms.zip(t0).map(|(c, t0)| c() - t0);
    let s = &out.summary;
    let as_is = job.translation.is_none();
    let flight = if spec.fly && as_is {
        let f = fly_mission(
            vehicle,
            problem.map(),
            &s.waypoints_m,
            &FlightConfig {
                seed: job.seed,
                wind: spec.flight_wind()?,
                wind_seed: job.seed,
                ..FlightConfig::default()
            },
        )?;
        Some(FlightFigures {
            collision_free: !f.collided && f.diverged.is_none(),
            mean_error_m: f.mean_error_m,
            rmse_m: f.rmse_m,
            max_error_m: f.max_error_m,
            total_path_m: f.total_path_m,
            mission_time_s: f.mission_time_s,
            energy_j: f.energy_j,
            energy_efficiency_pct: f.energy_efficiency_pct,
        })
    } else {
        None
    };
    let robust_flights = match (&spec.robustness, as_is) {
        (Some(r), true) => fly_many(
            vehicle,
            problem.map(),
            &s.waypoints_m,
            &FlightConfig {
                wind: WindConfig::preset(&r.wind)?,
                ..FlightConfig::default()
            },
            r.flights,
            1000 * job.seed + 1,
            &|| {},
        )?,
        _ => Vec::new(),
    };
    Ok(Record {
        job: job.index,
        map: label.to_string(),
        translation_m: job.translation.map(|t| spec.translations_m[t]),
        algo: job.algo.name().to_string(),
        seed: job.seed,
        evaluations: out.state.evaluations,
        path_length_m: s.length_m,
        cost: s.terms.cost,
        min_clearance_m: s.min_clearance_m,
        plan_collision_free: s.collision_free,
        waypoints_m: s.waypoints_m.iter().map(|w| w.to_array()).collect(),
        flight,
        convergence: if spec.convergence {
            out.state
                .history
                .iter()
                .map(|h| (h.evaluations, h.best_fitness))
                .collect()
        } else {
            Vec::new()
        },
        robust_flights,
        plan_ms,
    })
}

/// A job under the spso objective: the optimiser on the map's benchmark
/// model; the record's length is J1 (the path over the ground's heights at
/// the nodes), its waypoints the start, the nodes and the goal above sea
/// level, its clearance not measured (+inf), and the plan collision-free
/// when no term is at the penalty (or +inf).
fn benchmark_job(
    spec: &Spec,
    model: &SpsoModel,
    label: &str,
    job: &Job,
    config: OptimizerConfig,
    clock_ms: Option<&(dyn Fn() -> f64 + Sync)>,
) -> Result<Record> {
    let t0 = clock_ms.map(|c| c());
    let state = Run::new(model, model.search_space(), config, None)?.run();
    let plan_ms = clock_ms.zip(t0).map(|(c, t0)| c() - t0);
    let nodes = model.decode(&state.best_position);
    let terms = model.terms(&nodes).unwrap_or([f64::INFINITY; 5]);
    Ok(Record {
        job: job.index,
        map: label.to_string(),
        translation_m: None,
        algo: job.algo.name().to_string(),
        seed: job.seed,
        evaluations: state.evaluations,
        path_length_m: terms[0],
        cost: model.evaluate(&state.best_position),
        min_clearance_m: f64::INFINITY,
        plan_collision_free: model.feasible(&nodes),
        waypoints_m: model.path_above_sea(&nodes).unwrap_or_default(),
        flight: None,
        convergence: if spec.convergence {
            state.history.iter().map(|h| (h.evaluations, h.best_fitness)).collect()
        } else {
            Vec::new()
        },
        robust_flights: Vec::new(),
        plan_ms,
    })
}

/// Runs `jobs` in parallel (rayon); each record goes to `on_record` as it
/// completes (from any thread: a records file that grows line by line, a
/// progress bar). No job starts once `stop` is set; the ones running finish.
/// Returns the records of the jobs that ran, in job order.
pub fn run(
    spec: &Spec,
    problems: &Problems,
    vehicle: &VehicleParams,
    jobs: &[Job],
    clock_ms: Option<&(dyn Fn() -> f64 + Sync)>,
    stop: &AtomicBool,
    on_record: &(dyn Fn(&Record) -> Result<()> + Sync),
) -> Result<Vec<Record>> {
    jobs.par_iter()
        .filter(|_| !stop.load(Ordering::Relaxed))
        .map(|job| {
            let r = run_job(spec, problems, vehicle, job, clock_ms)?;
            on_record(&r)?;
            Ok(r)
        })
        .collect()
}
