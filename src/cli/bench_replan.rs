//! `quadplan bench replan`: seeded moving-obstacle scenarios of every
//! family (crossings, orbits, zig-zags, reversals, parked obstacles,
//! pop-ups, several at once, large sweeps) flown five ways (replanning,
//! replanning with the constant-velocity prediction alone, replanning only
//! on a fixed period, blind, and an oracle that knew the motions), and what
//! each achieved, over all and per family and speed band.

use std::time::Instant;

use anyhow::{Context, Result};
use glam::DVec3;
use rayon::prelude::*;
use serde::Serialize;

use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::{Map, PlanningProblem, plan};
use quadplan::sim::FlightConfig;
use quadplan::sim::MissionReference;
use quadplan::sim::replan::families::{Family, family_scenario};
use quadplan::sim::replan::scenario::SPEED_RANGE_M_S;
use quadplan::sim::replan::tracker::Prediction;
use quadplan::sim::replan::{FlightStop, ReplanConfig, fly_replanning};
use quadplan::stats::quantile;

/// Seed of the scenario series.
pub const SCENARIO_SEED: u64 = 2026;
/// Most scenarios one call flies.
pub const MAX_SCENARIOS: usize = 10_000;
/// The period of the periodic baseline (s).
const PERIOD_S: f64 = 1.0;
/// Speed bands reported (m/s): a scenario belongs to the first whose top it does not pass.
const BANDS: [(f64, f64); 4] = [(0.25, 0.5), (0.5, 1.0), (1.0, 1.5), (1.5, 2.0)];

/// One way of flying the scenarios.
struct Variant {
    name: &'static str,
    what: &'static str,
    config: ReplanConfig,
}

fn variants(base: &ReplanConfig) -> Vec<Variant> {
    vec![
        Variant {
            name: "replan",
            what: "replanning (triggers: predicted clearance, new obstacle)",
            config: base.clone(),
        },
        Variant {
            name: "cv",
            what: "replanning, constant-velocity prediction (no turns, no assumed acceleration)",
            config: ReplanConfig {
                prediction: Prediction::ConstantVelocity,
                max_obstacle_accel_m_s2: 0.0,
                ..base.clone()
            },
        },
        Variant {
            name: "periodic",
            what: "replanning every 1 s only",
            config: ReplanConfig {
                triggers: false,
                period_s: Some(PERIOD_S),
                ..base.clone()
            },
        },
        Variant {
            name: "blind",
            what: "no replanning",
            config: ReplanConfig::off(),
        },
        Variant {
            name: "oracle",
            what: "oracle: knew the motions from take-off",
            config: ReplanConfig {
                prediction: Prediction::Oracle,
                ..base.clone()
            },
        },
    ]
}

/// One scenario flown one way.
#[derive(Clone, Debug)]
struct Run {
    family: Family,
    speed_m_s: f64,
    stopped_by: Option<FlightStop>,
    /// Simulated past the flight's bound (s; none: within it).
    past_bound: bool,
    success: bool,
    clearance_m: f64,
    mission_time_s: f64,
    walls_ms: Vec<f64>,
    late: usize,
    stops: usize,
    adopted: usize,
    max_join_jump: f64,
}

/// Success in one speed band.
#[derive(Debug, Serialize)]
pub(super) struct Band {
    pub(super) min_m_s: f64,
    pub(super) max_m_s: f64,
    pub(super) runs: usize,
    pub(super) success_rate: f64,
}

/// Replan wall-clock latency (ms).
#[derive(Debug, Serialize)]
pub(super) struct Latency {
    pub(super) p50: Option<f64>,
    pub(super) p95: Option<f64>,
    pub(super) p99: Option<f64>,
}

/// One variant's figures on one family.
#[derive(Debug, Serialize)]
pub(super) struct FamilyVariantJson {
    pub(super) name: &'static str,
    pub(super) success_rate: f64,
    pub(super) bands: Vec<Band>,
    pub(super) clearance_p5_m: f64,
}

/// One family's figures, per variant.
#[derive(Debug, Serialize)]
pub(super) struct FamilyJson {
    pub(super) family: Family,
    pub(super) runs: usize,
    pub(super) variants: Vec<FamilyVariantJson>,
}

/// One variant's figures.
#[derive(Debug, Serialize)]
pub(super) struct VariantJson {
    pub(super) name: &'static str,
    pub(super) what: &'static str,
    pub(super) success_rate: f64,
    pub(super) bands: Vec<Band>,
    pub(super) clearance_p5_m: f64,
    /// Flights its bound stopped, by name.
    pub(super) stopped_timeout: usize,
    pub(super) stopped_replan_limit: usize,
    /// Flights that ran past their bound (the bound's own check: must be 0).
    pub(super) past_bound: usize,
    pub(super) replans: usize,
    pub(super) latency_ms: Latency,
    pub(super) late: usize,
    pub(super) stops_per_run: f64,
    pub(super) adopted_per_encounter_median: f64,
    pub(super) max_join_jump: f64,
    /// Median of (mission time - the oracle's) / the oracle's over the scenarios both completed (%).
    pub(super) flight_time_overhead_pct_median: Option<f64>,
    /// The scenarios (0-based; `maps generate --moving` file i + 1) that failed.
    pub(super) failed: Vec<usize>,
}

