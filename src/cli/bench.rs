//! `quadplan bench`: benchmark figures printed as medians (not timed tests).

use std::sync::Mutex;
use std::time::Instant;

use anyhow::Result;
use quadplan::control::SensorNoise;
use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, Objective, OptimizerConfig};
use quadplan::planning::planner::start_on;
use quadplan::planning::{Map, PlanningProblem, plan};
use quadplan::sim::{FlightConfig, fly_mission};

pub use super::common::summarize_ms;

/// Arguments of `bench`.
#[derive(Debug, Clone, clap::Args)]
pub struct BenchArgs {
    /// Which benchmark.
    #[arg(value_enum, default_value_t = BenchKind::Flight)]
    pub kind: BenchKind,
    /// Repetitions, at most 100 000; the median is reported.
    #[arg(long, default_value_t = 21)]
    pub runs: usize,
    /// Seeds per map and algorithm for `quality` and `spso`, at most 10 000.
    #[arg(long, default_value_t = 100)]
    pub seeds: u64,
    /// Algorithms for `quality` and `spso` (default: all five) and `plan` (default: cma-es and hho-gwo).
    #[arg(long, num_args = 1.., value_parser = super::common::parse_algorithm)]
    pub algos: Vec<Algorithm>,
    /// `quality` only: also run every map moved by DX,DY,DZ metres and print both medians.
    #[arg(long, allow_hyphen_values = true)]
    pub translate: Option<String>,
    /// Starts for `best-known`, at most 10 000.
    #[arg(long, default_value_t = 200)]
    pub starts: u64,
    /// Moving-obstacle scenarios for `replan`, at most 10 000.
    #[arg(long, default_value_t = 100)]
    pub scenarios: usize,
    /// `replan` only: fly only this family's scenarios (crossing, orbit_hold, orbit_release, orbit_leg,
    /// zigzag, reversal, stop_and_leave, pop_up, multi, sweep); default: every family in turn.
    #[arg(long)]
    pub family: Option<String>,
    /// `replan` only: the largest acceleration assumed of a moving obstacle (m/s^2) by the replanning,
    /// periodic and oracle flights (the `cv` baseline assumes none); default: the replanner's.
    #[arg(long, value_name = "A")]
    pub obstacle_accel: Option<f64>,
    /// `replan` only: write its figures as JSON to FILE, or to stdout with `-`.
    #[arg(long)]
    pub json: Option<String>,
    /// `plan` and `render`: this map file instead of map 1 (`spso`: instead of SPSO's site).
    #[arg(long)]
    pub map: Option<std::path::PathBuf>,
    /// `spso` only: render the site with each planner's best path on SPSO's cost to this PNG.
    #[arg(long)]
    pub shot: Option<std::path::PathBuf>,
    /// `spso` only: every instance map in this folder (maps/suite-sk), ranked across them.
    #[arg(long, conflicts_with_all = ["map", "shot"])]
    pub suite: Option<std::path::PathBuf>,
}

/// Available benchmarks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchKind {
    /// The paper's map-1 hybrid mission at 1 kHz with control, sensors and filters.
    Flight,
    /// One plan of map 1 or --map's (30 x 500 budget) on one thread, per algorithm.
    Plan,
    /// Planning quality: each algorithm's median and worst length over
    /// --seeds seeds against the best-known path stored in each map.
    Quality,
    /// Recompute the best-known path of each built-in map (--starts long runs
    /// + local polish) and print the `[best_known]` tables for the map files.
    BestKnown,
    /// Replanning while flying: --scenarios seeded moving-obstacle
    /// scenarios of every family (or --family's) flown with replanning,
    /// with the constant-velocity prediction alone, with it only on a fixed
    /// period, blind, and by an oracle that knew the motions.
    Replan,
    /// SPSO's benchmark: each planner (--algos, default all five) and SPSO's
    /// own PSO over --seeds seeds on SPSO's cost at its budget, and on
    /// quadplan's J on the same site (--map, default maps/sites/spso-christmas-island.toml).
    Spso,
    /// A 1280x720 off-screen frame of the full scene: render and readback times.
    #[cfg(feature = "render")]
    Render,
}

