//! pycma's termination criteria for one CMA-ES run (pycma 4.6,
//! `_CMAStopDict._update`), tested after each generation's update: the
//! histories they need and the tests themselves. Every test compares
//! differences of values or sizes of steps, never a value's magnitude, so
//! adding a constant to the objective changes none of them.

use super::bipop_params::BlackBoxParams;
use super::cmaes_strategy::Strategy;

/// What one run remembers of its values for the termination tests.
#[derive(Clone, Debug, Default)]
pub(super) struct RunHistory {
    /// Best value of each generation, the latest first, at most
    /// 10 + 30 n / lambda of them (pycma's `fit.hist`).
    pub(super) recent_best: Vec<f64>,
    /// Best and median value of every fifth generation, the latest first
    /// (pycma's `fit.histbest` and `fit.histmedian`).
    pub(super) sparse_best: Vec<f64>,
    pub(super) sparse_median: Vec<f64>,
    /// The run's evaluations, its best value and the evaluations when it was found.
    pub(super) evaluations: usize,
    pub(super) best: f64,
    pub(super) best_at: usize,
    /// Generations in a row whose best equals their 75th percentile.
    pub(super) flat_generations: usize,
    /// The current generation's values, sorted.
    pub(super) sorted: Vec<f64>,
}

impl RunHistory {
    pub(super) fn new() -> Self {
        Self {
            best: f64::INFINITY,
            ..Self::default()
        }
    }

    /// Records generation `generation` (counted from 1) of `values`, in `dim` dimensions.
    pub(super) fn record(&mut self, values: &[f64], generation: usize, dim: usize) {
        self.sorted.clear();
        self.sorted.extend_from_slice(values);
        self.sorted.sort_by(f64::total_cmp);
        let lambda = values.len();
        for (k, &f) in values.iter().enumerate() {
            if f < self.best {
                self.best = f;
                self.best_at = self.evaluations + k + 1;
            }
        }
        self.evaluations += lambda;
        let first = self.sorted[0];
        self.recent_best.insert(0, first);
        if self.recent_best.len() as f64 > 10.0 + 30.0 * dim as f64 / lambda as f64 {
            self.recent_best.pop();
        }
        if generation.is_multiple_of(5) {
            self.sparse_best.insert(0, first);
            self.sparse_median.insert(0, median(&self.sorted));
            if self.sparse_best.len() > 20_000 {
                self.sparse_best.pop();
                self.sparse_median.pop();
            }
        }
        if first < self.sorted[(0.75 * lambda as f64) as usize] {
            self.flat_generations = 0;
        } else {
            self.flat_generations += 1;
        }
    }
}

/// numpy's median of sorted values.
fn median(sorted: &[f64]) -> f64 {
    let n = sorted.len();
    if n % 2 == 1 {
        sorted[n / 2]
    } else {
        0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
    }
}

fn span(values: &[f64]) -> f64 {
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    hi - lo
}

/// The run's scale in the objective's units: `range[j]` converts unit coordinates.
pub(super) struct Scale<'a> {
    pub(super) range: &'a [f64],
    /// The run's first standard deviation of each unit coordinate.
    pub(super) start_sd: &'a [f64],
    /// The run's first sigma.
    pub(super) sigma0: f64,
    /// The largest number of generations of this run (BIPOP shortens small runs).
    pub(super) max_generations: f64,
    /// The run's `tolstagnation` in generations.
    pub(super) stagnation: usize,
}

/// The names of pycma's criteria that `run` meets after its latest update.
pub(super) fn stop_reasons(run: &Strategy, h: &RunHistory, p: &BlackBoxParams, s: &Scale<'_>) -> Vec<&'static str> {
    let n = run.mean.len();
    let lambda = run.k.lambda;
    let g = run.generation;
    let mut out = Vec::new();
    if g == 0 {
        return out;
    }
    if !(run.sigma.is_finite() && run.sigma > 0.0) {
        out.push("tolx");
        return out;
    }
    if g as f64 >= s.max_generations {
        out.push("maxiter");
    }
    let sd: Vec<f64> = run
        .cov
        .diagonal()
        .iter()
        .map(|c| run.sigma * c.max(0.0).sqrt())
        .collect();
    if sd.iter().zip(s.start_sd).any(|(v, v0)| *v > v0 * p.tolfacupx) {
        out.push("tolfacupx");
    }
    let in_units = |j: usize, v: f64| s.range[j] * v;
    if (0..n).all(|j| in_units(j, sd[j]) < p.tolx) && (0..n).all(|j| in_units(j, run.sigma * run.pc[j].abs()) < p.tolx)
    {
        out.push("tolx");
    }
    let historic = span(&h.recent_best);
    if span(&h.sorted) < p.tolfun && historic < p.tolfun {
        out.push("tolfun");
    }
    if h.recent_best.len() > 9 && historic < p.tolfunhist {
        out.push("tolfunhist");
    }
    let stagnation = s.stagnation;
    let l = (stagnation as f64 / 10.0).max(h.sparse_best.len() as f64 / 10.0);
    if stagnation > 0 && l <= g as f64 {
        let l = l as usize;
        let len = h.sparse_best.len();
        let med = |v: &[f64]| {
            let mut v = v.to_vec();
            v.sort_by(f64::total_cmp);
            median(&v)
        };
        if g as f64 > n as f64 * (5.0 + 100.0 / lambda as f64)
            && (h.evaluations - h.best_at) as f64 / lambda as f64 > stagnation as f64 / 2.0
            && len > 100
            && 2 * l < len
            && med(&h.sparse_median[..l]) >= med(&h.sparse_median[l..2 * l])
            && med(&h.sparse_best[..l]) >= med(&h.sparse_best[l..2 * l])
        {
            out.push("tolstagnation");
        }
    }
    let largest_scale = run.scales.max();
    if p.tolupsigma > 1.0 && run.sigma / s.sigma0 / largest_scale > p.tolupsigma {
        out.push("tolupsigma");
    }
    if p.noeffectcoord && (0..n).any(|j| run.mean[j] == run.mean[j] + 0.2 * sd[j]) {
        out.push("noeffectcoord");
    }
    if p.noeffectaxis {
        let i = g % n;
        let step = 0.1 * run.sigma * run.scales[i];
        if (0..n).all(|j| run.mean[j] == run.mean[j] + step * run.basis[(j, i)]) {
            out.push("noeffectaxis");
        }
    }
    if p.tolconditioncov > 0.0 && largest_scale > p.tolconditioncov.sqrt() * run.scales.min() {
        out.push("tolconditioncov");
    }
    if h.flat_generations > p.tolflatfitness {
        out.push("tolflatfitness");
    }
    out
}
