//! `quadplan screenshot`: render a stage off-screen (no window, no GPU needed) to a PNG.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};

use quadplan::model::VehicleParams;
use quadplan::optim::Algorithm;
use quadplan::planning::{PlanningProblem, planner};
use quadplan::render::{GpuContext, OffscreenTarget, SceneRenderer, save_png};
use quadplan::scene::compose::{flight_frame, mission_frame, path_frame, scene_frame, swarm_frame};
use quadplan::scene::{DrawData, OrbitCamera, Stage, map_extent};
use quadplan::sim::FlightConfig;
use quadplan::sim::replan::world::TubeRecorder;
use quadplan::sim::replan::{ReplanConfig, fly_plan, fly_replanning_fed};

use super::common::load_map;
use super::common::{parse_algorithm, problem_for};
use super::plan::PlanOptions;

/// Arguments of `screenshot`.
#[derive(Debug, Clone, clap::Args)]
pub struct ScreenshotArgs {
    /// Map file.
    #[arg(long, default_value = "maps/map1.toml")]
    pub map: PathBuf,
    /// Optimiser for the swarm, path and flight stages.
    #[arg(long, default_value = "cma-es", value_parser = parse_algorithm, num_args = 0..=1, default_missing_value = "cma-es")]
    pub algo: Algorithm,
    /// Optimiser seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// scene | swarm | path | flight | mission (the plan beside its exported mission's straight lines).
    #[arg(long, default_value = "path")]
    pub stage: String,
    /// Image size WIDTHxHEIGHT in pixels.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// Camera yaw,pitch,distance (degrees, degrees, metres); default frames the map.
    #[arg(long, allow_hyphen_values = true)]
    pub camera: Option<String>,
    /// Flight stage: time of the frame (s); default: halfway from pick-up to release.
    #[arg(long)]
    pub time: Option<f64>,
    /// Output PNG.
    #[arg(long)]
    pub out: PathBuf,
}

/// Parses `WIDTHxHEIGHT`.
pub fn parse_size(s: &str) -> Result<(u32, u32)> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .with_context(|| format!("--size {s:?}: expected WIDTHxHEIGHT, e.g. 1280x720"))?;
    let w: u32 = w
        .trim()
        .parse()
        .with_context(|| format!("--size {s:?}: width is not a whole number"))?;
    let h: u32 = h
        .trim()
        .parse()
        .with_context(|| format!("--size {s:?}: height is not a whole number"))?;
    if !(16..=8192).contains(&w) || !(16..=8192).contains(&h) {
        bail!("--size {s:?}: each side must be 16..=8192 px");
    }
    Ok((w, h))
}

