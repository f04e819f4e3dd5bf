//! CMA-ES with increasing-population restarts (IPOP-CMA-ES): the recommended planner.
//!
//! The covariance matrix adaptation evolution strategy of Hansen and
//! Ostermeier (2001), with the default parameters and update equations of
//! Hansen, "The CMA Evolution Strategy: A Tutorial" (arXiv:1604.00772, 2016),
//! and the restart rule of Auger and Hansen, "A restart CMA evolution strategy
//! with increasing population size" (IEEE CEC 2005): when a run has
//! converged (no progress in its best values, or a step size too small to
//! move), it starts again with twice the population, until the evaluation
//! budget is spent. The best point of all runs is kept.
//!
//! Why this method: CMA-ES is invariant under translations, rotations and
//! rescalings of the search space and under order-preserving transformations
//! of the objective, so it has none of the pull towards the origin of the
//! coordinates that the original GWO and HHO update rules carry. It works in
//! the box's own coordinates u = (x - lower) / (upper - lower), so moving a
//! map as a whole changes none of its decisions.
//!
//! Choices:
//! - the first run starts at the best point of the evaluated initial
//!   population (for planning, the straight-line start every algorithm
//!   gets); each restart starts at a uniform random point of the box, as in
//!   Auger and Hansen (2005), with the same initial step size;
//! - the box is handled by evaluating the point clamped into it and adding a
//!   quadratic penalty on the distance clamped away (a simple form of the
//!   boundary handling in Hansen's tutorial, Appendix B); the population
//!   shown and the best point kept are always inside the box, with their
//!   true objective values;
//! - the eigendecomposition of C is refreshed every
//!   lambda / ((c1 + c_mu) n 10) generations (the tutorial's lazy update).

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::best::Best;
use super::engine::{Engine, Step};
use super::problem::SearchSpace;
use super::state::Leaders;

/// CMA-ES settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CmaesParams {
    /// Initial step size, as a fraction of each dimension's range.
    pub sigma0_fraction: f64,
    /// Population size of the first run; `None` = 4 + floor(3 ln n), the tutorial's default.
    pub lambda0: Option<usize>,
    /// Factor by which each restart grows the population (2 in IPOP-CMA-ES).
    pub lambda_growth: f64,
    /// A run has converged when its best values over the last generations
    /// differ by less than this, relative to their magnitude.
    pub tol_fun_rel: f64,
    /// ... or when sigma times the largest standard deviation falls below this
    /// (in units of the box's range).
    pub tol_x: f64,
    /// Active covariance update: the worst half of each generation shrinks
    /// the covariance along its directions (the tutorial's default weights).
    pub active: bool,
}

impl Default for CmaesParams {
    /// sigma0 = 0.3 of the range, lambda0 from the tutorial, doubling
    /// population; a run is over once its best values stall within 0.1 %
    /// (relative to their magnitude, so an objective with a large constant
    /// offset restarts early) or its steps fall below 1e-9 of the range. A
    /// tight value tolerance (the tutorial's 1e-11) leaves a
    /// 15 030-evaluation budget to the first run alone: on the planning maps
    /// it then creeps along the obstacles' penalty ridges and never restarts,
    /// and its median plan is longer (measured over 20 seeds: +2.9 % above
    /// the best-known path on map 1, against +1.6 % with 0.1 %).
    fn default() -> Self {
        Self {
            sigma0_fraction: 0.3,
            lambda0: None,
            lambda_growth: 2.0,
            tol_fun_rel: 1e-3,
            tol_x: 1e-9,
            active: true,
        }
    }
}

impl CmaesParams {
    /// The first run's population size in `dim` dimensions.
    pub fn first_lambda(&self, dim: usize) -> usize {
        self.lambda0
            .unwrap_or_else(|| 4 + (3.0 * (dim as f64).ln()).floor() as usize)
    }
}

