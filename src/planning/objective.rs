//! The planning objective (Eq. 22-29, Algorithm 1) over the six free waypoints.
//!
//! Decision vector: waypoints 2-4 and 6-8, 18 numbers inside the map bounds;
//! waypoints 1, 5, 9 are the map's start, hold and release. The curve scored is
//! the reference spline of [`super::path`], sampled at
//! [`OBJECTIVE_SAMPLES_PER_SEGMENT`](super::path::OBJECTIVE_SAMPLES_PER_SEGMENT)
//! points per segment; the plan is then checked exactly on the dense
//! reference that is flown.
//!
//! J = (d + w_E E_t)(1 + zeta V), where
//! - d (m) is the length of the sampled curve (Eq. 22);
//! - E_t (J) is the energy to fly it at the cruise speed (Eq. 23): at every
//!   sample the model's thrust for the curve's centripetal acceleration,
//!   gravity and drag, shared by four motors at K_E w^3 each, with the empty
//!   mass up to the hold and the payload on board after it. The paper adds
//!   metres and joules; `w_E` = cruise speed / empty hover power turns joules
//!   into metre-equivalents (straight level empty flight scores d + d);
//! - V is the violation (Eq. 27-28), a length-weighted mean over the curve's
//!   segments of max(1 - (dist - r_uav - margin) / r_obs, 0) for every
//!   obstacle, plus the depth below ground (z < 0; on a map with a terrain,
//!   the segment's exact lowest height under the terrain inflated like the
//!   obstacles, except within the inflation of a stop on the ground, where
//!   the vehicle lands and the terrain counts bare) per metre. Cylinders,
//!   boxes and no-fly zones add their depth (UAV radius and margin inflating
//!   them) over their size: a cylinder's radius, a box's smallest half
//!   extent, a zone's 2 area / perimeter. Unlike the
//!   paper's Eq. 24 (which adds r_uav to the distance and so shrinks the
//!   obstacles) the obstacles are inflated by the UAV radius, and the
//!   distance is the exact segment distance, so V = 0 means the sampled
//!   reference clears every inflated obstacle by the margin;
//! - zeta = 1000, ten times the Yarpiz example's beta: V here is a
//!   length-weighted mean, so a path that grazes an obstacle over a few
//!   decimetres has a tiny V, and with beta = 100 grazing could still pay off
//!   against a detour. With 1000 the penalty's slope exceeds what shortening
//!   the path can gain, so optima sit on the safe side of the boundary.

use glam::DVec3;

use super::leg_sums::{LEG_POINTS, LegScorer, LegSums};
use super::map::Map;
pub use super::objective_terms::{
    CostTerms, DECISION_DIM, FREE_WAYPOINTS, ObjectiveConstants, ObjectiveWeights, PLAN_GROUND_TOLERANCE_M, PlanSummary,
};
use super::path::{HOLD_INDEX, MISSION_WAYPOINTS, planned_polyline};
use crate::error::{Error, Result};
use crate::model::{PowerModel, VehicleParams};
use crate::optim::{Objective, SearchSpace};
use crate::world::{Solid, static_clearance_m};

/// The planning problem on one map for one airframe.
#[derive(Clone, Debug)]
pub struct PlanningProblem {
    map: Map,
    uav_radius_m: f64,
    power: PowerModel,
    mass_empty_kg: f64,
    mass_loaded_kg: f64,
    cruise_speed_m_s: f64,
    energy_weight_m_per_j: f64,
    weights: ObjectiveWeights,
    space: SearchSpace,
    /// The map's cylinders, boxes and no-fly zones, placed once (spheres are scored from the map's list).
    shaped: Vec<Solid>,
    /// The mission points that stand on a terrain (within the inflation of
    /// it), local x, y: the terrain is not inflated around them.
    ground_stops_xy: Vec<glam::DVec2>,
}

/// The largest safety margin a problem takes (m): a tenth of the largest
/// map's side, past any clearance a map can give.
pub const MAX_SAFETY_MARGIN_M: f64 = 100.0;

