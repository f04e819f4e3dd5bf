//! `quadplan export`: a plan as an autopilot mission (QGroundControl
//! `.plan`, the `QGC WPL 110` waypoint file) or as the CSV of its timed
//! reference.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use glam::DVec3;

use quadplan::autopilot::{self, End, Firmware, GeoMission, Mission, Options, qgc, wpl};
use quadplan::geo::GeoOrigin;
use quadplan::planning::Map;
use quadplan::planning::path::MISSION_WAYPOINTS;
use quadplan::sim::{MissionReference, ReferenceParams};

use super::common::{load_map, problem_for, read_waypoints, write_json};
use super::outputs::ExportJson;

/// `--format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// QGroundControl's plan file (JSON).
    QgcPlan,
    /// The MAVLink waypoint text file (QGC WPL 110), read by Mission Planner and ArduPilot's tools.
    Wpl,
    /// The dense timed reference in the map's local frame (time, position, velocity, yaw).
    Csv,
}

impl Format {
    /// The name `--format` takes.
    pub fn name(self) -> &'static str {
        match self {
            Format::QgcPlan => "qgc-plan",
            Format::Wpl => "wpl",
            Format::Csv => "csv",
        }
    }
}

/// How an exported mission gives its altitudes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AltitudeRef {
    /// Above the home position.
    Relative,
    /// Above mean sea level.
    Amsl,
}

/// Arguments of `export`.
#[derive(Debug, Clone, clap::Args)]
pub struct ExportArgs {
    /// Map file (TOML, see maps/README.md).
    #[arg(long, default_value = "maps/map1.toml")]
    pub map: PathBuf,
    /// Plan with this optimiser (default, and `--algo` alone: the recommended cma-es).
    #[arg(long, value_parser = super::common::parse_algorithm, conflicts_with = "waypoints", num_args = 0..=1, default_missing_value = "cma-es")]
    pub algo: Option<quadplan::optim::Algorithm>,
    /// Optimiser seed.
    #[arg(long, default_value_t = 1, conflicts_with = "waypoints")]
    pub seed: u64,
    /// Export these 9 waypoints (JSON array of [x, y, z]) instead of planning.
    #[arg(long)]
    pub waypoints: Option<PathBuf>,
    /// Plan on the paper's J, or (spso) on the map's SPSO-family benchmark
    /// cost at SPSO_MAIN.m's budget and export that path's straight lines
    /// (qgc-plan and wpl: take-off, a waypoint per node, the end).
    #[arg(long, value_enum, default_value_t = super::plan::ObjectiveArg::Paper, conflicts_with = "waypoints")]
    pub objective: super::plan::ObjectiveArg,
    /// qgc-plan, wpl or csv.
    #[arg(long, value_enum)]
    pub format: Format,
    /// The map's origin on Earth, LAT,LON,ALT (degrees, degrees, metres above
    /// mean sea level); overrides the map's [geo]; qgc-plan and wpl need one.
    #[arg(long, allow_hyphen_values = true)]
    pub origin: Option<String>,
    /// The autopilot (qgc-plan's firmwareType): px4 or ardupilot.
    #[arg(long, default_value = "px4")]
    pub firmware: String,
    /// After the release: hover (stay there), land (straight below) or rtl (return to launch).
    #[arg(long, default_value = "hover")]
    pub end: String,
    /// Altitudes of qgc-plan and wpl items: relative (above home, MAV_FRAME_GLOBAL_RELATIVE_ALT)
    /// or amsl (above mean sea level through the origin's altitude, MAV_FRAME_GLOBAL).
    #[arg(long, value_enum, default_value = "relative")]
    pub altitude: AltitudeRef,
    /// Clearance the exported straight lines must keep beyond the UAV radius (m).
    #[arg(long, default_value_t = 0.2)]
    pub margin_m: f64,
    /// Output file, or `-` for stdout.
    #[arg(long)]
    pub out: String,
    /// Also write what the export measured as JSON to FILE (or `-`).
    #[arg(long)]
    pub json: Option<String>,
}

/// The origin: `--origin`, else the map's `[geo]`.
pub fn origin_of(arg: Option<&str>, map: &Map) -> Result<Option<GeoOrigin>> {
    match arg {
        Some(text) => Ok(Some(GeoOrigin::parse(text).context("--origin")?)),
        None => Ok(map.geo),
    }
}

/// The nine waypoints to export or fly: a file's, or a plan's.
pub fn plan_waypoints(
    map: &Map,
    waypoints: Option<&Path>,
    algo: Option<quadplan::optim::Algorithm>,
    seed: u64,
) -> Result<[DVec3; MISSION_WAYPOINTS]> {
    let vehicle = quadplan::model::VehicleParams::default();
    let points = match waypoints {
        Some(path) => read_waypoints(path)?,
        None => {
            let opts = super::plan::PlanOptions {
                seed,
                ..super::plan::PlanOptions::new(algo.unwrap_or(quadplan::optim::Algorithm::RECOMMENDED))
            };
            let problem = problem_for(map.clone(), &vehicle)?;
            let (out, _) = super::plan::timed_plan(&problem, opts.config()?)?;
            out.summary.waypoints_m.to_vec()
        }
    };
    Ok(quadplan::sim::mission::check_waypoints(map, &points)?)
}

