//! CMA-ES for black-box objectives, as pycma runs it: one distribution over
//! all coordinates (Hansen's tutorial defaults with active CMA,
//! `cmaes_strategy`), pycma's termination criteria
//! (`cmaes_stop`), IPOP or BIPOP restarts until the budget or the
//! target is reached (Auger and Hansen 2005; Hansen, "Benchmarking a
//! BI-population CMA-ES on the BBOB-2009 function testbed", GECCO 2009,
//! with the bookkeeping of pycma's `fmin`), and the box handled by pycma's
//! `BoundTransform` ([`LinQuad`]). Not yet pycma's: its cap on each
//! coordinate's standard deviation at a third of the range (`maxstd`, which
//! pycma sets whenever there are bounds).
//!
//! The distribution lives in the box's unit coordinates
//! u = (x - lower) / (upper - lower), so the default first step, 0.2 of
//! each range, fits boxes of any shape (pycma's `CMA_stds` set to the
//! ranges); a step given in the objective's units becomes a diagonal first
//! covariance. The first run starts at the best point of the evaluated start
//! population (`x0`, or uniform random points); every restart at a uniform
//! random point of the box. Nothing depends on the objective's values but
//! their order and their differences: f and f + c give the same search
//! wherever the arithmetic of f + c is exact.
//!
//! This is `quadplan.minimize`'s CMA-ES. The planner's own
//! ([`super::cmaes`]) keeps its cooperative runs, roadmap starts and local
//! phase, tuned on the maps.
//!
//! ```
//! use quadplan::optim::{minimize, Algorithm, BlackBoxParams, OptimizerConfig, SearchSpace};
//!
//! let space = SearchSpace::uniform(10, -5.0, 5.0)?;
//! let rastrigin = |x: &[f64]| {
//!     x.iter().map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos() + 10.0).sum::<f64>()
//! };
//! let params = BlackBoxParams { ftarget: 1e-8, ..BlackBoxParams::default() };
//! let config = OptimizerConfig::new(Algorithm::Cmaes).agents(1).max_evaluations(100_000).seed(1)
//!     .cmaes_black_box(params)?;
//! let state = minimize(&rastrigin, space, config)?;
//! println!("{:e} after {} runs, stopped on {:?}", state.best_fitness, state.runs.len(), state.stop);
//! assert!(state.evaluations <= 100_000 && state.stop.is_some());
//! # Ok::<(), quadplan::Error>(())
//! ```

use nalgebra::{DMatrix, DVector};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::best::Best;
use super::bipop_params::{BlackBoxParams, Restarts, Sigma0};
use super::bound_transform::LinQuad;
use super::cmaes_stop::{RunHistory, Scale, stop_reasons};
use super::cmaes_strategy::{Constants, Strategy};
use super::engine::{Engine, Step};
use super::problem::SearchSpace;
use super::state::{Leaders, RunRecord};

/// The black-box CMA-ES's state beside the population.
#[derive(Clone, Debug)]
pub struct BlackBoxCmaes {
    p: BlackBoxParams,
    lower: Vec<f64>,
    range: Vec<f64>,
    transform: LinQuad,
    /// The first run's standard deviation of each unit coordinate.
    sd0: Vec<f64>,
    /// The current run; made at its first generation (its n x n matrices
    /// take a second to allocate in 10^4 dimensions, where Ctrl-C is looked for).
    run: Option<Strategy>,
    /// The next run's mean, step factor and population, until it is made.
    pending: Option<(DVector<f64>, f64, usize)>,
    /// Dimension of the search.
    dim: usize,
    history: RunHistory,
    /// This run's first standard deviations and sigma, and its generation limit.
    start_sd: Vec<f64>,
    start_sigma: f64,
    max_generations: f64,
    /// Every run so far, the current one last.
    runs: Vec<RunRecord>,
    /// BIPOP's bookkeeping: the first population (unrounded, as pycma's
    /// `fmin` keeps it: 4 + 3 ln 5 = 8.83 in 5-D grows to 17, 35, 70, ...) and
    /// the evaluations spent by each regime's finished runs (the first run
    /// counts as small).
    popsize0: f64,
    small_evaluations: usize,
    large_evaluations: usize,
    runs_with_small: usize,
    /// Why the search is over (`ftarget`, `restarts`), once it is.
    finished: Option<&'static str>,
    steps: Vec<DVector<f64>>,
    z: DVector<f64>,
}

