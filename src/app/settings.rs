//! What the user sets in the side panel: which optimisers Plan runs, their
//! budget and seed, the payload, the cruise speed, the watching pace and the wind.

use crate::optim::Algorithm;
use crate::sim::ReferenceParams;

/// One algorithm or all four side by side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AlgoChoice {
    /// A single optimiser.
    One(Algorithm),
    /// All five (the recommended planner and the paper's four), run together on the same seed.
    All,
}

impl AlgoChoice {
    /// The algorithms this choice runs.
    pub fn algorithms(self) -> Vec<Algorithm> {
        match self {
            AlgoChoice::One(a) => vec![a],
            AlgoChoice::All => Algorithm::ALL.to_vec(),
        }
    }
}

/// What the user set in the panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Which optimisers Plan runs.
    pub algo: AlgoChoice,
    /// Population size.
    pub agents: usize,
    /// Iterations (budget agents x (iterations + 1) evaluations for each).
    pub iterations: usize,
    /// Optimiser seed (also the sensor-noise seed of the flight).
    pub seed: u64,
    /// Payload picked up at the hold point (kg).
    pub payload_kg: f64,
    /// Cruise speed of the reference (m/s).
    pub cruise_speed_m_s: f64,
    /// Pause after each iteration so the swarm can be watched (ms); 0 = full speed.
    pub pace_ms: u64,
    /// Wind preset of the flights (one of [`crate::model::wind::PRESETS`]).
    pub wind: String,
    /// Seed of the turbulence.
    pub wind_seed: u64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            algo: AlgoChoice::One(Algorithm::RECOMMENDED),
            agents: 30,
            iterations: 500,
            seed: 1,
            payload_kg: 1.0,
            cruise_speed_m_s: ReferenceParams::default().cruise_speed_m_s,
            pace_ms: 4,
            wind: "calm".into(),
            wind_seed: 1,
        }
    }
}
