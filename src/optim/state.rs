//! What an optimiser exposes after each iteration: the population, its
//! leaders, the best point so far and the convergence history.

/// Candidate positions and their objective values.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Population {
    /// One position per agent.
    pub positions: Vec<Vec<f64>>,
    /// Objective value of each position.
    pub fitness: Vec<f64>,
}

impl Population {
    /// Number of agents.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True with no agents.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Index of the best agent.
    pub fn best_index(&self) -> Option<usize> {
        (0..self.fitness.len()).min_by(|&a, &b| self.fitness[a].total_cmp(&self.fitness[b]))
    }
}

/// The agents that steer the others, for drawing them highlighted.
#[derive(Clone, Debug, PartialEq)]
pub enum Leaders {
    /// PSO: the global best position.
    GlobalBest(Vec<f64>),
    /// GWO: alpha, beta and delta wolves (best three so far).
    Wolves {
        /// Best.
        alpha: Vec<f64>,
        /// Second.
        beta: Vec<f64>,
        /// Third.
        delta: Vec<f64>,
    },
    /// HHO: the rabbit (best so far).
    Rabbit(Vec<f64>),
    /// CMA-ES: the mean of the search distribution.
    Mean(Vec<f64>),
}

impl Leaders {
    /// The leader positions, best first.
    pub fn positions(&self) -> Vec<&[f64]> {
        match self {
            Leaders::GlobalBest(g) | Leaders::Rabbit(g) | Leaders::Mean(g) => vec![g.as_slice()],
            Leaders::Wolves { alpha, beta, delta } => vec![alpha.as_slice(), beta.as_slice(), delta.as_slice()],
        }
    }
}

/// One point of the convergence history.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IterationRecord {
    /// Iteration number (1-based; 0 is the initial population).
    pub iteration: usize,
    /// Evaluations spent when it ended.
    pub evaluations: usize,
    /// Best objective value found so far.
    pub best_fitness: f64,
}

/// Everything observable about a run after an iteration.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Iterations done.
    pub iteration: usize,
    /// Evaluations spent.
    pub evaluations: usize,
    /// Evaluation budget.
    pub budget: usize,
    /// Current population.
    pub population: Population,
    /// Leaders of the current phase.
    pub leaders: Leaders,
    /// Which algorithm is moving the agents now (`"hho"` then `"gwo"` for the hybrid).
    /// CMA-ES's population is its current generation, and its size grows at each restart.
    pub phase: &'static str,
    /// Best point found so far.
    pub best_position: Vec<f64>,
    /// Its objective value.
    pub best_fitness: f64,
    /// Best value after each iteration, starting with the initial population.
    pub history: Vec<IterationRecord>,
}

impl State {
    /// Fraction of the budget spent, in [0, 1].
    pub fn progress(&self) -> f64 {
        if self.budget == 0 {
            1.0
        } else {
            self.evaluations as f64 / self.budget as f64
        }
    }
}
