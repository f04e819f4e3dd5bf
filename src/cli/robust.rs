//! `quadplan robust`: fly one plan under many noise and wind seeds and report
//! the clearance distribution, P(collision) with its 95 % interval, tracking
//! and energy spread, and the safety margin that would keep P(collision) <= 1 %.

use std::path::PathBuf;

use anyhow::{Result, bail};

use quadplan::optim::Algorithm;
use quadplan::sim::replan::ReplanConfig;
use quadplan::sim::replan::study::fly_many_replanning;
use quadplan::sim::robust::{MAX_FLIGHTS, Spread, planned_clearance_m};
use quadplan::sim::{FlightConfig, FlightOutcome, Robustness, fly_many};

use super::common::{load_map, load_vehicle, read_waypoints, write_json};
use super::outputs::RobustJson;
use super::wind::{WindArgs, wind_json};

/// Arguments of `robust`.
#[derive(Debug, Clone, clap::Args)]
pub struct RobustArgs {
    /// Map file.
    #[arg(long, default_value = "maps/map1.toml")]
    pub map: PathBuf,
    /// Plan with this optimiser (default, and `--algo` alone: the recommended cma-es).
    #[arg(long, value_parser = super::common::parse_algorithm, conflicts_with = "waypoints", num_args = 0..=1, default_missing_value = "cma-es")]
    pub algo: Option<Algorithm>,
    /// Optimiser seed.
    #[arg(long, default_value_t = 1, conflicts_with = "waypoints")]
    pub seed: u64,
    /// Fly these 9 waypoints (JSON array of [x, y, z]) instead of planning.
    #[arg(long)]
    pub waypoints: Option<PathBuf>,
    /// Wind.
    #[command(flatten)]
    pub wind: WindArgs,
    /// Number of flights (each with its own noise and turbulence seed).
    #[arg(long, default_value_t = 500)]
    pub flights: usize,
    /// First seed: flight i uses seed + i for the noise and for the turbulence.
    #[arg(long, default_value_t = 1)]
    pub first_seed: u64,
    /// Payload mass picked up at the hold point (kg).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub payload_kg: f64,
    /// Write the figures as JSON to FILE, or to stdout with `-`.
    #[arg(long)]
    pub json: Option<String>,
    /// Write one CSV row per flight to FILE.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Replanning in flight.
    #[command(flatten)]
    pub replan: super::replan_args::ReplanArgs,
}

