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

use nalgebra::{DMatrix, DVector};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::best::Best;
use super::eigen;
use super::engine::{Engine, Step};
use super::problem::SearchSpace;
use super::state::Leaders;

/// CMA-ES settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CmaesParams {
    /// Initial step size of the first run, as a fraction of each dimension's range.
    pub sigma0_fraction: f64,
    /// Population size of the first run; `None` = 4 + floor(3 ln n), the
    /// tutorial's default (n: the group's dimension).
    pub lambda0: Option<usize>,
    /// Factor by which each restart grows the population (1: BIPOP's small
    /// regime, the default; 2: IPOP-CMA-ES).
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
    /// One run per group of the search space, taking turns (cooperative
    /// coevolution); without groups, or when false, one run over all coordinates.
    pub cooperative: bool,
    /// Initial step size of each restart, as a fraction of the range.
    pub restart_sigma_fraction: f64,
    /// Restart with every point of the group at one random point of the box
    /// (only when the space is a list of points); otherwise, and when false,
    /// at a uniform random point of the box.
    pub collapsed_restarts: bool,
    /// A run is given up after this many generations if its best value
    /// is still `stall_gap_rel` (relative) above the best point; 0: never.
    pub stall_generations: usize,
    /// See [`CmaesParams::stall_generations`].
    pub stall_gap_rel: f64,
    /// Share of the budget, at the end, spent by one local run per group
    /// from the best point (0: none).
    pub refine_share: f64,
    /// Initial step size of the local runs, as a fraction of the range.
    pub refine_sigma_fraction: f64,
    /// Restarts take the space's starts ([`SearchSpace::with_starts`])
    /// before random points.
    pub space_starts: bool,
    /// Initial step size of a restart from one of the space's starts, as a
    /// fraction of the range.
    pub start_sigma_fraction: f64,
}

impl Default for CmaesParams {
    /// First step 0.3 of the range, restarts at 0.15 with the tutorial's
    /// population, the last 30 % of the budget local at 0.02; a run is over
    /// once its best values stall within 1 % (relative to their magnitude)
    /// or its steps fall below 1e-9 of the range; a run 2 % above the
    /// best after 80 generations is given up (the local runs excepted). Measured on the three maps
    /// (bench quality, 100 seeds) against other settings in `docs/explanation/paper-notes.md`.
    fn default() -> Self {
        Self {
            sigma0_fraction: 0.3,
            lambda0: None,
            lambda_growth: 1.0,
            tol_fun_rel: 1e-2,
            tol_x: 1e-9,
            active: true,
            cooperative: true,
            restart_sigma_fraction: 0.15,
            collapsed_restarts: true,
            stall_generations: 80,
            stall_gap_rel: 0.02,
            refine_share: 0.3,
            refine_sigma_fraction: 0.02,
            space_starts: true,
            start_sigma_fraction: 0.02,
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

    /// A first run of a group: mean at the group's coordinates of the unit
    /// point `u`, the given step, the first population size.
    fn at(u: &DVector<f64>, range: &std::ops::Range<usize>, sigma: f64, p: &CmaesParams) -> Self {
        let mean = u.rows(range.start, range.len()).into_owned();
        Self::new(mean, sigma, p.first_lambda(range.len()), p.active)
    }

    /// Steps y = B D z of one generation, drawn from `rng` into `steps`
    /// (resized to lambda vectors of the run's dimension; `z` is scratch).
    /// The arithmetic is that of `&basis * z.component_mul(&scales)`, in place.
    /// Stops early, returning false, once `interrupted` says so (each step is O(n^2)).
    fn sample_into(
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
    /// (each rank-one term is O(n^2); the run is then over).
    fn update(&mut self, ranked: &[&DVector<f64>], interrupted: &dyn Fn() -> bool) {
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
            self.basis.tr_mul_to(y, &mut whitened);
            whitened.component_div_assign(&self.scales);
            let rescale = n / whitened.norm_squared().max(1e-300);
            self.cov.ger(k.cmu * w * rescale, y, y, 1.0);
        }
        self.sigma *= ((k.cs / k.damps) * (ps_norm / k.chi_n - 1.0)).exp();
        let lazy_gap = k.lambda as f64 / ((k.c1 + k.cmu) * n * 10.0);
        if (self.generation - self.eigen_generation) as f64 >= lazy_gap {
            self.refresh_eigen(interrupted);
        }
    }

    /// Leaves the old basis in place if `interrupted` stops the
    /// decomposition (the run is then over).
    fn refresh_eigen(&mut self, interrupted: &dyn Fn() -> bool) {
        self.eigen_generation = self.generation;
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
fn ensure_len(v: &mut DVector<f64>, n: usize) {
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
