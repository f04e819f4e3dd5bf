//! Harris hawks optimisation (Heidari et al. 2019; the paper's Eq. 39-51).
//!
//! Escaping energy E = 2 E0 (1 - t/T), E0 uniform in [-1, 1], with t/T the
//! fraction of this phase's evaluation budget spent (HHO's dives cost extra
//! evaluations, so its schedule runs on evaluations, not iterations). Per hawk:
//! - |E| >= 1, exploration: with q >= 0.5 perch relative to a random hawk,
//!   x = x_rand - r1 |x_rand - 2 r2 x|, otherwise relative to the rabbit and
//!   the population mean, x = (x_rabbit - x_mean) - r3 (lb + r4 (ub - lb));
//! - |E| < 1, with r uniform and J = 2 (1 - r5) the rabbit's jump strength:
//!   - r >= 0.5, |E| >= 0.5, soft besiege: x = (x_rabbit - x) - E |J x_rabbit - x|;
//!   - r >= 0.5, |E| < 0.5, hard besiege: x = x_rabbit - E |x_rabbit - x|;
//!   - r < 0.5, |E| >= 0.5, soft besiege with progressive rapid dives:
//!     Y = x_rabbit - E |J x_rabbit - x|, Z = Y + S * LF(D); greedy: keep Y if
//!     better than x, else Z if better, else stay;
//!   - r < 0.5, |E| < 0.5, hard besiege with rapid dives: as above with
//!     Y = x_rabbit - E |J x_rabbit - x_mean|.
//!
//! Choices where the paper and the original code differ (docs/explanation/paper-notes.md): the
//! Levy flight uses normal u, v (Mantegna, beta = 1.5, scale 0.01) as in the
//! original code, not the paper's uniform ones; the branch conditions on r are
//! the partition r < 0.5 / r >= 0.5 (the paper's Algorithm 4 overlaps); the
//! population mean is taken at the start of the iteration (the original's
//! running in-place mean depends on update order, and batching the
//! evaluations needs positions fixed first); every candidate is clamped to the
//! box before it is evaluated (the original evaluates dive candidates
//! unclamped). Positions from exploration and plain besiege are accepted
//! without comparison, as in the original.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::best::Best;
use super::engine::{Engine, Step};
use super::problem::SearchSpace;
use super::state::Leaders;

/// Mantegna's sigma_u for beta = 1.5:
/// (Gamma(2.5) sin(0.75 pi) / (Gamma(1.25) 1.5 2^0.25))^(1 / 1.5).
const LEVY_SIGMA_U: f64 = 0.696_574_502_557_696_2;
const LEVY_BETA: f64 = 1.5;

/// What drives HHO's escaping energy and ends its run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum HhoSchedule {
    /// The default, for comparisons at equal cost: E falls with the fraction
    /// of the evaluation budget spent, dives included, and the run ends when
    /// the budget is spent.
    #[default]
    Evaluations,
    /// The paper's way (HHO.m): E falls with t / T over a fixed number of
    /// iterations T, and the dives' extra evaluations are not counted against
    /// any budget. Reproduces the published F1-F13 runs (30 hawks, T = 500).
    Iterations,
}

/// HHO keeps no state beyond the population and the rabbit (the best point).
#[derive(Clone, Debug, Default)]
pub struct Hho;

