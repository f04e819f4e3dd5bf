//! The JSON the commands write (`plan --json`, `fly --json`, `robust
//! --json`, `export --json`), as types: serialised as they are, and with
//! the `schema` feature described by the JSON Schemas of `quadplan schema`
//! (committed under docs/schemas, checked against these types by a test).
//! A number that may be infinite or undefined is written as `null`; such
//! fields say so in their schema.

use serde::Serialize;

use quadplan::model::WindConfig;
use quadplan::sim::{Divergence, FlightReport, Robustness};

/// `plan --json`, and `fly --json`'s `plan`.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct PlanJson {
    /// The map file as given.
    pub map: String,
    /// The optimiser: cma-es, pso, gwo, hho or hho-gwo.
    pub algo: String,
    /// Optimiser seed.
    pub seed: u64,
    /// Population size.
    pub agents: usize,
    /// Iterations run (CMA-ES runs more, smaller ones; HHO fewer).
    pub iterations: usize,
    /// Objective evaluations spent: agents x (iterations + 1) for every algorithm.
    pub evaluations: usize,
    /// The UAV's collision radius (m).
    pub uav_radius_m: f64,
    /// Clearance demanded beyond the UAV radius (m).
    pub safety_margin_m: f64,
    /// The map's best-known length for this radius and margin (m); null when the map has none.
    pub best_known_m: Option<f64>,
    /// The nine waypoints [x, y, z] (m).
    pub waypoints: Vec<[f64; 3]>,
    /// The dense reference curve from waypoint 1 to 9, as flown (m).
    pub reference: Vec<[f64; 3]>,
    /// Length of the reference (m).
    pub path_length_m: f64,
    /// Energy term of the objective at the cruise speed (J).
    pub energy_j: f64,
    /// Violation term (0 when the sampled curve keeps the margin).
    pub violation: f64,
    /// The objective J.
    pub cost: f64,
    /// Exact smallest clearance of the reference, UAV radius included (m); null on a map without obstacles.
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub min_clearance_m: f64,
    /// Lowest point of the reference above the ground below it (m; the
    /// terrain's, or z = 0).
    pub min_altitude_m: f64,
    /// True when the reference clears every obstacle and stays above the ground.
    pub collision_free: bool,
    /// Best J after each iteration, from the start population on.
    pub convergence: Vec<f64>,
    /// Evaluations spent at each entry of `convergence`.
    pub convergence_evaluations: Vec<usize>,
    /// Wall time of the planning (ms).
    pub elapsed_ms: f64,
}

/// A flight's figures (`fly --json`'s `flight` and `spline_flight`).
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct FlightJson {
    /// Flown path length, climb included (m).
    pub total_path_m: f64,
    /// Mean Euclidean tracking error, the paper's Eq. 52 as printed (m).
    pub mean_error_m: f64,
    /// Root-mean-square tracking error (m).
    pub rmse_m: f64,
    /// Largest tracking error (m).
    pub max_error_m: f64,
    /// Take-off to the end of the release pause (s); shorter when the flight ended early.
    pub mission_time_s: f64,
    /// Electrical energy used (J).
    pub energy_j: f64,
    /// The paper's Eq. 53 with the airframe's battery (%).
    pub energy_efficiency_pct: f64,
    /// Control steps in which the mixer or the altitude loop saturated.
    pub saturated_steps: u64,
    /// Smallest clearance of the flown trajectory, UAV radius included (m); null on a map without obstacles.
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub min_clearance_m: f64,
    /// On a map with cylinders, boxes, no-fly zones or a terrain only: the
    /// static shape the flight came closest to, "obstacle 2", "cylinder 0",
    /// "box 1", "no-fly 0" or "terrain" (by `terrain_clearance_m`).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(with = "Option<String>"))]
    pub closest_shape: Option<quadplan::world::SolidId>,
    /// Where `closest_shape` is given: each static shape's clearance, UAV
    /// radius off (m), in the map's order, the terrain's last.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub shape_clearances: Vec<quadplan::sim::ShapeClearance>,
    /// On a map with a terrain only: the lowest height above it less the UAV
    /// radius (m), away from the touch-downs (where the reference is at least
    /// 0.5 m above the ground).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub terrain_clearance_m: Option<f64>,
    /// Lowest true height above the ground below (m; the terrain's, or z = 0).
    pub min_altitude_m: f64,
    /// True when the flight hit an obstacle or the ground.
    pub collided: bool,
    /// What it hit, "obstacle" or "ground"; null when it hit nothing.
    pub collision_cause: Option<String>,
    /// Set when the watchdog ended the flight; null otherwise.
    pub diverged: Option<Divergence>,
    /// When the payload was picked up (s); null when it never was.
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub hold_time_s: f64,
    /// When the payload was released (s); null when it never was.
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub release_time_s: f64,
    /// Mean wind speed met (m/s).
    pub wind_mean_m_s: f64,
    /// Highest wind speed met (m/s).
    pub wind_max_m_s: f64,
    /// Rows [t_s, x_m, y_m, z_m, mass_kg] of the telemetry, at most 2000 (evenly strided).
    pub trajectory: Vec<[f64; 5]>,
}

