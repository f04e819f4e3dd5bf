//! Cooperative CMA-ES with restarts: the recommended planner.
//!
//! The covariance matrix adaptation evolution strategy of Hansen and
//! Ostermeier (2001), with the default parameters and update equations of
//! Hansen, "The CMA Evolution Strategy: A Tutorial" (arXiv:1604.00772, 2016)
//! and its active covariance update (Jastrebski and Arnold 2006), run
//! - **cooperatively** over the search space's groups of coordinates
//!   ([`SearchSpace::with_groups`]; the planner's two legs), after Potter
//!   and De Jong, "A cooperative coevolutionary approach to function
//!   optimization" (PPSN 1994), with CMA-ES as the optimiser of each group
//!   as in Mei, Omidvar, Li and Yao, "A competitive divide-and-conquer
//!   algorithm for unconstrained large-scale black-box optimization" (ACM
//!   TOMS 2016): one run per group, the groups taking turns a generation
//!   each, every candidate completed with the best point found so far;
//! - with **restarts** (Auger and Hansen, CEC 2005; Hansen, "Benchmarking a
//!   BI-population CMA-ES", GECCO 2009): when a group's run has converged it
//!   starts again elsewhere, here in the small-population regime of
//!   BIPOP-CMA-ES (the default population, a smaller first step), so a
//!   budget of 15 030 evaluations holds a dozen restarts per group; the
//!   first restarts of each group start from the search space's starts
//!   ([`SearchSpace::with_starts`]: for planning, the routes of
//!   probabilistic roadmaps, `planning::roadmap`) with small steps, the
//!   later ones at random points;
//! - and a last **local phase**: over the final share of the budget each
//!   group restarts once more from the best point with small steps (a run
//!   that holds the best point goes on instead).
//!
//! Without groups it is one CMA-ES run with the same restarts and local
//! phase.
//!
//! Why this method: CMA-ES is invariant under translations, rotations and
//! rescalings of the search space and under order-preserving transformations
//! of the objective, so it has none of the pull towards the origin of the
//! coordinates that the original GWO and HHO update rules carry. It works in
//! the box's own coordinates u = (x - lower) / (upper - lower), so moving a
//! map as a whole changes none of its decisions. On the planning maps the
//! gap to the best-known path is a matter of which way around the obstacles
//! each leg goes; the legs hardly interact (with both clear, J is one term
//! per leg), so searching them apart finds the right way for each leg far
//! more often than searching the 18 numbers at once. Restarts put every
//! waypoint of the group at one random point of the box (a leg bent once,
//! when the space is a list of points, [`SearchSpace::with_point_dim`]):
//! three independent random waypoints make zigzags that the largest basin
//! swallows, while a bend at a random point tries the ways around the
//! obstacles evenly. Some ways are too narrow for random restarts to find
//! (map 2's second leg climbs the crease where two obstacles overlap): a
//! roadmap built on the map's geometry finds them, and its routes, given as
//! starts, are polished first. The measured effect of each choice is in
//! `docs/explanation/paper-notes.md`.
//!
//! Other choices:
//! - the first run starts at the best point of the evaluated initial
//!   population (for planning, the straight-line start every algorithm
//!   gets), with `sigma0_fraction`; restarts use `restart_sigma_fraction`;
//! - a run still `stall_gap_rel` above the best point after
//!   `stall_generations` generations is given up as a worse basin;
//! - the box is handled by evaluating the point clamped into it and adding a
//!   quadratic penalty on the distance clamped away (a simple form of the
//!   boundary handling in Hansen's tutorial, Appendix B); the population
//!   shown and the best point kept are always inside the box, with their
//!   true objective values;
//! - the eigendecomposition of C is refreshed every
//!   lambda / ((c1 + c_mu) n 10) generations. That is the bound of the
//!   tutorial's lazy update (its `purecmaes.m`), but the tutorial counts it
//!   in evaluations, so this refreshes lambda times less often: every third
//!   generation for the planner's 9-coordinate legs, where the tutorial
//!   would refresh every generation. All measured quality figures are with
//!   this rule.

use nalgebra::DVector;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::best::Best;
pub use super::cmaes_params::CmaesParams;
use super::cmaes_strategy::Strategy;
use super::engine::{Engine, Step};
use super::problem::SearchSpace;
use super::state::Leaders;

/// One group of coordinates and the CMA-ES run that moves it.
#[derive(Clone, Debug)]
struct Block {
    range: std::ops::Range<usize>,
    run: Strategy,
    /// The run is the local phase's (it restarts only from the best point).
    local: bool,
    /// How many of the space's starts this group's restarts have taken.
    starts_taken: usize,
}

