//! `quadplan reproduce`: every map x algorithm x seed, planned and flown, in
//! parallel, with the paper's figures beside ours.

use std::path::PathBuf;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;

use quadplan::model::VehicleParams;
use quadplan::optim::Algorithm;
use quadplan::planning::{Map, PlanningProblem};

use super::common::plan_and_fly;
use super::common::{load_map, write_json};
use super::common::{parse_algorithm, problem_for};

/// The most seeds `reproduce` and `report` accept (a larger count is a typo, not a study).
pub const MAX_RUNS: u64 = 100_000;

/// Arguments of `reproduce`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReproduceArgs {
    /// Seeds 1..=N for every map and algorithm (N at most 100 000).
    #[arg(long, default_value_t = 10)]
    pub runs: u64,
    /// Map files (default: the paper's three maps).
    #[arg(long, num_args = 1..)]
    pub maps: Vec<PathBuf>,
    /// Algorithms (default: all four).
    #[arg(long, num_args = 1.., value_parser = parse_algorithm)]
    pub algos: Vec<Algorithm>,
    /// Population size.
    #[arg(long, default_value_t = 30)]
    pub agents: usize,
    /// Iterations.
    #[arg(long, default_value_t = 500)]
    pub iters: usize,
    /// Write the rows as JSON to FILE, or to stdout with `-`.
    #[arg(long)]
    pub json: Option<String>,
    /// Write the rows as CSV to FILE.
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

/// One planned and flown run.
#[derive(Clone, Debug, Serialize)]
pub struct RunRecord {
    /// Map label.
    pub map: String,
    /// Algorithm.
    pub algo: String,
    /// Seed.
    pub seed: u64,
    /// Evaluations used.
    pub evaluations: usize,
    /// Planned length (m).
    pub path_length_m: f64,
    /// Objective value.
    pub cost: f64,
    /// Exact clearance of the plan (m).
    pub min_clearance_m: f64,
    /// Plan clear of obstacles.
    pub plan_collision_free: bool,
    /// Flight clear of obstacles.
    pub flight_collision_free: bool,
    /// Mean tracking error, Eq. 52 (m).
    pub mean_error_m: f64,
    /// RMS tracking error (m).
    pub rmse_m: f64,
    /// Flown path incl. climb (m).
    pub total_path_m: f64,
    /// Mission time (s).
    pub mission_time_s: f64,
    /// Eq. 53 (%).
    pub energy_efficiency_pct: f64,
    /// Planning wall time on one thread (ms).
    pub plan_ms: f64,
}

/// Statistics of one map x algorithm.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// Map label.
    pub map: String,
    /// Algorithm.
    pub algo: String,
    /// Seeds run.
    pub runs: usize,
    /// Evaluations per run.
    pub evaluations: usize,
    /// Fraction of runs whose plan and flight are collision-free.
    pub success_rate: f64,
    /// Planned length statistics (m).
    pub path_length_mean_m: f64,
    /// Sample standard deviation (m).
    pub path_length_std_m: f64,
    /// Shortest (m).
    pub path_length_best_m: f64,
    /// Longest (m).
    pub path_length_worst_m: f64,
    /// Median (m).
    pub path_length_median_m: f64,
    /// Objective mean.
    pub cost_mean: f64,
    /// Objective standard deviation.
    pub cost_std: f64,
    /// Mean of the flights' mean errors (m).
    pub mean_error_mean_m: f64,
    /// Mean of the flights' RMSE (m).
    pub rmse_mean_m: f64,
    /// Mean mission time (s).
    pub mission_time_mean_s: f64,
    /// Mean efficiency (%).
    pub energy_efficiency_mean_pct: f64,
    /// Median planning time (ms).
    pub plan_ms_median: f64,
}

pub use quadplan::stats::{mean_std, median};