impl FlightJson {
    /// The figures of a report, the trajectory downsampled to at most 2000 rows.
    pub fn of(r: &FlightReport) -> Self {
        let stride = r.telemetry.len().div_ceil(2000).max(1);
        Self {
            total_path_m: r.total_path_m,
            mean_error_m: r.mean_error_m,
            rmse_m: r.rmse_m,
            max_error_m: r.max_error_m,
            mission_time_s: r.mission_time_s,
            energy_j: r.energy_j,
            energy_efficiency_pct: r.energy_efficiency_pct,
            saturated_steps: r.saturated_steps,
            min_clearance_m: r.min_clearance_m,
            closest_shape: r.closest_shape,
            shape_clearances: r.shape_clearances.clone(),
            terrain_clearance_m: r.terrain_clearance_m,
            min_altitude_m: r.min_altitude_m,
            collided: r.collided,
            collision_cause: r.collision_cause.clone(),
            diverged: r.diverged.clone(),
            hold_time_s: r.hold_time_s,
            release_time_s: r.release_time_s,
            wind_mean_m_s: r.wind_mean_m_s,
            wind_max_m_s: r.wind_max_m_s,
            trajectory: r
                .telemetry
                .iter()
                .step_by(stride)
                .map(|row| [row.t_s, row.pos_m.x, row.pos_m.y, row.pos_m.z, row.mass_kg])
                .collect(),
        }
    }
}

/// The wind a flight met: its settings and the turbulence seed.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct WindJson {
    /// The wind's settings (a preset expanded, or a wind file's).
    pub config: WindConfig,
    /// Seed of the turbulence.
    pub seed: u64,
}

/// What `fly --mission` read.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct MissionJson {
    /// The mission file.
    pub file: String,
    /// Its items.
    pub items: usize,
    /// Its NAV_WAYPOINT items.
    pub waypoints: usize,
    /// Cruise speed (m/s).
    pub cruise_speed_m_s: f64,
    /// The origin used: latitude, longitude (degrees), altitude (m).
    pub origin: [f64; 3],
    /// Exact clearance of the straight lines the items fly, UAV radius included (m); null without obstacles.
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub path_clearance_m: f64,
}

/// `fly --json`.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct FlyJson {
    /// The UAV's collision radius (m).
    pub uav_radius_m: f64,
    /// The payload picked up at the hold point (kg).
    pub payload_kg: f64,
    /// The wind.
    pub wind: WindJson,
    /// The nine waypoints of the spline flight [x, y, z] (m); absent when only a mission is flown.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<Vec<[f64; 3]>>,
    /// The flight: the mission's with --mission, else the spline's.
    pub flight: FlightJson,
    /// The plan flown, with --algo.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plan: Option<PlanJson>,
    /// The mission read, with --mission.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mission: Option<MissionJson>,
    /// With --mission and a plan: the plan's spline flight, beside the mission's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spline_flight: Option<FlightJson>,
    /// With --replan, or on a map with moving obstacles: what replanning did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub replan: Option<super::replan_args::ReplanJson>,
}

