//! The tables a map file carries besides its world and mission: results
//! the paper published on it, the best plan known, and how a generated map
//! was made. Plain records: nothing here imports the rest of `planning`.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// A result published in the paper (Tables 2-5), for side-by-side comparison.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperResult {
    /// Algorithm name: `pso`, `gwo`, `hho` or `hho-gwo`.
    pub algo: String,
    /// Planned path length, waypoint 1 to 9 (m).
    pub path_length_m: f64,
    /// Flown path including the climb (m).
    pub total_path_m: f64,
    /// The paper's "RMSE" (Eq. 52 as printed, a mean Euclidean error) (m).
    pub rmse_m: f64,
    /// Mission time (s).
    pub mission_time_s: f64,
    /// Energy efficiency, Eq. 53 (%).
    pub energy_efficiency_pct: f64,
    /// The nine published waypoints (m).
    pub waypoints_m: Vec<DVec3>,
}

/// The best-known plan of a map: a reference for judging planners that does
/// not come from the contest itself (written by `quadplan bench best-known`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BestKnown {
    /// Planned length, waypoint 1 to 9 (m).
    pub length_m: f64,
    /// Objective value J at these waypoints.
    pub cost: f64,
    /// Exact clearance of the reference curve (m).
    pub min_clearance_m: f64,
    /// Safety margin of the objective it was found with (m).
    pub safety_margin_m: f64,
    /// UAV collision radius it was found with (m).
    pub uav_radius_m: f64,
    /// How it was found.
    pub method: String,
    /// The nine waypoints (m).
    pub waypoints_m: Vec<DVec3>,
}

/// How hard a generated map is meant to be.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Difficulty {
    /// Radii 1-1.8 m, 20 % of the obstacles on the straight line.
    Easy,
    /// Radii 1.5-2.5 m, 50 % on the line.
    Medium,
    /// Radii 2-3 m, 80 % on the line (as many as fit there; the rest anywhere).
    Hard,
}

impl Difficulty {
    /// Name as written in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Difficulty::Easy => "easy",
            Difficulty::Medium => "medium",
            Difficulty::Hard => "hard",
        }
    }
}

impl std::str::FromStr for Difficulty {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "easy" => Ok(Difficulty::Easy),
            "medium" => Ok(Difficulty::Medium),
            "hard" => Ok(Difficulty::Hard),
            _ => Err(Error::invalid(
                "difficulty",
                format!("unknown difficulty {s:?}; use easy, medium or hard"),
            )),
        }
    }
}

/// How a generated map was made and how hard it measured; the `[generated]` table of its file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Generated {
    /// The generator's seed.
    pub seed: u64,
    /// Index of the map in its series (0-based).
    pub index: usize,
    /// Sub-seed drawn (a draw without a collision-free path is replaced by the next).
    pub draw: u64,
    /// Requested difficulty.
    pub difficulty: Difficulty,
    /// Length of the straight start-hold-release line (m), the path's lower bound.
    pub straight_length_m: f64,
    /// Share of that line inside an obstacle grown by the UAV radius and the safety margin.
    pub blocked_fraction: f64,
    /// Best path found over the straight line (>= 1).
    pub detour_ratio: f64,
}
