//! `plan`: one optimiser on a map's planning problem, as `quadplan plan`
//! runs it (the same start population, roadmap starts and budget, so the
//! same seed gives the same waypoints bit for bit), with the GIL released
//! and Ctrl-C between iterations.

use std::path::PathBuf;
use std::sync::atomic::Ordering;

use pyo3::prelude::*;
use pyo3::types::PyDict;

use quadplan::planning::objective::DECISION_DIM;
use quadplan::planning::planner;

use crate::arrays;
use crate::errors::IntoPy;
use crate::interrupt::interruptible;
use crate::map::PyMap;
use crate::optimizer::state_dict;
use crate::options::config;
use crate::problem::{PyPlanningProblem, summary_into};

/// Plans on `map` and returns the plan as a dict (the Python package's `Plan`).
#[pyfunction]
#[pyo3(signature = (map, algorithm = "cma-es", seed = 1, agents = 30, iterations = 500, margin_m = 0.2,
    payload_kg = None, vehicle = None, x0 = None, parallel = false, **options))]
#[allow(clippy::too_many_arguments)]
pub fn plan<'py>(
    py: Python<'py>,
    map: PyRef<'py, PyMap>,
    algorithm: &str,
    seed: u64,
    agents: usize,
    iterations: usize,
    margin_m: f64,
    payload_kg: Option<f64>,
    vehicle: Option<PathBuf>,
    x0: Option<&Bound<'py, PyAny>>,
    parallel: bool,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let problem = PyPlanningProblem::build(&map, margin_m, payload_kg, vehicle)?;
    let config = config(algorithm, agents, iterations, seed, None, options, false)?.parallel(parallel);
    config.validate_for_dim(DECISION_DIM).py_err()?;
    let initial = match x0 {
        Some(x) => Some(arrays::rows("x0", x, DECISION_DIM, true)?.0),
        None => None,
    };
    let p = &*problem.problem;
    let (state, summary, wall_ms) = interruptible(py, |stop| {
        let t0 = std::time::Instant::now();
        let mut run = planner::start(p, config.clone(), initial.as_deref())?;
        while run.step() {
            if stop.load(Ordering::Relaxed) {
                return Err(quadplan::Error::Interrupted);
            }
        }
        let state = run.state().clone();
        let summary = p.summarize(&state.best_position);
        Ok((state, summary, t0.elapsed().as_secs_f64() * 1e3))
    })?
    .py_err()?;
    let d = state_dict(py, &state, DECISION_DIM)?;
    d.set_item("map", &p.map().name)?;
    d.set_item("algorithm", config.algorithm.name())?;
    d.set_item("seed", seed)?;
    d.set_item("agents", agents)?;
    d.set_item("uav_radius_m", p.uav_radius_m())?;
    d.set_item("margin_m", p.safety_margin_m())?;
    d.set_item("best_known_m", p.best_known_m())?;
    summary_into(&d, &summary)?;
    d.set_item("wall_ms", wall_ms)?;
    Ok(d)
}
