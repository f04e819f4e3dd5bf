//! `quadplan report`: every map x algorithm x seed planned and flown, then
//! the paper's tables regenerated with spread across seeds, Wilcoxon tests
//! against the hybrid, plots, 3D renders, and every run as JSON and CSV.
//!
//! Same seeds -> the same report: wall-clock times are left out of every file.

mod doc;
mod findings;
mod images;
mod output;
mod plots;
mod plots_flight;
mod renders;
mod robustness;
mod suite;
mod tables;

use std::path::PathBuf;

use anyhow::Result;
use glam::DVec3;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::PlanningProblem;
use quadplan::stats::{median, wilcoxon_signed_rank};

use super::common::plan_and_fly;
use doc::Doc;

/// Arguments of `report`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReportArgs {
    /// Seeds 1..=N for every map and algorithm (N at most 100 000).
    #[arg(long, default_value_t = 10)]
    pub runs: u64,
    /// Output folder. The report is built in a temporary folder beside it and
    /// renamed into place when complete, so a failed run leaves nothing half
    /// written; an existing folder is replaced only with --force.
    #[arg(long, default_value = "report")]
    pub out: PathBuf,
    /// Replace an existing output folder.
    #[arg(long)]
    pub force: bool,
    /// Population size.
    #[arg(long, default_value_t = 30)]
    pub agents: usize,
    /// Iterations.
    #[arg(long, default_value_t = 500)]
    pub iters: usize,
    /// Map files (default: the paper's three maps).
    #[arg(long, num_args = 1..)]
    pub maps: Vec<PathBuf>,
    /// Robustness section: flights of every plan under the moderate wind (0 leaves the section out).
    #[arg(long, default_value_t = 20)]
    pub robust_flights: usize,
    /// Rank the algorithms across every map file in this folder instead (for
    /// example maps/suite): mean ranks, Friedman's test, Nemenyi's critical
    /// difference and its diagram; plans only, no flights.
    #[arg(long, conflicts_with_all = ["maps", "robust_flights"])]
    pub suite: Option<PathBuf>,
}

/// One planned and flown run, as written to results.json and results.csv.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunResult {
    /// Map label.
    pub map: String,
    /// Algorithm.
    pub algo: String,
    /// Seed (optimiser and sensor noise).
    pub seed: u64,
    /// Objective evaluations used.
    pub evaluations: usize,
    /// Planned length, waypoint 1 to 9 (m).
    pub path_length_m: f64,
    /// Objective value J.
    pub cost: f64,
    /// Exact clearance of the plan (m).
    pub min_clearance_m: f64,
    /// Plan and flight both clear of every obstacle.
    pub success: bool,
    /// Mean tracking error, Eq. 52 (m).
    pub mean_error_m: f64,
    /// RMS tracking error (m).
    pub rmse_m: f64,
    /// Largest tracking error (m).
    pub max_error_m: f64,
    /// Flown path incl. climb (m).
    pub total_path_m: f64,
    /// Mission time (s).
    pub mission_time_s: f64,
    /// Energy (J).
    pub energy_j: f64,
    /// Eq. 53 (%).
    pub energy_efficiency_pct: f64,
    /// The nine waypoints (m).
    pub waypoints_m: Vec<DVec3>,
    /// Best cost after each iteration: (evaluations, best J).
    pub convergence: Vec<(usize, f64)>,
}

/// A Wilcoxon comparison of one algorithm against the hybrid on one map.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Comparison {
    /// Map label.
    pub map: String,
    /// The algorithm compared with the hybrid.
    pub algo: String,
    /// `path_length_m` or `cost`.
    pub metric: String,
    /// Median of (algo - hybrid) over seeds.
    pub median_difference: f64,
    /// The test.
    pub test: quadplan::stats::Wilcoxon,
    /// Plain words.
    pub verdict: String,
}

