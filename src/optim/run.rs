//! The steppable run: configuration, initialisation, one iteration at a time.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::best::Best;
use super::cmaes::CmaesParams;
use super::engine::{Engine, Method, Sequence, Step};
use super::gwo::GwoLeaderRule;
use super::hho::HhoSchedule;
use super::problem::{Evaluator, Objective, ObjectiveRef, SearchSpace};
use super::pso::PsoParams;
use super::state::{IterationRecord, Population, State};
use crate::error::{Error, Result};

/// The paper's four optimisers and the recommended planner.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Algorithm {
    /// Particle swarm optimisation.
    Pso,
    /// Grey wolf optimiser.
    Gwo,
    /// Harris hawks optimisation.
    Hho,
    /// HHO, then GWO from HHO's final population (the paper's Algorithm 4).
    HhoGwo,
    /// Cooperative CMA-ES with restarts ([`super::cmaes`]): the recommended planner, not in the paper.
    Cmaes,
}

impl Algorithm {
    /// The paper's four, in its order of presentation.
    pub const PAPER: [Algorithm; 4] = [Algorithm::Pso, Algorithm::Gwo, Algorithm::Hho, Algorithm::HhoGwo];

    /// All five: the paper's four, then the recommended planner.
    pub const ALL: [Algorithm; 5] = [
        Algorithm::Pso,
        Algorithm::Gwo,
        Algorithm::Hho,
        Algorithm::HhoGwo,
        Algorithm::Cmaes,
    ];

    /// The default planner: near-optimal and translation-invariant.
    pub const RECOMMENDED: Algorithm = Algorithm::Cmaes;

    /// Short name: `pso`, `gwo`, `hho`, `hho-gwo`, `cma-es`.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Pso => "pso",
            Algorithm::Gwo => "gwo",
            Algorithm::Hho => "hho",
            Algorithm::HhoGwo => "hho-gwo",
            Algorithm::Cmaes => "cma-es",
        }
    }
}

impl std::fmt::Display for Algorithm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Algorithm {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Algorithm::ALL
            .into_iter()
            .find(|a| a.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| {
                Error::invalid(
                    "algorithm",
                    format!("unknown algorithm {s:?}; use cma-es, pso, gwo, hho or hho-gwo"),
                )
            })
    }
}

/// Most agents and iterations accepted (a run beyond this is a typo, not a study).
pub const MAX_AGENTS: usize = 100_000;
/// See [`MAX_AGENTS`].
pub const MAX_ITERATIONS: usize = 1_000_000;

/// How to run an optimiser.
#[derive(Clone, Debug, PartialEq)]
pub struct OptimizerConfig {
    /// Which algorithm.
    pub algorithm: Algorithm,
    /// Population size.
    pub agents: usize,
    /// Iterations of PSO or GWO. Every algorithm gets the same budget of
    /// `agents * (iterations + 1)` objective evaluations (the initial population
    /// included); HHO, whose dives cost extra evaluations, makes fewer
    /// iterations, and CMA-ES, whose generations are smaller, makes more.
    pub iterations: usize,
    /// Seed of the run's random generator.
    pub seed: u64,
    /// Hybrid only: share of the budget spent by HHO before GWO takes over.
    hho_share: f64,
    /// PSO coefficients.
    pso: PsoParams,
    /// GWO (and the hybrid's GWO phase): how alpha, beta and delta are updated.
    gwo_leaders: GwoLeaderRule,
    /// HHO (and the hybrid's HHO phase): what drives the escaping energy and ends the run.
    hho_schedule: HhoSchedule,
    /// CMA-ES settings.
    cmaes: CmaesParams,
    /// Evaluate each population in parallel (results do not depend on it).
    parallel: bool,
}

impl OptimizerConfig {
    /// Defaults: 30 agents, 500 iterations, seed 1, hybrid share 0.5, parallel.
    pub fn new(algorithm: Algorithm) -> Self {
        Self {
            algorithm,
            agents: 30,
            iterations: 500,
            seed: 1,
            hho_share: 0.5,
            pso: PsoParams::default(),
            gwo_leaders: GwoLeaderRule::default(),
            hho_schedule: HhoSchedule::default(),
            cmaes: CmaesParams::default(),
            parallel: true,
        }
    }

