//! The steppable run: configuration, initialisation, one iteration at a time.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::best::Best;
pub use super::config::{Algorithm, MAX_AGENTS, MAX_ITERATIONS, OptimizerConfig};
use super::engine::{Engine, Step};
use super::problem::{Evaluator, Objective, ObjectiveRef, SearchSpace};
use super::state::{IterationRecord, Population, State};
use crate::error::{Error, Result};

/// A run in progress: call [`Run::step`] until it returns false, reading
/// [`Run::state`] in between (to draw the swarm, for instance).
pub struct Run<'a, O: Objective + ?Sized> {
    config: OptimizerConfig,
    space: SearchSpace,
    eval: Evaluator<'a, O>,
    rng: ChaCha8Rng,
    engine: Box<dyn Engine>,
    best: Best,
    state: State,
    /// Evaluations spent by the initial population.
    start_evaluations: usize,
    /// An interrupted iteration ended the run.
    aborted: bool,
}

impl<'a, O: Objective + ?Sized> Run<'a, O> {
    /// Validates the configuration, draws (or takes) the initial population and evaluates it.
    ///
    /// `initial` warm-starts the run: its points (clamped into the box) are used
    /// first, the rest of the population is drawn at random; extra points are ignored.
    pub fn new(
        objective: &'a O,
        space: SearchSpace,
        config: OptimizerConfig,
        initial: Option<&[Vec<f64>]>,
    ) -> Result<Self> {
        Self::with_ref(ObjectiveRef::Borrowed(objective), space, config, initial)
    }

    /// Like [`Run::new`], with the objective borrowed or shared ([`ObjectiveRef`]).
    pub fn with_ref(
        objective: ObjectiveRef<'a, O>,
        space: SearchSpace,
        config: OptimizerConfig,
        initial: Option<&[Vec<f64>]>,
    ) -> Result<Self> {
        let build = |space: &SearchSpace, pop: &Population, best: &Best| config.engine(space, pop, best);
        Self::with_engine(objective, space, config.clone(), initial, build)
    }

    /// Like [`Run::with_ref`], with the engine built by `engine` from the
    /// evaluated initial population and its best point: for compositions
    /// other than the paper's hybrid, such as PSO then CMA-ES
    /// (`Sequence::new(Method::Pso(p).start(..), Method::Cmaes(c), 0.3)`).
    /// `config` still sets the population size, budget, seed and parallelism.
    pub fn with_engine(
        objective: ObjectiveRef<'a, O>,
        space: SearchSpace,
        config: OptimizerConfig,
        initial: Option<&[Vec<f64>]>,
        engine: impl FnOnce(&SearchSpace, &Population, &Best) -> Box<dyn Engine>,
    ) -> Result<Self> {
        let dim = space.dim();
        config.validate_for_dim(dim)?;
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let mut positions = Vec::with_capacity(config.agents);
        for (k, x) in initial.unwrap_or(&[]).iter().take(config.agents).enumerate() {
            if x.len() != dim || !x.iter().all(|v| v.is_finite()) {
                return Err(Error::invalid(
                    format!("initial[{k}]"),
                    format!("need {dim} finite numbers, got {} values", x.len()),
                ));
            }
            let mut x = x.clone();
            space.clamp(&mut x);
            positions.push(x);
        }
        while positions.len() < config.agents {
            positions.push(space.sample(&mut rng));
        }
        let mut eval = Evaluator::with_ref(objective, config.budget(), config.parallel);
        let fitness = eval.batch(&positions);
        let population = Population { positions, fitness };
        let mut best = Best::none(dim);
        for (x, f) in population.positions.iter().zip(&population.fitness) {
            best.consider(x, *f);
        }
        let engine = engine(&space, &population, &best);
        let leaders = engine.leaders(&best, &space);
        let state = State {
            iteration: 0,
            evaluations: eval.used(),
            budget: config.budget(),
            population,
            leaders,
            phase: engine.name(),
            best_position: best.position.clone(),
            best_fitness: best.fitness,
            history: vec![IterationRecord {
                iteration: 0,
                evaluations: eval.used(),
                best_fitness: best.fitness,
            }],
            runs: engine.runs().to_vec(),
            stop: None,
        };
        let mut run = Self {
            start_evaluations: eval.used(),
            aborted: false,
            config,
            space,
            eval,
            rng,
            engine,
            best,
            state,
        };
        run.state.stop = run.stop_reason();
        Ok(run)
    }

    /// The configuration.
    pub fn config(&self) -> &OptimizerConfig {
        &self.config
    }

    /// The observable state after the last iteration.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// True once the budget is spent (or, for HHO run the paper's way, its
    /// iterations), or the engine has ended the search ([`Run::stop_reason`]).
    pub fn is_done(&self) -> bool {
        self.stop_reason().is_some()
    }

    /// Why the search is over, once it is (see [`State::stop`]).
    pub fn stop_reason(&self) -> Option<&'static str> {
        if self.aborted {
            Some("interrupted")
        } else if let Some(why) = self.engine.finished() {
            Some(why)
        } else if self.eval.remaining() == 0 {
            Some("maxfevals")
        } else if self.config.uncounted_dives() && self.state.iteration >= self.config.iterations {
            Some("iterations")
        } else {
            None
        }
    }

    /// Runs one iteration; false (and nothing done) once the budget is spent.
    pub fn step(&mut self) -> bool {
        self.step_until(&|| false).unwrap_or(false)
    }

    /// [`Run::step`] that `interrupted` can cut short (Ctrl-C: it is
    /// looked at between the long parts of an iteration). Then the run is
    /// over, done from now on, and the error is [`Error::Interrupted`].
    pub fn step_until(&mut self, interrupted: &dyn Fn() -> bool) -> Result<bool> {
        if self.is_done() {
            return Ok(false);
        }
        let progress = if self.config.uncounted_dives() {
            // HHO.m: E1 = 2 (1 - t / T) with t = 0, 1, ..., T - 1.
            self.state.iteration as f64 / self.config.iterations as f64
        } else {
            let span = self.config.budget().saturating_sub(self.start_evaluations).max(1);
            (self.eval.used() - self.start_evaluations) as f64 / span as f64
        };
        self.engine.step(Step {
            space: &self.space,
            population: &mut self.state.population,
            best: &mut self.best,
            eval: &mut self.eval,
            rng: &mut self.rng,
            progress,
            interrupted,
        });
        if interrupted() {
            self.aborted = true;
            self.state.stop = self.stop_reason();
            return Err(Error::Interrupted);
        }
        let s = &mut self.state;
        s.iteration += 1;
        s.evaluations = self.eval.used();
        s.leaders = self.engine.leaders(&self.best, &self.space);
        s.phase = self.engine.name();
        s.best_position.clone_from(&self.best.position);
        s.best_fitness = self.best.fitness;
        s.history.push(IterationRecord {
            iteration: s.iteration,
            evaluations: s.evaluations,
            best_fitness: s.best_fitness,
        });
        let runs = self.engine.runs();
        if !runs.is_empty() {
            s.runs.clear();
            s.runs.extend_from_slice(runs);
        }
        self.state.stop = self.stop_reason();
        Ok(true)
    }

    /// Runs to the end of the budget, calling `observe` after every iteration.
    pub fn run_observed(mut self, mut observe: impl FnMut(&State)) -> State {
        while self.step() {
            observe(&self.state);
        }
        self.state
    }

    /// Runs to the end of the budget.
    pub fn run(self) -> State {
        self.run_observed(|_| {})
    }
}