/// What results.json holds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ReportData {
    /// Seeds per map x algorithm.
    pub runs: u64,
    /// Population size.
    pub agents: usize,
    /// Iterations (budget agents x (iterations + 1)).
    pub iterations: usize,
    /// Every run.
    pub results: Vec<RunResult>,
    /// Every test against the hybrid.
    pub comparisons: Vec<Comparison>,
    /// Every algorithm's median on each map and on the map moved as a whole.
    pub translation: Vec<findings::TranslationRow>,
    /// Every map and algorithm under wind (empty with --robust-flights 0).
    #[serde(default)]
    pub robustness: Vec<robustness::RobustRow>,
}

fn run_one(
    label: &str,
    problem: &PlanningProblem,
    vehicle: &VehicleParams,
    algo: Algorithm,
    seed: u64,
    args: &ReportArgs,
) -> Result<RunResult> {
    // The wall time is dropped: the report holds no clock readings.
    let (out, _, flight) = plan_and_fly(problem, vehicle, algo, seed, args.agents, args.iters)?;
    let s = &out.summary;
    Ok(RunResult {
        map: label.to_string(),
        algo: algo.name().to_string(),
        seed,
        evaluations: out.state.evaluations,
        path_length_m: s.length_m,
        cost: s.terms.cost,
        min_clearance_m: s.min_clearance_m,
        success: s.collision_free && !flight.collided && flight.diverged.is_none(),
        mean_error_m: flight.mean_error_m,
        rmse_m: flight.rmse_m,
        max_error_m: flight.max_error_m,
        total_path_m: flight.total_path_m,
        mission_time_s: flight.mission_time_s,
        energy_j: flight.energy_j,
        energy_efficiency_pct: flight.energy_efficiency_pct,
        waypoints_m: s.waypoints_m.to_vec(),
        convergence: out
            .state
            .history
            .iter()
            .map(|h| (h.evaluations, h.best_fitness))
            .collect(),
    })
}

/// The results of `algo` on `map`, in seed order.
pub fn group<'a>(results: &'a [RunResult], map: &str, algo: &str) -> Vec<&'a RunResult> {
    let mut g: Vec<&RunResult> = results.iter().filter(|r| r.map == map && r.algo == algo).collect();
    g.sort_by_key(|r| r.seed);
    g
}

/// The best run: the shortest successful one (or the shortest, if none succeeded).
pub fn best<'a>(g: &[&'a RunResult]) -> Option<&'a RunResult> {
    let pick = |ok: bool| {
        g.iter()
            .filter(|r| !ok || r.success)
            .min_by(|a, b| a.path_length_m.total_cmp(&b.path_length_m))
            .copied()
    };
    pick(true).or_else(|| pick(false))
}

/// Wilcoxon signed-rank tests of each algorithm against the hybrid, paired by seed.
pub fn comparisons(results: &[RunResult], maps: &[String]) -> Vec<Comparison> {
    let hybrid = Algorithm::HhoGwo.name();
    let mut out = Vec::new();
    for map in maps {
        let h = group(results, map, hybrid);
        for algo in Algorithm::ALL.iter().filter(|a| a.name() != hybrid) {
            let g = group(results, map, algo.name());
            if g.len() != h.len() || g.is_empty() {
                continue;
            }
            for metric in ["path_length_m", "cost"] {
                let value = |r: &RunResult| if metric == "cost" { r.cost } else { r.path_length_m };
                let a: Vec<f64> = g.iter().map(|r| value(r)).collect();
                let b: Vec<f64> = h.iter().map(|r| value(r)).collect();
                let Some(test) = wilcoxon_signed_rank(&a, &b) else {
                    continue;
                };
                let diffs: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
                let md = median(&diffs);
                let what = if metric == "cost" { "cost" } else { "planned length" };
                let verdict = if test.p_value < 0.05 {
                    format!(
                        "{} is {} than the hybrid on {what} (p = {:.4}, median difference {md:+.3})",
                        algo.name(),
                        if md < 0.0 { "better (lower)" } else { "worse (higher)" },
                        test.p_value
                    )
                } else {
                    format!(
                        "no significant difference between {} and the hybrid on {what} (p = {:.4})",
                        algo.name(),
                        test.p_value
                    )
                };
                out.push(Comparison {
                    map: map.clone(),
                    algo: algo.name().to_string(),
                    metric: metric.to_string(),
                    median_difference: md,
                    test,
                    verdict,
                });
            }
        }
    }
    out
}