/// Plans and flies one seed.
pub fn one_run(
    label: &str,
    problem: &PlanningProblem,
    vehicle: &VehicleParams,
    algo: Algorithm,
    seed: u64,
    agents: usize,
    iters: usize,
) -> Result<RunRecord> {
    let (out, plan_ms, flight) = plan_and_fly(problem, vehicle, algo, seed, agents, iters)?;
    let s = &out.summary;
    Ok(RunRecord {
        map: label.to_string(),
        algo: algo.name().to_string(),
        seed,
        evaluations: out.state.evaluations,
        path_length_m: s.length_m,
        cost: s.terms.cost,
        min_clearance_m: s.min_clearance_m,
        plan_collision_free: s.collision_free,
        flight_collision_free: !flight.collided && flight.diverged.is_none(),
        mean_error_m: flight.mean_error_m,
        rmse_m: flight.rmse_m,
        total_path_m: flight.total_path_m,
        mission_time_s: flight.mission_time_s,
        energy_efficiency_pct: flight.energy_efficiency_pct,
        plan_ms,
    })
}

/// Aggregates the records of one map x algorithm.
pub fn aggregate(records: &[&RunRecord]) -> Row {
    let col = |f: fn(&RunRecord) -> f64| records.iter().map(|r| f(r)).collect::<Vec<f64>>();
    let lengths = col(|r| r.path_length_m);
    let (lm, ls) = mean_std(&lengths);
    let (cm, cs) = mean_std(&col(|r| r.cost));
    let ok = records
        .iter()
        .filter(|r| r.plan_collision_free && r.flight_collision_free)
        .count();
    Row {
        map: records[0].map.clone(),
        algo: records[0].algo.clone(),
        runs: records.len(),
        evaluations: records[0].evaluations,
        success_rate: ok as f64 / records.len() as f64,
        path_length_mean_m: lm,
        path_length_std_m: ls,
        path_length_best_m: lengths.iter().cloned().fold(f64::INFINITY, f64::min),
        path_length_worst_m: lengths.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        path_length_median_m: median(&lengths),
        cost_mean: cm,
        cost_std: cs,
        mean_error_mean_m: mean_std(&col(|r| r.mean_error_m)).0,
        rmse_mean_m: mean_std(&col(|r| r.rmse_m)).0,
        mission_time_mean_s: mean_std(&col(|r| r.mission_time_s)).0,
        energy_efficiency_mean_pct: mean_std(&col(|r| r.energy_efficiency_pct)).0,
        plan_ms_median: median(&col(|r| r.plan_ms)),
    }
}

/// Runs every job in parallel with a progress bar; the result order is the job order.
pub fn run_all(
    maps: &[(String, PlanningProblem)],
    algos: &[Algorithm],
    runs: u64,
    agents: usize,
    iters: usize,
    vehicle: &VehicleParams,
) -> Result<Vec<RunRecord>> {
    let jobs: Vec<(usize, Algorithm, u64)> = (0..maps.len())
        .flat_map(|m| algos.iter().flat_map(move |&a| (1..=runs).map(move |s| (m, a, s))))
        .collect();
    let bar = ProgressBar::new(jobs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} runs, eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let records = jobs
        .par_iter()
        .map(|&(m, algo, seed)| {
            let r = one_run(&maps[m].0, &maps[m].1, vehicle, algo, seed, agents, iters);
            bar.inc(1);
            r
        })
        .collect::<Result<Vec<_>>>()?;
    bar.finish_and_clear();
    Ok(records)
}

/// The rows, one per map x algorithm, in input order.
pub fn rows(records: &[RunRecord], maps: &[(String, PlanningProblem)], algos: &[Algorithm]) -> Vec<Row> {
    let mut out = Vec::new();
    for (label, _) in maps {
        for a in algos {
            let group: Vec<&RunRecord> = records
                .iter()
                .filter(|r| &r.map == label && r.algo == a.name())
                .collect();
            if !group.is_empty() {
                out.push(aggregate(&group));
            }
        }
    }
    out
}

/// Loads the maps named on the command line, or the three built-ins.
pub fn problems(paths: &[PathBuf], vehicle: &VehicleParams) -> Result<Vec<(String, PlanningProblem)>> {
    let maps: Vec<(String, Map)> = if paths.is_empty() {
        (1..=3)
            .map(|n| Ok((format!("map{n}"), Map::builtin(n, vehicle.uav_radius_m())?)))
            .collect::<Result<_>>()?
    } else {
        paths
            .iter()
            .map(|p| {
                let label = p
                    .file_stem()
                    .map_or_else(|| p.display().to_string(), |s| s.to_string_lossy().into_owned());
                Ok((label, load_map(p, vehicle.uav_radius_m())?))
            })
            .collect::<Result<_>>()?
    };
    maps.into_iter()
        .map(|(l, m)| Ok((l, problem_for(m, vehicle)?)))
        .collect()
}

