//! Sweeps from Python: a spec (given as the JSON of its fields) checked,
//! written as TOML, run into a records file (sharded and resumable, as
//! `quadplan reproduce --spec FILE --shard K/N --json FILE` runs it), and
//! records files read back or merged.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use pyo3::prelude::*;

use quadplan::experiment::{Job, Problems, RecordsFile, Shard, Spec, load_spec_maps, parse_records as parse};
use quadplan::model::VehicleParams;

use crate::errors::{IntoPy, invalid};
use crate::flight::to_python;
use crate::interrupt::interruptible_polled;

fn spec_of(spec_json: &str) -> PyResult<Spec> {
    let spec: Spec = serde_json::from_str(spec_json).map_err(|e| invalid("spec", e))?;
    spec.validate().py_err()?;
    Ok(spec)
}

/// The spec with its defaults filled in, checked, as a dict; and its hash.
#[pyfunction]
pub fn spec_check<'py>(py: Python<'py>, spec_json: &str) -> PyResult<(Bound<'py, PyAny>, String, usize)> {
    let spec = spec_of(spec_json)?;
    let jobs = spec.jobs().py_err()?.len();
    Ok((to_python(py, &spec)?, spec.hash().py_err()?, jobs))
}

/// The spec as the TOML a spec file holds (the text its hash is taken of).
#[pyfunction]
pub fn spec_to_toml(spec_json: &str) -> PyResult<String> {
    spec_of(spec_json)?.to_toml().py_err()
}

/// A spec file's TOML, checked, as a dict.
#[pyfunction]
pub fn spec_from_toml<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    to_python(py, &Spec::from_toml(text).py_err()?)
}

/// Runs shard `k` of `n` of the spec into the records file `path` (the
/// jobs in parallel, the GIL released, Ctrl-C between jobs: the records
/// written so far stay valid and `resume` runs only the rest). `progress`,
/// if given, is called as `progress(done, total)` about every 50 ms.
/// Returns the number of records in the file.
#[pyfunction]
#[pyo3(signature = (spec_json, path, k = 0, n = 1, resume = false, progress = None))]
pub fn run_sweep(
    py: Python<'_>,
    spec_json: &str,
    path: PathBuf,
    k: usize,
    n: usize,
    resume: bool,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<usize> {
    let spec = spec_of(spec_json)?;
    let shard: Shard = format!("{k}/{n}").parse().py_err()?;
    let vehicle = VehicleParams::default();
    let maps = load_spec_maps(&spec, &vehicle)
        .py_err()?
        .into_iter()
        .map(|(label, problem, _)| (label, problem))
        .collect();
    let problems = Problems::new(&spec, maps).py_err()?;
    let file = RecordsFile::open(&spec, shard, &path, resume).py_err()?;
    let done = file.done();
    let jobs: Vec<Job> = spec
        .jobs()
        .py_err()?
        .into_iter()
        .filter(|j| shard.contains(j) && !done.contains(&j.index))
        .collect();
    let total = done.len() + jobs.len();
    let finished = AtomicUsize::new(done.len());
    let report = |py: Python<'_>| -> PyResult<()> {
        if let Some(p) = &progress {
            p.call1((finished.load(Ordering::Relaxed), total))?;
        }
        let _ = py;
        Ok(())
    };
    let records = interruptible_polled(
        py,
        |stop| {
            let t0 = std::time::Instant::now();
            let clock = move || t0.elapsed().as_secs_f64() * 1e3;
            let sink = |r: &quadplan::experiment::Record| -> quadplan::Result<()> {
                file.append(r)?;
                finished.fetch_add(1, Ordering::Relaxed);
                Ok(())
            };
            let records = quadplan::experiment::run(&spec, &problems, &vehicle, &jobs, Some(&clock), stop, &sink)?;
            if stop.load(Ordering::Relaxed) {
                return Err(quadplan::Error::Interrupted);
            }
            Ok(records)
        },
        report,
    )?
    .py_err()?;
    let all = file.finish(records).py_err()?;
    if let Some(p) = &progress {
        p.call1((all.len(), total))?;
    }
    Ok(all.len())
}

/// A records file as (header, records): the header's spec, hash and shard,
/// and one dict per record (clearances without obstacles are None).
#[pyfunction]
pub fn parse_records<'py>(py: Python<'py>, path: PathBuf) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let name = path.display().to_string();
    let text = py
        .detach(|| quadplan::fsio::read_text(&path))
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{name}: {e}")))?;
    let (header, records) = py.detach(|| parse(&name, &text)).py_err()?;
    Ok((to_python(py, &header)?, to_python(py, &records)?))
}

/// Merges the records files of a sharded run: (spec, records in job order).
#[pyfunction]
pub fn merge_records<'py>(py: Python<'py>, paths: Vec<PathBuf>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let (spec, records) = py.detach(|| quadplan::experiment::merge_files(&paths)).py_err()?;
    Ok((to_python(py, &spec)?, to_python(py, &records)?))
}

/// Writes `text` to `path` through the project's one file writer: atomic
/// for a regular file (the old file or the new one, never half of either).
#[pyfunction]
pub fn write_text(py: Python<'_>, path: PathBuf, text: &str) -> PyResult<()> {
    py.detach(|| quadplan::fsio::write_atomic(&path, text.as_bytes()))
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{}: {e}", path.display())))
}