/// `bench replan --json`.
#[derive(Debug, Serialize)]
pub(super) struct BenchReplanJson {
    pub(super) scenarios: usize,
    /// The family flown (none: all of them in turn).
    pub(super) family: Option<Family>,
    pub(super) seed: u64,
    pub(super) speed_range_m_s: (f64, f64),
    pub(super) config: ReplanConfig,
    pub(super) wall_s: f64,
    pub(super) variants: Vec<VariantJson>,
    pub(super) families: Vec<FamilyJson>,
}

/// The three built-in maps and the recommended planner's plan of each.
fn bases(vehicle: &VehicleParams) -> Result<Vec<(Map, [DVec3; 9])>> {
    (1..=3)
        .map(|n| {
            let map = Map::builtin(n, vehicle.uav_radius_m())?;
            let problem = quadplan::experiment::default_problem(map.clone(), vehicle)?;
            let cfg = OptimizerConfig::new(Algorithm::Cmaes)
                .agents(30)
                .iterations(500)
                .seed(1);
            let out = plan(&problem, cfg, None)?;
            Ok((map, out.summary.waypoints_m))
        })
        .collect()
}

fn fly_one(
    vehicle: &VehicleParams,
    problem: &PlanningProblem,
    wps: &[DVec3; 9],
    seed: u64,
    (family, speed_m_s): (Family, f64),
    cfg: &ReplanConfig,
) -> Result<Run> {
    let flight = FlightConfig {
        seed,
        ..FlightConfig::default()
    };
    let t0 = Instant::now();
    let clock_ms = || t0.elapsed().as_secs_f64() * 1e3;
    let f = fly_replanning(vehicle, problem, wps, &flight, cfg, &clock_ms)?;
    let planned_s = MissionReference::new(problem.map().takeoff_m(), wps, &flight.reference)?.duration_s();
    let end_s = (planned_s + cfg.overtime_s).min(quadplan::sim::mission::MAX_MISSION_S);
    Ok(Run {
        family,
        speed_m_s,
        stopped_by: f.stopped_by,
        past_bound: f.report.mission_time_s > end_s + 2.0 * flight.dt_s,
        success: f.completed && !f.report.collided,
        clearance_m: f.report.min_clearance_m,
        mission_time_s: f.report.mission_time_s,
        walls_ms: f.replans.iter().filter(|e| !e.late).map(|e| e.wall_ms).collect(),
        late: f.replans.iter().filter(|e| e.late).count(),
        stops: f.stops,
        adopted: f.adopted(),
        max_join_jump: f.max_join_jump(),
    })
}

fn rate(rs: &[&Run]) -> f64 {
    rs.iter().filter(|r| r.success).count() as f64 / rs.len().max(1) as f64
}

fn bands(runs: &[&Run]) -> Vec<Band> {
    BANDS
        .iter()
        .enumerate()
        .map(|(i, &(lo, hi))| {
            let rs: Vec<&Run> = runs
                .iter()
                .copied()
                .filter(|r| (i == 0 || r.speed_m_s > lo) && r.speed_m_s <= hi)
                .collect();
            Band {
                min_m_s: lo,
                max_m_s: hi,
                runs: rs.len(),
                success_rate: rate(&rs),
            }
        })
        .collect()
}

fn clearance_p5_m(runs: &[&Run]) -> f64 {
    quantile(&runs.iter().map(|r| r.clearance_m).collect::<Vec<_>>(), 0.05)
}

fn summarize(v: &Variant, runs: &[Run], oracle: &[Run]) -> VariantJson {
    let n = runs.len() as f64;
    let all: Vec<&Run> = runs.iter().collect();
    let stopped = |s: FlightStop| runs.iter().filter(|r| r.stopped_by == Some(s)).count();
    let walls: Vec<f64> = runs.iter().flat_map(|r| r.walls_ms.iter().copied()).collect();
    let q = |p: f64| (!walls.is_empty()).then(|| quantile(&walls, p));
    let overheads: Vec<f64> = runs
        .iter()
        .zip(oracle)
        .filter(|(r, o)| r.success && o.success)
        .map(|(r, o)| 100.0 * (r.mission_time_s - o.mission_time_s) / o.mission_time_s)
        .collect();
    VariantJson {
        name: v.name,
        what: v.what,
        success_rate: rate(&all),
        bands: bands(&all),
        clearance_p5_m: clearance_p5_m(&all),
        stopped_timeout: stopped(FlightStop::Timeout),
        stopped_replan_limit: stopped(FlightStop::ReplanLimit),
        past_bound: runs.iter().filter(|r| r.past_bound).count(),
        replans: walls.len() + runs.iter().map(|r| r.late).sum::<usize>(),
        latency_ms: Latency {
            p50: q(0.5),
            p95: q(0.95),
            p99: q(0.99),
        },
        late: runs.iter().map(|r| r.late).sum(),
        stops_per_run: runs.iter().map(|r| r.stops).sum::<usize>() as f64 / n,
        adopted_per_encounter_median: quadplan::stats::median(
            &runs.iter().map(|r| r.adopted as f64).collect::<Vec<_>>(),
        ),
        max_join_jump: runs.iter().map(|r| r.max_join_jump).fold(0.0, f64::max),
        flight_time_overhead_pct_median: (!overheads.is_empty()).then(|| quadplan::stats::median(&overheads)),
        failed: runs
            .iter()
            .enumerate()
            .filter(|(_, r)| !r.success)
            .map(|(i, _)| i)
            .collect(),
    }
}

