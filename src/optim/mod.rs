//! Population-based optimisers: the paper's PSO, GWO, HHO and hybrid HHO -> GWO,
//! and the recommended planner, cooperative CMA-ES with restarts; generic over any objective,
//! seeded, steppable.
//!
//! A [`Run`] is created from an objective, a [`SearchSpace`] and an
//! [`OptimizerConfig`]; each [`Run::step`] is one iteration and leaves a
//! [`State`] with the population, its leaders and the convergence history, so
//! a UI can advance one iteration per frame and a CLI can run to the end with
//! the same code. Every algorithm spends the same budget of objective
//! evaluations. The same seed gives bit-identical results whatever the number
//! of threads: random numbers are drawn on the calling thread, only the
//! (pure) objective evaluations run in parallel.
//!
//! ```
//! use quadplan::optim::{minimize, Algorithm, OptimizerConfig, SearchSpace};
//!
//! // Minimise a shifted sphere in 5 dimensions.
//! let space = SearchSpace::uniform(5, -10.0, 10.0).unwrap();
//! let sphere = |x: &[f64]| x.iter().map(|v| (v - 1.0).powi(2)).sum::<f64>();
//! let config = OptimizerConfig::new(Algorithm::HhoGwo).agents(20).iterations(200).seed(7);
//! let result = minimize(&sphere, space, config).unwrap();
//! assert!(result.best_fitness < 1e-3);
//! assert_eq!(result.evaluations, 20 * 201);
//! assert!(result.best_position.iter().all(|v| (v - 1.0).abs() < 0.02));
//! println!("best {} after {} iterations", result.best_fitness, result.history.len() - 1);
//! ```

mod algorithm;
mod best;
pub mod bipop;
mod bipop_params;
mod bound_transform;
pub mod cmaes;
mod cmaes_params;
mod cmaes_stop;
mod cmaes_strategy;
pub mod config;
mod eigen;
pub mod engine;
pub mod gwo;
pub mod hho;
pub mod problem;
pub mod pso;
pub mod run;
pub mod state;

pub use best::Best;
pub use bipop_params::{BlackBoxParams, Restarts, Sigma0};
pub use bound_transform::LinQuad;
pub use cmaes::CmaesParams;
pub use engine::{Engine, Method, Sequence, Step};
pub use gwo::GwoLeaderRule;
pub use hho::HhoSchedule;
pub use problem::{Evaluate, Evaluator, Objective, SearchSpace};
pub use pso::PsoParams;
pub use run::{Algorithm, OptimizerConfig, Run};
pub use state::{IterationRecord, Leaders, Population, RunRecord, Snapshot, State};

/// Minimises `objective` over `space` and returns the final state: best point
/// and value, evaluations used, best value per iteration.
pub fn minimize<O: Objective + ?Sized>(
    objective: &O,
    space: SearchSpace,
    config: OptimizerConfig,
) -> crate::Result<State> {
    Ok(Run::new(objective, space, config, None)?.run())
}
