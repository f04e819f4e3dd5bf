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

/// One planner's runs: cost (or length) per seed and wall time per run (ms).
struct Runs {
    name: String,
    values: Vec<f64>,
    ms: Vec<f64>,
}

/// Runs `bench spso` over seeds 1..=`seeds` for `algos` (default all five) and SPSO's PSO.
pub fn bench_spso(seeds: u64, algos: &[Algorithm], map: Option<&Path>) -> Result<()> {
    anyhow::ensure!((1..=10_000).contains(&seeds), "--seeds must be 1..=10000, got {seeds}");
    let vehicle = VehicleParams::default();
    let map = load_map(map.unwrap_or(Path::new(SITE)), vehicle.uav_radius_m())?;
    let model = SpsoModel::from_map(&map)?;
    let algos = if algos.is_empty() { &Algorithm::ALL[..] } else { algos };
    let spso = SpsoPsoSettings::default();
    let timed = |f: &dyn Fn() -> Result<f64>| -> Result<(f64, f64)> {
        let t0 = Instant::now();
        let v = f()?;
        Ok((v, t0.elapsed().as_secs_f64() * 1e3))
    };
    let each = |name: &str, run: &(dyn Fn(u64) -> Result<f64> + Sync)| -> Result<Runs> {
        let out: Vec<(f64, f64)> = (1..=seeds)
            .into_par_iter()
            .map(|s| timed(&|| run(s)))
            .collect::<Result<_>>()?;
        Ok(Runs {
            name: name.to_string(),
            values: out.iter().map(|o| o.0).collect(),
            ms: out.iter().map(|o| o.1).collect(),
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
        on_spso.push(each(a.name(), &|s| {
            let state = Run::new(&model, space.clone(), config(s), None)?.run();
            Ok(model.evaluate(&state.best_position))
        })?);
    }
    on_spso.push(each("SPSO's PSO", &|s| {
        Ok(spso_pso(&model, &space, 3, spso, s)?.best_cost)
    })?);
    outln!(
        "SPSO's objective (5 J1 + J2 + 10 J3 + J4) on {}: seeds 1..={seeds}, {} x {} (SPSO_MAIN.m's budget)",
        map.name,
        spso.particles,
        spso.iterations
    );
    table("cost", &on_spso)?;
    // quadplan's own objective on the same site, at the planner's budget.
    let problem = problem_for(map.clone(), &vehicle)?;
    let mut on_j = Vec::new();
    for &a in algos {
        on_j.push(each(a.name(), &|s| {
            let config = OptimizerConfig::new(a)
                .agents(30)
                .iterations(500)
                .seed(s)
                .parallel(false);
            plan_length(&problem, config)
        })?);
    }
    let small = SpsoPsoSettings {
        particles: 30,
        iterations: 500,
        ..spso
    };
    on_j.push(each("SPSO's PSO", &|s| {
        let r = spso_pso(&problem, &problem.space(), 3, small, s)?;
        let summary = problem.summarize(&r.best);
        Ok(if summary.collision_free {
            summary.length_m
        } else {
            f64::INFINITY
        })
    })?);
    outln!(
        "quadplan's objective J on the same site (the terrain along every segment, a UAV radius of {:.3} m, a pick-up on the ground): 30 x 500",
        problem.uav_radius_m()
    );
    table("length m", &on_j)
}

/// The planned length, or +inf where the plan is not collision-free.
fn plan_length(problem: &PlanningProblem, config: OptimizerConfig) -> Result<f64> {
    let s = plan(problem, config, None)?.summary;
    Ok(if s.collision_free { s.length_m } else { f64::INFINITY })
}

/// Prints one row per planner: how many runs found a finite value, then the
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
        let finite = r.values.iter().filter(|v| v.is_finite()).count();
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
