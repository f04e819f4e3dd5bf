//! Running an optimiser on the planning problem.

use super::objective::{PlanSummary, PlanningProblem};
use super::roadmap::{RoadmapParams, roadmap_starts};
use crate::error::Result;
use crate::optim::problem::ObjectiveRef;
use crate::optim::{Algorithm, Objective, OptimizerConfig, Run, SearchSpace, State};

/// A finished plan: the checked result and the optimiser's final state.
#[derive(Clone, Debug)]
pub struct PlanOutcome {
    /// The best plan found, decoded and checked exactly.
    pub summary: PlanSummary,
    /// The optimiser's final state (population, convergence history, evaluations).
    pub state: State,
}

/// Plans with `config`, warm-started from `initial` decision vectors, or by
/// default from [`straight_line_population`] (the same start for every
/// algorithm with the same seed and population size).
pub fn plan(problem: &PlanningProblem, config: OptimizerConfig, initial: Option<&[Vec<f64>]>) -> Result<PlanOutcome> {
    let state = start(problem, config, initial)?.run();
    Ok(PlanOutcome {
        summary: problem.summarize(&state.best_position),
        state,
    })
}

/// A run on the planning problem, not yet stepped: what the app steps one
/// iteration per frame. Starts like [`plan`].
pub fn start<'a>(
    problem: &'a PlanningProblem,
    config: OptimizerConfig,
    initial: Option<&[Vec<f64>]>,
) -> Result<Run<'a, PlanningProblem>> {
    start_on(problem, problem, config, initial)
}

/// Like [`start`], with the run's evaluations sent to `objective`: a wrapper
/// of `problem` (the benchmark's, which records the batches a run asks for).
/// Start population and box are `problem`'s, as in [`start`].
pub fn start_on<'a, O: Objective + ?Sized>(
    objective: &'a O,
    problem: &PlanningProblem,
    config: OptimizerConfig,
    initial: Option<&[Vec<f64>]>,
) -> Result<Run<'a, O>> {
    let initial = initial_or_default(problem, &config, initial);
    let space = space_for(problem, &config)?;
    Run::new(objective, space, config, Some(&initial))
}

/// Like [`start`], on a shared problem: the run owns its share and can be
/// kept across frames (the web app steps it a few iterations per frame).
pub fn start_shared(
    problem: std::sync::Arc<PlanningProblem>,
    config: OptimizerConfig,
    initial: Option<&[Vec<f64>]>,
) -> Result<Run<'static, PlanningProblem>> {
    let initial = initial_or_default(&problem, &config, initial);
    let space = space_for(&problem, &config)?;
    Run::with_ref(ObjectiveRef::Shared(problem), space, config, Some(&initial))
}

/// The problem's box, with the routes of the run's roadmaps as starts
/// when the method takes them (the recommended planner; the paper's
/// methods search the plain box).
fn space_for(problem: &PlanningProblem, config: &OptimizerConfig) -> Result<SearchSpace> {
    let space = problem.space();
    if config.algorithm != Algorithm::Cmaes || !config.cmaes_params().space_starts {
        return Ok(space);
    }
    let starts = roadmap_starts(
        problem.map(),
        problem.inflate_m(),
        &RoadmapParams::default(),
        config.seed,
    );
    space.with_starts(starts)
}

fn initial_or_default(
    problem: &PlanningProblem,
    config: &OptimizerConfig,
    initial: Option<&[Vec<f64>]>,
) -> Vec<Vec<f64>> {
    match initial {
        Some(i) => i.to_vec(),
        None => straight_line_population(problem, config.agents, config.seed),
    }
}

/// A starting population for path planning: every agent starts on the
/// straight lines start -> hold -> release (free waypoints at 1/4, 2/4, 3/4
/// of each line), displaced by Gaussian noise whose spread grows from 0.5 m
/// for the first agent to half the box's largest side for the last, so the
/// swarm holds both near-straight paths and wide detours. Clamped into the box.
pub fn straight_line_population(problem: &PlanningProblem, agents: usize, seed: u64) -> Vec<Vec<f64>> {
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    let m = &problem.map().mission;
    let b = &problem.map().bounds;
    let span = (b.max_m - b.min_m).max_element();
    // A stream of its own, so the optimiser's stream is the same with or without this start.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x005e_ed1a_7e0f_9a7b);
    let space = problem.space();
    (0..agents)
        .map(|k| {
            let frac = if agents > 1 {
                k as f64 / (agents - 1) as f64
            } else {
                0.0
            };
            let sigma = 0.5 + frac * (0.5 * span - 0.5);
            let mut x = Vec::with_capacity(18);
            for (a, c) in [(m.start_m, m.hold_m), (m.hold_m, m.release_m)] {
                for i in 1..=3 {
                    let p = a.lerp(c, i as f64 / 4.0);
                    for axis in 0..3 {
                        let n: f64 = StandardNormal.sample(&mut rng);
                        x.push(p[axis] + sigma * n);
                    }
                }
            }
            space.clamp(&mut x);
            x
        })
        .collect()
}
