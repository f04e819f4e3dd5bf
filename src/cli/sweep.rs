//! Running an experiment from the command line, for `reproduce`, `report`,
//! `report --suite` and `bench quality` alike: the spec's maps loaded, one
//! progress bar (jobs done, rate, ETA), Ctrl-C that stops between jobs, and
//! records streamed to a JSON Lines file as they complete (`--resume` keeps
//! the complete ones and runs only the rest).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::Result;

use quadplan::experiment::{Job, Problems, Record, RecordsFile, Shard, Spec, load_spec_maps};
use quadplan::model::VehicleParams;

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

/// The spec's maps, loaded and labelled by file stem (a note on stderr for
/// each that fell back to its embedded copy).
pub fn spec_maps(spec: &Spec, vehicle: &VehicleParams) -> Result<Vec<(String, quadplan::planning::PlanningProblem)>> {
    Ok(load_spec_maps(spec, vehicle)?
        .into_iter()
        .map(|(label, problem, embedded)| {
            if let Some(n) = embedded {
                note!("maps/map{n}.toml not found here, using the embedded map {n}");
            }
            (label, problem)
        })
        .collect())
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
    let bar = super::progress::bar(jobs.len(), options.unit);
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
    let name = path.display().to_string();
    let file = RecordsFile::open(spec, shard, path, resume).map_err(|e| {
        if resume {
            anyhow::anyhow!("--resume {e}")
        } else {
            e.into()
        }
    })?;
    let sink = |r: &Record| -> Result<()> { Ok(file.append(r)?) };
    let new = run_jobs(spec, problems, shard, &file.done(), options, &sink)?;
    let (n_kept, n_new) = (file.kept().len(), new.len());
    let all = file.finish(new)?;
    if resume || shard != Shard::ALL {
        summary!("{name}: {n_kept} records kept, {n_new} new");
    }
    Ok(all)
}

/// Reads and merges records files: one spec, every job once.
pub fn merge_files(paths: &[PathBuf]) -> Result<(Spec, Vec<Record>)> {
    Ok(quadplan::experiment::merge_files(paths)?)
}