/// Runs `robust`.
pub fn run(args: &RobustArgs) -> Result<()> {
    if !(1..=MAX_FLIGHTS).contains(&args.flights) {
        bail!("--flights {}: need 1..={MAX_FLIGHTS}", args.flights);
    }
    let vehicle = load_vehicle(None, args.payload_kg)?;
    let map = load_map(&args.map, vehicle.uav_radius_m())?;
    let wind = args.wind.resolve(&map)?;
    let (waypoints, source) = match &args.waypoints {
        Some(path) => (read_waypoints(path)?, format!("waypoints from {}", path.display())),
        None => {
            let algo = args.algo.unwrap_or(Algorithm::RECOMMENDED);
            let opts = super::plan::PlanOptions {
                seed: args.seed,
                ..super::plan::PlanOptions::new(algo)
            };
            let problem = super::common::problem_for(map.clone(), &vehicle)?;
            let (out, _) = super::plan::timed_plan(&problem, opts.config()?)?;
            (out.summary.waypoints_m.to_vec(), format!("{algo} seed {}", args.seed))
        }
    };
    let planned_clearance_m = planned_clearance_m(&map, &waypoints, vehicle.uav_radius_m())?;
    let base = FlightConfig {
        wind: wind.clone(),
        ..FlightConfig::default()
    };
    let bar = super::progress::bar(args.flights, "flights");
    let t0 = std::time::Instant::now();
    let replan_cfg = args.replan.config()?;
    let mut replan_value = None;
    let outcomes = if replan_cfg.is_some() || !map.moving_obstacles.is_empty() {
        let cfg = replan_cfg.unwrap_or_else(ReplanConfig::off);
        let problem = super::common::problem_for(map.clone(), &vehicle)?;
        let never = std::sync::atomic::AtomicBool::new(false);
        let (outcomes, study) = fly_many_replanning(
            &vehicle,
            &problem,
            &waypoints,
            &base,
            &cfg,
            args.flights,
            args.first_seed,
            &never,
            &|| bar.inc(1),
        )?;
        replan_value = Some(study);
        outcomes
    } else {
        fly_many(
            &vehicle,
            &map,
            &waypoints,
            &base,
            args.flights,
            args.first_seed,
            &|| bar.inc(1),
        )?
    };
    bar.finish_and_clear();
    let elapsed_s = t0.elapsed().as_secs_f64();
    let r = Robustness::of(&outcomes, planned_clearance_m);
    if let Some(path) = &args.csv {
        write_csv(path, &outcomes)?;
    }
    let value = RobustJson {
        map: args.map.display().to_string(),
        plan: source.clone(),
        waypoints: waypoints.iter().map(|w| w.to_array()).collect(),
        wind: wind_json(&wind, args.wind.wind_seed),
        first_seed: args.first_seed,
        payload_kg: args.payload_kg,
        robustness: r.clone(),
        elapsed_s,
        replan: replan_value.clone(),
    };
    match &args.json {
        Some(target) => write_json(target, &serde_json::to_value(&value)?)?,
        None => {
            print_table(&source, &r, elapsed_s)?;
            if let Some(s) = &replan_value {
                outln!(
                    "  {}: {} of {} flights completed, {:.2} replans adopted per flight, {} stops, {} late, \
                     min moving clearance {:.3} m",
                    if s.enabled { "replanning" } else { "flown blind" },
                    s.completed,
                    r.flights,
                    s.adopted_per_flight,
                    s.stops,
                    s.late,
                    s.min_moving_clearance_m
                );
            }
        }
    }
    let csv = args.csv.as_ref().map(|p| p.display().to_string());
    summary!(
        "robust: {} flights of {source} in {elapsed_s:.1} s: P(collision) {:.4} ({} of {}), min clearance median {:.3} m, \
         margin needed {:.3} m{}",
        r.flights,
        r.collision.estimate,
        r.collision.count,
        r.collision.trials,
        r.min_clearance_m.median,
        r.margin_needed_m,
        super::progress::dest(&[args.json.as_deref(), csv.as_deref()])
    );
    Ok(())
}

fn write_csv(path: &std::path::Path, outcomes: &[FlightOutcome]) -> Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for o in outcomes {
        w.serialize(o)?;
    }
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))?;
    quadplan::fsio::write_atomic(path, &bytes).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))
}

fn print_table(source: &str, r: &Robustness, elapsed_s: f64) -> anyhow::Result<()> {
    outln!("{} flights of {source} ({elapsed_s:.1} s)", r.flights);
    let spread = |s: &Spread, unit: &str, k: f64| {
        format!(
            "min {:.3} / p1 {:.3} / p5 {:.3} / median {:.3} / p95 {:.3} / max {:.3} {unit}",
            s.min * k,
            s.p1 * k,
            s.p5 * k,
            s.median * k,
            s.p95 * k,
            s.max * k
        )
    };
    outln!("  planned clearance     {:.3} m", r.planned_clearance_m);
    outln!("  min clearance         {}", spread(&r.min_clearance_m, "m", 1.0));
    if let Some(above) = &r.min_above_terrain_m {
        outln!("  min above terrain     {}", spread(above, "m", 1.0));
    }
    if let Some(aloft) = &r.terrain_clearance_m {
        outln!("  terrain clear aloft   {}", spread(aloft, "m", 1.0));
    }
    outln!(
        "  P(collision)          {:.4} ({} of {}), 95 % Wilson {:.4} .. {:.4}",
        r.collision.estimate,
        r.collision.count,
        r.collision.trials,
        r.collision.ci95_lo,
        r.collision.ci95_hi
    );
    outln!("  mean tracking error   {}", spread(&r.mean_error_m, "m", 1.0));
    outln!("  max tracking error    {}", spread(&r.max_error_m, "m", 1.0));
    outln!(
        "  energy                mean {:.2} kJ, std {:.3} kJ ({})",
        r.energy_j.mean / 1e3,
        r.energy_j.std / 1e3,
        spread(&r.energy_j, "kJ", 1e-3)
    );
    outln!(
        "  margin needed         {:.3} m of clearance lost at the 99th percentile: plan with safety_margin_m >= {:.2} for P(collision) <= 1 %",
        r.margin_needed_m,
        r.suggested_safety_margin_m
    );
    Ok(())
}
