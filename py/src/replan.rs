//! Flights with replanning from Python: `fly` on a map with moving
//! obstacles (blind, or with the replanner) and the replay of a live flight
//! saved from the app, as `quadplan fly --replan [--scenario FILE]` flies
//! them; the replans come back as the CLI's `replan` object.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyDict;

use quadplan::sim::replan::live::LiveScenario;
use quadplan::sim::replan::{ReplanConfig, ReplanFlight, fly_replanning_until};

use crate::errors::{IntoPy, invalid};
use crate::flight::{flight_dict, to_python, toml_value};
use crate::interrupt::interruptible;

/// The replanner's settings: the defaults with `given`'s fields over them
/// (refused by name when unknown or bad).
pub fn config(given: &Bound<'_, PyDict>) -> PyResult<ReplanConfig> {
    let toml::Value::Table(mut table) =
        toml::Value::try_from(ReplanConfig::default()).map_err(|e| invalid("replan", e))?
    else {
        return Err(invalid("replan", "the defaults are not a table"));
    };
    let toml::Value::Table(over) = toml_value("replan", given.as_any())? else {
        return Err(invalid("replan", "must be a dict"));
    };
    table.extend(over);
    let cfg: ReplanConfig = table
        .try_into()
        .map_err(|e: toml::de::Error| invalid("replan", e.message()))?;
    cfg.validate().py_err()?;
    Ok(cfg)
}

/// The CLI's `replan` object of a flight (clearances as floats, inf kept).
pub fn replan_dict<'py>(
    py: Python<'py>,
    f: &ReplanFlight,
    cfg: &ReplanConfig,
    enabled: bool,
    moving_obstacles: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("enabled", enabled)?;
    d.set_item("config", to_python(py, cfg)?)?;
    d.set_item("moving_obstacles", moving_obstacles)?;
    d.set_item("events", to_python(py, &f.replans)?)?;
    d.set_item("adopted", f.adopted())?;
    d.set_item("late", f.replans.iter().filter(|e| e.late).count())?;
    d.set_item("stops", f.stops)?;
    d.set_item("max_join_jump", f.max_join_jump())?;
    d.set_item("moving_clearance_m", f.moving_clearance_m)?;
    d.set_item("static_clearance_m", f.static_clearance_m)?;
    d.set_item("completed", f.completed)?;
    d.set_item("stopped_by", f.stopped_by.map(|s| s.name()))?;
    d.set_item("moves", to_python(py, &f.moves)?)?;
    Ok(d)
}

/// Flies with replanning (`replan` a dict of its settings over the
/// defaults), or blind (`replan` None) measured against the moving obstacles.
#[pyfunction]
#[pyo3(signature = (map, waypoints, replan = None, payload_kg = 1.0, wind = None, wind_seed = 1, noise_seed = 1,
    noise = true, vehicle = None))]
#[allow(clippy::too_many_arguments)]
pub fn fly_replan<'py>(
    py: Python<'py>,
    map: PyRef<'py, crate::map::PyMap>,
    waypoints: &Bound<'py, PyAny>,
    replan: Option<&Bound<'py, PyDict>>,
    payload_kg: f64,
    wind: Option<&Bound<'py, PyAny>>,
    wind_seed: u64,
    noise_seed: u64,
    noise: bool,
    vehicle: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let (airframe, waypoints, wind) = crate::flight::inputs(py, &map.map, waypoints, payload_kg, wind, vehicle)?;
    let (cfg, enabled) = match replan {
        Some(d) => (config(d)?, true),
        None => (ReplanConfig::off(), false),
    };
    let flight = crate::flight::flight_config(noise_seed, &wind, wind_seed, noise);
    let m = map.map.clone();
    let f = interruptible(py, |stop| -> quadplan::Result<ReplanFlight> {
        let problem = quadplan::experiment::default_problem(m, &airframe)?;
        let t0 = std::time::Instant::now();
        let clock_ms = || t0.elapsed().as_secs_f64() * 1e3;
        fly_replanning_until(&airframe, &problem, &waypoints, &flight, &cfg, &clock_ms, stop)
    })?
    .py_err()?;
    let d = flight_dict(py, &f.report, &airframe, &waypoints, &wind, wind_seed, noise_seed)?;
    d.set_item(
        "replan",
        replan_dict(py, &f, &cfg, enabled, map.map.moving_obstacles.len())?,
    )?;
    Ok(d)
}

/// Replays a live flight saved from the app (`Save live flight`), as
/// `quadplan fly --replan --scenario FILE` does.
#[pyfunction]
pub fn replay<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let text = quadplan::fsio::read_text(&path)
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("cannot read {}: {e}", path.display())))?;
    let s = LiveScenario::parse(&text).py_err()?;
    let f = interruptible(py, |_| {
        let t0 = std::time::Instant::now();
        s.replay(&|| t0.elapsed().as_secs_f64() * 1e3)
    })?
    .py_err()?;
    let d = flight_dict(
        py,
        &f.report,
        &s.vehicle,
        &s.waypoints_m,
        &s.flight.wind,
        s.flight.wind_seed,
        s.flight.seed,
    )?;
    d.set_item(
        "replan",
        replan_dict(py, &f, &s.replan, true, s.map.moving_obstacles.len())?,
    )?;
    Ok(d)
}
