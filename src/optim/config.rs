//! How to run an optimiser: the algorithms, their settings and the evaluation budget, validated by field.

pub use super::algorithm::Algorithm;
use super::best::Best;
use super::bipop_params::BlackBoxParams;
use super::cmaes::CmaesParams;
use super::engine::{Engine, Method, Sequence};
use super::gwo::GwoLeaderRule;
use super::hho::HhoSchedule;
use super::problem::SearchSpace;
use super::pso::PsoParams;
use super::state::Population;
use crate::error::{Error, Result};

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
    /// CMA-ES settings (the planner's).
    cmaes: CmaesParams,
    /// The black-box CMA-ES's settings, which replace the planner's CMA-ES when set.
    black_box: Option<BlackBoxParams>,
    /// The budget in evaluations, when set instead of `agents * (iterations + 1)`.
    max_evaluations: Option<usize>,
    /// Evaluate each population in parallel (results do not depend on it).
    pub(super) parallel: bool,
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
            black_box: None,
            max_evaluations: None,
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

    /// CMA-ES as a black-box optimiser ([`super::bipop`]: pycma's
    /// termination, BIPOP or IPOP restarts, its bound transform) instead of
    /// the planner's; for `Algorithm::Cmaes` only.
    pub fn cmaes_black_box(mut self, params: BlackBoxParams) -> Result<Self> {
        params.validate()?;
        self.black_box = Some(params);
        Ok(self)
    }

    /// The black-box CMA-ES's settings, when it replaces the planner's.
    pub fn black_box_params(&self) -> Option<&BlackBoxParams> {
        self.black_box.as_ref()
    }

    /// Sets the budget to `evaluations` (the start population included),
    /// whatever `agents` and `iterations` are.
    pub fn max_evaluations(mut self, evaluations: usize) -> Self {
        self.max_evaluations = Some(evaluations);
        self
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
        if let Some(n) = self.max_evaluations {
            return n;
        }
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
        // CMA-ES only starts from the best of its start population: one point will do.
        let fewest = if self.algorithm == Algorithm::Cmaes { 1 } else { 2 };
        if !(fewest..=MAX_AGENTS).contains(&self.agents) {
            return Err(Error::invalid(
                "agents",
                format!("need {fewest}..={MAX_AGENTS} agents, got {}", self.agents),
            ));
        }
        if let Some(n) = self.max_evaluations {
            if n <= self.agents {
                return Err(Error::invalid(
                    "maxfevals",
                    format!("must exceed the start population ({} agents), got {n}", self.agents),
                ));
            }
            if self.uncounted_dives() {
                return Err(Error::invalid(
                    "maxfevals",
                    "HHO run the paper's way counts iterations, not evaluations",
                ));
            }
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
            if let Some(b) = &self.black_box {
                b.validate()?;
            }
        } else if self.black_box.is_some() {
            return Err(Error::invalid(
                "black_box",
                format!(
                    "the black-box CMA-ES settings apply to cma-es, not to {}",
                    self.algorithm
                ),
            ));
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
            Algorithm::Cmaes => match self.black_box {
                Some(b) => Method::BlackBox(b),
                None => Method::Cmaes(self.cmaes),
            },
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
            let lambda = match &self.black_box {
                Some(b) => b.first_popsize(dim),
                None => self.cmaes.first_lambda(dim),
            };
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
