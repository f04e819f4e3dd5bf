//! Grey wolf optimiser (Mirjalili, Mirjalili and Lewis 2014; the paper's Eq. 32-38).
//!
//! For every wolf and dimension, with r1, r2 uniform: A = 2 a r1 - a, C = 2 r2,
//! D = |C x_leader - x|, X_leader = x_leader - A D, for the alpha, beta and
//! delta wolves; the new position is the mean of the three. `a` falls linearly
//! from 2 to 0 over this phase's budget. Boundary handling: clamp to the box,
//! as the original code does.
//!
//! Leaders ([`GwoLeaderRule`]): by default exactly the authors' GWO.m. The
//! three start at the origin with score +inf, and as each wolf is evaluated,
//! in order, it replaces alpha if better than alpha, else beta if better than
//! beta, else delta if better than delta. A new alpha does not push the old
//! one down to beta, so beta and delta can go stale, and a leader never
//! replaced stays at the origin. The option [`GwoLeaderRule::BestDistinct`]
//! keeps the three best distinct points seen instead.

use rand::Rng;

use super::best::Best;
use super::engine::{Engine, Step};
use super::problem::SearchSpace;
use super::state::{Leaders, Population};

/// How GWO updates alpha, beta and delta.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GwoLeaderRule {
    /// The authors' GWO.m: each leader is replaced in turn, with no shifting down.
    #[default]
    Authors,
    /// The three best distinct points seen so far, ranked (old alpha becomes beta).
    BestDistinct,
}

/// GWO's state: the three leaders.
#[derive(Clone, Debug)]
pub struct Gwo {
    rule: GwoLeaderRule,
    leaders: [Best; 3],
    /// The candidates' storage, kept between iterations (it holds the
    /// positions they replaced), so an iteration allocates nothing per wolf.
    candidates: Vec<Vec<f64>>,
}

impl Gwo {
    /// Starts from an evaluated population; `carried` is the best point of an
    /// earlier phase (the hybrid's hand-off), offered before the population.
    pub fn new(rule: GwoLeaderRule, pop: &Population, carried: Option<&Best>) -> Self {
        let dim = pop.positions.first().map_or(0, Vec::len);
        let mut gwo = Self {
            rule,
            leaders: [Best::none(dim), Best::none(dim), Best::none(dim)],
            candidates: Vec::new(),
        };
        if let Some(b) = carried {
            gwo.offer(&b.position, b.fitness);
        }
        for (x, f) in pop.positions.iter().zip(&pop.fitness) {
            gwo.offer(x, *f);
        }
        if rule == GwoLeaderRule::BestDistinct {
            // With fewer than three distinct points, the last one fills the ranks.
            for k in 1..3 {
                if gwo.leaders[k].fitness == f64::INFINITY {
                    gwo.leaders[k] = gwo.leaders[k - 1].clone();
                }
            }
        }
        gwo
    }

    /// Offers an evaluated point to the leaders, under the chosen rule.
    fn offer(&mut self, x: &[f64], f: f64) {
        let [alpha, beta, delta] = &mut self.leaders;
        match self.rule {
            GwoLeaderRule::Authors => {
                // GWO.m, lines "if fitness<Alpha_score ... if fitness>Alpha_score && fitness<Beta_score ...".
                if f < alpha.fitness {
                    set(alpha, x, f);
                }
                if f > alpha.fitness && f < beta.fitness {
                    set(beta, x, f);
                }
                if f > alpha.fitness && f > beta.fitness && f < delta.fitness {
                    set(delta, x, f);
                }
            }
            GwoLeaderRule::BestDistinct => {
                if self.leaders.iter().any(|l| l.position == x) {
                    return;
                }
                if let Some(rank) = self.leaders.iter().position(|l| f < l.fitness) {
                    self.leaders[rank..].rotate_right(1);
                    set(&mut self.leaders[rank], x, f);
                }
            }
        }
    }
}

impl Engine for Gwo {
    fn name(&self) -> &'static str {
        "gwo"
    }

    fn leaders(&self, _best: &Best, _space: &SearchSpace) -> Leaders {
        Leaders::Wolves {
            alpha: self.leaders[0].position.clone(),
            beta: self.leaders[1].position.clone(),
            delta: self.leaders[2].position.clone(),
        }
    }

    /// One iteration; `progress` in [0, 1] of this phase drives `a` from 2 to 0.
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
        let a = 2.0 * (1.0 - progress.clamp(0.0, 1.0));
        let mut candidates = std::mem::take(&mut self.candidates);
        candidates.clone_from(&pop.positions);
        for x in &mut candidates {
            for (j, xj) in x.iter_mut().enumerate() {
                let mut sum = 0.0;
                for leader in &self.leaders {
                    let (r1, r2): (f64, f64) = (rng.random(), rng.random());
                    let big_a = 2.0 * a * r1 - a;
                    let c = 2.0 * r2;
                    let d = (c * leader.position[j] - *xj).abs();
                    sum += leader.position[j] - big_a * d;
                }
                *xj = sum / 3.0;
            }
            space.clamp(x);
        }
        let fitness = eval.batch(&candidates);
        for (i, f) in fitness.into_iter().enumerate() {
            pop.fitness[i] = f;
            best.consider(&candidates[i], f);
            self.offer(&candidates[i], f);
            // The wolf moves; its old position's storage is reused next iteration.
            std::mem::swap(&mut pop.positions[i], &mut candidates[i]);
        }
        self.candidates = candidates;
    }
}

fn set(leader: &mut Best, x: &[f64], f: f64) {
    leader.fitness = f;
    leader.position.clear();
    leader.position.extend_from_slice(x);
}
