//! `quadplan reproduce`: every map x algorithm x seed, planned and flown, in
//! parallel, with the paper's figures beside ours; a thin view over
//! `quadplan::experiment` (spec, numbered jobs, records, rows), which also
//! splits a sweep into shards (`--shard K/N`) that `quadplan merge` joins.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use quadplan::experiment::{Record, Row, Shard, Spec, rows, run_job};
use quadplan::model::VehicleParams;
use quadplan::optim::Algorithm;
use quadplan::planning::{Map, PlanningProblem};

use super::common::{load_map, parse_algorithm, problem_for, write_json};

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
    /// Write records.csv, rows.json and rows.csv into this folder (what `merge` writes too).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// With --shard: keep the records already in the --json file (of the same
    /// spec and shard) and run only the jobs it lacks.
    #[arg(long, requires = "shard")]
    pub resume: bool,
}

/// Arguments of `merge`.
#[derive(Debug, Clone, clap::Args)]
pub struct MergeArgs {
    /// The shards' records files.
    #[arg(required = true, num_args = 1..)]
    pub records: Vec<PathBuf>,
    /// Output folder: records.csv, rows.json and rows.csv, as one unsharded run writes them.
    #[arg(long)]
    pub out: PathBuf,
}

impl ReproduceArgs {
    /// The experiment these options describe.
    pub fn spec(&self) -> Result<Spec> {
        if let Some(path) = &self.spec {
            let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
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
        let spec = Spec {
            maps,
            algorithms: algos.iter().map(|a| a.name().to_string()).collect(),
            seeds: self.runs,
            agents: self.agents,
            iterations: self.iters,
        };
        spec.validate().context("reproduce")?;
        Ok(spec)
    }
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

/// The maps of a spec, loaded and labelled by file stem.
pub fn spec_problems(spec: &Spec, vehicle: &VehicleParams) -> Result<Vec<(String, PlanningProblem)>> {
    let paths: Vec<PathBuf> = spec.maps.iter().map(PathBuf::from).collect();
    problems(&paths, vehicle)
}

/// Where each record goes as it completes (a records file that grows line by line).
pub type RecordSink<'a> = &'a (dyn Fn(&Record) -> Result<()> + Sync);

/// Set by Ctrl-C (SIGINT): no new job starts, the ones running finish.
static STOP: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

#[cfg(unix)]
extern "C" fn on_sigint(_: libc::c_int) {
    STOP.store(true, std::sync::atomic::Ordering::Relaxed);
}

/// Makes Ctrl-C stop a sweep between jobs (records written so far stay valid).
fn stop_on_ctrl_c() {
    #[cfg(unix)]
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        libc::signal(
            libc::SIGINT,
            on_sigint as extern "C" fn(libc::c_int) as libc::sighandler_t,
        );
    }
}

/// Runs the jobs of `shard` not in `done` in parallel with a progress bar;
/// each record is also handed to `sink` as it completes (a records file
/// grows line by line). `maps` are the spec's maps ([`spec_problems`]).
/// Returns the new records in job order.
pub fn run_spec(
    spec: &Spec,
    maps: &[(String, PlanningProblem)],
    shard: Shard,
    done: &[usize],
    sink: Option<RecordSink<'_>>,
) -> Result<Vec<Record>> {
    let vehicle = VehicleParams::default();
    let jobs: Vec<_> = spec
        .jobs()?
        .into_iter()
        .filter(|j| shard.contains(j) && !done.contains(&j.index))
        .collect();
    let bar = ProgressBar::new(jobs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} runs, {per_sec}, eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    stop_on_ctrl_c();
    let t0 = std::time::Instant::now();
    let clock = move || t0.elapsed().as_secs_f64() * 1e3;
    let records = jobs
        .par_iter()
        .filter(|_| !STOP.load(std::sync::atomic::Ordering::Relaxed))
        .map(|job| {
            let (label, problem) = &maps[job.map];
            let r = run_job(spec, label, problem, &vehicle, job, &clock)?;
            if let Some(sink) = sink {
                sink(&r)?;
            }
            bar.inc(1);
            Ok(r)
        })
        .collect::<Result<Vec<_>>>()?;
    bar.finish_and_clear();
    if STOP.load(std::sync::atomic::Ordering::Relaxed) {
        anyhow::bail!(
            "stopped by Ctrl-C after {} of {} jobs; the records written so far are valid (rerun with --resume)",
            records.len(),
            jobs.len()
        );
    }
    Ok(records)
}

/// Runs one shard, appending each record to `path` as it completes; with
/// `resume`, keeps the complete records already there (same spec and shard).
fn run_shard(spec: &Spec, shard: Shard, path: &Path, resume: bool) -> Result<()> {
    use std::io::Write as _;
    let name = path.display().to_string();
    let mut done = Vec::new();
    let mut kept = String::new();
    if resume && path.exists() {
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {name}"))?;
        // A line cut by an interruption is dropped; every complete one is kept.
        let complete: String = match text.rfind('\n') {
            Some(end) => text[..=end].to_string(),
            None => String::new(),
        };
        if !complete.is_empty() {
            let (header, records) = quadplan::experiment::parse_records(&name, &complete)?;
            anyhow::ensure!(
                header.spec_hash == spec.hash()? && header.shard == shard,
                "--resume {name}: the file holds shard {}/{} of spec {}, not shard {}/{} of spec {}",
                header.shard.k,
                header.shard.n,
                header.spec_hash,
                shard.k,
                shard.n,
                spec.hash()?
            );
            done = records.iter().map(|r| r.job).collect();
            kept = complete;
        }
    }
    if kept.is_empty() {
        kept = quadplan::experiment::records_jsonl(spec, shard, &[])?;
    }
    // Rewrite what is kept (atomically), then append new records line by line.
    quadplan::fsio::write_atomic(path, kept.as_bytes()).with_context(|| format!("cannot write {name}"))?;
    let file = std::fs::OpenOptions::new()
        .append(true)
        .open(path)
        .with_context(|| format!("cannot append to {name}"))?;
    let file = std::sync::Mutex::new(file);
    let sink = |r: &Record| -> Result<()> {
        let mut line = serde_json::to_string(r)?;
        line.push('\n');
        let mut f = file.lock().map_err(|_| anyhow::anyhow!("records file lock poisoned"))?;
        f.write_all(line.as_bytes())?;
        f.flush()?;
        Ok(())
    };
    let maps = spec_problems(spec, &VehicleParams::default())?;
    let new = run_spec(spec, &maps, shard, &done, Some(&sink))?;
    eprintln!("{name}: {} records kept, {} new", done.len(), new.len());
    Ok(())
}

/// Runs `reproduce`.
pub fn run(args: &ReproduceArgs) -> Result<()> {
    let spec = args.spec()?;
    let shard = match &args.shard {
        Some(s) => s.parse::<Shard>().context("--shard")?,
        None => Shard::ALL,
    };
    if args.shard.is_some() {
        let target = args
            .json
            .as_deref()
            .filter(|t| *t != "-")
            .context("--shard streams its records file: add --json FILE")?;
        return run_shard(&spec, shard, Path::new(target), args.resume);
    }
    let maps = spec_problems(&spec, &VehicleParams::default())?;
    let records = run_spec(&spec, &maps, shard, &[], None)?;
    let rows = rows(&records);
    if let Some(path) = &args.csv {
        write_text(&path.display().to_string(), &rows_csv(&rows)?)?;
    }
    if let Some(dir) = &args.out {
        write_outputs(dir, &records, &rows)?;
    }
    match &args.json {
        Some(target) => write_json(target, &serde_json::json!({ "rows": rows }))?,
        None if args.out.is_none() => print_rows(&rows, &maps),
        None => {}
    }
    Ok(())
}

/// Runs `merge`: checks the shards belong to one spec and cover every job once, then writes the outputs.
pub fn run_merge(args: &MergeArgs) -> Result<()> {
    let files = args
        .records
        .iter()
        .map(|p| {
            let name = p.display().to_string();
            let text = std::fs::read_to_string(p).with_context(|| format!("cannot read {name}"))?;
            let (header, records) = quadplan::experiment::parse_records(&name, &text)?;
            Ok((name, header, records))
        })
        .collect::<Result<Vec<_>>>()?;
    let (_, records) = quadplan::experiment::merge(files)?;
    write_outputs(&args.out, &records, &rows(&records))?;
    eprintln!("merged {} records into {}", records.len(), args.out.display());
    Ok(())
}

/// records.csv, rows.json and rows.csv in `dir`: the same files for an unsharded run and a merge.
fn write_outputs(dir: &Path, records: &[Record], rows: &[Row]) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in records {
        w.serialize(r)?;
    }
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))?;
    write_text(
        &dir.join("records.csv").display().to_string(),
        &String::from_utf8(bytes)?,
    )?;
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
        print!("{text}");
        return Ok(());
    }
    quadplan::fsio::write_atomic(Path::new(target), text.as_bytes()).with_context(|| format!("cannot write {target}"))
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