/// Refuses a seed count out of range or a budget some algorithm cannot run
/// with, before anything is written (the report and the suite ranking).
fn check_runs_and_budget(args: &ReportArgs) -> Result<()> {
    anyhow::ensure!(
        (1..=super::reproduce::MAX_RUNS).contains(&args.runs),
        "--runs must be 1..={}, got {}",
        super::reproduce::MAX_RUNS,
        args.runs
    );
    for a in Algorithm::ALL {
        OptimizerConfig::new(a)
            .agents(args.agents)
            .iterations(args.iters)
            .validate_for_dim(quadplan::planning::objective::DECISION_DIM)?;
    }
    Ok(())
}

/// Runs `report` (or, with `--suite`, the cross-map ranking).
pub fn run(args: &ReportArgs) -> Result<()> {
    check_runs_and_budget(args)?;
    if let Some(dir) = &args.suite {
        return suite::run_suite(args, dir);
    }
    let target = args.out.clone();
    let staging = output::staging_for(&target, args.force)?;
    let staged = ReportArgs {
        out: staging.path().to_path_buf(),
        ..args.clone()
    };
    let args = &staged;
    let vehicle = VehicleParams::default();
    let maps = super::reproduce::problems(&args.maps, &vehicle)?;
    let jobs: Vec<(usize, Algorithm, u64)> = (0..maps.len())
        .flat_map(|m| {
            Algorithm::ALL
                .into_iter()
                .flat_map(move |a| (1..=args.runs).map(move |s| (m, a, s)))
        })
        .collect();
    let bar = ProgressBar::new(jobs.len() as u64 + 1);
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} {msg}, eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_message("runs");
    let results: Vec<RunResult> = jobs
        .par_iter()
        .map(|&(m, algo, seed)| {
            let r = run_one(&maps[m].0, &maps[m].1, &vehicle, algo, seed, args);
            bar.inc(1);
            r
        })
        .collect::<Result<_>>()?;
    bar.set_message("plots and renders");
    let labels: Vec<String> = maps.iter().map(|(l, _)| l.clone()).collect();
    let comparisons = comparisons(&results, &labels);
    let mut data = ReportData {
        runs: args.runs,
        agents: args.agents,
        iterations: args.iters,
        results,
        comparisons,
        translation: Vec::new(),
        robustness: Vec::new(),
    };
    bar.set_message("translation test");
    data.translation = findings::translation_rows(&data, &maps, &vehicle)?;
    if args.robust_flights > 0 {
        bar.set_message("robustness flights");
        data.robustness =
            robustness::robustness_rows(&data, &maps, &vehicle.with_payload_kg(1.0)?, args.robust_flights)?;
    }
    output::write_atomic(&args.out.join("results.json"), &serde_json::to_string_pretty(&data)?)?;
    output::write_atomic(&args.out.join("results.csv"), &output::csv(&data.results))?;
    let mut doc = Doc::default();
    tables::write_tables(&mut doc, &data, &maps);
    let images = images::make_images(args, &data, &maps, &vehicle)?;
    doc.heading(2, "Figures");
    for (file, caption) in &images {
        doc.image(file, caption);
    }
    output::write_atomic(&args.out.join("index.md"), doc.markdown())?;
    output::write_atomic(&args.out.join("index.html"), &doc.html_page("quadplan report"))?;
    bar.inc(1);
    bar.finish_and_clear();
    output::move_into_place(staging, &target)?;
    eprintln!(
        "wrote {} (index.md, index.html, results.json, results.csv, {} PNGs)",
        target.display(),
        images.len()
    );
    Ok(())
}
