//! `quadplan bench`: benchmark figures printed as medians (not timed tests).

use std::time::Instant;

use anyhow::Result;

use quadplan::control::SensorNoise;
use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, Objective, OptimizerConfig};
use quadplan::planning::Map;
use quadplan::planning::{PlanningProblem, plan};
use quadplan::sim::{FlightConfig, fly_mission};
use rayon::prelude::*;

/// Arguments of `bench`.
#[derive(Debug, Clone, clap::Args)]
pub struct BenchArgs {
    /// Which benchmark.
    #[arg(value_enum, default_value_t = BenchKind::Flight)]
    pub kind: BenchKind,
    /// Repetitions; the median is reported.
    #[arg(long, default_value_t = 21)]
    pub runs: usize,
    /// Seeds per map and algorithm for `quality`.
    #[arg(long, default_value_t = 100)]
    pub seeds: u64,
}

/// Available benchmarks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchKind {
    /// The paper's map-1 hybrid mission at 1 kHz with control, sensors and filters.
    Flight,
    /// One plan of map 1 (hybrid, 30 x 500) on one thread.
    Plan,
    /// Planning quality: each algorithm's median length over --seeds seeds
    /// against the best-known path of each map (long runs + local polish).
    Quality,
    /// A 1280x720 off-screen frame of the full scene: render and readback times.
    #[cfg(feature = "render")]
    Render,
}