impl Block {
    /// The run's best value so far.
    fn run_best(&self) -> f64 {
        self.run.recent_best.iter().copied().fold(f64::INFINITY, f64::min)
    }
}

/// The method's state beside the population: one run per group of
/// coordinates (one group unless the space is grouped and `cooperative`).
#[derive(Clone, Debug)]
pub struct Cmaes {
    params: CmaesParams,
    blocks: Vec<Block>,
    /// The block the next generation moves.
    active: usize,
    /// Coordinates per point of the space, for collapsed restarts.
    point_dim: Option<usize>,
    /// The space's starts in unit coordinates, taken by restarts first.
    starts: Vec<DVector<f64>>,
    /// Buffers one generation reuses: so that a step allocates nothing per candidate.
    scratch: Scratch,
}

/// Buffers of one generation, kept between steps.
#[derive(Clone, Debug, Default)]
struct Scratch {
    /// The steps y = B D z drawn for the active run.
    steps: Vec<DVector<f64>>,
    /// One draw z.
    z: DVector<f64>,
    /// The mean moved by one step, before and after clamping into the unit box.
    moved: DVector<f64>,
    clamped: DVector<f64>,
    /// The candidates in the search space's coordinates.
    candidates: Vec<Vec<f64>>,
    /// Squared distance each candidate was clamped by (unit coordinates).
    excess_sq: Vec<f64>,
}

impl Cmaes {
    /// Starts the first run of each group at the best point of an evaluated population.
    pub fn new(params: CmaesParams, space: &SearchSpace, best: &Best) -> Self {
        let mean = to_unit(space, &best.position);
        let ranges = if params.cooperative {
            space.groups()
        } else {
            std::iter::once(0..space.dim()).collect()
        };
        let blocks = ranges
            .into_iter()
            .map(|range| Block {
                run: Strategy::at(&mean, &range, params.sigma0_fraction, &params),
                range,
                local: false,
                starts_taken: 0,
            })
            .collect();
        Self {
            params,
            blocks,
            active: 0,
            point_dim: space.point_dim().filter(|_| params.collapsed_restarts),
            starts: if params.space_starts {
                space.starts().iter().map(|x| to_unit(space, x)).collect()
            } else {
                Vec::new()
            },
            scratch: Scratch::default(),
        }
    }

    /// A new run of the active block at the next of the space's starts, or
    /// at a random start, `lambda_growth` times the population.
    fn restart(&mut self, rng: &mut ChaCha8Rng) {
        let p = self.params;
        let block = &mut self.blocks[self.active];
        if let Some(start) = self.starts.get(block.starts_taken) {
            block.starts_taken += 1;
            block.run = Strategy::at(start, &block.range, p.start_sigma_fraction, &p);
            return;
        }
        let n = block.range.len();
        let mut mean = DVector::from_fn(n, |_, _| rng.random::<f64>());
        if let Some(k) = self.point_dim {
            let first: Vec<f64> = mean.rows(0, k).iter().copied().collect();
            mean = DVector::from_fn(n, |j, _| first[j % k]);
        }
        let old = block.run.k.lambda;
        let lambda = ((old as f64) * p.lambda_growth).round() as usize;
        block.run = Strategy::new(mean, p.restart_sigma_fraction, lambda.max(old), p.active);
    }

    /// A local run of the active block from the best point.
    fn restart_local(&mut self, best_unit: &DVector<f64>) {
        let p = self.params;
        let block = &mut self.blocks[self.active];
        block.run = Strategy::at(best_unit, &block.range, p.refine_sigma_fraction, &p);
        block.local = true;
    }
}