/// Each family's figures, per variant (`columns[k]`: variant k's runs).
fn per_family(variants: &[Variant], columns: &[Vec<Run>]) -> Vec<FamilyJson> {
    Family::ALL
        .iter()
        .filter_map(|&family| {
            let runs = columns[0].iter().filter(|r| r.family == family).count();
            (runs > 0).then(|| FamilyJson {
                family,
                runs,
                variants: variants
                    .iter()
                    .zip(columns)
                    .map(|(v, col)| {
                        let rs: Vec<&Run> = col.iter().filter(|r| r.family == family).collect();
                        FamilyVariantJson {
                            name: v.name,
                            success_rate: rate(&rs),
                            bands: bands(&rs),
                            clearance_p5_m: clearance_p5_m(&rs),
                        }
                    })
                    .collect(),
            })
        })
        .collect()
}

/// Scenario `i` of a series: its family, index within it, and base map.
fn scenario_slot(i: usize, family: Option<Family>) -> (Family, usize, usize) {
    match family {
        Some(f) => (f, i, i % 3),
        None => {
            let n = Family::ALL.len();
            (Family::ALL[i % n], i / n, (i / n) % 3)
        }
    }
}

/// Runs `bench replan`: `scenarios` of `family` (none: of every family in turn).
pub fn bench_replan(scenarios: usize, family: Option<Family>, base: &ReplanConfig, json: Option<&str>) -> Result<()> {
    anyhow::ensure!(
        (1..=MAX_SCENARIOS).contains(&scenarios),
        "--scenarios must be 1..={MAX_SCENARIOS}, got {scenarios}"
    );
    let t0 = Instant::now();
    let vehicle = VehicleParams::default();
    let bases = bases(&vehicle)?;
    let params = FlightConfig::default().reference;
    let variants = variants(base);
    // Every scenario flown every way; each flight on one thread (the
    // replans' latency is one core's), scenarios side by side.
    let bar = super::progress::bar(scenarios, "scenarios");
    let per_scenario: Vec<Vec<Run>> = (0..scenarios)
        .into_par_iter()
        .map(|i| -> Result<Vec<Run>> {
            let (fam, index, base) = scenario_slot(i, family);
            let (base, wps) = &bases[base];
            let (map, speed) = family_scenario(base, wps, &params, fam, SCENARIO_SEED, index)
                .with_context(|| format!("scenario {i} ({} {index})", fam.name()))?;
            let problem = quadplan::experiment::default_problem(map, &vehicle)?;
            let runs = variants
                .iter()
                .map(|v| fly_one(&vehicle, &problem, wps, i as u64, (fam, speed), &v.config))
                .collect();
            bar.inc(1);
            runs
        })
        .collect::<Result<_>>()?;
    bar.finish_and_clear();
    let columns: Vec<Vec<Run>> = (0..variants.len())
        .map(|k| per_scenario.iter().map(|r| r[k].clone()).collect())
        .collect();
    let oracle = &columns[variants.len() - 1];
    let out: Vec<VariantJson> = (0..variants.len())
        .map(|k| summarize(&variants[k], &columns[k], oracle))
        .collect();
    let value = BenchReplanJson {
        scenarios,
        family,
        seed: SCENARIO_SEED,
        speed_range_m_s: SPEED_RANGE_M_S,
        config: base.clone(),
        wall_s: t0.elapsed().as_secs_f64(),
        variants: out,
        families: per_family(&variants, &columns),
    };
    if let Some(target) = json {
        super::common::write_json(target, &serde_json::to_value(&value)?)?;
    }
    if json != Some("-") {
        super::bench_replan_table::print_table(&value)?;
    }
    let first = &value.variants[0];
    summary!(
        "bench replan: {scenarios} scenarios x {} ways in {:.1} s; {}: success {:.1} %{}",
        variants.len(),
        value.wall_s,
        first.name,
        100.0 * first.success_rate,
        super::progress::dest(&[json])
    );
    Ok(())
}