/// `robust --json`.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct RobustJson {
    /// The map file as given.
    pub map: String,
    /// Where the waypoints came from ("cma-es seed 1", "waypoints from FILE").
    pub plan: String,
    /// The nine waypoints flown [x, y, z] (m).
    pub waypoints: Vec<[f64; 3]>,
    /// The wind (its seed is not used: flight i has turbulence seed first_seed + i).
    pub wind: WindJson,
    /// Flight i uses noise and turbulence seeds first_seed + i.
    pub first_seed: u64,
    /// The payload (kg).
    pub payload_kg: f64,
    /// The study's figures.
    pub robustness: Robustness,
    /// Wall time of the flights (s).
    pub elapsed_s: f64,
    /// With --replan, or on a map with moving obstacles: what replanning did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub replan: Option<quadplan::sim::replan::study::ReplanStudy>,
}

/// `export --json`: what the export measured.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct ExportJson {
    /// The map file as given.
    pub map: String,
    /// qgc-plan, wpl or csv.
    pub format: String,
    /// Mission items (not for csv).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub items: Option<usize>,
    /// NAV_WAYPOINT items (not for csv).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<usize>,
    /// Exact clearance of the mission's straight lines, UAV radius included (m); null without obstacles.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path_clearance_m: Option<f64>,
    /// The margin the lines keep (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub margin_m: Option<f64>,
    /// Exact clearance of the planned curve (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plan_clearance_m: Option<f64>,
    /// Smallest and largest acceptance radius given (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub acceptance_m: Option<[f64; 2]>,
    /// The path the items fly, from the take-off point [x, y, z] (m, local).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path_m: Option<Vec<[f64; 3]>>,
}

/// The schemas `quadplan schema` writes: file name and schema.
#[cfg(feature = "schema")]
pub fn schemas() -> Vec<(&'static str, schemars::Schema)> {
    use quadplan::experiment::{Record, RecordsHeader, Spec};
    vec![
        ("plan.schema.json", schemars::schema_for!(PlanJson)),
        (
            "plan-spso.schema.json",
            schemars::schema_for!(super::plan_spso::SpsoPlanJson),
        ),
        ("fly.schema.json", schemars::schema_for!(FlyJson)),
        ("robust.schema.json", schemars::schema_for!(RobustJson)),
        ("export.schema.json", schemars::schema_for!(ExportJson)),
        ("records-header.schema.json", schemars::schema_for!(RecordsHeader)),
        ("record.schema.json", schemars::schema_for!(Record)),
        ("spec.schema.json", schemars::schema_for!(Spec)),
    ]
}

/// Arguments of `schema`.
#[cfg(feature = "schema")]
#[derive(Debug, Clone, clap::Args)]
pub struct SchemaArgs {
    /// Folder to write the schemas into (docs/schemas in the repository).
    #[arg(long, default_value = "docs/schemas")]
    pub out: std::path::PathBuf,
    /// Write nothing: fail if a schema in the folder differs from the types.
    #[arg(long)]
    pub check: bool,
}

/// Runs `schema`.
#[cfg(feature = "schema")]
pub fn run_schema(args: &SchemaArgs) -> anyhow::Result<()> {
    use anyhow::Context;
    let (mut drifted, mut missing) = (Vec::new(), Vec::new());
    for (name, schema) in schemas() {
        let text = serde_json::to_string_pretty(&schema)? + "\n";
        let path = args.out.join(name);
        if args.check {
            match std::fs::read_to_string(&path) {
                Err(_) => missing.push(path.display().to_string()),
                Ok(committed) if committed != text => drifted.push(path.display().to_string()),
                Ok(_) => {}
            }
        } else {
            std::fs::create_dir_all(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
            quadplan::fsio::write_atomic(&path, text.as_bytes())
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
    }
    anyhow::ensure!(
        missing.is_empty(),
        "these schemas are missing: {} (run `quadplan schema --out {}` to write them, or --out the folder that holds them)",
        missing.join(", "),
        args.out.display()
    );
    anyhow::ensure!(
        drifted.is_empty(),
        "these schemas differ from the output types: {} (run `quadplan schema` and commit them)",
        drifted.join(", ")
    );
    Ok(())
}