/// Strategy constants of one run (they depend on n and lambda only).
#[derive(Clone, Debug)]
struct Constants {
    lambda: usize,
    /// Recombination weights of the mu best steps (positive, summing to 1).
    weights: Vec<f64>,
    /// Active CMA: weights of the other lambda - mu steps in the covariance
    /// update (negative, worst last), or empty without it.
    neg_weights: Vec<f64>,
    mueff: f64,
    cc: f64,
    cs: f64,
    c1: f64,
    cmu: f64,
    damps: f64,
    chi_n: f64,
}

impl Constants {
    /// The tutorial's defaults (Hansen 2016, Eq. 48-58); with `active`, the
    /// negative weights of its Eq. 49-53 (active CMA, Jastrebski and Arnold 2006).
    fn new(n: usize, lambda: usize, active: bool) -> Self {
        let nf = n as f64;
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=lambda)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let sum_pos: f64 = raw[..mu].iter().sum();
        let weights: Vec<f64> = raw[..mu].iter().map(|w| w / sum_pos).collect();
        let mueff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
        let cs = (mueff + 2.0) / (nf + mueff + 5.0);
        let c1 = 2.0 / ((nf + 1.3).powi(2) + mueff);
        let cmu = (1.0 - c1).min(2.0 * (mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0).powi(2) + mueff));
        let neg = &raw[mu..];
        let neg_weights = if active && !neg.is_empty() {
            let sum_neg: f64 = neg.iter().map(|w| w.abs()).sum();
            let mueff_neg = sum_neg.powi(2) / neg.iter().map(|w| w * w).sum::<f64>();
            let alpha = (1.0 + c1 / cmu)
                .min(1.0 + 2.0 * mueff_neg / (mueff + 2.0))
                .min((1.0 - c1 - cmu) / (nf * cmu));
            neg.iter().map(|w| w * alpha / sum_neg.max(1e-300)).collect()
        } else {
            Vec::new()
        };
        let damps = 1.0 + 2.0 * (((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Self {
            lambda,
            weights,
            neg_weights,
            mueff,
            cc,
            cs,
            c1,
            cmu,
            damps,
            chi_n,
        }
    }
}

/// The state of one CMA-ES run, in the box's unit coordinates.
#[derive(Clone, Debug)]
struct Strategy {
    k: Constants,
    mean: DVector<f64>,
    sigma: f64,
    cov: DMatrix<f64>,
    /// Eigenvectors of `cov` (columns) and the square roots of its eigenvalues.
    basis: DMatrix<f64>,
    scales: DVector<f64>,
    pc: DVector<f64>,
    ps: DVector<f64>,
    generation: usize,
    eigen_generation: usize,
    /// Best value of each generation, for the convergence test.
    recent_best: Vec<f64>,
}

impl Strategy {
    fn new(mean: DVector<f64>, sigma: f64, lambda: usize, active: bool) -> Self {
        let n = mean.len();
        Self {
            k: Constants::new(n, lambda, active),
            mean,
            sigma,
            cov: DMatrix::identity(n, n),
            basis: DMatrix::identity(n, n),
            scales: DVector::from_element(n, 1.0),
            pc: DVector::zeros(n),
            ps: DVector::zeros(n),
            generation: 0,
            eigen_generation: 0,
            recent_best: Vec::new(),
        }
    }

    /// Steps y = B D z of one generation, drawn from `rng`.
    fn sample(&self, rng: &mut ChaCha8Rng) -> Vec<DVector<f64>> {
        let n = self.mean.len();
        (0..self.k.lambda)
            .map(|_| {
                let z = DVector::from_fn(n, |_, _| StandardNormal.sample(rng));
                &self.basis * z.component_mul(&self.scales)
            })
            .collect()
    }

    /// Updates mean, paths, covariance and step size from all lambda steps
    /// ranked best first (Hansen 2016, Eq. 39-47).
    fn update(&mut self, ranked: &[&DVector<f64>]) {
        debug_assert_eq!(ranked.len(), self.k.lambda);
        let k = &self.k;
        let n = self.mean.len() as f64;
        let mut y_w = DVector::zeros(self.mean.len());
        for (w, y) in k.weights.iter().zip(ranked) {
            y_w.axpy(*w, y, 1.0);
        }
        self.mean.axpy(self.sigma, &y_w, 1.0);
        // C^(-1/2) y_w = B D^-1 B^T y_w.
        let inv_sqrt_y = &self.basis * (self.basis.tr_mul(&y_w)).component_div(&self.scales);
        self.ps *= 1.0 - k.cs;
        self.ps.axpy((k.cs * (2.0 - k.cs) * k.mueff).sqrt(), &inv_sqrt_y, 1.0);
        self.generation += 1;
        let ps_norm = self.ps.norm();
        let decay = 1.0 - (1.0 - k.cs).powi(2 * self.generation as i32);
        let hsig = ps_norm / decay.sqrt() / k.chi_n < 1.4 + 2.0 / (n + 1.0);
        self.pc *= 1.0 - k.cc;
        if hsig {
            self.pc.axpy((k.cc * (2.0 - k.cc) * k.mueff).sqrt(), &y_w, 1.0);
        }
        // The weights sum to 1 + sum(neg_weights); Eq. 47's factor keeps C's scale.
        let weight_sum = 1.0 + k.neg_weights.iter().sum::<f64>();
        let old_weight = 1.0 - k.c1 - k.cmu * weight_sum + if hsig { 0.0 } else { k.c1 * k.cc * (2.0 - k.cc) };
        self.cov *= old_weight;
        self.cov.ger(k.c1, &self.pc, &self.pc, 1.0);
        for (w, y) in k.weights.iter().zip(ranked) {
            self.cov.ger(k.cmu * w, y, y, 1.0);
        }
        // Active update: the worst steps shrink C along their directions,
        // rescaled to the length n in the C^(-1/2) metric (Eq. 46).
        let worst_steps = ranked.iter().skip(k.weights.len());
        for (w, y) in k.neg_weights.iter().zip(worst_steps) {
            let whitened = (self.basis.tr_mul(y)).component_div(&self.scales);
            let rescale = n / whitened.norm_squared().max(1e-300);
            self.cov.ger(k.cmu * w * rescale, y, y, 1.0);
        }
        self.sigma *= ((k.cs / k.damps) * (ps_norm / k.chi_n - 1.0)).exp();
        let lazy_gap = k.lambda as f64 / ((k.c1 + k.cmu) * n * 10.0);
        if (self.generation - self.eigen_generation) as f64 >= lazy_gap {
            self.refresh_eigen();
        }
    }

    fn refresh_eigen(&mut self) {
        self.eigen_generation = self.generation;
        // Symmetrise against round-off before decomposing.
        let sym = 0.5 * (&self.cov + self.cov.transpose());
        let eig = SymmetricEigen::new(sym);
        self.cov = eig.recompose();
        self.basis = eig.eigenvectors;
        self.scales = eig.eigenvalues.map(|v| v.max(1e-300).sqrt());
    }

    /// True when the run has converged: its best values over the last
    /// 10 + 30 n / lambda generations agree to `tol_fun_rel`, its step is
    /// below `tol_x`, or its covariance has become degenerate.
    fn converged(&self, p: &CmaesParams) -> bool {
        let n = self.mean.len();
        let window = 10 + (30 * n).div_ceil(self.k.lambda);
        let largest_sd = self.sigma * self.cov.diagonal().max().max(0.0).sqrt();
        let max_scale = self.scales.max();
        let min_scale = self.scales.min();
        if !(largest_sd.is_finite() && self.sigma > 0.0) || largest_sd < p.tol_x {
            return true;
        }
        if min_scale <= 0.0 || max_scale / min_scale > 1e7 {
            return true;
        }
        if self.recent_best.len() >= window {
            let tail = &self.recent_best[self.recent_best.len() - window..];
            let hi = tail.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let lo = tail.iter().copied().fold(f64::INFINITY, f64::min);
            if hi - lo <= p.tol_fun_rel * lo.abs().max(1e-300) {
                return true;
            }
        }
        false
    }
}

/// IPOP-CMA-ES's state beside the population.
#[derive(Clone, Debug)]
pub struct Cmaes {
    params: CmaesParams,
    run: Strategy,
}

impl Cmaes {
    /// Starts the first run at the best point of an evaluated population.
    pub fn new(params: CmaesParams, space: &SearchSpace, best: &Best) -> Self {
        let mean = to_unit(space, &best.position);
        let lambda = params.first_lambda(space.dim());
        Self {
            params,
            run: Strategy::new(mean, params.sigma0_fraction, lambda, params.active),
        }
    }

    fn restart(&mut self, space: &SearchSpace, rng: &mut ChaCha8Rng) {
        let lambda = ((self.run.k.lambda as f64) * self.params.lambda_growth).round() as usize;
        let mean = DVector::from_fn(space.dim(), |_, _| rng.random::<f64>());
        self.run = Strategy::new(
            mean,
            self.params.sigma0_fraction,
            lambda.max(self.run.k.lambda),
            self.params.active,
        );
    }
}

impl Engine for Cmaes {
    fn name(&self) -> &'static str {
        "cma-es"
    }

    fn leaders(&self, _best: &Best, space: &SearchSpace) -> Leaders {
        Leaders::Mean(from_unit(space, &self.run.mean))
    }

    /// One generation: sample lambda points, evaluate them clamped into the
    /// box, update the distribution; restart with a larger population once
    /// the run has converged.
    fn step(&mut self, step: Step<'_>) {
        let Step {
            space,
            population: pop,
            best,
            eval,
            rng,
            progress: _,
        } = step;
        if self.run.converged(&self.params) {
            self.restart(space, rng);
        }
        let steps = self.run.sample(rng);
        let mut excess_sq = Vec::with_capacity(steps.len());
        let candidates: Vec<Vec<f64>> = steps
            .iter()
            .map(|y| {
                let u: DVector<f64> = &self.run.mean + self.run.sigma * y;
                let clamped = u.map(|v| if v.is_nan() { 0.5 } else { v.clamp(0.0, 1.0) });
                excess_sq.push((&u - &clamped).norm_squared());
                from_unit(space, &clamped)
            })
            .collect();
        let fitness = eval.batch(&candidates);
        for (x, f) in candidates.iter().zip(&fitness) {
            best.consider(x, *f);
        }
        pop.positions.clone_from(&candidates);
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
            .zip(&excess_sq)
            .map(|(f, e)| f + 10.0 * scale * e)
            .collect();
        let mut order: Vec<usize> = (0..steps.len()).collect();
        order.sort_by(|&a, &b| penalised[a].total_cmp(&penalised[b]));
        self.run.recent_best.push(penalised[order[0]]);
        let ranked: Vec<&DVector<f64>> = order.iter().map(|&i| &steps[i]).collect();
        self.run.update(&ranked);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_constants_match_the_tutorial_for_n_18() {
        let k = Constants::new(18, CmaesParams::default().first_lambda(18), true);
        assert_eq!(k.lambda, 12); // 4 + floor(3 ln 18) = 4 + 8
        assert_eq!(k.weights.len(), 6);
        assert!((k.weights.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(k.weights.windows(2).all(|w| w[0] > w[1]));
        // mu_eff of the log weights for mu = 6 is about 3.7.
        assert!((k.mueff - 3.729).abs() < 0.01, "{}", k.mueff);
        assert!(k.c1 + k.cmu < 1.0 && k.cs < 1.0 && k.cc < 1.0);
        assert_eq!(k.neg_weights.len(), 6);
        assert!(k.neg_weights.iter().all(|w| *w < 0.0));
        assert!(
            k.neg_weights.windows(2).all(|w| w[0] > w[1]),
            "the worst step weighs most"
        );
        // Eq. 53's alpha_posdef keeps C positive definite: c1 + c_mu sum|w-| <= 1 - c_mu... bound.
        let neg_sum: f64 = k.neg_weights.iter().map(|w| w.abs()).sum();
        assert!(k.cmu * neg_sum <= (1.0 - k.c1 - k.cmu) / 18.0 + 1e-12);
    }
}