/// Runs `reproduce`.
pub fn run(args: &ReproduceArgs) -> Result<()> {
    anyhow::ensure!(
        (1..=MAX_RUNS).contains(&args.runs),
        "--runs must be 1..={MAX_RUNS}, got {}",
        args.runs
    );
    let vehicle = VehicleParams::default();
    let maps = problems(&args.maps, &vehicle)?;
    let algos = if args.algos.is_empty() {
        Algorithm::ALL.to_vec()
    } else {
        args.algos.clone()
    };
    quadplan::optim::OptimizerConfig::new(algos[0])
        .agents(args.agents)
        .iterations(args.iters)
        .validate()?;
    let records = run_all(&maps, &algos, args.runs, args.agents, args.iters, &vehicle)?;
    let rows = rows(&records, &maps, &algos);
    if let Some(path) = &args.csv {
        let mut text = String::from(
            "map,algo,runs,evaluations,success_rate,path_length_mean_m,path_length_std_m,path_length_best_m,path_length_worst_m,path_length_median_m,cost_mean,cost_std,mean_error_mean_m,rmse_mean_m,mission_time_mean_s,energy_efficiency_mean_pct,plan_ms_median\n",
        );
        for r in &rows {
            text += &format!(
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                r.map,
                r.algo,
                r.runs,
                r.evaluations,
                r.success_rate,
                r.path_length_mean_m,
                r.path_length_std_m,
                r.path_length_best_m,
                r.path_length_worst_m,
                r.path_length_median_m,
                r.cost_mean,
                r.cost_std,
                r.mean_error_mean_m,
                r.rmse_mean_m,
                r.mission_time_mean_s,
                r.energy_efficiency_mean_pct,
                r.plan_ms_median
            );
        }
        std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))?;
    }
    match &args.json {
        Some(target) => write_json(target, &serde_json::json!({ "rows": rows }))?,
        None => print_rows(&rows, &maps),
    }
    Ok(())
}

fn print_rows(rows: &[Row], maps: &[(String, PlanningProblem)]) {
    println!(
        "{:<6} {:<8} {:>4} {:>7} {:>21} {:>7} {:>8} {:>7} {:>7} {:>6} {:>8} | paper: {:>6} {:>6} {:>6} {:>6}",
        "map",
        "algo",
        "runs",
        "success",
        "length m mean+-std",
        "median",
        "best",
        "err m",
        "rmse m",
        "time s",
        "plan ms",
        "len m",
        "err m",
        "time s",
        "eff %"
    );
    for r in rows {
        let paper = maps
            .iter()
            .find(|(l, _)| *l == r.map)
            .and_then(|(_, p)| p.map().paper_result(&r.algo));
        let p = |f: fn(&quadplan::planning::map::PaperResult) -> f64| {
            paper.map_or("-".to_string(), |x| format!("{:.2}", f(x)))
        };
        println!(
            "{:<6} {:<8} {:>4} {:>6.0}% {:>12.3} +- {:>5.3} {:>7.3} {:>8.3} {:>7.3} {:>7.3} {:>6.1} {:>8.1} | paper: {:>6} {:>6} {:>6} {:>6}",
            r.map,
            r.algo,
            r.runs,
            r.success_rate * 100.0,
            r.path_length_mean_m,
            r.path_length_std_m,
            r.path_length_median_m,
            r.path_length_best_m,
            r.mean_error_mean_m,
            r.rmse_mean_m,
            r.mission_time_mean_s,
            r.plan_ms_median,
            p(|x| x.path_length_m),
            p(|x| x.rmse_m),
            p(|x| x.mission_time_s),
            p(|x| x.energy_efficiency_pct)
        );
    }
    println!(
        "(paper: planned length, its 'RMSE' (Eq. 52, a mean error), mission time, energy efficiency; single runs)"
    );
}
