//! The best-known plan of a map, computed apart from any benchmark: many
//! long runs of the recommended planner, the best few polished by a local
//! CMA-ES, the shortest collision-free result kept (`quadplan bench
//! best-known` prints it as a map file's `[best_known]` table).

use rayon::prelude::*;

use super::map::BestKnown;
use super::objective::ObjectiveWeights;
use super::planner::{PlanOutcome, plan};
use super::{PlanSummary, PlanningProblem};
use crate::error::{Error, Result};
use crate::optim::{Algorithm, CmaesParams, OptimizerConfig};

/// A local CMA-ES run from `x`: small steps, one population size, ten times
/// the planning budget (compass search stalls on the penalty's ridges).
pub fn polish(problem: &PlanningProblem, x: &[f64], seed: u64) -> Result<PlanOutcome> {
    let config = OptimizerConfig::new(Algorithm::Cmaes)
        .agents(2)
        .iterations(75_000)
        .seed(seed)
        .parallel(false)
        .cmaes(CmaesParams {
            sigma0_fraction: 0.03,
            lambda_growth: 1.0,
            tol_fun_rel: 1e-12,
            tol_x: 1e-10,
            cooperative: false,
            restart_sigma_fraction: 0.03,
            collapsed_restarts: false,
            stall_generations: 0,
            refine_share: 0.0,
            space_starts: false,
            ..CmaesParams::default()
        })?;
    plan(problem, config, Some(&[x.to_vec(), x.to_vec()]))
}

/// The best-known plan of `problem`: `starts` runs of the recommended
/// planner at ten times the budget, the 8 lowest-cost ones polished, the
/// shortest collision-free result kept.
pub fn compute(problem: &PlanningProblem, starts: u64) -> Result<(BestKnown, PlanSummary)> {
    let runs = (1..=starts)
        .into_par_iter()
        .map(|seed| {
            let config = OptimizerConfig::new(Algorithm::RECOMMENDED)
                .iterations(5009)
                .seed(seed)
                .parallel(false);
            plan(problem, config, None)
        })
        .collect::<Result<Vec<_>>>()?;
    let mut order: Vec<&PlanOutcome> = runs.iter().filter(|r| r.summary.collision_free).collect();
    order.sort_by(|a, b| a.state.best_fitness.total_cmp(&b.state.best_fitness));
    let polished = order
        .par_iter()
        .take(8)
        .enumerate()
        .map(|(k, r)| polish(problem, &r.state.best_position, k as u64 + 1))
        .collect::<Result<Vec<_>>>()?;
    let best = polished
        .iter()
        .chain(order.iter().copied())
        .filter(|r| r.summary.collision_free)
        .min_by(|a, b| a.summary.length_m.total_cmp(&b.summary.length_m))
        .ok_or_else(|| Error::invalid("starts", "no collision-free plan among the starts"))?;
    let s = best.summary.clone();
    Ok((
        BestKnown {
            length_m: s.length_m,
            cost: s.terms.cost,
            min_clearance_m: s.min_clearance_m,
            safety_margin_m: ObjectiveWeights::default().safety_margin_m,
            uav_radius_m: problem.uav_radius_m(),
            method: format!(
                "quadplan bench best-known --starts {starts}: {starts} runs of cma-es (seeds 1-{starts}, 30 agents x \
                 5009 iterations, ten times the planning budget), the 8 lowest-cost ones polished by a local CMA-ES \
                 (sigma 3 % of the range, 150 000 evaluations); the shortest collision-free plan"
            ),
            waypoints_m: s.waypoints_m.to_vec(),
        },
        s,
    ))
}