    /// Sets the population size.
    pub fn agents(mut self, agents: usize) -> Self {
        self.agents = agents;
        self
    }

    /// Sets the iteration count (and so the budget).
    pub fn iterations(mut self, iterations: usize) -> Self {
        self.iterations = iterations;
        self
    }

    /// Sets the seed.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Hybrid only: the share of the budget HHO spends before GWO takes over, in (0, 1).
    pub fn hho_share(mut self, share: f64) -> Result<Self> {
        check_hho_share(share)?;
        self.hho_share = share;
        Ok(self)
    }

    /// PSO's coefficients: finite and >= 0, a velocity limit > 0.
    pub fn pso(mut self, params: PsoParams) -> Result<Self> {
        check_pso(&params)?;
        self.pso = params;
        Ok(self)
    }

    /// CMA-ES's settings: step sizes > 0, lambda growth >= 1, tolerances and
    /// the stall gap >= 0, a local share in [0, 1), a population of at least 4.
    pub fn cmaes(mut self, params: CmaesParams) -> Result<Self> {
        check_cmaes(&params)?;
        self.cmaes = params;
        Ok(self)
    }

    /// GWO's leader rule (also the hybrid's GWO phase).
    pub fn gwo_leaders(mut self, rule: GwoLeaderRule) -> Self {
        self.gwo_leaders = rule;
        self
    }

    /// HHO's schedule (plain HHO only; the hybrid refuses the paper's iterations).
    pub fn hho_schedule(mut self, schedule: HhoSchedule) -> Self {
        self.hho_schedule = schedule;
        self
    }

    /// Evaluates each population in parallel (default) or on the calling
    /// thread; the results are the same either way.
    pub fn parallel(mut self, parallel: bool) -> Self {
        self.parallel = parallel;
        self
    }

    /// The CMA-ES settings in use.
    pub fn cmaes_params(&self) -> &CmaesParams {
        &self.cmaes
    }

    /// Total objective evaluations allowed: `agents * (iterations + 1)`, the
    /// same for every algorithm. Only HHO run the paper's way
    /// ([`HhoSchedule::Iterations`]) may spend more: its dives are not
    /// counted, so up to `agents * (2 iterations + 1)`.
    pub fn budget(&self) -> usize {
        let per_iteration = if self.uncounted_dives() { 2 } else { 1 };
        self.agents
            .saturating_mul(self.iterations.saturating_mul(per_iteration).saturating_add(1))
    }

    /// True for plain HHO run the paper's way: a fixed number of iterations
    /// whatever its dives cost.
    pub fn uncounted_dives(&self) -> bool {
        self.algorithm == Algorithm::Hho && self.hho_schedule == HhoSchedule::Iterations
    }

    /// Rejects zero or absurd sizes and a hybrid share outside (0, 1).
    pub fn validate(&self) -> Result<()> {
        if !(2..=MAX_AGENTS).contains(&self.agents) {
            return Err(Error::invalid(
                "agents",
                format!("need 2..={MAX_AGENTS} agents, got {}", self.agents),
            ));
        }
        if !(1..=MAX_ITERATIONS).contains(&self.iterations) {
            return Err(Error::invalid(
                "iterations",
                format!("need 1..={MAX_ITERATIONS} iterations, got {}", self.iterations),
            ));
        }
        check_hho_share(self.hho_share)?;
        if self.algorithm == Algorithm::HhoGwo && self.hho_schedule == HhoSchedule::Iterations {
            return Err(Error::invalid(
                "hho_schedule",
                "the paper's iteration schedule applies to plain HHO only; the hybrid shares an evaluation budget",
            ));
        }
        if self.algorithm == Algorithm::Cmaes {
            check_cmaes(&self.cmaes)?;
        }
        check_pso(&self.pso)?;
        Ok(())
    }

    /// The single method of an algorithm (the hybrid's first phase for `HhoGwo`).
    pub fn method(&self) -> Method {
        match self.algorithm {
            Algorithm::Pso => Method::Pso(self.pso),
            Algorithm::Gwo => Method::Gwo(self.gwo_leaders),
            Algorithm::Hho | Algorithm::HhoGwo => Method::Hho,
            Algorithm::Cmaes => Method::Cmaes(self.cmaes),
        }
    }