/// The mission of nine waypoints with the default airframe and reference.
pub fn mission_of(map: &Map, waypoints: &[DVec3; MISSION_WAYPOINTS], end: End, margin_m: f64) -> Result<Mission> {
    Ok(autopilot::build(map, waypoints, &mission_options(end, margin_m))?)
}

/// A mission's options with the default airframe and reference.
fn mission_options(end: End, margin_m: f64) -> Options {
    Options {
        margin_m,
        uav_radius_m: quadplan::model::VehicleParams::default().uav_radius_m(),
        reference: ReferenceParams::default(),
        end,
    }
}

/// Runs `export`.
pub fn run(args: &ExportArgs) -> Result<()> {
    let vehicle = quadplan::model::VehicleParams::default();
    let map = load_map(&args.map, vehicle.uav_radius_m())?;
    let origin = origin_of(args.origin.as_deref(), &map)?;
    let end: End = args.end.parse().context("--end")?;
    let firmware: Firmware = args.firmware.parse().context("--firmware")?;
    if args.objective == super::plan::ObjectiveArg::Spso {
        anyhow::ensure!(
            args.format != Format::Csv,
            "--objective spso exports a mission (qgc-plan or wpl); the csv is a nine-waypoint plan's timed reference"
        );
    }
    let waypoints = match args.objective {
        super::plan::ObjectiveArg::Paper => {
            Some(plan_waypoints(&map, args.waypoints.as_deref(), args.algo, args.seed)?)
        }
        super::plan::ObjectiveArg::Spso => None,
    };
    let mut report = ExportJson {
        map: args.map.display().to_string(),
        format: args.format.name().to_string(),
        items: None,
        waypoints: None,
        path_clearance_m: None,
        margin_m: None,
        plan_clearance_m: None,
        acceptance_m: None,
        path_m: None,
    };
    let mut detail = String::new();
    let text = match args.format {
        Format::Csv => {
            if args.altitude == AltitudeRef::Amsl {
                bail!(
                    "--altitude amsl applies to qgc-plan and wpl; the csv gives local z and, with an origin, AMSL altitudes already"
                );
            }
            let waypoints = waypoints.expect("planned on J: checked above");
            let reference = MissionReference::new(map.takeoff_m(), &waypoints, &ReferenceParams::default())?;
            autopilot::csv::reference_csv(&reference, origin.as_ref(), 50.0)?
        }
        Format::QgcPlan | Format::Wpl => {
            let Some(origin) = origin else {
                bail!(
                    "{}: a mission needs the map's place on Earth: add a [geo] table to the map \
                     (lat_deg, lon_deg, alt_m) or pass --origin LAT,LON,ALT",
                    args.map.display()
                );
            };
            let mission = match &waypoints {
                Some(w) => mission_of(&map, w, end, args.margin_m)?,
                None => {
                    let algo = args.algo.unwrap_or(quadplan::optim::Algorithm::RECOMMENDED);
                    let path = super::plan_spso::best_path(&map, algo, args.seed)?;
                    autopilot::path_mission::through_points(&map, &path, &mission_options(end, args.margin_m))?
                }
            };
            let geo = GeoMission::from_local(&mission, &origin);
            let geo = match args.altitude {
                AltitudeRef::Relative => geo,
                AltitudeRef::Amsl => geo.to_amsl(),
            };
            detail = format!(
                ": {} items ({} waypoints), path clearance {:.3} m (margin {:.3} m; the planned curve {:.3} m), \
                 acceptance radii {:.2}-{:.2} m",
                mission.items.len(),
                mission.waypoint_count(),
                mission.clearance_m,
                mission.margin_m,
                mission.plan_clearance_m,
                mission.acceptance_m.0,
                mission.acceptance_m.1
            );
            report.items = Some(mission.items.len());
            report.waypoints = Some(mission.waypoint_count());
            report.path_clearance_m = Some(mission.clearance_m);
            report.margin_m = Some(mission.margin_m);
            report.plan_clearance_m = Some(mission.plan_clearance_m);
            report.acceptance_m = Some([mission.acceptance_m.0, mission.acceptance_m.1]);
            report.path_m = Some(mission.path_m.iter().map(|p| p.to_array()).collect());
            match args.format {
                Format::QgcPlan => serde_json::to_string_pretty(&qgc::to_plan(&geo, firmware))?,
                _ => wpl::to_wpl(&geo),
            }
        }
    };
    if args.out == "-" {
        outln_inline!("{text}");
    } else {
        quadplan::fsio::write_atomic(Path::new(&args.out), text.as_bytes())
            .with_context(|| format!("cannot write {}", args.out))?;
    }
    if let Some(target) = &args.json {
        write_json(target, &serde_json::to_value(&report)?)?;
    }
    summary!(
        "export: {}{detail}{}",
        args.format.name(),
        super::progress::dest(&[Some(args.out.as_str()), args.json.as_deref()])
    );
    Ok(())
}