impl Engine for Hho {
    fn name(&self) -> &'static str {
        "hho"
    }

    fn leaders(&self, best: &Best, _space: &SearchSpace) -> Leaders {
        Leaders::Rabbit(best.position.clone())
    }

    /// One iteration; `progress` in [0, 1] of this phase drives the escaping energy.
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
        let n = pop.len();
        let dim = space.dim();
        let rabbit = best.position.clone();
        let mut mean = vec![0.0; dim];
        for x in &pop.positions {
            for (m, v) in mean.iter_mut().zip(x) {
                *m += v / n as f64;
            }
        }
        let e1 = 2.0 * (1.0 - progress.clamp(0.0, 1.0));

        // All random draws happen here, in hawk order, so results do not
        // depend on evaluation order. `first` holds each hawk's move (for a
        // dive, its Y); `dives` the Z of the hawks that dive.
        let mut first: Vec<Vec<f64>> = Vec::with_capacity(n);
        let mut dives: Vec<Option<Vec<f64>>> = Vec::with_capacity(n);
        for i in 0..n {
            let x = &pop.positions[i];
            let e = e1 * (2.0 * rng.random::<f64>() - 1.0);
            let mut z = None;
            let mut m: Vec<f64> = if e.abs() >= 1.0 {
                let q: f64 = rng.random();
                if q >= 0.5 {
                    let k = rng.random_range(0..n);
                    let xr = &pop.positions[k];
                    let (r1, r2): (f64, f64) = (rng.random(), rng.random());
                    (0..dim).map(|j| xr[j] - r1 * (xr[j] - 2.0 * r2 * x[j]).abs()).collect()
                } else {
                    let (r3, r4): (f64, f64) = (rng.random(), rng.random());
                    (0..dim)
                        .map(|j| {
                            let (lo, hi) = (space.lower()[j], space.upper()[j]);
                            (rabbit[j] - mean[j]) - r3 * (lo + r4 * (hi - lo))
                        })
                        .collect()
                }
            } else {
                let r: f64 = rng.random();
                let jump = 2.0 * (1.0 - rng.random::<f64>());
                match (r >= 0.5, e.abs() >= 0.5) {
                    (true, true) => (0..dim)
                        .map(|j| (rabbit[j] - x[j]) - e * (jump * rabbit[j] - x[j]).abs())
                        .collect(),
                    (true, false) => (0..dim).map(|j| rabbit[j] - e * (rabbit[j] - x[j]).abs()).collect(),
                    (false, soft) => {
                        let anchor = if soft { x } else { &mean };
                        let y: Vec<f64> = (0..dim)
                            .map(|j| rabbit[j] - e * (jump * rabbit[j] - anchor[j]).abs())
                            .collect();
                        let mut dive: Vec<f64> = (0..dim).map(|j| y[j] + rng.random::<f64>() * levy(rng)).collect();
                        space.clamp(&mut dive);
                        z = Some(dive);
                        y
                    }
                }
            };
            space.clamp(&mut m);
            first.push(m);
            dives.push(z);
        }

        // First batch: plain moves and the Y of every dive. A plain move is
        // accepted without comparison, a dive's Y only if it is better than x.
        let f_first = eval.batch(&first);
        let (mut retry, mut second) = (Vec::new(), Vec::new());
        for (i, f) in f_first.iter().copied().enumerate() {
            best.consider(&first[i], f);
            let improves = f < pop.fitness[i];
            match dives[i].take() {
                Some(z) if !improves => {
                    retry.push(i);
                    second.push(z);
                }
                _ => {
                    std::mem::swap(&mut pop.positions[i], &mut first[i]);
                    pop.fitness[i] = f;
                }
            }
        }
        // Second batch: Z for the dives whose Y did not improve.
        let f_second = eval.batch(&second);
        for (k, f) in f_second.into_iter().enumerate() {
            let i = retry[k];
            best.consider(&second[k], f);
            if f < pop.fitness[i] {
                std::mem::swap(&mut pop.positions[i], &mut second[k]);
                pop.fitness[i] = f;
            }
        }
    }
}

/// One Levy-flight step (Mantegna's algorithm, beta = 1.5, scaled by 0.01 as in the original code).
fn levy(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = StandardNormal.sample(rng);
    let v: f64 = StandardNormal.sample(rng);
    0.01 * u * LEVY_SIGMA_U / v.abs().powf(1.0 / LEVY_BETA)
}

#[cfg(test)]
mod tests {
    #[test]
    fn mantegna_sigma_matches_the_gamma_formula() {
        // Gamma(2.5) = 1.329340388179137, Gamma(1.25) = 0.9064024770554771.
        let num = 1.329_340_388_179_137 * (0.75 * std::f64::consts::PI).sin();
        let den = 0.906_402_477_055_477 * 1.5 * 2f64.powf(0.25);
        let sigma = (num / den).powf(1.0 / 1.5);
        assert!((sigma - super::LEVY_SIGMA_U).abs() < 1e-12, "{sigma}");
    }
}