/// Runs `bench`.
pub fn run(args: &BenchArgs) -> Result<()> {
    let runs = args.runs;
    anyhow::ensure!((1..=100_000).contains(&runs), "--runs must be 1..=100000, got {runs}");
    anyhow::ensure!(
        args.suite.is_none() || args.kind == BenchKind::Spso,
        "--suite applies to bench spso only"
    );
    match args.kind {
        BenchKind::Flight => bench_flight(args.runs),
        BenchKind::Plan => bench_plan(args.runs, &args.algos, args.map.as_deref()),
        BenchKind::Quality => super::bench_quality::bench_quality(args.seeds, &args.algos, args.translate.as_deref()),
        BenchKind::BestKnown => super::bench_quality::bench_best_known(args.starts),
        BenchKind::Replan => {
            let family = args
                .family
                .as_deref()
                .map(quadplan::sim::replan::families::Family::from_name)
                .transpose()?;
            let mut base = quadplan::sim::replan::ReplanConfig::default();
            if let Some(a) = args.obstacle_accel {
                base.max_obstacle_accel_m_s2 = a;
                base.validate()?;
            }
            super::bench_replan::bench_replan(args.scenarios, family, &base, args.json.as_deref())
        }
        BenchKind::Spso => match &args.suite {
            Some(dir) => super::bench_spso_suite::bench_spso_suite(args.seeds, &args.algos, dir),
            None => super::bench_spso::bench_spso(args.seeds, &args.algos, args.map.as_deref(), args.shot.as_deref()),
        },
        #[cfg(feature = "render")]
        BenchKind::Render => bench_render(args.runs, args.map.as_deref()),
    }
}

fn bench_flight(runs: usize) -> Result<()> {
    let vehicle = VehicleParams::default();
    let map = Map::builtin(1, vehicle.uav_radius_m())?;
    let wps = map
        .paper_result("hho-gwo")
        .map(|p| p.waypoints_m.clone())
        .unwrap_or_default();
    let cfg = FlightConfig {
        noise: SensorNoise::DEFAULT,
        ..FlightConfig::default()
    };
    // Warm-up (page faults, caches).
    let first = fly_mission(&vehicle, &map, &wps, &cfg)?;
    let steps = (first.mission_time_s / cfg.dt_s).round();
    let mut times = Vec::with_capacity(runs);
    for seed in 0..runs as u64 {
        let cfg = FlightConfig { seed, ..cfg.clone() };
        let t0 = Instant::now();
        let r = fly_mission(&vehicle, &map, &wps, &cfg)?;
        times.push(t0.elapsed().as_secs_f64() * 1e3);
        std::hint::black_box(r);
    }
    let (median, min, max) = summarize_ms(times);
    outln!(
        "flight: map 1 hybrid waypoints, {:.1} s mission, {steps} steps at {:.0} Hz, sensors + Kalman + cascade, one thread",
        first.mission_time_s,
        1.0 / cfg.dt_s
    );
    outln!(
        "  runs {runs}: median {median:.2} ms (min {min:.2}, max {max:.2}), {:.0} x real time, {:.0} ns/step",
        first.mission_time_s * 1e3 / median,
        median * 1e6 / steps
    );
    Ok(())
}

/// `--map`'s map and its name, or map 1.
fn bench_map(map_file: Option<&std::path::Path>, vehicle: &VehicleParams) -> Result<(Map, String)> {
    Ok(match map_file {
        Some(path) => (
            super::common::load_map(path, vehicle.uav_radius_m())?,
            path.display().to_string(),
        ),
        None => (Map::builtin(1, vehicle.uav_radius_m())?, "map 1".to_string()),
    })
}

fn bench_plan(runs: usize, algos: &[Algorithm], map_file: Option<&std::path::Path>) -> Result<()> {
    let vehicle = VehicleParams::default();
    let (map, label) = bench_map(map_file, &vehicle)?;
    let problem = super::common::problem_for(map, &vehicle)?;
    let default = [Algorithm::RECOMMENDED, Algorithm::HhoGwo];
    for &algo in if algos.is_empty() { &default[..] } else { algos } {
        bench_plan_one(runs, algo, &problem, &label)?;
    }
    Ok(())
}

fn bench_plan_one(runs: usize, algo: Algorithm, problem: &PlanningProblem, label: &str) -> Result<()> {
    let mut times = Vec::with_capacity(runs);
    let mut evals = 0;
    for seed in 0..=runs as u64 {
        let config = OptimizerConfig::new(algo).seed(seed).parallel(false);
        let t0 = Instant::now();
        let out = plan(problem, config, None)?;
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        evals = out.state.evaluations;
        if seed > 0 {
            times.push(ms); // seed 0 is the warm-up
        }
    }
    let (median, min, max) = summarize_ms(times);
    outln!("plan: {label}, {algo}, budget 30 agents x (500 + 1) = {evals} evaluations, one thread");
    outln!(
        "  runs {runs}: median {median:.1} ms (min {min:.1}, max {max:.1}), {:.2} us per evaluation",
        median * 1e3 / evals as f64
    );
    let (objective_ms, candidates) = objective_alone_ms(problem, OptimizerConfig::new(algo).seed(1), runs)?;
    let per_eval_us = |ms: f64| ms * 1e3 / candidates as f64;
    outln!(
        "  the objective alone on seed 1's {candidates} candidates, in the run's batches: median {objective_ms:.1} ms, {:.2} us per evaluation, {:.0} % of the run",
        per_eval_us(objective_ms),
        100.0 * objective_ms / median,
    );
    outln!(
        "  the rest (the optimiser's steps; for cma-es also its roadmaps): {:.2} us per evaluation",
        per_eval_us(median - objective_ms),
    );
    Ok(())
}