impl PlanningProblem {
    /// Validates the map against the airframe and the weights, and builds the problem.
    pub fn new(map: Map, params: &VehicleParams, cruise_speed_m_s: f64, weights: ObjectiveWeights) -> Result<Self> {
        let uav_radius_m = params.uav_radius_m();
        map.validate(uav_radius_m)?;
        params.validate()?;
        let (lo, hi) = crate::sim::reference::SPEED_ACCEL_RANGE;
        if !(cruise_speed_m_s.is_finite() && (lo..=hi).contains(&cruise_speed_m_s)) {
            return Err(Error::invalid(
                "cruise_speed_m_s",
                format!("must be in [{lo}, {hi}] m/s, got {cruise_speed_m_s:?}"),
            ));
        }
        if !(weights.zeta.is_finite() && weights.zeta >= 0.0) {
            return Err(Error::invalid("zeta", format!("must be >= 0, got {}", weights.zeta)));
        }
        if !(weights.safety_margin_m.is_finite() && (0.0..=MAX_SAFETY_MARGIN_M).contains(&weights.safety_margin_m)) {
            return Err(Error::invalid(
                "safety_margin_m",
                format!("must be 0..={MAX_SAFETY_MARGIN_M} m, got {:?}", weights.safety_margin_m),
            ));
        }
        let power = PowerModel::new(params);
        let mass_empty_kg = params.mass_properties(false).mass_kg;
        let hover_w = power.steady_flight_w(mass_empty_kg, DVec3::ZERO, DVec3::ZERO);
        let energy_weight_m_per_j = match weights.energy_weight_m_per_j {
            Some(w) if w.is_finite() && w >= 0.0 => w,
            Some(w) => {
                return Err(Error::invalid(
                    "energy_weight_m_per_j",
                    format!("must be >= 0, got {w}"),
                ));
            }
            None => cruise_speed_m_s / hover_w,
        };
        let space = search_space(&map)?;
        Ok(Self {
            mass_loaded_kg: params.mass_properties(true).mass_kg,
            shaped: map.shaped_solids(),
            ground_stops_xy: map.stops_on_ground_xy(uav_radius_m + weights.safety_margin_m),
            map,
            uav_radius_m,
            power,
            mass_empty_kg,
            cruise_speed_m_s,
            energy_weight_m_per_j,
            weights,
            space,
        })
    }

    /// The same problem on the map moved as a whole by `offset_m` (the
    /// translation test of the optimisers).
    pub fn translated(&self, offset_m: DVec3) -> Result<Self> {
        let map = self.map.translated(offset_m);
        map.validate(self.uav_radius_m)?;
        Ok(Self {
            space: search_space(&map)?,
            shaped: map.shaped_solids(),
            ground_stops_xy: map.stops_on_ground_xy(self.inflate_m()),
            map,
            ..self.clone()
        })
    }

    /// The map.
    pub fn map(&self) -> &Map {
        &self.map
    }

    /// The UAV's collision radius (m).
    pub fn uav_radius_m(&self) -> f64 {
        self.uav_radius_m
    }

    /// How far every obstacle is inflated for the objective: UAV radius plus safety margin (m).
    pub fn inflate_m(&self) -> f64 {
        self.uav_radius_m + self.weights.safety_margin_m
    }

    /// Extra clearance demanded on top of the UAV radius (m).
    pub fn safety_margin_m(&self) -> f64 {
        self.weights.safety_margin_m
    }

    /// The map's stored best-known length, if it was found with this
    /// problem's collision radius and safety margin (m).
    pub fn best_known_m(&self) -> Option<f64> {
        self.map.best_known_m(self.uav_radius_m, self.weights.safety_margin_m)
    }

    /// The constants of J (see [`ObjectiveConstants`]).
    pub fn constants(&self) -> ObjectiveConstants {
        ObjectiveConstants {
            cruise_speed_m_s: self.cruise_speed_m_s,
            energy_weight_m_per_j: self.energy_weight_m_per_j,
            zeta: self.weights.zeta,
            inflate_m: self.inflate_m(),
            mass_empty_kg: self.mass_empty_kg,
            mass_loaded_kg: self.mass_loaded_kg,
            drag_n_s_per_m: self.power.drag_n_s_per_m().to_array(),
            power_per_thrust_pow_1_5: self.power.power_per_thrust_pow_1_5(),
            samples_per_segment: super::path::OBJECTIVE_SAMPLES_PER_SEGMENT,
        }
    }

