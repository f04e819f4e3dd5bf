//! One CMA-ES distribution in a box's unit coordinates: its strategy
//! constants (Hansen's tutorial defaults, with active CMA's negative
//! weights), sampling, the mean / step-size / covariance update, the lazy
//! eigendecomposition and the convergence test. `cmaes` runs blocks of
//! these with restarts.

use nalgebra::{DMatrix, DVector};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::cmaes::{CmaesParams, ensure_len};
use super::eigen;

/// Strategy constants of one run (they depend on n and lambda only).
#[derive(Clone, Debug)]
pub(super) struct Constants {
    pub(super) lambda: usize,
    /// Recombination weights of the mu best steps (positive, summing to 1).
    pub(super) weights: Vec<f64>,
    /// Active CMA: weights of the other lambda - mu steps in the covariance
    /// update (negative, worst last), or empty without it.
    pub(super) neg_weights: Vec<f64>,
    pub(super) mueff: f64,
    pub(super) cc: f64,
    pub(super) cs: f64,
    pub(super) c1: f64,
    pub(super) cmu: f64,
    pub(super) damps: f64,
    pub(super) chi_n: f64,
    /// pycma's update rules (the black-box CMA-ES): its hsig test on the
    /// squared path length and its clip of log sigma's change to [-1, 1].
    pub(super) pycma: bool,
}

