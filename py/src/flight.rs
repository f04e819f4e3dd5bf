//! `fly` and `robust`: the mission flown through nine waypoints, once with
//! its telemetry, or many times under independent noise and turbulence
//! seeds, exactly as `quadplan fly` and `quadplan robust` fly them.

use std::path::{Path, PathBuf};

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use quadplan::control::SensorNoise;
use quadplan::model::{VehicleParams, WindConfig};
use quadplan::planning::Map;
use quadplan::sim::robust::{fly_many_until, planned_clearance_m};
use quadplan::sim::{FlightConfig, FlightReport, Robustness, fly_mission_until};

use crate::arrays;
use crate::errors::{IntoPy, invalid};
use crate::interrupt::interruptible;
use crate::map::PyMap;

/// The airframe: a vehicle file (checked in closed loop once) or the
/// embedded one, with `payload_kg` (None: the airframe's own).
pub fn vehicle(path: Option<&Path>, payload_kg: Option<f64>) -> PyResult<VehicleParams> {
    quadplan::sim::load_vehicle(path, payload_kg).py_err()
}

/// The wind: None for the map's own (calm without one), a preset name or a
/// file path, or a dict of a wind file's fields.
pub fn wind(py: Python<'_>, map: &Map, wind: Option<&Bound<'_, PyAny>>) -> PyResult<WindConfig> {
    let Some(w) = wind else {
        return Ok(map.wind.clone().unwrap_or_default());
    };
    if w.is_instance_of::<PyDict>() {
        // Through TOML, the wind file's own format: NaN and inf survive to be
        // refused by name, and the errors are a wind file's.
        let text = toml::to_string(&toml_value("wind", w)?).map_err(|e| invalid("wind", e))?;
        return WindConfig::from_toml(&text).py_err();
    }
    let name: String = if w.is_instance_of::<PyString>() {
        w.extract()?
    } else {
        py.import("os")?
            .call_method1("fspath", (w,))
            .map_err(|_| invalid("wind", "must be None, a preset name, a path or a dict"))?
            .extract()?
    };
    WindConfig::from_preset_or_file(&name).py_err()
}

/// A Python value of plain types (dict with string keys, list, tuple, bool,
/// int, float, str, numpy scalars and arrays) as TOML.
pub fn toml_value(field: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if let Ok(d) = v.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, item) in d.iter() {
            let key: String = k.extract().map_err(|_| invalid(field, "keys must be strings"))?;
            let value = toml_value(&format!("{field}.{key}"), &item)?;
            table.insert(key, value);
        }
        return Ok(toml::Value::Table(table));
    }
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<pyo3::types::PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if let Ok(s) = v.extract::<String>() {
        return Ok(toml::Value::String(s));
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(toml::Value::Float(x));
    }
    if let Ok(items) = v.try_iter() {
        let list = items
            .enumerate()
            .map(|(i, item)| toml_value(&format!("{field}[{i}]"), &item?))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(toml::Value::Array(list));
    }
    Err(invalid(field, format!("cannot be a {}", v.get_type())))
}

/// Python's `json.loads` of a serialisable value (NaN and inf become None).
pub fn to_python<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| invalid("json", e))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// What both flights read from their arguments: the airframe with its
/// payload, the waypoints and the wind.
pub fn inputs(
    py: Python<'_>,
    map: &Map,
    waypoints: &Bound<'_, PyAny>,
    payload_kg: f64,
    wind: Option<&Bound<'_, PyAny>>,
    vehicle: Option<PathBuf>,
) -> PyResult<(VehicleParams, Vec<glam::DVec3>, WindConfig)> {
    Ok((
        self::vehicle(vehicle.as_deref(), Some(payload_kg))?,
        arrays::points("waypoints", waypoints)?,
        self::wind(py, map, wind)?,
    ))
}

/// Flies the mission once; the dict becomes the Python package's `Flight`.
#[pyfunction]
#[pyo3(signature = (map, waypoints, payload_kg = 1.0, wind = None, wind_seed = 1, noise_seed = 1, noise = true,
    vehicle = None))]
