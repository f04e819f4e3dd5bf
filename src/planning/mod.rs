//! Planning: maps, the reference curve through waypoints, exact collision
//! checks, the paper's objective and the planner that runs an optimiser on it.

pub mod best_known;
pub mod generate;
mod generate_sites;
pub mod leg_sums;
pub mod map;
mod map_check;
pub mod map_notes;
pub mod moving;
pub mod objective;
mod objective_terms;
pub mod path;
pub mod planner;
pub mod roadmap;
pub mod spso;
pub mod spso_pso;
pub mod spso_suite;
mod spso_terms;

pub use map::{Bounds, Map, MissionPoints, Obstacle};
pub use objective::{CostTerms, ObjectiveWeights, PlanSummary, PlanningProblem};
pub use planner::{PlanOutcome, plan, start};