    /// The 18-dimensional search box.
    pub fn space(&self) -> SearchSpace {
        self.space.clone()
    }

    /// The nine waypoints for a decision vector of 18 numbers.
    pub fn waypoints(&self, x: &[f64]) -> [DVec3; MISSION_WAYPOINTS] {
        let free = |k: usize| DVec3::new(x[3 * k], x[3 * k + 1], x[3 * k + 2]);
        let m = &self.map.mission;
        [
            m.start_m,
            free(0),
            free(1),
            free(2),
            m.hold_m,
            free(3),
            free(4),
            free(5),
            m.release_m,
        ]
    }

    /// The decision vector of nine waypoints (the inverse of [`Self::waypoints`]).
    pub fn decision_vector(waypoints_m: &[DVec3; MISSION_WAYPOINTS]) -> Vec<f64> {
        [1, 2, 3, 5, 6, 7]
            .iter()
            .flat_map(|&i| waypoints_m[i].to_array())
            .collect()
    }

    /// J and its terms at `x`.
    pub fn terms(&self, x: &[f64]) -> CostTerms {
        let wps = self.waypoints(x);
        let [a, b] = self.leg_points(&wps);
        self.combine(
            &self.leg_sums(&a, self.mass_empty_kg),
            &self.leg_sums(&b, self.mass_loaded_kg),
        )
    }

    /// The two legs' five points each: waypoints 1-5 and 5-9.
    fn leg_points(&self, wps: &[DVec3; MISSION_WAYPOINTS]) -> [[DVec3; LEG_POINTS]; 2] {
        let mut legs = [[DVec3::ZERO; LEG_POINTS]; 2];
        legs[0].copy_from_slice(&wps[..=HOLD_INDEX]);
        legs[1].copy_from_slice(&wps[HOLD_INDEX..]);
        legs
    }

    /// J from the two legs' sums: the legs add, then Eq. 22-29 combine them.
    fn combine(&self, a: &LegSums, b: &LegSums) -> CostTerms {
        let length = a.length_m + b.length_m;
        let energy = (a.energy_x_speed + b.energy_x_speed) / self.cruise_speed_m_s;
        let weighted_violation = a.weighted_violation + b.weighted_violation;
        let violation = if length > 0.0 { weighted_violation / length } else { 0.0 };
        let cost = (length + self.energy_weight_m_per_j * energy) * (1.0 + self.weights.zeta * violation);
        // Finite waypoints far enough out overflow the spline's sums (inf - inf):
        // such a path is infinitely long, not undefined.
        let cost = if cost.is_nan() { f64::INFINITY } else { cost };
        CostTerms {
            length_m: length,
            energy_j: energy,
            violation,
            cost,
        }
    }

    /// Length, energy and weighted violation of one leg through `points`,
    /// flown with `mass_kg` on board.
    fn leg_sums(&self, points: &[DVec3; LEG_POINTS], mass_kg: f64) -> LegSums {
        LegScorer {
            power: &self.power,
            obstacles: &self.map.obstacles,
            solids: &self.shaped,
            ground: self.map.ground.as_deref().map(|t| (t, self.ground_stops_xy.as_slice())),
            inflate_m: self.inflate_m(),
            cruise_speed_m_s: self.cruise_speed_m_s,
        }
        .sums(points, mass_kg)
    }

    /// One leg's sums through five points (a stop, three points, a stop),
    /// with the payload on board (`loaded`) or not: the parts J adds up, for
    /// objectives built of other legs (a replan's remainder).
    pub fn leg_terms(&self, points: &[DVec3; LEG_POINTS], loaded: bool) -> LegSums {
        let mass_kg = if loaded {
            self.mass_loaded_kg
        } else {
            self.mass_empty_kg
        };
        self.leg_sums(points, mass_kg)
    }

