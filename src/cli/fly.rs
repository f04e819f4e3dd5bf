//! `quadplan fly`: fly nine waypoints on a map and report the mission figures.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};

use quadplan::sim::{FlightConfig, fly_mission};

use super::common::{load_map, load_vehicle, read_waypoints, write_json};
use super::outputs::{FlightJson, FlyJson};
use super::replan_args::ReplanJson;
use quadplan::sim::replan::live::LiveScenario;
use quadplan::sim::replan::{ReplanConfig, fly_replanning};

/// Defaults of the planner options of `fly` (used only with `--algo`).
const PLAN_SEED: u64 = 1;
const PLAN_AGENTS: usize = 30;
const PLAN_ITERS: usize = 500;

/// Arguments of `fly`.
#[derive(Debug, Clone, clap::Args)]
pub struct FlyArgs {
    /// Map file (TOML, see maps/README.md).
    #[arg(long, default_value = "maps/map1.toml")]
    pub map: PathBuf,
    /// JSON file with 9 [x, y, z] waypoints; default: the paper's hybrid waypoints stored in the map.
    #[arg(long, conflicts_with = "algo")]
    pub waypoints: Option<PathBuf>,
    /// Plan first, then fly the plan: `--algo` alone plans with the
    /// recommended cma-es; or name one of the paper's pso, gwo, hho, hho-gwo.
    #[arg(long, value_parser = super::common::parse_algorithm, num_args = 0..=1, default_missing_value = "cma-es")]
    pub algo: Option<quadplan::optim::Algorithm>,
    /// Optimiser seed (with --algo).
    #[arg(long, default_value_t = PLAN_SEED)]
    pub seed: u64,
    /// Population size (with --algo).
    #[arg(long, default_value_t = PLAN_AGENTS)]
    pub agents: usize,
    /// Iterations (with --algo).
    #[arg(long, default_value_t = PLAN_ITERS)]
    pub iters: usize,
    /// Payload mass picked up at the hold point (kg).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub payload_kg: f64,
    /// Vehicle parameter file; default: the embedded assets/quadcopter.toml.
    #[arg(long)]
    pub vehicle: Option<PathBuf>,
    /// Sensor-noise seed.
    #[arg(long, default_value_t = 1)]
    pub noise_seed: u64,
    /// Turn sensor noise off.
    #[arg(long)]
    pub no_noise: bool,
    /// Run PX4's hover-thrust estimator in the controller: once valid, its
    /// estimate replaces the empty vehicle's weight as the altitude loop's
    /// feed-forward (PX4's defaults; off: the controller of earlier releases).
    #[arg(long)]
    pub hover_thrust_estimator: bool,
    /// Wind.
    #[command(flatten)]
    pub wind: super::wind::WindArgs,
    /// Write JSON to FILE, or to stdout with `-`.
    #[arg(long)]
    pub json: Option<String>,
    /// Fly an exported mission instead (QGroundControl .plan or QGC WPL 110
    /// file): straight lines, acceptance radii, the payload at the gripper
    /// items. With --algo or --waypoints, that plan's spline flight is
    /// flown too and reported beside it.
    #[arg(long)]
    pub mission: Option<PathBuf>,
    /// The map's origin on Earth for --mission, LAT,LON,ALT (default: the
    /// map's [geo], else the one that puts the mission's home at the map's take-off point).
    #[arg(long, allow_hyphen_values = true)]
    pub origin: Option<String>,
    /// Write the flight as a PX4 ULog to FILE (vehicle_local_position,
    /// vehicle_attitude, trajectory_setpoint, actuator_motors, battery_status).
    #[arg(long)]
    pub ulog: Option<PathBuf>,
    /// Write the flight's telemetry (100 Hz) as CSV to FILE.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Replanning in flight.
    #[command(flatten)]
    pub replan: super::replan_args::ReplanArgs,
    /// Replay a live flight saved from the app (with --replan): its map,
    /// airframe, settings, plan and the obstacles dragged while it flew;
    /// without --replan the same flight blind, measured against the drags.
    #[arg(long, conflicts_with_all = [
        "map", "waypoints", "algo", "payload_kg", "vehicle", "noise_seed", "no_noise", "wind",
        "mission", "sensing_range", "replan_budget", "latency_ms", "replan_period", "prediction",
        "obstacle_accel", "overtime",
    ])]
    pub scenario: Option<PathBuf>,
}

impl FlyArgs {
    /// `fly` on map 1 with the paper's hybrid waypoints, printed as a table
    /// (what a build without the window runs when given no command).
    #[cfg(not(feature = "app"))]
    pub fn default_demo() -> Self {
        Self {
            map: PathBuf::from("maps/map1.toml"),
            waypoints: None,
            algo: None,
            seed: PLAN_SEED,
            agents: PLAN_AGENTS,
            iters: PLAN_ITERS,
            payload_kg: 1.0,
            vehicle: None,
            noise_seed: 1,
            no_noise: false,
            hover_thrust_estimator: false,
            wind: super::wind::WindArgs {
                wind: None,
                wind_seed: 1,
            },
            json: None,
            mission: None,
            origin: None,
            ulog: None,
            csv: None,
            scenario: None,
            replan: super::replan_args::ReplanArgs {
                replan: false,
                sensing_range: quadplan::sim::replan::ReplanConfig::default().sensing_range_m,
                replan_budget: quadplan::sim::replan::ReplanConfig::default().budget,
                latency_ms: quadplan::sim::replan::ReplanConfig::default().latency_s * 1e3,
                replan_period: None,
                prediction: "turn-rate".into(),
                obstacle_accel: quadplan::sim::replan::ReplanConfig::default().max_obstacle_accel_m_s2,
                overtime: quadplan::sim::replan::ReplanConfig::default().overtime_s,
            },
        }
    }
}

