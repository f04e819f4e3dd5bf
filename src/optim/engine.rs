//! The optimiser engine interface, after argmin's Solver / State split: an
//! engine is started from an evaluated population ([`Method::start`]), moves
//! it one iteration per [`Engine::step`], and names its leaders for drawing.
//! The run ([`super::Run`]) owns everything an engine shares with the others
//! (the population, the best point, the evaluation budget, the random
//! generator, the history), so an engine holds only its own memory: PSO's
//! velocities and personal bests, GWO's three leaders, CMA-ES's distribution.
//!
//! Engines compose: [`Sequence`] runs engine A for a share of the budget and
//! then starts engine B from A's final population and best point. The paper's
//! hybrid HHO -> GWO is `Sequence` of [`Method::Hho`] and [`Method::Gwo`];
//! any other pair composes the same way.

use rand_chacha::ChaCha8Rng;

use super::best::Best;
use super::bipop::BlackBoxCmaes;
use super::bipop_params::BlackBoxParams;
use super::cmaes::{Cmaes, CmaesParams};
use super::gwo::{Gwo, GwoLeaderRule};
use super::hho::Hho;
use super::problem::{Evaluate, SearchSpace};
use super::pso::{Pso, PsoParams};
use super::state::{Leaders, Population, RunRecord};

/// What one iteration of an engine works on.
pub struct Step<'s> {
    /// The box.
    pub space: &'s SearchSpace,
    /// The population the engine moves (its positions and their values).
    pub population: &'s mut Population,
    /// The best point of the whole run; the engine offers every evaluated point.
    pub best: &'s mut Best,
    /// The counted evaluations.
    pub eval: &'s mut dyn Evaluate,
    /// The run's random generator (every draw happens on the calling thread).
    pub rng: &'s mut ChaCha8Rng,
    /// Fraction of this engine's share of the run already done, in [0, 1]:
    /// drives inertia (PSO), `a` (GWO) and the escaping energy (HHO).
    pub progress: f64,
    /// True once the caller wants the run stopped (Ctrl-C): an engine whose
    /// iteration is long (CMA-ES in many dimensions) looks between its parts
    /// and returns early; the run is then over.
    pub interrupted: &'s dyn Fn() -> bool,
}

/// One optimiser's own state and update rule.
pub trait Engine: Send + std::fmt::Debug {
    /// Short name of the method moving the agents now (`"hho"`, then `"gwo"` in the hybrid).
    fn name(&self) -> &'static str;
    /// One iteration: propose, evaluate through `step.eval`, update the population and the best.
    fn step(&mut self, step: Step<'_>);
    /// The agents that steer the others, for drawing them highlighted.
    fn leaders(&self, best: &Best, space: &SearchSpace) -> Leaders;
    /// Why the engine has ended the search before the budget (`ftarget`,
    /// `restarts`), once it has; the others never do.
    fn finished(&self) -> Option<&'static str> {
        None
    }
    /// The runs of a restarted engine, the current one last.
    fn runs(&self) -> &[RunRecord] {
        &[]
    }
}

/// A single optimiser with its settings: what [`Method::start`] turns into an engine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Particle swarm optimisation.
    Pso(PsoParams),
    /// Grey wolf optimiser.
    Gwo(GwoLeaderRule),
    /// Harris hawks optimisation.
    Hho,
    /// Cooperative CMA-ES with restarts: the planner's.
    Cmaes(CmaesParams),
    /// CMA-ES with pycma's termination, IPOP / BIPOP restarts and bound
    /// transform: the black-box optimiser's.
    BlackBox(BlackBoxParams),
}

impl Method {
    /// Short name: `pso`, `gwo`, `hho`, `cma-es`.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Pso(_) => "pso",
            Method::Gwo(_) => "gwo",
            Method::Hho => "hho",
            Method::Cmaes(_) | Method::BlackBox(_) => "cma-es",
        }
    }

    /// The engine, started from an evaluated population. `handed_over` says
    /// that `best` comes from an earlier engine of a [`Sequence`] (GWO then
    /// offers it to its leaders before the population).
    pub fn start(
        &self,
        space: &SearchSpace,
        population: &Population,
        best: &Best,
        handed_over: bool,
    ) -> Box<dyn Engine> {
        match *self {
            Method::Pso(p) => Box::new(Pso::new(p, population)),
            Method::Gwo(rule) => Box::new(Gwo::new(rule, population, handed_over.then_some(best))),
            Method::Hho => Box::new(Hho),
            // Boxed like the rest; its covariance and eigenbasis are the largest state.
            Method::Cmaes(p) => Box::new(Cmaes::new(p, space, best)),
            Method::BlackBox(p) => Box::new(BlackBoxCmaes::new(p, space, best)),
        }
    }
}

/// Engine A for a share of the budget, then engine B from A's population and
/// best point. The switch happens at the first iteration that starts with
/// `share` of the budget spent; each phase's `progress` runs from 0 to 1 over
/// its own evaluations (the `progress` handed in from outside is not used).
#[derive(Debug)]
pub struct Sequence {
    current: Box<dyn Engine>,
    next: Option<Method>,
    share: f64,
    /// Evaluations at the start of the current phase and at its planned end;
    /// set at the first step.
    phase: Option<(usize, usize)>,
}

impl Sequence {
    /// A, then `next` once `share` (in (0, 1)) of the budget is spent.
    pub fn new(first: Box<dyn Engine>, next: Method, share: f64) -> Self {
        Self {
            current: first,
            next: Some(next),
            share,
            phase: None,
        }
    }
}

impl Engine for Sequence {
    fn name(&self) -> &'static str {
        self.current.name()
    }

    fn step(&mut self, step: Step<'_>) {
        let used = step.eval.used();
        let budget = step.eval.budget();
        let (start, end) = *self.phase.get_or_insert_with(|| {
            let switch = ((budget as f64 * self.share).round() as usize).clamp(used, budget);
            (used, switch)
        });
        let (start, end) = match self.next {
            Some(next) if used >= end => {
                self.current = next.start(step.space, step.population, step.best, true);
                self.next = None;
                self.phase = Some((used, budget));
                (used, budget)
            }
            _ => (start, end),
        };
        let span = end.saturating_sub(start).max(1);
        let progress = (used - start) as f64 / span as f64;
        self.current.step(Step { progress, ..step });
    }

    fn leaders(&self, best: &Best, space: &SearchSpace) -> Leaders {
        self.current.leaders(best, space)
    }

    fn finished(&self) -> Option<&'static str> {
        self.current.finished()
    }

    fn runs(&self) -> &[RunRecord] {
        self.current.runs()
    }
}