    /// The engine of this configuration, started from an evaluated
    /// population: the hybrid is HHO, then GWO after `hho_share` of the budget.
    pub fn engine(&self, space: &SearchSpace, population: &Population, best: &Best) -> Box<dyn Engine> {
        let first = self.method().start(space, population, best, false);
        match self.algorithm {
            Algorithm::HhoGwo => Box::new(Sequence::new(first, Method::Gwo(self.gwo_leaders), self.hho_share)),
            _ => first,
        }
    }

    /// Rejects a budget too small for CMA-ES: after the initial population it
    /// must hold at least two generations of the first run.
    pub fn validate_for_dim(&self, dim: usize) -> Result<()> {
        self.validate()?;
        if self.algorithm == Algorithm::Cmaes {
            let lambda = self.cmaes.first_lambda(dim);
            let need = self.agents + 2 * lambda;
            if self.budget() < need {
                return Err(Error::invalid(
                    "iterations",
                    format!(
                        "cma-es needs a budget of at least agents + 2 x its population ({} + 2 x {lambda} = {need} \
                         evaluations in {dim} dimensions); agents x (iterations + 1) = {}",
                        self.agents,
                        self.budget()
                    ),
                ));
            }
        }
        Ok(())
    }
}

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
        };
        Ok(Self {
            start_evaluations: eval.used(),
            aborted: false,
            config,
            space,
            eval,
            rng,
            engine,
            best,
            state,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &OptimizerConfig {
        &self.config
    }

    /// The observable state after the last iteration.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// True once the budget is spent (or, for HHO run the paper's way, its iterations).
    pub fn is_done(&self) -> bool {
        self.aborted
            || self.eval.remaining() == 0
            || (self.config.uncounted_dives() && self.state.iteration >= self.config.iterations)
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

fn check_hho_share(share: f64) -> Result<()> {
    if share > 0.0 && share < 1.0 {
        Ok(())
    } else {
        Err(Error::invalid("hho_share", format!("must be in (0, 1), got {share}")))
    }
}

fn check_pso(p: &PsoParams) -> Result<()> {
    let named = [
        ("pso.w_start", p.w_start),
        ("pso.w_end", p.w_end),
        ("pso.c1", p.c1),
        ("pso.c2", p.c2),
        ("pso.v_max_fraction", p.v_max_fraction),
    ];
    for (name, v) in named {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::invalid(name, format!("must be finite and >= 0, got {v}")));
        }
    }
    if p.v_max_fraction == 0.0 {
        return Err(Error::invalid("pso.v_max_fraction", "must be > 0"));
    }
    Ok(())
}

fn check_cmaes(c: &CmaesParams) -> Result<()> {
    let named = [
        ("cmaes.sigma0_fraction", c.sigma0_fraction, f64::MIN_POSITIVE),
        ("cmaes.lambda_growth", c.lambda_growth, 1.0),
        ("cmaes.tol_fun_rel", c.tol_fun_rel, 0.0),
        ("cmaes.tol_x", c.tol_x, 0.0),
        (
            "cmaes.restart_sigma_fraction",
            c.restart_sigma_fraction,
            f64::MIN_POSITIVE,
        ),
        (
            "cmaes.refine_sigma_fraction",
            c.refine_sigma_fraction,
            f64::MIN_POSITIVE,
        ),
        ("cmaes.start_sigma_fraction", c.start_sigma_fraction, f64::MIN_POSITIVE),
        ("cmaes.stall_gap_rel", c.stall_gap_rel, 0.0),
        ("cmaes.refine_share", c.refine_share, 0.0),
    ];
    for (name, v, lo) in named {
        if !(v.is_finite() && v >= lo) {
            return Err(Error::invalid(name, format!("must be finite and >= {lo}, got {v}")));
        }
    }
    if c.refine_share >= 1.0 {
        return Err(Error::invalid(
            "cmaes.refine_share",
            format!(
                "must be below 1 (the local phase's share of the budget), got {}",
                c.refine_share
            ),
        ));
    }
    if c.lambda0.is_some_and(|l| l < 4) {
        return Err(Error::invalid(
            "cmaes.lambda0",
            "CMA-ES needs a population of at least 4",
        ));
    }
    Ok(())
}