/// Median and spread of a list of durations (ms).
pub fn summarize_ms(mut samples: Vec<f64>) -> (f64, f64, f64) {
    samples.sort_by(f64::total_cmp);
    let n = samples.len();
    if n == 0 {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let median = if n % 2 == 1 {
        samples[n / 2]
    } else {
        0.5 * (samples[n / 2 - 1] + samples[n / 2])
    };
    (median, samples[0], samples[n - 1])
}

/// Runs `bench`.
pub fn run(args: &BenchArgs) -> Result<()> {
    anyhow::ensure!(args.runs >= 1, "--runs must be at least 1");
    match args.kind {
        BenchKind::Flight => bench_flight(args.runs),
        BenchKind::Plan => bench_plan(args.runs),
        BenchKind::Quality => bench_quality(args.seeds),
        #[cfg(feature = "render")]
        BenchKind::Render => bench_render(args.runs),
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
    println!(
        "flight: map 1 hybrid waypoints, {:.1} s mission, {steps} steps at {:.0} Hz, sensors + Kalman + cascade, one thread",
        first.mission_time_s,
        1.0 / cfg.dt_s
    );
    println!(
        "  runs {runs}: median {median:.2} ms (min {min:.2}, max {max:.2}), {:.0} x real time, {:.0} ns/step",
        first.mission_time_s * 1e3 / median,
        median * 1e6 / steps
    );
    Ok(())
}

fn bench_plan(runs: usize) -> Result<()> {
    let vehicle = VehicleParams::default();
    let problem = super::plan::problem_for(Map::builtin(1, vehicle.uav_radius_m())?, &vehicle)?;
    let mut times = Vec::with_capacity(runs);
    let mut evals = 0;
    for seed in 0..=runs as u64 {
        let mut config = OptimizerConfig::new(Algorithm::HhoGwo).seed(seed);
        config.parallel = false;
        let t0 = Instant::now();
        let out = plan(&problem, config, None)?;
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        evals = out.state.evaluations;
        if seed > 0 {
            times.push(ms); // seed 0 is the warm-up
        }
    }
    let (median, min, max) = summarize_ms(times);
    println!("plan: map 1, hho-gwo, 30 agents x 500 iterations = {evals} evaluations, one thread");
    println!(
        "  runs {runs}: median {median:.1} ms (min {min:.1}, max {max:.1}), {:.2} us per evaluation",
        median * 1e3 / evals as f64
    );
    Ok(())
}

/// Compass search from `x`: tries +-step on every coordinate, keeps any
/// improvement, halves the step when none helps, stops below `min_step`.
fn polish(problem: &PlanningProblem, mut x: Vec<f64>, mut step: f64, min_step: f64) -> Vec<f64> {
    let space = problem.space();
    let mut f = problem.evaluate(&x);
    while step > min_step {
        let mut improved = false;
        for j in 0..x.len() {
            for dir in [1.0, -1.0] {
                let mut y = x.clone();
                y[j] += dir * step;
                space.clamp(&mut y);
                let fy = problem.evaluate(&y);
                if fy < f {
                    (x, f, improved) = (y, fy, true);
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    x
}

/// Length of the plan at `x` after compass polish, if it is collision-free.
fn polished_length(problem: &PlanningProblem, x: Vec<f64>) -> f64 {
    let s = problem.summarize(&polish(problem, x, 0.5, 1e-5));
    if s.collision_free { s.length_m } else { f64::INFINITY }
}

/// Long runs of every algorithm from several seeds, each polished by compass
/// search: the shortest collision-free length they reach.
fn long_runs_best(problem: &PlanningProblem) -> Result<f64> {
    let candidates: Vec<(Algorithm, u64)> = Algorithm::ALL
        .iter()
        .flat_map(|&a| (1000..1004).map(move |s| (a, s)))
        .collect();
    let lengths = candidates
        .par_iter()
        .map(|&(algo, seed)| -> Result<f64> {
            let mut config = OptimizerConfig::new(algo).agents(60).iterations(2000).seed(seed);
            config.parallel = false;
            let out = plan(problem, config, None)?;
            Ok(polished_length(problem, out.state.best_position))
        })
        .collect::<Result<Vec<f64>>>()?;
    Ok(lengths.into_iter().fold(f64::INFINITY, f64::min))
}

/// One benchmark run: planned length, collision-free, best decision vector.
type QualityRun = (f64, bool, Vec<f64>);

fn bench_quality(seeds: u64) -> Result<()> {
    anyhow::ensure!(seeds >= 1, "--seeds must be at least 1");
    let vehicle = VehicleParams::default();
    println!(
        "quality: median planned length over seeds 1..={seeds} (30 agents x 500 iterations) vs the best-known \
         collision-free path: the shortest of 16 long runs (60 x 2000) and of the 8 best benchmark runs, \
         each polished by compass search; same objective and 0.2 m margin"
    );
    println!(
        "{:<6} {:<8} {:>10} {:>10} {:>9} {:>8} {:>8}",
        "map", "algo", "median m", "best m", "vs known", "free", "known m"
    );
    for n in 1..=3 {
        let problem = super::plan::problem_for(Map::builtin(n, vehicle.uav_radius_m())?, &vehicle)?;
        let mut runs: Vec<(Algorithm, Vec<QualityRun>)> = Vec::new();
        for algo in Algorithm::ALL {
            let r = (1..=seeds)
                .into_par_iter()
                .map(|seed| -> Result<QualityRun> {
                    let mut config = OptimizerConfig::new(algo).seed(seed);
                    config.parallel = false;
                    let out = plan(&problem, config, None)?;
                    Ok((
                        out.summary.length_m,
                        out.summary.collision_free,
                        out.state.best_position,
                    ))
                })
                .collect::<Result<Vec<_>>>()?;
            runs.push((algo, r));
        }
        let t0 = Instant::now();
        let mut best_runs: Vec<&QualityRun> = runs.iter().flat_map(|(_, r)| r).filter(|r| r.1).collect();
        best_runs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let from_runs = best_runs
            .par_iter()
            .take(8)
            .map(|r| polished_length(&problem, r.2.clone()).min(r.0))
            .reduce(|| f64::INFINITY, f64::min);
        let known = long_runs_best(&problem)?.min(from_runs);
        let known_s = t0.elapsed().as_secs_f64();
        for (algo, r) in &runs {
            let lengths: Vec<f64> = r.iter().map(|r| r.0).collect();
            let free = r.iter().filter(|r| r.1).count();
            let median = super::reproduce::median(&lengths);
            let best = lengths.iter().cloned().fold(f64::INFINITY, f64::min);
            println!(
                "map{n:<3} {:<8} {median:>10.3} {best:>10.3} {:>8.2}% {:>4}/{seeds} {known:>8.3}",
                algo.name(),
                (median / known - 1.0) * 100.0,
                free
            );
        }
        println!("  (best-known search took {known_s:.1} s)");
    }
    Ok(())
}

#[cfg(feature = "render")]
fn bench_render(runs: usize) -> Result<()> {
    use glam::DQuat;
    use quadplan::render::GpuContext;
    use quadplan::scene::compose::{QUAD_DRAW_SCALE, TRAIL_RED_AT_M, coarse_path};
    use quadplan::scene::{OrbitCamera, SceneBuilder, map_extent};

    let vehicle = VehicleParams::default();
    let map = Map::builtin(1, vehicle.uav_radius_m())?;
    let problem = super::plan::problem_for(map.clone(), &vehicle)?;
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
        bench_render_frames(&ctx, &draw, &camera, runs, msaa)?;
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
    println!(
        "render: 1280x720 full scene ({} spheres, {} line segments), {}, {}x MSAA",
        draw.opaque_spheres.len() + draw.translucent_spheres.len(),
        draw.lines.len() + draw.translucent_lines.len(),
        ctx.describe(),
        target.samples()
    );
    let (m, lo_ms, hi_ms) = summarize_ms(render_ms);
    println!("  render (upload + draw + wait), runs {runs}: median {m:.1} ms (min {lo_ms:.1}, max {hi_ms:.1})");
    let (m, lo_ms, hi_ms) = summarize_ms(readback_ms);
    println!("  readback (copy + map + unpad):  median {m:.1} ms (min {lo_ms:.1}, max {hi_ms:.1})");
    let (m, lo_ms, hi_ms) = summarize_ms(encode_ms);
    println!("  PNG encode:                      median {m:.1} ms (min {lo_ms:.1}, max {hi_ms:.1})");
    Ok(())
}
