//! `quadplan bench spso`: quadplan's planners and SPSO's own PSO on SPSO's
//! benchmark, on both objectives: SPSO's cost (its MyCost.m, at its budget
//! of 500 particles x 200 iterations) and quadplan's own J on the same site
//! (the corrected problem: the terrain along every segment, the UAV's
//! radius, a pick-up on the ground; at the planner's budget of 30 x 500).

use std::path::Path;
use std::time::Instant;

use anyhow::Result;
use rayon::prelude::*;

use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, Objective, OptimizerConfig, Run};
use quadplan::planning::spso::SpsoModel;
use quadplan::planning::spso_pso::{SpsoPsoSettings, spso_pso};
use quadplan::planning::{PlanningProblem, plan};
use quadplan::stats::quantile;

use super::common::{load_map, problem_for};

/// The site SPSO's scenario is laid on.
const SITE: &str = "maps/sites/spso-christmas-island.toml";

/// One planner's runs: cost (or length) per seed, how many are feasible,
/// wall time per run (ms), and the best seed's vector (empty where not kept).
struct Runs {
    name: String,
    values: Vec<f64>,
    feasible: usize,
    ms: Vec<f64>,
    best: Vec<f64>,
}

/// A run's value and, where it is drawn, its vector.
type Outcome = Result<(f64, Vec<f64>)>;

/// Runs `bench spso` over seeds 1..=`seeds` for `algos` (default all five)
/// and SPSO's PSO; with `shot`, renders each one's best path on SPSO's cost.
pub fn bench_spso(seeds: u64, algos: &[Algorithm], map: Option<&Path>, shot: Option<&Path>) -> Result<()> {
    anyhow::ensure!((1..=10_000).contains(&seeds), "--seeds must be 1..=10000, got {seeds}");
    let vehicle = VehicleParams::default();
    let map = load_map(map.unwrap_or(Path::new(SITE)), vehicle.uav_radius_m())?;
    let model = SpsoModel::from_map(&map)?;
    let algos = if algos.is_empty() { &Algorithm::ALL[..] } else { algos };
    let spso = SpsoPsoSettings::default();
    // A run on the benchmark is feasible with no term at the penalty (or +inf);
    // on J, with a finite (collision-free) length.
    let on_benchmark = |_: f64, x: &[f64]| model.feasible(&model.decode(x));
    let on_paper = |v: f64, _: &[f64]| v.is_finite();
    let each = |name: &str, run: &(dyn Fn(u64) -> Outcome + Sync), ok: &dyn Fn(f64, &[f64]) -> bool| -> Result<Runs> {
        let out: Vec<(f64, Vec<f64>, f64)> = (1..=seeds)
            .into_par_iter()
            .map(|s| {
                let t0 = Instant::now();
                let (v, x) = run(s)?;
                Ok((v, x, t0.elapsed().as_secs_f64() * 1e3))
            })
            .collect::<Result<_>>()?;
        let best = out
            .iter()
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|o| o.1.clone())
            .unwrap_or_default();
        Ok(Runs {
            name: name.to_string(),
            values: out.iter().map(|o| o.0).collect(),
            feasible: out.iter().filter(|o| ok(o.0, &o.1)).count(),
            ms: out.iter().map(|o| o.2).collect(),
            best,
        })
    };
    // SPSO's objective at SPSO's budget: 500 x (200 + 1) evaluations.
    let space = model.search_space();
    let mut on_spso = Vec::new();
    for &a in algos {
        let config = |s: u64| {
            OptimizerConfig::new(a)
                .agents(spso.particles)
                .iterations(spso.iterations)
                .seed(s)
                .parallel(false)
        };
        on_spso.push(each(
            a.name(),
            &|s| {
                let state = Run::new(&model, space.clone(), config(s), None)?.run();
                Ok((model.evaluate(&state.best_position), state.best_position))
            },
            &on_benchmark,
        )?);
    }
    on_spso.push(each(
        "SPSO's PSO",
        &|s| {
            let r = spso_pso(&model, &space, 3, spso, s)?;
            Ok((r.best_cost, r.best))
        },
        &on_benchmark,
    )?);
    outln!(
        "{} on {}: seeds 1..={seeds}, {} x {} (SPSO_MAIN.m's budget)",
        model.objective_name().1,
        map.name,
        spso.particles,
        spso.iterations
    );
    table("cost", &on_spso)?;
    if let Some(path) = shot {
        shot_paths(&map, &model, &on_spso, algos, path)?;
    }
    // quadplan's own objective on the same site, at the planner's budget.
    let problem = problem_for(map.clone(), &vehicle)?;
    let mut on_j = Vec::new();
    for &a in algos {
        on_j.push(each(
            a.name(),
            &|s| {
                let config = OptimizerConfig::new(a)
                    .agents(30)
                    .iterations(500)
                    .seed(s)
                    .parallel(false);
                Ok((plan_length(&problem, config)?, Vec::new()))
            },
            &on_paper,
        )?);
    }
    let small = SpsoPsoSettings {
        particles: 30,
        iterations: 500,
        ..spso
    };
    on_j.push(each(
        "SPSO's PSO",
        &|s| {
            let r = spso_pso(&problem, &problem.space(), 3, small, s)?;
            let summary = problem.summarize(&r.best);
            let length = if summary.collision_free {
                summary.length_m
            } else {
                f64::INFINITY
            };
            Ok((length, Vec::new()))
        },
        &on_paper,
    )?);
    outln!(
        "quadplan's objective J on the same site (the terrain along every segment, a UAV radius of {:.3} m, a pick-up on the ground): 30 x 500",
        problem.uav_radius_m()
    );
    table("length m", &on_j)
}