/// An objective that records the batches a run asks for, then answers as the problem does.
struct Recording<'a> {
    problem: &'a PlanningProblem,
    batches: Mutex<Vec<Vec<Vec<f64>>>>,
}

impl Recording<'_> {
    fn record(&self, xs: &[Vec<f64>]) {
        // A poisoned lock still holds every batch pushed before.
        self.batches.lock().unwrap_or_else(|e| e.into_inner()).push(xs.to_vec());
    }
}

impl Objective for Recording<'_> {
    fn evaluate(&self, x: &[f64]) -> f64 {
        self.record(&[x.to_vec()]);
        self.problem.evaluate(x)
    }

    fn evaluate_batch(&self, xs: &[Vec<f64>], out: &mut [f64]) {
        self.record(xs);
        self.problem.evaluate_batch(xs, out);
    }
}

/// Median time (ms) of evaluating, `runs` times, the batches that one run of
/// `config` evaluates (recorded once), and the number of candidates: the
/// objective's share of a plan, without the optimiser's own work.
fn objective_alone_ms(problem: &PlanningProblem, config: OptimizerConfig, runs: usize) -> Result<(f64, usize)> {
    let batches = recorded_batches(problem, config)?;
    let mut out = vec![0.0; batches.iter().map(Vec::len).max().unwrap_or(0)];
    let mut times = Vec::with_capacity(runs);
    for _ in 0..=runs {
        let t0 = Instant::now();
        for batch in &batches {
            problem.evaluate_batch(batch, &mut out[..batch.len()]);
        }
        times.push(t0.elapsed().as_secs_f64() * 1e3);
        std::hint::black_box(&out);
    }
    times.remove(0); // warm-up
    Ok((summarize_ms(times).0, batches.iter().map(Vec::len).sum()))
}

/// The batches, in order, that one run of `config` on one thread evaluates.
fn recorded_batches(problem: &PlanningProblem, config: OptimizerConfig) -> Result<Vec<Vec<Vec<f64>>>> {
    let recording = Recording {
        problem,
        batches: Mutex::new(Vec::new()),
    };
    start_on(&recording, problem, config.parallel(false), None)?.run();
    Ok(recording.batches.into_inner().unwrap_or_else(|e| e.into_inner()))
}

#[cfg(feature = "render")]
fn bench_render(runs: usize, map_file: Option<&std::path::Path>) -> Result<()> {
    use glam::DQuat;
    use quadplan::render::GpuContext;
    use quadplan::scene::compose::{QUAD_DRAW_SCALE, TRAIL_RED_AT_M, coarse_path};
    use quadplan::scene::{OrbitCamera, SceneBuilder, map_extent};

    let vehicle = VehicleParams::default();
    let (map, label) = bench_map(map_file, &vehicle)?;
    let problem = super::common::problem_for(map.clone(), &vehicle)?;
    // Everything at once: map, 30-agent swarm with leaders, the plan, the quadcopter and its trail.
    let mut run = quadplan::planning::planner::start(&problem, OptimizerConfig::new(Algorithm::HhoGwo), None)?;
    while run.state().evaluations < run.state().budget / 4 && run.step() {}
    let state = run.state().clone();
    let out = plan(&problem, OptimizerConfig::new(Algorithm::HhoGwo), None)?;
    let flight = fly_mission(&vehicle, &map, &out.summary.waypoints_m, &FlightConfig::default())?;
    let mut b = SceneBuilder::new(1.0);
    b.map(&map, vehicle.uav_radius_m(), Default::default());
    let agents: Vec<_> = state
        .population
        .positions
        .iter()
        .map(|x| coarse_path(&problem.waypoints(x)))
        .collect();
    let leaders: Vec<_> = state
        .leaders
        .positions()
        .iter()
        .map(|x| coarse_path(&problem.waypoints(x)))
        .collect();
    b.swarm(&agents, &leaders);
    b.planned_path(&out.summary.reference_m, &out.summary.waypoints_m);
    let pts: Vec<_> = flight.telemetry.iter().map(|r| r.pos_m).collect();
    let errs: Vec<_> = flight.telemetry.iter().map(|r| r.pos_m.distance(r.ref_m)).collect();
    b.trail(&pts, &errs, TRAIL_RED_AT_M);
    let last = flight.telemetry.last().map(|r| r.pos_m).unwrap_or_default();
    b.quadcopter(&vehicle, last, DQuat::IDENTITY, true, QUAD_DRAW_SCALE);
    let draw = b.finish();
    let (lo, hi) = map_extent(&map);
    let camera = OrbitCamera::framing(lo, hi);

    let ctx = GpuContext::headless()?;
    // Screenshots use 4x MSAA; the frame-time target is met with 1x (lines keep their shader AA).
    for msaa in [4, 1] {
        bench_render_frames(&ctx, &draw, &camera, runs, msaa, &label)?;
    }
    if map.ground.is_some() {
        // Low and near: most tiles off screen, the near ones at every grid point.
        let close = OrbitCamera {
            distance_m: 0.25 * camera.distance_m,
            pitch_rad: 0.35,
            ..camera
        };
        bench_render_frames(
            &ctx,
            &draw,
            &close,
            runs,
            1,
            &format!("{label}, a quarter of the distance, 20 deg up"),
        )?;
    }
    Ok(())
}

