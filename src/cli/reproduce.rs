//! `quadplan reproduce`: every map x algorithm x seed, planned and flown, in
//! parallel, with the paper's figures beside ours; a thin view over
//! `quadplan::experiment` (spec, numbered jobs, records, rows), which also
//! splits a sweep into shards (`--shard K/N`) that `quadplan merge` joins.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use quadplan::experiment::{
    Output, Problems, Record, Row, Shard, Spec, SpecObjective, records_csv, records_jsonl, rows,
};
use quadplan::model::VehicleParams;
use quadplan::optim::Algorithm;

use super::common::{parse_algorithm, write_json};
use super::sweep::{Options, merge_files, run_jobs, run_to_file, spec_maps};

/// The most seeds `reproduce` and `report` accept (a larger count is a typo, not a study).
pub const MAX_RUNS: u64 = quadplan::experiment::MAX_SEEDS;

/// Arguments of `reproduce`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReproduceArgs {
    /// Seeds 1..=N for every map and algorithm (N at most 100 000).
    #[arg(long, default_value_t = 10)]
    pub runs: u64,
    /// Map files (default: the paper's three maps).
    #[arg(long, num_args = 1..)]
    pub maps: Vec<PathBuf>,
    /// Algorithms (default: all five).
    #[arg(long, num_args = 1.., value_parser = parse_algorithm)]
    pub algos: Vec<Algorithm>,
    /// Population size.
    #[arg(long, default_value_t = 30)]
    pub agents: usize,
    /// Iterations.
    #[arg(long, default_value_t = 500)]
    pub iters: usize,
    /// Run the experiment of this spec file (TOML: maps, algorithms, seeds,
    /// agents, iterations) instead of the options above.
    #[arg(long, conflicts_with_all = ["maps", "algos"])]
    pub spec: Option<PathBuf>,
    /// Run only shard K of N (job j runs in shard j mod N); with --json FILE,
    /// that shard's records file (JSON Lines with the spec and its hash).
    #[arg(long)]
    pub shard: Option<String>,
    /// Without --shard: the rows as JSON to FILE, or to stdout with `-`.
    #[arg(long)]
    pub json: Option<String>,
    /// Write the rows as CSV to FILE.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Stream the records into records.jsonl in this folder as they complete,
    /// then write records.csv, rows.json and rows.csv there (what `merge` writes too).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Keep the records already in the records file (--json FILE with
    /// --shard, DIR/records.jsonl with --out) of the same spec and shard, and
    /// run only the jobs it lacks.
    #[arg(long)]
    pub resume: bool,
}

/// Arguments of `merge`.
#[derive(Debug, Clone, clap::Args)]
pub struct MergeArgs {
    /// The shards' records files.
    #[arg(required = true, num_args = 1..)]
    pub records: Vec<PathBuf>,
    /// Output folder: what one unsharded run of the records' spec writes
    /// (reproduce's records and rows, or a report).
    #[arg(long)]
    pub out: PathBuf,
    /// Replace an existing report folder.
    #[arg(long)]
    pub force: bool,
}

impl ReproduceArgs {
    /// The experiment these options describe.
    pub fn spec(&self) -> Result<Spec> {
        if let Some(path) = &self.spec {
            let text = quadplan::fsio::read_text(path).with_context(|| format!("cannot read {}", path.display()))?;
            return Spec::from_toml(&text).with_context(|| format!("--spec {}", path.display()));
        }
        anyhow::ensure!(
            (1..=MAX_RUNS).contains(&self.runs),
            "--runs must be 1..={MAX_RUNS}, got {}",
            self.runs
        );
        let maps = if self.maps.is_empty() {
            (1..=3).map(|n| format!("maps/map{n}.toml")).collect()
        } else {
            self.maps.iter().map(|p| p.display().to_string()).collect()
        };
        let algos = if self.algos.is_empty() {
            Algorithm::ALL.to_vec()
        } else {
            self.algos.clone()
        };
        let spec = Spec::new(maps, &algos, self.runs, self.agents, self.iters);
        spec.validate().context("reproduce")?;
        Ok(spec)
    }
}