/// Applies `yaw,pitch,dist` (degrees, degrees, metres) to a camera.
pub fn parse_camera(s: &str, mut cam: OrbitCamera) -> Result<OrbitCamera> {
    let v: Vec<f32> = s
        .split(',')
        .map(|p| p.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--camera {s:?}: expected yaw,pitch,distance numbers"))?;
    let [yaw, pitch, dist] = v[..] else {
        bail!("--camera {s:?}: expected three numbers yaw,pitch,distance");
    };
    if !(yaw.is_finite() && pitch.is_finite() && dist.is_finite() && dist > 0.0 && pitch.abs() < 89.0) {
        bail!("--camera {s:?}: need finite angles, |pitch| < 89 degrees and distance > 0");
    }
    cam.yaw_rad = yaw.to_radians();
    cam.pitch_rad = pitch.to_radians();
    cam.distance_m = dist;
    Ok(cam)
}

/// Builds the frame of `stage` (planning and flying as needed).
pub fn build_stage(
    problem: &PlanningProblem,
    vehicle: &VehicleParams,
    opts: &PlanOptions,
    stage: Stage,
    time: Option<f64>,
    px_scale: f32,
) -> Result<DrawData> {
    let map = problem.map();
    Ok(match stage {
        Stage::Scene => scene_frame(map, vehicle.uav_radius_m(), px_scale).finish(),
        Stage::Swarm => {
            // Mid-run: a quarter of the budget, where the swarm is still spread.
            let mut run = planner::start(problem, opts.config()?, None)?;
            let budget = run.state().budget;
            while run.state().evaluations < budget / 4 && run.step() {}
            swarm_frame(problem, run.state(), px_scale)
        }
        Stage::Path | Stage::Flight | Stage::Mission => {
            let out = planner::plan(problem, opts.config()?, None)?;
            if stage == Stage::Path {
                path_frame(map, vehicle.uav_radius_m(), &out.summary, px_scale)
            } else if stage == Stage::Mission {
                let mission = super::export::mission_of(
                    map,
                    &out.summary.waypoints_m,
                    quadplan::autopilot::End::Hover,
                    problem.safety_margin_m(),
                )?;
                mission_frame(map, vehicle.uav_radius_m(), &out.summary, &mission.path_m, px_scale)
            } else {
                // A map with moving obstacles is flown with replanning, as
                // `fly_plan` flies it, and the tubes predicted at the frame's
                // moment are drawn.
                let t0 = std::time::Instant::now();
                let clock_ms = || t0.elapsed().as_secs_f64() * 1e3;
                let config = FlightConfig {
                    seed: opts.seed,
                    ..FlightConfig::default()
                };
                let mut tubes = TubeRecorder::new(0.1);
                let (flight, mut trace) = if map.moving_obstacles.is_empty() {
                    fly_plan(vehicle, map, &out.summary.waypoints_m, &config, &clock_ms)?
                } else {
                    let problem = PlanningProblem::new(
                        map.clone(),
                        vehicle,
                        config.reference.cruise_speed_m_s,
                        Default::default(),
                    )?;
                    let cfg = ReplanConfig::default();
                    let f = fly_replanning_fed(
                        vehicle,
                        &problem,
                        &out.summary.waypoints_m,
                        &config,
                        &cfg,
                        &clock_ms,
                        &mut tubes,
                    )?;
                    let trace = f.trace(&cfg);
                    (f.report, Some(trace))
                };
                let t = time.unwrap_or(0.5 * (flight.hold_time_s + flight.release_time_s));
                if !(t.is_finite() && t >= 0.0) {
                    bail!("--time {t}: must be a time >= 0 s");
                }
                if let Some(trace) = &mut trace {
                    trace.tubes = tubes.at(t);
                }
                flight_frame(map, vehicle, &out.summary, &flight, trace.as_ref(), t, px_scale)
            }
        }
    })
}

/// Runs `screenshot`.
pub fn run(args: &ScreenshotArgs) -> Result<()> {
    let stage: Stage = args.stage.parse()?;
    let (w, h) = parse_size(&args.size)?;
    if args
        .out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
        != Some("png")
    {
        bail!("--out {}: the output must be a .png file", args.out.display());
    }
    let vehicle = VehicleParams::default();
    let map = load_map(&args.map, vehicle.uav_radius_m())?;
    let (lo, hi) = map_extent(&map);
    let mut camera = OrbitCamera::framing(lo, hi);
    if let Some(c) = &args.camera {
        camera = parse_camera(c, camera)?;
    }
    let problem = problem_for(map, &vehicle)?;
    let opts = PlanOptions {
        seed: args.seed,
        ..PlanOptions::new(args.algo)
    };
    let px_scale = (h as f32 / 720.0).max(0.5);
    let draw = build_stage(&problem, &vehicle, &opts, stage, args.time, px_scale)?;
    let ctx = GpuContext::headless()?;
    let target = OffscreenTarget::new(&ctx, w, h)?;
    let mut renderer = SceneRenderer::new(
        &ctx.device,
        quadplan::render::offscreen::OFFSCREEN_FORMAT,
        target.samples(),
    );
    let (img, _) = target.render(&ctx, &mut renderer, &draw, &camera)?;
    save_png(&img, &args.out).with_context(|| format!("cannot write {}", args.out.display()))?;
    summary!(
        "wrote {} ({w}x{h}, {}, {}x MSAA)",
        args.out.display(),
        ctx.describe(),
        target.samples()
    );
    Ok(())
}
