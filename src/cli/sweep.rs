//! Running an experiment from the command line, for `reproduce`, `report`,
//! `report --suite` and `bench quality` alike: the spec's maps loaded, one
//! progress bar (jobs done, rate, ETA), Ctrl-C that stops between jobs, and
//! records streamed to a JSON Lines file as they complete (`--resume` keeps
//! the complete ones and runs only the rest).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};

use quadplan::experiment::{Job, Problems, Record, Shard, Spec, parse_records, records_jsonl};
use quadplan::model::VehicleParams;

use super::common::{load_map, problem_for};

/// Set by Ctrl-C (SIGINT): no new job starts, the ones running finish.
static STOP: AtomicBool = AtomicBool::new(false);

#[cfg(unix)]
extern "C" fn on_sigint(_: libc::c_int) {
    STOP.store(true, Ordering::Relaxed);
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

/// The label of a map file: its stem.
pub fn label_of(path: &Path) -> String {
    path.file_stem()
        .map_or_else(|| path.display().to_string(), |s| s.to_string_lossy().into_owned())
}

/// The spec's maps, loaded and labelled by file stem.
pub fn spec_maps(spec: &Spec, vehicle: &VehicleParams) -> Result<Vec<(String, quadplan::planning::PlanningProblem)>> {
    spec.maps
        .iter()
        .map(|m| {
            let path = PathBuf::from(m);
            let map = load_map(&path, vehicle.uav_radius_m())?;
            Ok((label_of(&path), problem_for(map, vehicle)?))
        })
        .collect()
}

/// How a sweep runs: the timing of its plans and what its bar counts.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Record each plan's wall time (the one field that then varies between runs).
    pub timed: bool,
    /// What the progress bar counts ("runs", "plans").
    pub unit: &'static str,
}

/// Runs the jobs of `shard` not in `done` with a progress bar; each record
/// also goes to `sink` as it completes. Returns the new records in job order.
pub fn run_jobs(
    spec: &Spec,
    problems: &Problems,
    shard: Shard,
    done: &[usize],
    options: Options,
    sink: &(dyn Fn(&Record) -> Result<()> + Sync),
) -> Result<Vec<Record>> {
    let vehicle = VehicleParams::default();
    let jobs: Vec<Job> = spec
        .jobs()?
        .into_iter()
        .filter(|j| shard.contains(j) && !done.contains(&j.index))
        .collect();
    let bar = ProgressBar::new(jobs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {}, {{per_sec}}, eta {{eta}}",
            options.unit
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    stop_on_ctrl_c();
    let t0 = std::time::Instant::now();
    let clock = move || t0.elapsed().as_secs_f64() * 1e3;
    let on_record = |r: &Record| -> quadplan::Result<()> {
        sink(r).map_err(|e| quadplan::Error::invalid("records", format!("{e:#}")))?;
        bar.inc(1);
        Ok(())
    };
    let records = quadplan::experiment::run(
        spec,
        problems,
        &vehicle,
        &jobs,
        options.timed.then_some(&clock as &(dyn Fn() -> f64 + Sync)),
        &STOP,
        &on_record,
    )?;
    bar.finish_and_clear();
    if STOP.load(Ordering::Relaxed) {
        anyhow::bail!(
            "stopped by Ctrl-C after {} of {} jobs; the records written so far are valid (rerun with --resume)",
            records.len(),
            jobs.len()
        );
    }
    Ok(records)
}

/// Runs the jobs of `shard` into the records file `path`, appending each
/// record as it completes; with `resume`, keeps the complete records already
/// there (same spec and shard) and runs only the rest. At the end the file
/// is rewritten in job order, so an unsharded file equals a merged one.
/// Returns every record of the shard, in job order.
pub fn run_to_file(
    spec: &Spec,
    problems: &Problems,
    shard: Shard,
    path: &Path,
    resume: bool,
    options: Options,
) -> Result<Vec<Record>> {
    use std::io::Write as _;
    let name = path.display().to_string();
    let mut kept: Vec<Record> = Vec::new();
    if resume && path.exists() {
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {name}"))?;
        // A line cut by an interruption is dropped; every complete one is kept.
        let complete = text.rfind('\n').map_or("", |end| &text[..=end]);
        if !complete.is_empty() {
            let (header, records) = parse_records(&name, complete)?;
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
            kept = records;
        }
    }
    // Rewrite what is kept (atomically), then append new records line by line.
    let write_all = |records: &[Record]| -> Result<()> {
        quadplan::fsio::write_atomic(path, records_jsonl(spec, shard, records)?.as_bytes())
            .with_context(|| format!("cannot write {name}"))
    };
    write_all(&kept)?;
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
    let done: Vec<usize> = kept.iter().map(|r| r.job).collect();
    let new = run_jobs(spec, problems, shard, &done, options, &sink)?;
    let (n_kept, n_new) = (kept.len(), new.len());
    let mut all = kept;
    all.extend(new);
    all.sort_by_key(|r| r.job);
    write_all(&all)?;
    if resume || shard != Shard::ALL {
        eprintln!("{name}: {n_kept} records kept, {n_new} new");
    }
    Ok(all)
}

/// Reads and merges records files: one spec, every job once.
pub fn merge_files(paths: &[PathBuf]) -> Result<(Spec, Vec<Record>)> {
    let files = paths
        .iter()
        .map(|p| {
            let name = p.display().to_string();
            let text = std::fs::read_to_string(p).with_context(|| format!("cannot read {name}"))?;
            let (header, records) = parse_records(&name, &text)?;
            Ok((name, header, records))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(quadplan::experiment::merge(files)?)
}