/// Runs `reproduce`.
pub fn run(args: &ReproduceArgs) -> Result<()> {
    let t0 = std::time::Instant::now();
    let spec = args.spec()?;
    let shard = match &args.shard {
        Some(s) => s.parse::<Shard>().context("--shard")?,
        None => Shard::ALL,
    };
    let problems = Problems::new(&spec, spec_maps(&spec, &VehicleParams::default())?)?;
    let options = Options {
        timed: true,
        unit: "runs",
    };
    if args.shard.is_some() {
        let target = args
            .json
            .as_deref()
            .filter(|t| *t != "-")
            .context("--shard streams its records file: add --json FILE")?;
        run_to_file(&spec, &problems, shard, Path::new(target), args.resume, options)?;
        return Ok(());
    }
    let records = match &args.out {
        // The records stream into the folder as they complete.
        Some(dir) => {
            std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
            run_to_file(
                &spec,
                &problems,
                shard,
                &dir.join("records.jsonl"),
                args.resume,
                options,
            )?
        }
        None => run_jobs(&spec, &problems, shard, &[], options, &|_| Ok(()))?,
    };
    let rows = rows(&records);
    if let Some(path) = &args.csv {
        write_text(&path.display().to_string(), &rows_csv(&rows)?)?;
    }
    if let Some(dir) = &args.out {
        write_outputs(dir, &spec, &records, &rows)?;
    }
    match &args.json {
        Some(target) => write_json(target, &serde_json::json!({ "rows": rows }))?,
        None if args.out.is_none() => print_rows(&rows, &problems, spec.objective)?,
        None => {}
    }
    let csv = args.csv.as_ref().map(|p| p.display().to_string());
    let out = args.out.as_ref().map(|p| p.display().to_string());
    summary!(
        "reproduce: {} runs in {:.1} s{}",
        records.len(),
        t0.elapsed().as_secs_f64(),
        super::progress::dest(&[args.json.as_deref(), csv.as_deref(), out.as_deref()])
    );
    Ok(())
}

/// Runs `merge`: checks the shards belong to one spec and cover every job
/// once, then writes what one unsharded run of that spec writes.
pub fn run_merge(args: &MergeArgs) -> Result<()> {
    let (spec, records) = merge_files(&args.records)?;
    match spec.output {
        Output::Rows => write_outputs(&args.out, &spec, &records, &rows(&records))?,
        #[cfg(feature = "report")]
        Output::Report => super::report::write_report(&spec, &records, &args.out, args.force)?,
        #[cfg(not(feature = "report"))]
        Output::Report => anyhow::bail!("these records are a report's; this build has no report feature"),
    }
    summary!("merged {} records into {}", records.len(), args.out.display());
    Ok(())
}

/// records.jsonl, records.csv, rows.json and rows.csv in `dir`: the same
/// files for an unsharded run and a merge.
fn write_outputs(dir: &Path, spec: &Spec, records: &[Record], rows: &[Row]) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    write_text(
        &dir.join("records.jsonl").display().to_string(),
        &records_jsonl(spec, Shard::ALL, records)?,
    )?;
    write_text(&dir.join("records.csv").display().to_string(), &records_csv(records)?)?;
    write_text(
        &dir.join("rows.json").display().to_string(),
        &serde_json::to_string_pretty(&serde_json::json!({ "rows": rows }))?,
    )?;
    write_text(&dir.join("rows.csv").display().to_string(), &rows_csv(rows)?)
}

fn rows_csv(rows: &[Row]) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))?;
    Ok(String::from_utf8(bytes)?)
}

fn write_text(target: &str, text: &str) -> Result<()> {
    if target == "-" {
        outln_inline!("{text}");
        return Ok(());
    }
    quadplan::fsio::write_atomic(Path::new(target), text.as_bytes()).with_context(|| format!("cannot write {target}"))
}

fn print_rows(rows: &[Row], problems: &Problems, objective: SpecObjective) -> anyhow::Result<()> {
    outln!(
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
        let paper = problems
            .iter()
            .find(|(l, _)| *l == r.map)
            .and_then(|(_, p)| p.map().paper_result(&r.algo));
        let p = |f: fn(&quadplan::planning::map::PaperResult) -> f64| {
            paper.map_or("-".to_string(), |x| format!("{:.2}", f(x)))
        };
        let opt = |v: Option<f64>, width: usize, digits: usize| {
            v.map_or_else(|| format!("{:>width$}", "-"), |v| format!("{v:>width$.digits$}"))
        };
        outln!(
            "{:<6} {:<8} {:>4} {:>6.0}% {:>12.3} +- {:>5.3} {:>7.3} {:>8.3} {} {} {} {} | paper: {:>6} {:>6} {:>6} {:>6}",
            r.map,
            r.algo,
            r.runs,
            r.success_rate * 100.0,
            r.path_length_mean_m,
            r.path_length_std_m,
            r.path_length_median_m,
            r.path_length_best_m,
            opt(r.mean_error_mean_m, 7, 3),
            opt(r.rmse_mean_m, 7, 3),
            opt(r.mission_time_mean_s, 6, 1),
            opt(r.plan_ms_median, 8, 1),
            p(|x| x.path_length_m),
            p(|x| x.rmse_m),
            p(|x| x.mission_time_s),
            p(|x| x.energy_efficiency_pct)
        );
    }
    outln!("(paper: planned length, its 'RMSE' (Eq. 52, a mean error), mission time, energy efficiency; single runs)");
    if objective == SpecObjective::Spso {
        outln!(
            "(objective spso: the length is J1, over the ground's heights at the nodes; success, no term at the penalty; the costs are rows.json's cost_mean)"
        );
    }
    Ok(())
}