impl Engine for Cmaes {
    fn name(&self) -> &'static str {
        "cma-es"
    }

    /// The distributions' means, each group's inside the best point found.
    fn leaders(&self, best: &Best, space: &SearchSpace) -> Leaders {
        let mut u = to_unit(space, &best.position);
        for b in &self.blocks {
            u.rows_mut(b.range.start, b.range.len()).copy_from(&b.run.mean);
        }
        Leaders::Mean(from_unit(space, &u))
    }

    /// One generation of the active group: sample lambda points (the other
    /// groups' coordinates taken from the best point so far), evaluate them
    /// clamped into the box, update the group's distribution; restart it when
    /// its run has converged or stalled, or for the local phase. Groups take turns.
    fn step(&mut self, step: Step<'_>) {
        let Step {
            space,
            population: pop,
            best,
            eval,
            rng,
            progress: _,
            interrupted,
        } = step;
        let context = to_unit(space, &best.position);
        let left = eval.budget().saturating_sub(eval.used()) as f64 / eval.budget().max(1) as f64;
        let block = &self.blocks[self.active];
        let stalled = self.params.stall_generations > 0
            && block.run.generation >= self.params.stall_generations
            && block.run_best() - best.fitness > self.params.stall_gap_rel * best.fitness.abs();
        let converged = block.run.converged(&self.params);
        if !block.local && left < self.params.refine_share && block.run_best() <= best.fitness {
            // The run holding the best point goes on as the local run.
            self.blocks[self.active].local = true;
        } else if (!block.local && left < self.params.refine_share) || (block.local && converged) {
            self.restart_local(&context);
        } else if !block.local && (converged || stalled) {
            self.restart(rng);
        }
        let block = &mut self.blocks[self.active];
        let Scratch {
            steps,
            z,
            moved,
            clamped,
            candidates,
            excess_sq,
        } = &mut self.scratch;
        if !block.run.sample_into(rng, steps, z, interrupted) {
            return;
        }
        // The other groups' coordinates are the best point's, the same in
        // every candidate: converted once, as `from_unit` converts them.
        let base = from_unit(space, &context);
        let range = block.range.clone();
        let (lower, upper) = (space.lower(), space.upper());
        candidates.resize_with(steps.len(), Vec::new);
        excess_sq.clear();
        let (mean, sigma) = (&block.run.mean, block.run.sigma);
        ensure_len(moved, mean.len());
        ensure_len(clamped, mean.len());
        for (y, x) in steps.iter().zip(candidates.iter_mut()) {
            // moved = mean + sigma y, clamped into the unit box (NaN to the middle).
            // On slices: through nalgebra's strided iterators these loops
            // took about 3 % more of a plan's instructions.
            for ((m, c), v) in moved.as_mut_slice().iter_mut().zip(mean.as_slice()).zip(y.as_slice()) {
                *m = c + sigma * v;
            }
            // (DVector's clone_from would allocate: its Clone is derived.)
            clamped.as_mut_slice().copy_from_slice(moved.as_slice());
            for v in clamped.as_mut_slice() {
                *v = if v.is_nan() { 0.5 } else { v.clamp(0.0, 1.0) };
            }
            *moved -= &*clamped;
            excess_sq.push(moved.norm_squared());
            x.clone_from(&base);
            for (j, u) in range.clone().zip(clamped.as_slice()) {
                x[j] = lower[j] + u * (upper[j] - lower[j]);
            }
            space.clamp(x); // round-off at the upper bound
        }
        let candidates = &*candidates;
        let fitness = eval.batch(candidates);
        for (x, f) in candidates.iter().zip(&fitness) {
            best.consider(x, *f);
        }
        pop.positions.clone_from(candidates);
        pop.positions.truncate(fitness.len());
        pop.fitness.clone_from(&fitness);
        if fitness.len() < steps.len() {
            return; // the budget ran out inside this generation
        }
        // Penalised values rank the steps; the penalty grows with the
        // objective's own scale so it neither vanishes nor dominates.
        let scale = 1.0
            + fitness
                .iter()
                .copied()
                .filter(|f| f.is_finite())
                .map(f64::abs)
                .fold(0.0, f64::max);
        let penalised: Vec<f64> = fitness
            .iter()
            .zip(excess_sq.iter())
            .map(|(f, e)| f + 10.0 * scale * e)
            .collect();
        let mut order: Vec<usize> = (0..steps.len()).collect();
        order.sort_by(|&a, &b| penalised[a].total_cmp(&penalised[b]));
        block.run.recent_best.push(penalised[order[0]]);
        let ranked: Vec<&DVector<f64>> = order.iter().map(|&i| &steps[i]).collect();
        block.run.update(&ranked, interrupted);
        self.active = (self.active + 1) % self.blocks.len();
    }
}

/// Gives `v` length `n` (zeros) unless it has it already: scratch vectors
/// keep their allocation while the run's dimension stays the same.
pub(super) fn ensure_len(v: &mut DVector<f64>, n: usize) {
    if v.len() != n {
        *v = DVector::zeros(n);
    }
}

fn to_unit(space: &SearchSpace, x: &[f64]) -> DVector<f64> {
    DVector::from_fn(space.dim(), |j, _| {
        (x[j] - space.lower()[j]) / (space.upper()[j] - space.lower()[j])
    })
}

fn from_unit(space: &SearchSpace, u: &DVector<f64>) -> Vec<f64> {
    let mut x: Vec<f64> = (0..space.dim())
        .map(|j| space.lower()[j] + u[j] * (space.upper()[j] - space.lower()[j]))
        .collect();
    space.clamp(&mut x); // round-off at the upper bound
    x
}
