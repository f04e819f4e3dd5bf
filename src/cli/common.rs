//! Helpers every command shares: loading the vehicle, a map and waypoints,
//! writing JSON, parsing an algorithm name, the planning problem of a map,
//! and flying one seed.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use glam::DVec3;

use quadplan::model::VehicleParams;
use quadplan::optim::Algorithm;
use quadplan::planning::{Map, PlanningProblem};
#[cfg(feature = "report")]
use quadplan::sim::{FlightConfig, FlightReport, fly_mission};

/// Loads the vehicle (with the payload applied) from a file or the embedded
/// default; a file's airframe is checked in closed loop once, before the mission.
pub fn load_vehicle(path: Option<&PathBuf>, payload_kg: f64) -> Result<VehicleParams> {
    quadplan::sim::load_vehicle(path.map(PathBuf::as_path), Some(payload_kg))
        .with_context(|| format!("--payload-kg {payload_kg}"))
}

/// Loads a map file. `maps/map1.toml` .. `maps/map3.toml` fall back to the
/// embedded copies when run outside the repository (a note goes to stderr).
pub fn load_map(path: &Path, uav_radius_m: f64) -> Result<Map> {
    let (map, embedded) = Map::load_or_embedded(path, uav_radius_m)?;
    if let Some(n) = embedded {
        note!("{} not found here, using the embedded map {n}", path.display());
    }
    Ok(map)
}

/// Reads a JSON array of [x, y, z] points, or the `waypoints` of an
/// object that has them (what `plan --json` and `fly --json` write).
pub fn read_waypoints(path: &Path) -> Result<Vec<DVec3>> {
    let text = quadplan::fsio::read_text(path).with_context(|| format!("cannot read {}", path.display()))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}: not valid JSON", path.display()))?;
    let value = match value.get("waypoints") {
        Some(w) if value.is_object() => w.clone(),
        _ => value,
    };
    let Some(rows) = value.as_array() else {
        bail!(
            "{}: expected a JSON array of [x, y, z] points, or an object with `waypoints` (plan --json)",
            path.display()
        );
    };
    rows.iter()
        .enumerate()
        .map(|(i, row)| {
            let xyz = row
                .as_array()
                .filter(|a| a.len() == 3)
                .and_then(|a| a.iter().map(|v| v.as_f64()).collect::<Option<Vec<f64>>>())
                .with_context(|| {
                    format!(
                        "{}: waypoints[{i}] must be [x, y, z] numbers, got {row}",
                        path.display()
                    )
                })?;
            Ok(DVec3::new(xyz[0], xyz[1], xyz[2]))
        })
        .collect()
}

/// Writes `value` to stdout (`-`) or a file, the file atomically.
pub fn write_json(target: &str, value: &serde_json::Value) -> Result<()> {
    let text = serde_json::to_string_pretty(value)?;
    if target == "-" {
        outln!("{text}");
        return Ok(());
    }
    quadplan::fsio::write_atomic(Path::new(target), text.as_bytes()).with_context(|| format!("cannot write {target}"))
}

/// Parses an algorithm name for clap.
pub fn parse_algorithm(s: &str) -> Result<Algorithm, String> {
    s.parse::<Algorithm>().map_err(|e| e.to_string())
}

/// The planning problem for a map with the default airframe and reference.
pub fn problem_for(map: Map, vehicle: &VehicleParams) -> Result<PlanningProblem> {
    Ok(quadplan::experiment::default_problem(map, vehicle)?)
}

/// Flies `waypoints_m` on the problem's map with sensor-noise seed `seed` (the report's telemetry flight).
#[cfg(feature = "report")]
pub fn fly_seeded(
    problem: &PlanningProblem,
    vehicle: &VehicleParams,
    waypoints_m: &[glam::DVec3],
    seed: u64,
) -> Result<FlightReport> {
    Ok(fly_mission(
        vehicle,
        problem.map(),
        waypoints_m,
        &FlightConfig {
            seed,
            ..FlightConfig::default()
        },
    )?)
}

/// Median, smallest and largest of a list of durations (ms); NaN when empty.
pub fn summarize_ms(samples: Vec<f64>) -> (f64, f64, f64) {
    use quadplan::stats::quantile;
    (
        quantile(&samples, 0.5),
        quantile(&samples, 0.0),
        quantile(&samples, 1.0),
    )
}