#[allow(clippy::too_many_arguments)]
pub fn fly<'py>(
    py: Python<'py>,
    map: PyRef<'py, PyMap>,
    waypoints: &Bound<'py, PyAny>,
    payload_kg: f64,
    wind: Option<&Bound<'py, PyAny>>,
    wind_seed: u64,
    noise_seed: u64,
    noise: bool,
    vehicle: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let (airframe, waypoints, wind) = inputs(py, &map.map, waypoints, payload_kg, wind, vehicle)?;
    let cfg = flight_config(noise_seed, &wind, wind_seed, noise);
    let m = &map.map;
    let report = interruptible(py, |stop| fly_mission_until(&airframe, m, &waypoints, &cfg, stop))?.py_err()?;
    flight_dict(py, &report, &airframe, &waypoints, &wind, wind_seed, noise_seed)
}

/// How `quadplan fly` flies with these seeds, wind and noise (on or off).
pub fn flight_config(noise_seed: u64, wind: &WindConfig, wind_seed: u64, noise: bool) -> FlightConfig {
    FlightConfig {
        seed: noise_seed,
        wind: wind.clone(),
        wind_seed,
        noise: if noise { SensorNoise::DEFAULT } else { SensorNoise::NONE },
        ..FlightConfig::default()
    }
}

/// The dict `fly` returns (the package's `Flight` fields) of a flown report.
pub fn flight_dict<'py>(
    py: Python<'py>,
    report: &FlightReport,
    airframe: &VehicleParams,
    waypoints: &[glam::DVec3],
    wind: &WindConfig,
    wind_seed: u64,
    noise_seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("figures", figures(py, report)?)?;
    d.set_item("uav_radius_m", airframe.uav_radius_m())?;
    d.set_item("payload_kg", airframe.mass.payload_kg)?;
    d.set_item("waypoints", arrays::points_array(py, waypoints)?)?;
    d.set_item("wind", to_python(py, wind)?)?;
    d.set_item("wind_seed", wind_seed)?;
    d.set_item("noise_seed", noise_seed)?;
    let rows = &report.telemetry;
    let t = PyDict::new(py);
    t.set_item(
        "t_s",
        arrays::array1(py, &rows.iter().map(|r| r.t_s).collect::<Vec<_>>()),
    )?;
    t.set_item(
        "position_m",
        arrays::array2(py, rows.iter().map(|r| r.pos_m.to_array()), 3)?,
    )?;
    t.set_item(
        "reference_m",
        arrays::array2(py, rows.iter().map(|r| r.ref_m.to_array()), 3)?,
    )?;
    t.set_item(
        "velocity_m_s",
        arrays::array2(py, rows.iter().map(|r| r.vel_m_s.to_array()), 3)?,
    )?;
    // glam's quaternion is stored x, y, z, w: scalar last, as scipy and RotorPy.
    t.set_item(
        "quat_xyzw",
        arrays::array2(py, rows.iter().map(|r| r.world_from_body.to_array()), 4)?,
    )?;
    t.set_item(
        "motor_rad_s",
        arrays::array2(py, rows.iter().map(|r| r.motor_rad_s), 4)?,
    )?;
    t.set_item(
        "mass_kg",
        arrays::array1(py, &rows.iter().map(|r| r.mass_kg).collect::<Vec<_>>()),
    )?;
    t.set_item(
        "energy_j",
        arrays::array1(py, &rows.iter().map(|r| r.energy_j).collect::<Vec<_>>()),
    )?;
    d.set_item("telemetry", t)?;
    Ok(d)
}

/// Every figure of a flight report, floats as they are (inf, NaN included).
fn figures<'py>(py: Python<'py>, r: &FlightReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("total_path_m", r.total_path_m)?;
    d.set_item("mean_error_m", r.mean_error_m)?;
    d.set_item("rmse_m", r.rmse_m)?;
    d.set_item("max_error_m", r.max_error_m)?;
    d.set_item("mission_time_s", r.mission_time_s)?;
    d.set_item("energy_j", r.energy_j)?;
    d.set_item("energy_efficiency_pct", r.energy_efficiency_pct)?;
    d.set_item("saturated_steps", r.saturated_steps)?;
    d.set_item("min_clearance_m", r.min_clearance_m)?;
    d.set_item("closest_shape", r.closest_shape.map(|id| id.to_string()))?;
    let each = PyDict::new(py);
    for s in &r.shape_clearances {
        each.set_item(s.shape.to_string(), s.clearance_m)?;
    }
    d.set_item("shape_clearances", (!r.shape_clearances.is_empty()).then_some(each))?;
    d.set_item("terrain_clearance_m", r.terrain_clearance_m)?;
    d.set_item("min_altitude_m", r.min_altitude_m)?;
    d.set_item("collided", r.collided)?;
    d.set_item("collision_cause", r.collision_cause.as_deref())?;
    let diverged = match &r.diverged {
        Some(div) => {
            let e = PyDict::new(py);
            e.set_item("t_s", div.t_s)?;
            e.set_item("cause", &div.cause)?;
            Some(e)
        }
        None => None,
    };
    d.set_item("diverged", diverged)?;
    d.set_item("hold_time_s", r.hold_time_s)?;
    d.set_item("release_time_s", r.release_time_s)?;
    d.set_item("wind_mean_m_s", r.wind_mean_m_s)?;
    d.set_item("wind_max_m_s", r.wind_max_m_s)?;
    Ok(d)
}