#[cfg(feature = "render")]
fn bench_render_frames(
    ctx: &quadplan::render::GpuContext,
    draw: &quadplan::scene::DrawData,
    camera: &quadplan::scene::OrbitCamera,
    runs: usize,
    msaa: u32,
    label: &str,
) -> Result<()> {
    use quadplan::render::{OffscreenTarget, SceneRenderer, offscreen::OFFSCREEN_FORMAT};
    let (ctx, draw, camera) = (ctx, draw, camera);
    let target = OffscreenTarget::with_samples(ctx, 1280, 720, msaa)?;
    let mut renderer = SceneRenderer::new(&ctx.device, OFFSCREEN_FORMAT, target.samples());
    target.render(ctx, &mut renderer, draw, camera)?; // warm-up: pipeline and shader compilation
    let (mut render_ms, mut readback_ms, mut encode_ms) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..runs {
        let (img, timing) = target.render(ctx, &mut renderer, draw, camera)?;
        render_ms.push(timing.render.as_secs_f64() * 1e3);
        readback_ms.push(timing.readback.as_secs_f64() * 1e3);
        let t0 = Instant::now();
        let mut png = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)?;
        encode_ms.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    outln!(
        "render: 1280x720 full scene of {label} ({} spheres, {} line segments, {} terrain triangles), {}, {}x MSAA",
        draw.opaque_spheres.len() + draw.translucent_spheres.len(),
        draw.lines.len() + draw.translucent_lines.len(),
        renderer.terrain_triangles(),
        ctx.describe(),
        target.samples()
    );
    let (m, lo_ms, hi_ms) = summarize_ms(render_ms);
    outln!("  render (upload + draw + wait), runs {runs}: median {m:.1} ms (min {lo_ms:.1}, max {hi_ms:.1})");
    let (m, lo_ms, hi_ms) = summarize_ms(readback_ms);
    outln!("  readback (copy + map + unpad):  median {m:.1} ms (min {lo_ms:.1}, max {hi_ms:.1})");
    let (m, lo_ms, hi_ms) = summarize_ms(encode_ms);
    outln!("  PNG encode:                      median {m:.1} ms (min {lo_ms:.1}, max {hi_ms:.1})");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_recorded_batches_are_the_candidates_the_run_evaluates() {
        let vehicle = VehicleParams::default();
        let map = Map::builtin(1, vehicle.uav_radius_m()).unwrap();
        let problem = super::super::common::problem_for(map, &vehicle).unwrap();
        for algo in [Algorithm::HhoGwo, Algorithm::Cmaes] {
            let config = OptimizerConfig::new(algo).agents(10).iterations(8).seed(3);
            let batches = recorded_batches(&problem, config.clone()).unwrap();
            let state = plan(&problem, config.parallel(false), None).unwrap().state;
            assert_eq!(batches.iter().map(Vec::len).sum::<usize>(), state.evaluations, "{algo}");
            // The run's best is among them, with the same value.
            let best = batches
                .iter()
                .flatten()
                .map(|x| problem.evaluate(x))
                .fold(f64::INFINITY, f64::min);
            assert_eq!(best.to_bits(), state.best_fitness.to_bits(), "{algo}");
        }
    }
}