impl BlackBoxCmaes {
    /// The first run at the best point of the evaluated start population.
    pub fn new(p: BlackBoxParams, space: &SearchSpace, best: &Best) -> Self {
        let n = space.dim();
        let lower = space.lower().to_vec();
        let range: Vec<f64> = space.upper().iter().zip(&lower).map(|(u, l)| u - l).collect();
        let sd0: Vec<f64> = match p.sigma0 {
            Sigma0::Fraction(f) => vec![f; n],
            Sigma0::Absolute(s) => range.iter().map(|r| s / r).collect(),
        };
        let mean = DVector::from_fn(n, |j, _| (best.position[j] - lower[j]) / range[j]);
        let popsize0 = p.popsize_unrounded(n);
        let mut engine = Self {
            transform: LinQuad::new(space.lower(), space.upper()),
            run: None,
            pending: None,
            dim: n,
            history: RunHistory::new(),
            start_sd: Vec::new(),
            start_sigma: 1.0,
            max_generations: p.max_generations(n, popsize0),
            runs: Vec::new(),
            popsize0,
            small_evaluations: 0,
            large_evaluations: 0,
            runs_with_small: 0,
            finished: (best.fitness <= p.ftarget).then_some("ftarget"),
            steps: Vec::new(),
            z: DVector::zeros(n),
            sd0,
            lower,
            range,
            p,
        };
        engine.begin(mean, 1.0, popsize0 as usize, "first");
        engine
    }

    /// Starts a run at `mean` with the first run's steps times `factor`
    /// (its distribution is made by [`BlackBoxCmaes::make_run`]).
    fn begin(&mut self, mean: DVector<f64>, factor: f64, lambda: usize, regime: &'static str) {
        let n = mean.len();
        let sd: Vec<f64> = self.sd0.iter().map(|s| s * factor).collect();
        let sigma = sd.iter().copied().fold(0.0, f64::max);
        self.start_sd = sd;
        self.start_sigma = sigma;
        // pycma's fmin keeps the first run's evaluated limits for its restarts.
        self.max_generations = self.p.max_generations(n, self.popsize0);
        self.run = None;
        self.pending = Some((mean, factor, lambda));
        self.history = RunHistory::new();
        self.runs.push(RunRecord {
            regime,
            popsize: lambda,
            sigma0: sigma,
            evaluations: 0,
            generations: 0,
            best: f64::INFINITY,
            stop: Vec::new(),
        });
    }

    /// The pending run's distribution.
    fn make_run(&mut self) {
        let Some((mean, _, lambda)) = self.pending.take() else {
            return;
        };
        let n = mean.len();
        let (sd, sigma) = (&self.start_sd, self.start_sigma);
        let mut run = Strategy::new(mean, sigma, lambda, self.p.active);
        run.k = Constants::pycma(n, lambda, self.p.active);
        // Per-coordinate steps as a diagonal first covariance (the identity
        // when every coordinate starts alike).
        let rel = DVector::from_fn(n, |j, _| sd[j] / sigma);
        if rel.iter().any(|r| *r != 1.0) {
            run.cov = DMatrix::from_diagonal(&rel.map(|r| r * r));
            run.scales = rel;
        }
        // The tutorial's lazy eigendecomposition counted in evaluations, as pycma does.
        run.lazy_gap = 1.0 / ((run.k.c1 + run.k.cmu) * n as f64 * 10.0);
        self.run = Some(run);
    }

    /// The current run's mean (unit coordinates), made or pending.
    fn mean(&self) -> &DVector<f64> {
        match (&self.run, &self.pending) {
            (Some(run), _) => &run.mean,
            (None, Some((mean, _, _))) => mean,
            (None, None) => unreachable!("a run is always made or pending"),
        }
    }