/// Renders SPSO's site with each planner's best path on SPSO's cost, in its
/// algorithm's colour (SPSO's PSO in black), to the PNG `path`.
#[cfg(feature = "render")]
fn shot_paths(
    map: &quadplan::planning::Map,
    model: &SpsoModel,
    runs: &[Runs],
    algos: &[Algorithm],
    path: &Path,
) -> Result<()> {
    use quadplan::render::{GpuContext, OffscreenTarget, SceneRenderer, offscreen::OFFSCREEN_FORMAT, save_png};
    use quadplan::scene::compose::scene_frame;
    use quadplan::scene::{OrbitCamera, map_extent, palette};
    let vehicle = VehicleParams::default();
    let mut b = scene_frame(map, vehicle.uav_radius_m(), 1.0);
    for (k, r) in runs.iter().enumerate() {
        let Some(points) = (r.best.len() == quadplan::planning::spso::DIMENSION)
            .then(|| model.path_above_sea(&model.decode(&r.best)))
            .flatten()
        else {
            continue;
        };
        let color = algos
            .get(k)
            .map_or(palette::srgb(20, 20, 20, 1.0), |&a| palette::algorithm(a));
        let line: Vec<glam::DVec3> = points.iter().map(|p| glam::DVec3::from_array(*p)).collect();
        b.polyline(&line, 3.0, color);
    }
    let (lo, hi) = map_extent(map);
    let camera = super::screenshot::parse_camera("-110,38,1150", OrbitCamera::framing(lo, hi))?;
    let ctx = GpuContext::headless()?;
    let target = OffscreenTarget::new(&ctx, 1280, 720)?;
    let mut renderer = SceneRenderer::new(&ctx.device, OFFSCREEN_FORMAT, target.samples());
    let (img, _) = target.render(&ctx, &mut renderer, &b.finish(), &camera)?;
    save_png(&img, path)?;
    note!("wrote {} (1280x720, {})", path.display(), ctx.describe());
    Ok(())
}

#[cfg(not(feature = "render"))]
fn shot_paths(_: &quadplan::planning::Map, _: &SpsoModel, _: &[Runs], _: &[Algorithm], path: &Path) -> Result<()> {
    anyhow::bail!("--shot {}: this build has no renderer (feature render)", path.display())
}

/// The planned length, or +inf where the plan is not collision-free.
fn plan_length(problem: &PlanningProblem, config: OptimizerConfig) -> Result<f64> {
    let s = plan(problem, config, None)?.summary;
    Ok(if s.collision_free { s.length_m } else { f64::INFINITY })
}

/// Prints one row per planner: how many runs are feasible, then the
/// best, median and worst over all runs (an infeasible run counts as +inf),
/// and the median wall time.
fn table(what: &str, rows: &[Runs]) -> Result<()> {
    outln!(
        "  {:<12} {:>9} {:>12} {:>12} {:>12} {:>10}",
        "planner",
        "feasible",
        format!("best {what}"),
        "median",
        "worst",
        "median ms"
    );
    for r in rows {
        let finite = r.feasible;
        // Order statistics that keep +inf (an infeasible run) as the largest value.
        let mut sorted = r.values.clone();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        };
        let (best, worst) = (sorted[0], sorted[n - 1]);
        outln!(
            "  {:<12} {:>5}/{:<3} {best:>12.3} {median:>12.3} {worst:>12.3} {:>10.0}",
            r.name,
            finite,
            r.values.len(),
            quantile(&r.ms, 0.5)
        );
    }
    Ok(())
}