/// Flies the mission `flights` times, flight i with noise and turbulence
/// seeds `first_seed + i`, in parallel; the dict becomes `Robustness`.
#[pyfunction]
#[pyo3(signature = (map, waypoints, payload_kg = 1.0, wind = None, flights = 500, first_seed = 1, vehicle = None))]
#[allow(clippy::too_many_arguments)]
pub fn robust<'py>(
    py: Python<'py>,
    map: PyRef<'py, PyMap>,
    waypoints: &Bound<'py, PyAny>,
    payload_kg: f64,
    wind: Option<&Bound<'py, PyAny>>,
    flights: usize,
    first_seed: u64,
    vehicle: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let (airframe, waypoints, wind) = inputs(py, &map.map, waypoints, payload_kg, wind, vehicle)?;
    let m = &map.map;
    let planned = planned_clearance_m(m, &waypoints, airframe.uav_radius_m()).py_err()?;
    let base = FlightConfig {
        wind: wind.clone(),
        ..FlightConfig::default()
    };
    let outcomes = interruptible(py, |stop| {
        fly_many_until(&airframe, m, &waypoints, &base, flights, first_seed, stop, &|| {})
    })?
    .py_err()?;
    let r = Robustness::of(&outcomes, planned);
    let d = PyDict::new(py);
    d.set_item("summary", to_python(py, &r)?)?;
    d.set_item("planned_clearance_m", planned)?;
    d.set_item("waypoints", arrays::points_array(py, &waypoints)?)?;
    d.set_item("wind", to_python(py, &wind)?)?;
    d.set_item("first_seed", first_seed)?;
    d.set_item("payload_kg", airframe.mass.payload_kg)?;
    let column =
        |f: fn(&quadplan::sim::FlightOutcome) -> f64| arrays::array1(py, &outcomes.iter().map(f).collect::<Vec<_>>());
    let f = PyDict::new(py);
    f.set_item(
        "flight",
        PyArray1::from_vec(py, outcomes.iter().map(|o| o.flight as i64).collect()),
    )?;
    f.set_item(
        "noise_seed",
        PyArray1::from_vec(py, outcomes.iter().map(|o| o.noise_seed).collect()),
    )?;
    f.set_item(
        "wind_seed",
        PyArray1::from_vec(py, outcomes.iter().map(|o| o.wind_seed).collect()),
    )?;
    f.set_item("min_clearance_m", column(|o| o.min_clearance_m))?;
    if m.ground.is_some() {
        f.set_item(
            "min_above_terrain_m",
            column(|o| o.min_above_terrain_m.unwrap_or(f64::NAN)),
        )?;
        f.set_item(
            "terrain_clearance_m",
            column(|o| o.terrain_clearance_m.unwrap_or(f64::NAN)),
        )?;
    }
    f.set_item(
        "collided",
        PyArray1::from_vec(py, outcomes.iter().map(|o| o.collided).collect()),
    )?;
    f.set_item("mean_error_m", column(|o| o.mean_error_m))?;
    f.set_item("max_error_m", column(|o| o.max_error_m))?;
    f.set_item("energy_j", column(|o| o.energy_j))?;
    f.set_item("wind_mean_m_s", column(|o| o.wind_mean_m_s))?;
    f.set_item("wind_max_m_s", column(|o| o.wind_max_m_s))?;
    d.set_item("flights", f)?;
    Ok(d)
}