    /// J of legs' sums, with `extra_weighted_violation` (violation times
    /// length, m) added to theirs: Eq. 22-29 over any list of legs.
    pub fn cost_of_legs(&self, legs: &[LegSums], extra_weighted_violation: f64) -> CostTerms {
        let length = legs.iter().map(|l| l.length_m).sum::<f64>();
        let energy = legs.iter().map(|l| l.energy_x_speed).sum::<f64>() / self.cruise_speed_m_s;
        let weighted = legs.iter().map(|l| l.weighted_violation).sum::<f64>() + extra_weighted_violation;
        let violation = if length > 0.0 { weighted / length } else { 0.0 };
        CostTerms {
            length_m: length,
            energy_j: energy,
            violation,
            cost: (length + self.energy_weight_m_per_j * energy) * (1.0 + self.weights.zeta * violation),
        }
    }

    /// Decodes `x`, builds the flown reference and checks it exactly.
    pub fn summarize(&self, x: &[f64]) -> PlanSummary {
        let waypoints_m = self.waypoints(x);
        let reference_m = planned_polyline(&waypoints_m);
        let min_clearance_m = static_clearance_m(&reference_m, &self.map.obstacles, &self.shaped, self.uav_radius_m);
        let min_altitude_m = match &self.map.ground {
            None => reference_m.iter().map(|p| p.z).fold(f64::INFINITY, f64::min),
            Some(t) => reference_m
                .iter()
                .map(|p| t.height_above_m(*p))
                .fold(f64::INFINITY, f64::min),
        };
        PlanSummary {
            waypoints_m,
            length_m: reference_m.windows(2).map(|w| w[0].distance(w[1])).sum(),
            terms: self.terms(x),
            collision_free: min_clearance_m >= 0.0 && min_altitude_m >= -PLAN_GROUND_TOLERANCE_M,
            min_clearance_m,
            min_altitude_m,
            reference_m,
        }
    }
}

/// The box of the six free waypoints: the map's bounds, six times over,
/// grouped by leg (waypoints 2-4, then 6-8; with both legs clear of the
/// obstacles, J is the sum of one term per leg), read as 3-D points.
fn search_space(map: &Map) -> Result<SearchSpace> {
    let (lo, hi) = (map.bounds.min_m.to_array(), map.bounds.max_m.to_array());
    SearchSpace::new(
        (0..FREE_WAYPOINTS).flat_map(|_| lo).collect(),
        (0..FREE_WAYPOINTS).flat_map(|_| hi).collect(),
    )?
    .with_groups(&[DECISION_DIM / 2, DECISION_DIM / 2])?
    .with_point_dim(3)
}

impl Objective for PlanningProblem {
    fn evaluate(&self, x: &[f64]) -> f64 {
        self.terms(x).cost
    }

    /// Each leg is measured once for a run of candidates that share it (the
    /// cooperative planner moves one leg at a time, so a batch shares the
    /// other); the values equal [`Self::evaluate`]'s bit for bit.
    fn evaluate_batch(&self, xs: &[Vec<f64>], out: &mut [f64]) {
        let masses = [self.mass_empty_kg, self.mass_loaded_kg];
        let mut last: [Option<([DVec3; LEG_POINTS], LegSums)>; 2] = [None, None];
        for (x, f) in xs.iter().zip(out) {
            let legs = self.leg_points(&self.waypoints(x));
            let sums: [LegSums; 2] = std::array::from_fn(|i| match &last[i] {
                Some((points, sums)) if same_points(points, &legs[i]) => *sums,
                _ => {
                    let sums = self.leg_sums(&legs[i], masses[i]);
                    last[i] = Some((legs[i], sums));
                    sums
                }
            });
            *f = self.combine(&sums[0], &sums[1]).cost;
        }
    }
}

/// Bit-for-bit equal points (so a shared leg's sums are reused only when
/// measuring it again would give the very same numbers).
fn same_points(a: &[DVec3; LEG_POINTS], b: &[DVec3; LEG_POINTS]) -> bool {
    a.iter().zip(b).all(|(p, q)| {
        p.to_array()
            .iter()
            .zip(q.to_array())
            .all(|(u, v)| u.to_bits() == v.to_bits())
    })
}

#[cfg(test)]
#[path = "objective_tests.rs"]
mod tests;
