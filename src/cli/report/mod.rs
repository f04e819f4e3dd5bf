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
mod suite_bench;
mod tables;

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use quadplan::experiment::{
    Comparison, Output, Problems, Record, RobustRow, RobustSpec, Shard, Spec, TranslationRow, comparisons, records_csv,
    records_jsonl, robustness_rows, translation_rows,
};
use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::PlanningProblem;

use super::sweep::{Options, run_jobs, run_to_file, spec_maps};
use doc::Doc;

pub use quadplan::experiment::{best, group};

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
    #[arg(long, conflicts_with_all = ["maps", "robust_flights", "shard"])]
    pub suite: Option<PathBuf>,
    /// With --suite: rank on the paper's J (planned lengths), or on each
    /// map's SPSO-family benchmark cost (a folder of instances such as
    /// maps/suite-sk): mean relative errors, best-found counts, Wilcoxon
    /// tests and convergence as well (SPSO's budget: --agents 500 --iters 200).
    #[arg(long, value_enum, default_value_t = super::plan::ObjectiveArg::Paper, requires = "suite")]
    pub objective: super::plan::ObjectiveArg,
    /// Run only shard K of N of the report's jobs (job j runs in shard j mod
    /// N) into the records file --json FILE; `quadplan merge` joins the
    /// shards' files into the report.
    #[arg(long, requires = "json")]
    pub shard: Option<String>,
    /// With --shard: the shard's records file (JSON Lines with the spec and its hash).
    #[arg(long, requires = "shard")]
    pub json: Option<PathBuf>,
    /// With --shard: keep the complete records already in the --json file
    /// (same spec and shard) and run only the jobs it lacks.
    #[arg(long, requires = "shard")]
    pub resume: bool,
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
    /// Every run on the maps as they are.
    pub results: Vec<Record>,
    /// Every test against the hybrid.
    pub comparisons: Vec<Comparison>,
    /// Every algorithm's median on each map and on the map moved as a whole.
    pub translation: Vec<TranslationRow>,
    /// Every map and algorithm under wind (empty with --robust-flights 0).
    #[serde(default)]
    pub robustness: Vec<RobustRow>,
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

/// The experiment a report runs: every algorithm on every map, planned and
/// flown with its convergence kept, planned again on the maps moved as a
/// whole, and flown again under wind.
pub fn report_spec(args: &ReportArgs) -> Result<Spec> {
    let maps = if args.maps.is_empty() {
        (1..=3).map(|n| format!("maps/map{n}.toml")).collect()
    } else {
        args.maps.iter().map(|p| p.display().to_string()).collect()
    };
    let mut spec = Spec::new(maps, &Algorithm::ALL, args.runs, args.agents, args.iters);
    spec.convergence = true;
    spec.translations_m = findings::OFFSETS_M.to_vec();
    spec.output = Output::Report;
    if args.robust_flights > 0 {
        spec.robustness = Some(RobustSpec {
            wind: robustness::PRESET.to_string(),
            flights: args.robust_flights,
        });
    }
    spec.validate().context("report")?;
    Ok(spec)
}

/// Runs `report` (or, with `--suite`, the cross-map ranking; with
/// `--shard`, one shard's records).
pub fn run(args: &ReportArgs) -> Result<()> {
    check_runs_and_budget(args)?;
    if let Some(dir) = &args.suite {
        return match args.objective {
            super::plan::ObjectiveArg::Paper => suite::run_suite(args, dir),
            super::plan::ObjectiveArg::Spso => suite_bench::run_bench_suite(args, dir),
        };
    }
    let spec = report_spec(args)?;
    let vehicle = VehicleParams::default();
    let maps = spec_maps(&spec, &vehicle)?;
    let problems = Problems::new(&spec, maps.clone())?;
    // The report holds no clock readings: same seeds, same files.
    let options = Options {
        timed: false,
        unit: "runs",
    };
    if let Some(shard) = &args.shard {
        let shard: Shard = shard.parse().context("--shard")?;
        let path = args.json.as_deref().context("--shard needs --json FILE")?;
        run_to_file(&spec, &problems, shard, path, args.resume, options)?;
        return Ok(());
    }
    // Refuse an existing folder (without --force) before the runs.
    let staging = output::staging_for(&args.out, args.force)?;
    let records = run_jobs(&spec, &problems, Shard::ALL, &[], options, &|_| Ok(()))?;
    let images = write_into(staging.path(), &spec, &records, &maps, &vehicle)?;
    output::move_into_place(staging, &args.out)?;
    summary!(
        "wrote {} (index.md, index.html, results.json, results.csv, records.jsonl, {images} PNGs)",
        args.out.display()
    );
    Ok(())
}

/// Writes the report of `records` (every job of `spec`) into `out`,
/// replacing an existing folder only with `force`: what `merge` does with a
/// report's shards.
pub fn write_report(spec: &Spec, records: &[Record], out: &Path, force: bool) -> Result<()> {
    let vehicle = VehicleParams::default();
    let maps = spec_maps(spec, &vehicle)?;
    let staging = output::staging_for(out, force)?;
    write_into(staging.path(), spec, records, &maps, &vehicle)?;
    output::move_into_place(staging, out)
}

/// The report's files in `out`; returns the number of images.
fn write_into(
    out: &Path,
    spec: &Spec,
    records: &[Record],
    maps: &[(String, PlanningProblem)],
    vehicle: &VehicleParams,
) -> Result<usize> {
    let labels: Vec<String> = maps.iter().map(|(l, _)| l.clone()).collect();
    let results: Vec<Record> = records.iter().filter(|r| r.translation_m.is_none()).cloned().collect();
    let data = ReportData {
        runs: spec.seeds,
        agents: spec.agents,
        iterations: spec.iterations,
        comparisons: comparisons(&results, &labels),
        translation: translation_rows(records, &spec.translations_m),
        robustness: robustness_rows(records),
        results,
    };
    output::write_atomic(&out.join("records.jsonl"), &records_jsonl(spec, Shard::ALL, records)?)?;
    output::write_atomic(&out.join("results.json"), &serde_json::to_string_pretty(&data)?)?;
    output::write_atomic(&out.join("results.csv"), &records_csv(&data.results)?)?;
    let mut doc = Doc::default();
    tables::write_tables(&mut doc, &data, maps);
    let images = images::make_images(out, &data, maps, vehicle)?;
    doc.heading(2, "Figures");
    for (file, caption) in &images {
        doc.image(file, caption);
    }
    output::write_atomic(&out.join("index.md"), doc.markdown())?;
    output::write_atomic(&out.join("index.html"), &doc.html_page("quadplan report"))?;
    Ok(images.len())
}
