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

/// One run of a restarted optimiser (the black-box CMA-ES): how it started
/// and why it stopped.
#[derive(Clone, Debug, PartialEq)]
pub struct RunRecord {
    /// `first`, then BIPOP's `large` or `small`, or IPOP's `ipop`.
    pub regime: &'static str,
    /// Population size (lambda).
    pub popsize: usize,
    /// First step size, in unit coordinates of the box (its largest coordinate's).
    pub sigma0: f64,
    /// Evaluations of its complete generations.
    pub evaluations: usize,
    /// Generations done.
    pub generations: usize,
    /// Its best value.
    pub best: f64,
    /// The termination criteria it met (pycma's names), empty while it goes on.
    pub stop: Vec<&'static str>,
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
    /// The restarted optimiser's runs so far, the current one last (empty for the others).
    pub runs: Vec<RunRecord>,
    /// Why the search is over once it is: `maxfevals` (the budget is spent),
    /// `ftarget`, `restarts` (none left), `iterations` (HHO the paper's
    /// way) or `interrupted`; `None` while it goes on.
    pub stop: Option<&'static str>,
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

/// A state sent to a watcher (the app's worker sends one per iteration): the
/// population, leaders and best point in full, and only the history entries
/// added since the previous snapshot, so a run's messages cost time linear in
/// its length.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// The state, its `history` holding only the new entries.
    pub state: State,
    /// Index in the full history of the first new entry.
    pub history_start: usize,
}

impl State {
    /// A snapshot with the history entries from `history_start` on.
    pub fn snapshot_since(&self, history_start: usize) -> Snapshot {
        let start = history_start.min(self.history.len());
        Snapshot {
            state: State {
                iteration: self.iteration,
                evaluations: self.evaluations,
                budget: self.budget,
                population: self.population.clone(),
                leaders: self.leaders.clone(),
                phase: self.phase,
                best_position: self.best_position.clone(),
                best_fitness: self.best_fitness,
                history: self.history[start..].to_vec(),
                runs: self.runs.clone(),
                stop: self.stop,
            },
            history_start: start,
        }
    }

    /// Rebuilds the watcher's copy of the state: `previous` (if any) keeps its
    /// history up to the snapshot's start, the rest comes from the snapshot.
    pub fn from_snapshot(previous: Option<State>, snapshot: Snapshot) -> State {
        let Snapshot {
            mut state,
            history_start,
        } = snapshot;
        let mut history = previous.map(|p| p.history).unwrap_or_default();
        history.truncate(history_start);
        history.append(&mut state.history);
        state.history = history;
        state
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state_with(n: usize) -> State {
        State {
            iteration: n,
            evaluations: 10 * n,
            budget: 100,
            population: Population::default(),
            leaders: Leaders::Mean(vec![0.0]),
            phase: "pso",
            best_position: vec![n as f64],
            best_fitness: 1.0 / (n as f64 + 1.0),
            history: (0..=n)
                .map(|k| IterationRecord {
                    iteration: k,
                    evaluations: 10 * k,
                    best_fitness: 1.0 / (k as f64 + 1.0),
                })
                .collect(),
            runs: Vec::new(),
            stop: None,
        }
    }

    #[test]
    fn snapshots_rebuild_the_full_state_from_new_entries_only() {
        let mut watched: Option<State> = None;
        let mut sent = 0;
        for n in 0..5 {
            let full = state_with(n);
            let snap = full.snapshot_since(sent);
            assert_eq!(
                snap.state.history.len(),
                full.history.len() - sent,
                "only new entries travel"
            );
            sent = full.history.len();
            let rebuilt = State::from_snapshot(watched.take(), snap);
            assert_eq!(rebuilt, full);
            watched = Some(rebuilt);
        }
        // A new run starting from 0 replaces the old history.
        let restart = state_with(1).snapshot_since(0);
        assert_eq!(State::from_snapshot(watched, restart), state_with(1));
    }
}