    /// The next run after the current one stopped, as pycma's `fmin` picks
    /// it; or the end of the search when no restart is left.
    fn restart(&mut self, rng: &mut ChaCha8Rng) {
        let done = self.runs.len();
        let spent = self.history.evaluations;
        if matches!(self.runs.last().map(|r| r.regime), Some("first" | "small")) {
            self.small_evaluations += spent;
        } else {
            self.large_evaluations += spent;
        }
        let out_of_restarts = match self.p.restarts {
            Restarts::None => true,
            _ => self.p.max_restarts.is_some_and(|m| done - self.runs_with_small > m),
        };
        if out_of_restarts {
            self.finished = Some("restarts");
            return;
        }
        let n = self.dim;
        let mean = DVector::from_fn(n, |_, _| rng.random::<f64>());
        let inc = self.p.incpopsize;
        let bipop_small = self.p.restarts == Restarts::Bipop && self.small_evaluations < self.large_evaluations.max(1);
        if bipop_small {
            self.runs_with_small += 1;
            let factor = 0.01f64.powf(rng.random::<f64>());
            let multiplier = inc.powi((done - self.runs_with_small) as i32);
            let u: f64 = rng.random();
            let lambda = ((self.popsize0 * multiplier.powf(u * u)) as usize).max(2);
            self.begin(mean, factor, lambda, "small");
            let cap = 0.5 * self.large_evaluations as f64 / lambda as f64;
            self.max_generations = self.p.max_generations(n, self.popsize0).min(cap);
        } else {
            let lambda = (self.popsize0 * inc.powi((done - self.runs_with_small) as i32)) as usize;
            if self.p.restarts == Restarts::Bipop {
                self.begin(mean, 1.0, lambda, "large");
            } else {
                self.begin(mean, 1.0, lambda, "ipop");
            }
        }
    }

    /// A point of unit coordinates `u` in the box, through the transform.
    fn to_box(&self, u: &DVector<f64>, x: &mut Vec<f64>) {
        x.clear();
        x.extend(u.iter().enumerate().map(|(j, v)| {
            let genotype = self.lower[j] + v * self.range[j];
            self.transform.apply_coord(j, genotype)
        }));
    }
}

impl Engine for BlackBoxCmaes {
    fn name(&self) -> &'static str {
        "cma-es"
    }

    /// The current run's mean, mapped into the box.
    fn leaders(&self, _best: &Best, _space: &SearchSpace) -> Leaders {
        let mut x = Vec::new();
        self.to_box(self.mean(), &mut x);
        Leaders::Mean(x)
    }

    /// One generation: sample, evaluate through the transform, rank,
    /// update, test the termination criteria, and restart (or end the
    /// search) when they are met.
    fn step(&mut self, step: Step<'_>) {
        let Step {
            population: pop,
            best,
            eval,
            rng,
            interrupted,
            ..
        } = step;
        if self.finished.is_some() || interrupted() {
            return;
        }
        self.make_run();
        if interrupted() {
            return;
        }
        let Some(run) = self.run.as_ref() else {
            return;
        };
        let mut steps = std::mem::take(&mut self.steps);
        let mut z = std::mem::take(&mut self.z);
        let sampled = run.sample_into(rng, &mut steps, &mut z, interrupted);
        self.z = z;
        if !sampled {
            self.steps = steps;
            return;
        }
        let (mean, sigma) = (&run.mean, run.sigma);
        let mut candidates = Vec::with_capacity(steps.len());
        for y in &steps {
            let mut x = Vec::with_capacity(mean.len());
            self.to_box(&(mean + sigma * y), &mut x);
            candidates.push(x);
        }
        let fitness = eval.batch(&candidates);
        for (x, f) in candidates.iter().zip(&fitness) {
            best.consider(x, *f);
        }
        let complete = fitness.len() == steps.len();
        candidates.truncate(fitness.len());
        pop.positions = candidates;
        pop.fitness.clone_from(&fitness);
        if best.fitness <= self.p.ftarget {
            self.finished = Some("ftarget");
        }
        if !complete {
            self.steps = steps;
            return; // the budget ran out inside this generation
        }
        let mut order: Vec<usize> = (0..steps.len()).collect();
        order.sort_by(|&a, &b| fitness[a].total_cmp(&fitness[b]));
        let ranked: Vec<&DVector<f64>> = order.iter().map(|&i| &steps[i]).collect();
        let Some(run) = self.run.as_mut() else {
            return;
        };
        run.update(&ranked, interrupted);
        let run = &*run;
        self.history.record(&fitness, run.generation, self.dim);
        let scale = Scale {
            range: &self.range,
            start_sd: &self.start_sd,
            sigma0: self.start_sigma,
            max_generations: self.max_generations,
            stagnation: self.p.stagnation(self.dim, self.popsize0),
        };
        let stop = stop_reasons(run, &self.history, &self.p, &scale);
        let stopped = !stop.is_empty();
        if let Some(r) = self.runs.last_mut() {
            r.evaluations = self.history.evaluations;
            r.generations = run.generation;
            r.best = self.history.best;
            r.stop = stop;
        }
        self.steps = steps;
        if stopped && self.finished.is_none() {
            self.restart(rng);
        }
    }

    fn finished(&self) -> Option<&'static str> {
        self.finished
    }

    fn runs(&self) -> &[RunRecord] {
        &self.runs
    }
}
