//! Grey wolf optimiser (Mirjalili, Mirjalili and Lewis 2014; the paper's Eq. 32-38).
//!
//! For every wolf and dimension, with r1, r2 uniform: A = 2 a r1 - a, C = 2 r2,
//! D = |C x_leader - x|, X_leader = x_leader - A D, for the alpha, beta and
//! delta wolves; the new position is the mean of the three. `a` falls linearly
//! from 2 to 0 over this phase's budget. Alpha, beta and delta are the three
//! best distinct points seen so far (the original code's intent; its
//! rank-update cascade can let beta and delta go stale). Boundary handling:
//! clamp to the box, as the original code does.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::best::Best;
use super::problem::{Evaluator, Objective, SearchSpace};
use super::state::{Leaders, Population};

/// GWO's state: the three leaders.
#[derive(Clone, Debug)]
pub struct Gwo {
    leaders: [Best; 3],
}

impl Gwo {
    /// Starts from an evaluated population (and the best point seen before, for a hand-off).
    pub fn new(pop: &Population, best: &Best) -> Self {
        let mut ranked: Vec<Best> = std::iter::once(best.clone())
            .chain(pop.positions.iter().zip(&pop.fitness).map(|(x, f)| Best {
                position: x.clone(),
                fitness: *f,
            }))
            .collect();
        ranked.sort_by(|a, b| a.fitness.total_cmp(&b.fitness));
        ranked.dedup_by(|a, b| a.position == b.position);
        // With fewer than three distinct points, the last one fills the ranks.
        let pick = |k: usize| ranked[k.min(ranked.len() - 1)].clone();
        Self {
            leaders: [pick(0), pick(1), pick(2)],
        }
    }

    /// Inserts a point into the ranked leaders if it beats one of them and is not already there.
    fn offer(&mut self, x: &[f64], f: f64) {
        if self.leaders.iter().any(|l| l.position == x) {
            return;
        }
        if let Some(rank) = self.leaders.iter().position(|l| f < l.fitness) {
            self.leaders[rank..].rotate_right(1);
            self.leaders[rank] = Best {
                position: x.to_vec(),
                fitness: f,
            };
        }
    }

    /// Leaders for drawing.
    pub fn leaders(&self) -> Leaders {
        Leaders::Wolves {
            alpha: self.leaders[0].position.clone(),
            beta: self.leaders[1].position.clone(),
            delta: self.leaders[2].position.clone(),
        }
    }

    /// One iteration; `progress` in [0, 1] of this phase drives `a` from 2 to 0.
    pub fn step<O: Objective + ?Sized>(
        &mut self,
        space: &SearchSpace,
        pop: &mut Population,
        best: &mut Best,
        eval: &mut Evaluator<'_, O>,
        rng: &mut ChaCha8Rng,
        progress: f64,
    ) {
        let a = 2.0 * (1.0 - progress.clamp(0.0, 1.0));
        let mut candidates = pop.positions.clone();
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
            pop.positions[i].clone_from(&candidates[i]);
            pop.fitness[i] = f;
            best.consider(&candidates[i], f);
            self.offer(&candidates[i], f);
        }
    }
}
