//! The optimisers by name: the paper's four and the recommended planner.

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
