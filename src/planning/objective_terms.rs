//! The objective's weights, the terms of J at one candidate, the numbers
//! J is made of, and the summary of a decoded plan.

use glam::DVec3;

use super::path::MISSION_WAYPOINTS;

/// How far below the ground (z = 0) a planned reference may dip and still be
/// collision-free (m), the same as the flight's tolerance away from a
/// touch-down (`sim::mission::GROUND_TOLERANCE_AWAY_M`): a spline arriving at
/// a hold point on the ground overshoots it, by a fraction of a millimetre
/// for the recommended planner and by about a centimetre for plans whose
/// waypoints hug the ground (measured: -0.012 m, hho-gwo on map 2, seed 3,
/// 30 x 200). Deeper is a collision with the ground.
pub const PLAN_GROUND_TOLERANCE_M: f64 = 0.05;

/// Free waypoints (2-4 and 6-8), and the length of the decision vector.
pub const FREE_WAYPOINTS: usize = 6;
/// See [`FREE_WAYPOINTS`]: three coordinates each.
pub const DECISION_DIM: usize = 3 * FREE_WAYPOINTS;

/// Weights of the objective.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectiveWeights {
    /// Violation coefficient zeta (Eq. 29).
    pub zeta: f64,
    /// Weight on the energy term in metres per joule; `None` = cruise speed / empty hover power.
    pub energy_weight_m_per_j: Option<f64>,
    /// Extra clearance demanded on top of the UAV radius (m).
    pub safety_margin_m: f64,
}

impl Default for ObjectiveWeights {
    fn default() -> Self {
        Self {
            zeta: 1000.0,
            energy_weight_m_per_j: None,
            safety_margin_m: 0.2,
        }
    }
}

/// The terms of J at one decision vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CostTerms {
    /// d: length of the reference from waypoint 1 to 9 (m).
    pub length_m: f64,
    /// E_t: energy at the cruise speed (J).
    pub energy_j: f64,
    /// V: violation (dimensionless, 0 when clear).
    pub violation: f64,
    /// J.
    pub cost: f64,
}

/// The numbers J is made of beyond the map: what a port of the objective
/// to another language needs to give the same values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectiveConstants {
    /// Speed along the curve at which the energy is counted (m/s).
    pub cruise_speed_m_s: f64,
    /// w_E: metres per joule of energy in J.
    pub energy_weight_m_per_j: f64,
    /// zeta, the violation's weight (Eq. 29).
    pub zeta: f64,
    /// How far each obstacle is inflated: UAV radius plus safety margin (m).
    pub inflate_m: f64,
    /// Mass on the first leg, without the payload (kg).
    pub mass_empty_kg: f64,
    /// Mass on the second leg, with the payload (kg).
    pub mass_loaded_kg: f64,
    /// Linear drag per axis (N s/m).
    pub drag_n_s_per_m: [f64; 3],
    /// Power per thrust^1.5 with four equal motors (W / N^1.5).
    pub power_per_thrust_pow_1_5: f64,
    /// Spline samples per segment the objective scores.
    pub samples_per_segment: usize,
}

/// A decoded, checked plan.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanSummary {
    /// The nine waypoints.
    pub waypoints_m: [DVec3; MISSION_WAYPOINTS],
    /// The dense reference from waypoint 1 to 9, as flown.
    pub reference_m: Vec<DVec3>,
    /// Length of `reference_m` (m).
    pub length_m: f64,
    /// Objective terms (scored on the same spline, sampled coarser).
    pub terms: CostTerms,
    /// Exact smallest clearance of the reference to every obstacle, cylinder
    /// and box, less the UAV radius (m).
    pub min_clearance_m: f64,
    /// Lowest point of the reference above the ground below it (m: its
    /// height on a flat ground, z = 0, or above the terrain); the hold
    /// point is on it, so a spline arriving there can dip a fraction of a
    /// millimetre below; V penalises it, and it is reported, not hidden.
    pub min_altitude_m: f64,
    /// True only when `min_clearance_m >= 0` and the reference stays above
    /// the ground within [`PLAN_GROUND_TOLERANCE_M`] (never because V = 0 at samples).
    pub collision_free: bool,
}