/// Runs `fly`.
pub fn run(args: &FlyArgs) -> Result<()> {
    let scenario = match &args.scenario {
        Some(path) => {
            let text = quadplan::fsio::read_text(path).with_context(|| format!("cannot read {}", path.display()))?;
            Some(LiveScenario::parse(&text).with_context(|| path.display().to_string())?)
        }
        None => None,
    };
    let vehicle = match &scenario {
        Some(s) => s.vehicle.clone(),
        None => load_vehicle(args.vehicle.as_ref(), args.payload_kg)?,
    };
    let map = match &scenario {
        Some(s) => s.map.clone(),
        None => load_map(&args.map, vehicle.uav_radius_m())?,
    };
    let mut plan_value = None;
    if args.algo.is_none() {
        // Planner options without a planner would be silently ignored.
        for (given, default, name) in [
            (args.seed, PLAN_SEED, "--seed"),
            (args.agents as u64, PLAN_AGENTS as u64, "--agents"),
            (args.iters as u64, PLAN_ITERS as u64, "--iters"),
        ] {
            if given != default {
                bail!("{name} applies only when planning: add --algo [NAME]");
            }
        }
    }
    if args.origin.is_some() && args.mission.is_none() {
        bail!("--origin applies to --mission only (and to the ULog's reference position: give the map a [geo])");
    }
    let replan_cfg = args.replan.config()?;
    if args.mission.is_some() && (replan_cfg.is_some() || !map.moving_obstacles.is_empty()) {
        bail!(
            "--mission flies an exported mission as it is: it does not replan, and the map must have no moving obstacles"
        );
    }
    let plan_given = args.algo.is_some() || args.waypoints.is_some();
    let waypoints = match (&args.waypoints, args.algo) {
        _ if scenario.is_some() => scenario.as_ref().map(|s| s.waypoints_m.clone()).unwrap_or_default(),
        (_, Some(algo)) => {
            let opts = super::plan::PlanOptions {
                seed: args.seed,
                agents: args.agents,
                iters: args.iters,
                ..super::plan::PlanOptions::new(algo)
            };
            let problem = super::common::problem_for(map.clone(), &vehicle)?;
            let (out, ms) = super::plan::timed_plan(&problem, opts.config()?)?;
            plan_value = Some(super::plan::plan_json(
                &args.map.display().to_string(),
                &opts,
                &problem,
                &out,
                ms,
            ));
            out.summary.waypoints_m.to_vec()
        }
        (Some(path), None) => read_waypoints(path)?,
        (None, None) => {
            let paper = map.paper_result("hho-gwo").with_context(|| {
                format!(
                    "{}: no --waypoints given and the map has no paper waypoints (plan some with --algo)",
                    args.map.display()
                )
            })?;
            note!(
                "flying the paper's published hho-gwo waypoints for {} (two decimals, as printed); \
                 --algo plans and flies quadplan's own, --waypoints FILE flies yours",
                map.name
            );
            paper.waypoints_m.clone()
        }
    };
    let mut cfg = match &scenario {
        Some(s) => s.flight_config(),
        None => FlightConfig {
            seed: args.noise_seed,
            wind: args.wind.resolve(&map)?,
            wind_seed: args.wind.wind_seed,
            ..FlightConfig::default()
        },
    };
    let wind = cfg.wind.clone();
    if args.no_noise {
        cfg.noise = quadplan::control::SensorNoise::NONE;
    }
    if args.hover_thrust_estimator {
        cfg.hover_thrust = Some(quadplan::control::HoverThrustSettings::default());
    }
    let mut replan_value = None;
    let spline = if replan_cfg.is_some() || !map.moving_obstacles.is_empty() || scenario.is_some() {
        // Moving obstacles: fly with the replanner, or blind (measured against them).
        let enabled = replan_cfg.is_some();
        let t0 = std::time::Instant::now();
        let clock_ms = || t0.elapsed().as_secs_f64() * 1e3;
        let (flight, rcfg) = match &scenario {
            Some(s) if enabled => (s.replay(&clock_ms)?, s.replan.clone()),
            Some(s) => {
                // Blind: the scenario's settings with the replanning off.
                let blind = LiveScenario {
                    replan: ReplanConfig {
                        triggers: false,
                        period_s: None,
                        ..s.replan.clone()
                    },
                    ..s.clone()
                };
                (blind.replay(&clock_ms)?, blind.replan)
            }
            None => {
                let rcfg = replan_cfg.unwrap_or_else(ReplanConfig::off);
                let problem = super::common::problem_for(map.clone(), &vehicle)?;
                (
                    fly_replanning(&vehicle, &problem, &waypoints, &cfg, &rcfg, &clock_ms)?,
                    rcfg,
                )
            }
        };
        replan_value = Some(ReplanJson::of(&flight, &rcfg, enabled, map.moving_obstacles.len()));
        Some(flight.report)
    } else if args.mission.is_none() || plan_given {
        Some(fly_mission(&vehicle, &map, &waypoints, &cfg)?)
    } else {
        None
    };
    let mission = match &args.mission {
        Some(path) => Some(super::mission_fly::fly_file(
            path,
            args.origin.as_deref(),
            &vehicle,
            &map,
            &cfg,
        )?),
        None => None,
    };
    // The flight reported (and logged): the mission's when there is one.
    let (report, beside, mission_info) = match (mission, spline) {
        (Some((m, info)), s) => (m, s, Some(info)),
        (None, Some(s)) => (s, None, None),
        (None, None) => bail!("nothing to fly"),
    };
    let value = FlyJson {
        uav_radius_m: vehicle.uav_radius_m(),
        payload_kg: vehicle.mass.payload_kg,
        wind: super::wind::wind_json(&wind, cfg.wind_seed),
        waypoints: (args.mission.is_none() || plan_given).then(|| waypoints.iter().map(|w| w.to_array()).collect()),
        flight: FlightJson::of(&report),
        plan: plan_value,
        mission: mission_info,
        spline_flight: beside.as_ref().map(FlightJson::of),
        replan: replan_value,
    };
    if let Some(path) = &args.csv {
        let text = quadplan::autopilot::csv::telemetry_csv(&report)?;
        quadplan::fsio::write_atomic(path, text.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    if let Some(path) = &args.ulog {
        let ctx = quadplan::autopilot::ulog::LogContext {
            battery_energy_j: vehicle.energy.battery_energy_j,
            max_motor_rad_s: vehicle.rotor.max_speed_rad_s,
            payload_kg: vehicle.mass.payload_kg,
            origin: map.geo,
        };
        let bytes = quadplan::autopilot::ulog::flight_log(&report, &ctx);
        quadplan::fsio::write_atomic(path, &bytes).with_context(|| format!("cannot write {}", path.display()))?;
    }
    match &args.json {
        Some(target) => write_json(target, &serde_json::to_value(&value)?)?,
        None => {
            if let Some(p) = &value.plan {
                outln!(
                    "planned with {} seed {}: {:.3} m, min clearance {:.3} m, collision-free {}",
                    p.algo,
                    p.seed,
                    p.path_length_m,
                    p.min_clearance_m,
                    p.collision_free
                );
            }
            if let Some(m) = &value.mission {
                outln!(
                    "mission {}: {} items, {} waypoints, its straight path's clearance {:.3} m",
                    m.file,
                    m.items,
                    m.waypoints,
                    m.path_clearance_m
                );
            }
            if let Some(r) = &value.replan {
                super::fly_table::print_replans(r)?;
            }
            super::fly_table::print_table(&map, &report, beside.as_ref(), vehicle.uav_radius_m())?
        }
    }
    let csv = args.csv.as_ref().map(|p| p.display().to_string());
    let ulog = args.ulog.as_ref().map(|p| p.display().to_string());
    let replans = value.replan.as_ref().map_or(String::new(), |r| {
        format!(
            ", {} replans ({} adopted), moving clearance {:.3} m, completed {}",
            r.events.len(),
            r.adopted,
            r.moving_clearance_m,
            r.completed
        )
    });
    summary!(
        "fly: {}: {}, mission {:.1} s, mean tracking error {:.3} m, min clearance {:.3} m{}, {:.1} kJ{replans}{}",
        map.name,
        match (&report.collision_cause, &report.diverged) {
            (_, Some(_)) => "diverged".to_string(),
            (Some(cause), _) => format!("collided ({cause})"),
            (None, None) => "no collision".to_string(),
        },
        report.mission_time_s,
        report.mean_error_m,
        report.min_clearance_m,
        report.nearest_solid().map_or(String::new(), |s| format!(" ({s})"))
            + &report
                .terrain_clearance_m
                .map_or(String::new(), |c| format!(", terrain clearance aloft {c:.3} m")),
        report.energy_j / 1e3,
        super::progress::dest(&[args.json.as_deref(), csv.as_deref(), ulog.as_deref()])
    );
    // The figures are out; a flight that did not complete is still a failure.
    if let Some(stop) = value.replan.as_ref().and_then(|r| r.stopped_by) {
        bail!(
            "the flight was stopped by its bound ({}) at {:.2} s: {}",
            stop.name(),
            report.mission_time_s,
            stop.cause()
        );
    }
    if let Some(d) = &report.diverged {
        bail!("the flight diverged at {:.2} s: {}", d.t_s, d.cause);
    }
    if report.collision_cause.as_deref() == Some("ground") {
        bail!("the vehicle hit the ground; the flight ended early");
    }
    Ok(())
}
