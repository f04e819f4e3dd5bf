//! Particle swarm optimisation (Kennedy and Eberhart 1995; the paper's Eq. 30-31)
//! with an inertia weight (Shi and Eberhart 1998).
//!
//! v <- w v + c1 r1 (pbest - x) + c2 r2 (gbest - x), x <- x + v, with r1, r2
//! uniform per dimension, w moving linearly from `w_start` to `w_end` over the
//! budget, and |v_j| clamped to `v_max_fraction` of the range of dimension j.
//! The paper omits inertia and the velocity clamp; without them PSO diverges.
//! The default coefficients are one standard set, see [`PsoParams::default`].
//! Boundary handling: a component that leaves the box is clamped to the bound
//! and its velocity reversed (the "velocity mirror" of the widely used Yarpiz
//! code the paper's formulation follows).

use rand::Rng;

use super::best::Best;
use super::engine::{Engine, Step};
use super::problem::SearchSpace;
use super::state::{Leaders, Population};

/// PSO coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PsoParams {
    /// Inertia weight at the start.
    pub w_start: f64,
    /// Inertia weight at the end of the budget.
    pub w_end: f64,
    /// Cognitive coefficient c1.
    pub c1: f64,
    /// Social coefficient c2.
    pub c2: f64,
    /// Velocity limit as a fraction of each dimension's range.
    pub v_max_fraction: f64,
}

impl Default for PsoParams {
    /// The constriction coefficients of Clerc and Kennedy (2002), the set that
    /// Bratton and Kennedy (2007, "Defining a standard for particle swarm
    /// optimization") recommend: chi = 0.72984 as a constant inertia weight
    /// (`w_start` = `w_end`) and c1 = c2 = chi x 2.05 = 1.49618; with the
    /// velocity limit of 10 % of each range of the Yarpiz code that the
    /// paper's formulation follows.
    fn default() -> Self {
        Self {
            w_start: 0.72984,
            w_end: 0.72984,
            c1: 1.49618,
            c2: 1.49618,
            v_max_fraction: 0.1,
        }
    }
}

/// PSO's own state beside the population.
#[derive(Clone, Debug)]
pub struct Pso {
    params: PsoParams,
    velocity: Vec<Vec<f64>>,
    pbest: Population,
}

impl Pso {
    /// Starts from an evaluated population, at rest.
    pub fn new(params: PsoParams, pop: &Population) -> Self {
        Self {
            params,
            velocity: pop.positions.iter().map(|x| vec![0.0; x.len()]).collect(),
            pbest: pop.clone(),
        }
    }
}

impl Engine for Pso {
    fn name(&self) -> &'static str {
        "pso"
    }

    fn leaders(&self, best: &Best, _space: &SearchSpace) -> Leaders {
        Leaders::GlobalBest(best.position.clone())
    }

    /// One iteration; `progress` in [0, 1] drives the inertia schedule.
    fn step(&mut self, step: Step<'_>) {
        let Step {
            space,
            population: pop,
            best,
            eval,
            rng,
            progress,
            interrupted: _,
        } = step;
        let p = self.params;
        let w = p.w_start + (p.w_end - p.w_start) * progress.clamp(0.0, 1.0);
        let mut candidates = pop.positions.clone();
        for (i, x) in candidates.iter_mut().enumerate() {
            let v = &mut self.velocity[i];
            for j in 0..x.len() {
                let (lo, hi) = (space.lower()[j], space.upper()[j]);
                let v_max = p.v_max_fraction * (hi - lo);
                let (r1, r2): (f64, f64) = (rng.random(), rng.random());
                v[j] = (w * v[j]
                    + p.c1 * r1 * (self.pbest.positions[i][j] - x[j])
                    + p.c2 * r2 * (best.position[j] - x[j]))
                    .clamp(-v_max, v_max);
                x[j] += v[j];
                if x[j] < lo || x[j] > hi {
                    x[j] = x[j].clamp(lo, hi);
                    v[j] = -v[j];
                }
            }
        }
        let fitness = eval.batch(&candidates);
        for (i, f) in fitness.into_iter().enumerate() {
            pop.positions[i].clone_from(&candidates[i]);
            pop.fitness[i] = f;
            if f < self.pbest.fitness[i] {
                self.pbest.fitness[i] = f;
                self.pbest.positions[i].clone_from(&candidates[i]);
            }
            best.consider(&candidates[i], f);
        }
    }
}