impl Constants {
    /// The tutorial's defaults (Hansen 2016, Eq. 48-58); with `active`, the
    /// negative weights of its Eq. 49-53 (active CMA, Jastrebski and Arnold 2006).
    pub(super) fn new(n: usize, lambda: usize, active: bool) -> Self {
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
            pycma: false,
        }
    }

    /// pycma 4.6's constants where they differ from the tutorial's: c1
    /// times min(1, lambda / 6), c_mu with its rank-mu offset 0.25
    /// (`interfaces.StatisticalModelSamplerWithZeroMeanBaseClass.parameters`),
    /// c_sigma = (mu_eff + 2) / (n + mu_eff + 3) capped at 1/2 and its damping
    /// (`sigma_adaptation.CMAAdaptSigmaCSA`, no mirrored samples), the negative
    /// weights rescaled to these rates.
    pub(super) fn pycma(n: usize, lambda: usize, active: bool) -> Self {
        let mut k = Self::new(n, lambda, active);
        let nf = n as f64;
        let mueff = k.mueff;
        k.c1 = (lambda as f64 / 6.0).min(1.0) * 2.0 / ((nf + 1.3).powi(2) + mueff);
        k.cmu = (1.0 - k.c1).min(2.0 * (0.25 + mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0).powi(2) + mueff));
        k.cs = ((mueff + 2.0) / (nf + mueff + 3.0)).min(0.5);
        let inner = (3.0 * (1.0 - 0.5f64.powf(nf / 9.0))).max(1.0);
        k.damps = 1.0 + 2.0 * (inner * ((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + k.cs;
        if !k.neg_weights.is_empty() {
            // From the raw log weights (the tutorial's may have been scaled to zero).
            let mu = lambda / 2;
            let raw: Vec<f64> = (mu + 1..=lambda)
                .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
                .collect();
            let sum_neg: f64 = raw.iter().map(|w| w.abs()).sum();
            let mueff_neg = sum_neg.powi(2) / raw.iter().map(|w| w * w).sum::<f64>().max(1e-300);
            let target = (1.0 + k.c1 / k.cmu)
                .min((1.0 - k.c1 - k.cmu) / (nf * k.cmu))
                .min(1.0 + 2.0 * mueff_neg / (mueff + 2.0))
                .max(0.0);
            k.neg_weights = raw.iter().map(|w| w * target / sum_neg.max(1e-300)).collect();
        }
        k.pycma = true;
        k
    }
}

/// The state of one CMA-ES run, in the box's unit coordinates.
#[derive(Clone, Debug)]
pub(super) struct Strategy {
    pub(super) k: Constants,
    pub(super) mean: DVector<f64>,
    pub(super) sigma: f64,
    pub(super) cov: DMatrix<f64>,
    /// Eigenvectors of `cov` (columns) and the square roots of its eigenvalues.
    pub(super) basis: DMatrix<f64>,
    pub(super) scales: DVector<f64>,
    pub(super) pc: DVector<f64>,
    pub(super) ps: DVector<f64>,
    pub(super) generation: usize,
    pub(super) eigen_generation: usize,
    /// Best value of each generation, for the convergence test.
    pub(super) recent_best: Vec<f64>,
    /// Generations between eigendecompositions: lambda / ((c1 + c_mu) n 10)
    /// (the tutorial's bound, counted in generations; see `cmaes`).
    pub(super) lazy_gap: f64,
}

impl Strategy {
    pub(super) fn new(mean: DVector<f64>, sigma: f64, lambda: usize, active: bool) -> Self {
        let n = mean.len();
        let k = Constants::new(n, lambda, active);
        Self {
            lazy_gap: k.lambda as f64 / ((k.c1 + k.cmu) * n as f64 * 10.0),
            k,
            mean,
            sigma,
            cov: identity(n),
            basis: identity(n),
            scales: DVector::from_element(n, 1.0),
            pc: DVector::zeros(n),
            ps: DVector::zeros(n),
            generation: 0,
            eigen_generation: 0,
            recent_best: Vec::new(),
        }
    }

    /// A first run of a group: mean at the group's coordinates of the unit
    /// point `u`, the given step, the first population size.
    pub(super) fn at(u: &DVector<f64>, range: &std::ops::Range<usize>, sigma: f64, p: &CmaesParams) -> Self {
        let mean = u.rows(range.start, range.len()).into_owned();
        Self::new(mean, sigma, p.first_lambda(range.len()), p.active)
    }

    /// Steps y = B D z of one generation, drawn from `rng` into `steps`
    /// (resized to lambda vectors of the run's dimension; `z` is scratch).
    /// The arithmetic is that of `&basis * z.component_mul(&scales)`, in place.
    /// Stops early, returning false, once `interrupted` says so (each step is O(n^2)).
    pub(super) fn sample_into(
        &self,
        rng: &mut ChaCha8Rng,
        steps: &mut Vec<DVector<f64>>,
        z: &mut DVector<f64>,
        interrupted: &dyn Fn() -> bool,
    ) -> bool {
        let n = self.mean.len();
        ensure_len(z, n);
        steps.resize_with(self.k.lambda, || DVector::zeros(n));
        for y in steps.iter_mut() {
            if interrupted() {
                return false;
            }
            ensure_len(y, n);
            for v in z.as_mut_slice() {
                *v = StandardNormal.sample(rng);
            }
            z.component_mul_assign(&self.scales);
            y.gemv(1.0, &self.basis, z, 0.0);
        }
        true
    }

    /// Updates mean, paths, covariance and step size from all lambda steps
    /// ranked best first (Hansen 2016, Eq. 39-47).
    /// Stops early, the state half updated, once `interrupted` says so
    /// (each whole-matrix step and rank-one term is O(n^2), a tenth of a
    /// second in 10^4 dimensions: it is asked before each; the run is then over).
    pub(super) fn update(&mut self, ranked: &[&DVector<f64>], interrupted: &dyn Fn() -> bool) {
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
        let hsig = if k.pycma {
            self.ps.norm_squared() / decay / n - 1.0 < 1.0 + 4.0 / (n + 1.0)
        } else {
            ps_norm / decay.sqrt() / k.chi_n < 1.4 + 2.0 / (n + 1.0)
        };
        self.pc *= 1.0 - k.cc;
        if hsig {
            self.pc.axpy((k.cc * (2.0 - k.cc) * k.mueff).sqrt(), &y_w, 1.0);
        }
        // The weights sum to 1 + sum(neg_weights); Eq. 47's factor keeps C's scale.
        let weight_sum = 1.0 + k.neg_weights.iter().sum::<f64>();
        let old_weight = 1.0 - k.c1 - k.cmu * weight_sum + if hsig { 0.0 } else { k.c1 * k.cc * (2.0 - k.cc) };
        if interrupted() {
            return;
        }
        self.cov *= old_weight;
        if interrupted() {
            return;
        }
        self.cov.ger(k.c1, &self.pc, &self.pc, 1.0);
        for (w, y) in k.weights.iter().zip(ranked) {
            if interrupted() {
                return;
            }
            self.cov.ger(k.cmu * w, y, y, 1.0);
        }
        // Active update: the worst steps shrink C along their directions,
        // rescaled to the length n in the C^(-1/2) metric (Eq. 46).
        let worst_steps = ranked.iter().skip(k.weights.len());
        let mut whitened = DVector::zeros(self.mean.len());
        for (w, y) in k.neg_weights.iter().zip(worst_steps) {
            if interrupted() {
                return;
            }
            self.basis.tr_mul_to(y, &mut whitened);
            whitened.component_div_assign(&self.scales);
            let rescale = n / whitened.norm_squared().max(1e-300);
            self.cov.ger(k.cmu * w * rescale, y, y, 1.0);
        }
        let log_change = (k.cs / k.damps) * (ps_norm / k.chi_n - 1.0);
        self.sigma *= if k.pycma {
            log_change.clamp(-1.0, 1.0)
        } else {
            log_change
        }
        .exp();
        if (self.generation - self.eigen_generation) as f64 >= self.lazy_gap {
            self.refresh_eigen(interrupted);
        }
    }

    /// Leaves the old basis in place if `interrupted` stops the
    /// decomposition (the run is then over).
    pub(super) fn refresh_eigen(&mut self, interrupted: &dyn Fn() -> bool) {
        self.eigen_generation = self.generation;
        if interrupted() {
            return;
        }
        // Symmetrise against round-off before decomposing.
        let sym = 0.5 * (&self.cov + self.cov.transpose());
        let Some(eig) = eigen::symmetric_eigen(sym, interrupted) else {
            return;
        };
        self.cov = eig.recompose();
        self.basis = eig.eigenvectors;
        self.scales = eig.eigenvalues.map(|v| v.max(1e-300).sqrt());
    }

    /// True when the run has converged: its best values over the last
    /// 10 + 30 n / lambda generations agree to `tol_fun_rel`, its step is
    /// below `tol_x`, or its covariance has become degenerate.
    pub(super) fn converged(&self, p: &CmaesParams) -> bool {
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

/// The n x n identity, allocated zeroed (`vec![0.0; _]`: pages the system
/// maps lazily), so that in 10^4 dimensions its 800 MB are touched by the
/// first whole-matrix steps, between which Ctrl-C is looked for, and not all
/// at once here.
fn identity(n: usize) -> DMatrix<f64> {
    let mut m = DMatrix::from_vec(n, n, vec![0.0; n * n]);
    m.fill_diagonal(1.0);
    m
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

    #[test]
    fn pycma_constants_stay_finite_when_c_mu_takes_all_the_rate() {
        // In 3-D with 112 points, c_mu = 1 - c1: no room for negative weights.
        for lambda in [6, 14, 56, 112, 224, 4000] {
            let k = Constants::pycma(3, lambda, true);
            assert!(k.c1 + k.cmu <= 1.0 + 1e-15, "lambda {lambda}");
            assert!(
                k.neg_weights.iter().all(|w| w.is_finite() && *w <= 0.0),
                "lambda {lambda}: {:?}",
                k.neg_weights
            );
            let neg: f64 = -k.neg_weights.iter().sum::<f64>();
            assert!(k.cmu * neg <= (1.0 - k.c1 - k.cmu) / 3.0 + 1e-12, "lambda {lambda}");
        }
    }
}
