//! A replan's objective: the paper's J over what is left of the mission
//! from the join point, its free waypoints the decision vector, with the
//! predicted obstacles seen where they will be when the reference passes.
//!
//! The remainder is one or two legs of five points each, as the planner's
//! are: a leg that starts moving at the join keeps the join and a lead-in
//! point along its tangent fixed, so that the new curve leaves in the
//! direction the vehicle flies, and re-optimises two points; a leg that
//! starts at rest (after a stop, or the leg after the hold point)
//! re-optimises three. The hold and release points stay where they are.
//! Each sample's time is the join's plus its arc length at the cruise speed
//! (and the hold's pause before the second leg); a predicted obstacle adds
//! the same violation as a static one, at its position then.

use glam::DVec3;

use crate::optim::{Objective, SearchSpace};
use crate::planning::leg_sums::{LEG_POINTS, LegSums};
use crate::planning::path::{OBJECTIVE_SAMPLES_PER_SEGMENT, spline_into};

/// Most samples one leg of five points has.
const LEG_SAMPLES: usize = (LEG_POINTS - 1) * OBJECTIVE_SAMPLES_PER_SEGMENT + 1;
use crate::planning::{Map, Obstacle, PlanningProblem};
use crate::world::penetration_depth_m;

/// A predicted obstacle: its radius and where it will be.
#[derive(Clone, Debug)]
pub struct Predicted {
    /// Radius (m).
    pub radius_m: f64,
    /// Centre at `t0_s` (m).
    pub c0_m: DVec3,
    /// Velocity at `t0_s` (m/s).
    pub velocity_m_s: DVec3,
    /// The velocity's turn rate (rad/s about a world axis; zero: straight on).
    pub turn_rad_s: DVec3,
    /// Time of `c0_m` (s).
    pub t0_s: f64,
    /// Not there before this time (s).
    pub appear_s: f64,
    /// The script's own motion (an oracle's prediction), when set.
    pub script: Option<crate::planning::moving::MovingObstacle>,
    /// The radius grows by this per second after `t0_s`: the prediction's
    /// uncertainty (m/s; none for an oracle).
    pub growth_m_s: f64,
    /// And by half this times the look-ahead squared: how far an
    /// obstacle accelerating as observed drifts from its constant-velocity
    /// prediction (m/s^2; none for an oracle or a turning track).
    pub accel_m_s2: f64,
    /// And by half this times the look-ahead squared, the look-ahead held
    /// to [`Self::TUBE_S`]: the bounded-acceleration reachable tube of an
    /// obstacle that may accelerate this much away from its prediction (the
    /// replanner's `max_obstacle_accel_m_s2`, and what a turning track's
    /// turn does not explain of its observed acceleration) (m/s^2; none for
    /// an oracle).
    pub tube_accel_m_s2: f64,
}

impl Predicted {
    /// Most the radius grows by (m).
    pub const MAX_GROWTH_M: f64 = 1.5;
    /// The reachable tube widens for this long (s), then stays as wide: the
    /// time the vehicle needs to react (a replan's lead and latency, and a
    /// stop from cruise speed at the reference's deceleration). A deviation
    /// later than that is sensed and replanned around before it matters.
    pub const TUBE_S: f64 = 2.5;

    /// Where it will be at `t_s` and how large it may be then, if there.
    pub fn sphere_at(&self, t_s: f64) -> Option<(DVec3, f64)> {
        let dt = (t_s - self.t0_s).max(0.0);
        let tube_dt = dt.min(Self::TUBE_S);
        let grown =
            (self.growth_m_s * dt + 0.5 * self.accel_m_s2 * dt * dt + 0.5 * self.tube_accel_m_s2 * tube_dt * tube_dt)
                .min(Self::MAX_GROWTH_M);
        self.center_at(t_s).map(|c| (c, self.radius_m + grown))
    }

    /// Where it will be at `t_s`, if there.
    pub fn center_at(&self, t_s: f64) -> Option<DVec3> {
        if t_s < self.appear_s {
            return None;
        }
        Some(match &self.script {
            Some(s) if !s.present(t_s) => return None,
            Some(s) => s.center_at(t_s),
            None => self.c0_m + super::turn::turned_displacement_m(self.velocity_m_s, self.turn_rad_s, t_s - self.t0_s),
        })
    }
}

/// Where a tracked obstacle is predicted over the look-ahead, and how
/// large: the tube the replanner keeps the vehicle out of (what the app
/// draws while flying live).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PredictedTube {
    /// Index in the map's `moving_obstacles`.
    pub obstacle: usize,
    /// Centre and radius (m), every [`PredictedTube::STEP_S`] from now.
    pub spheres_m: Vec<(DVec3, f64)>,
}

impl PredictedTube {
    /// Time between two of its spheres (s).
    pub const STEP_S: f64 = 0.5;

    /// `o`'s tube from `t_s` over `horizon_s`.
    pub fn of(obstacle: usize, o: &Predicted, t_s: f64, horizon_s: f64) -> Self {
        let n = (horizon_s / Self::STEP_S).floor() as usize;
        Self {
            obstacle,
            spheres_m: (0..=n)
                .filter_map(|k| o.sphere_at(t_s + k as f64 * Self::STEP_S))
                .collect(),
        }
    }
}

/// One leg of the remainder.
#[derive(Clone, Debug)]
pub struct RemainderLeg {
    /// Its fixed leading points: the join (and its lead-in point), or the stop it starts at.
    pub fixed: Vec<DVec3>,
    /// The stop it ends at.
    pub stop: DVec3,
    /// The payload on board.
    pub loaded: bool,
    /// Pause before it starts (s): the hold's, for the leg after the hold point.
    pub pause_before_s: f64,
}

impl RemainderLeg {
    /// Free points of this leg.
    pub fn free(&self) -> usize {
        LEG_POINTS - 1 - self.fixed.len()
    }
}

/// The remainder's objective.
pub struct Remainder<'a> {
    /// The static problem: map, airframe, weights.
    pub problem: &'a PlanningProblem,
    /// The legs, in order.
    pub legs: Vec<RemainderLeg>,
    /// Time at the first leg's start (s).
    pub t0_s: f64,
    /// The speed profile's limits, for the samples' times.
    pub params: crate::sim::ReferenceParams,
    /// Speed at the first leg's start (m/s): the join's.
    pub join_speed_m_s: f64,
    /// Predicted obstacles.
    pub moving: Vec<Predicted>,
    /// Clearance planned beyond the UAV radius from the predicted obstacles
    /// (m): more than the safety margin that triggers a replan, so that a
    /// plan is not triggered again by the next small change of a prediction.
    pub moving_margin_m: f64,
}

impl Remainder<'_> {
    /// Decision-vector length.
    pub fn dim(&self) -> usize {
        3 * self.legs.iter().map(RemainderLeg::free).sum::<usize>()
    }

    /// The box: the map's bounds for every free point.
    pub fn space(&self) -> crate::Result<SearchSpace> {
        let b = &self.problem.map().bounds;
        let n = self.dim() / 3;
        let sizes: Vec<usize> = self.legs.iter().map(|l| 3 * l.free()).collect();
        SearchSpace::new(
            (0..n).flat_map(|_| b.min_m.to_array()).collect(),
            (0..n).flat_map(|_| b.max_m.to_array()).collect(),
        )?
        .with_groups(&sizes)?
        .with_point_dim(3)
    }

    /// The legs' five points each for `x`.
    pub fn points(&self, x: &[f64]) -> Vec<[DVec3; LEG_POINTS]> {
        let mut k = 0;
        self.legs
            .iter()
            .map(|l| {
                let mut p = [DVec3::ZERO; LEG_POINTS];
                p[..l.fixed.len()].copy_from_slice(&l.fixed);
                for slot in p.iter_mut().take(LEG_POINTS - 1).skip(l.fixed.len()) {
                    *slot = DVec3::new(x[k], x[k + 1], x[k + 2]);
                    k += 3;
                }
                p[LEG_POINTS - 1] = l.stop;
                p
            })
            .collect()
    }

    /// The decision vector of legs' points (the inverse of [`Self::points`]).
    pub fn vector(&self, points: &[[DVec3; LEG_POINTS]]) -> Vec<f64> {
        self.legs
            .iter()
            .zip(points)
            .flat_map(|(l, p)| {
                p[l.fixed.len()..LEG_POINTS - 1]
                    .iter()
                    .flat_map(|q| q.to_array())
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    /// Violation times length against the predicted obstacles, each seen
    /// where it will be when the reference passes: the samples' times come
    /// from the speed profile the reference will have (the join's speed,
    /// the cruise speed, the lateral limit in turns, the acceleration limit,
    /// a stop at each leg's end).
    fn moving_violation(&self, points: &[[DVec3; LEG_POINTS]]) -> f64 {
        if self.moving.is_empty() {
            return 0.0;
        }
        let inflate = self.problem.uav_radius_m() + self.moving_margin_m;
        let p = &self.params;
        let two_a = 2.0 * p.max_accel_m_s2;
        let mut t = self.t0_s;
        let mut weighted = 0.0;
        // A leg's samples on the stack: its position, its speed limit, and
        // the distance from the sample before (ds[0] unused).
        let mut pos = [DVec3::ZERO; LEG_SAMPLES];
        let mut v = [0.0; LEG_SAMPLES];
        let mut ds = [0.0; LEG_SAMPLES];
        for (k, (leg, pts)) in self.legs.iter().zip(points).enumerate() {
            t += leg.pause_before_s;
            let mut n = 0;
            spline_into(pts, OBJECTIVE_SAMPLES_PER_SEGMENT, &mut |smp| {
                if n < LEG_SAMPLES {
                    let kappa = smp.curvature_per_m.length();
                    pos[n] = smp.pos_m;
                    v[n] = if kappa > 1e-9 {
                        p.cruise_speed_m_s.min((p.max_lateral_accel_m_s2 / kappa).sqrt())
                    } else {
                        p.cruise_speed_m_s
                    };
                    n += 1;
                }
            });
            if n < 2 {
                continue;
            }
            v[0] = if k == 0 { self.join_speed_m_s } else { 0.0 };
            v[n - 1] = 0.0;
            // Each distance once (a.distance(b) and b.distance(a) are the same
            // to the bit), and each pass's square root only where it can lower
            // the speed: where v^2 + 2 a ds clears v[i]^2 by more than the
            // rounding of either, its root is above v[i] and the min keeps v[i].
            for i in 1..n {
                ds[i] = pos[i].distance(pos[i - 1]);
            }
            // (A NaN keeps v[i] either way: f64::min drops it.)
            let lowers = |reach2: f64, vi: f64| reach2 < vi * vi * (1.0 + 1e-12);
            for i in 1..n {
                let reach2 = v[i - 1] * v[i - 1] + two_a * ds[i];
                if lowers(reach2, v[i]) {
                    v[i] = v[i].min(reach2.sqrt());
                }
            }
            for i in (1..n - 1).rev() {
                let reach2 = v[i + 1] * v[i + 1] + two_a * ds[i + 1];
                if lowers(reach2, v[i]) {
                    v[i] = v[i].min(reach2.sqrt());
                }
            }
            for i in 0..n - 1 {
                let (a, b) = (pos[i], pos[i + 1]);
                let ds = ds[i + 1];
                let vsum = v[i] + v[i + 1];
                let dt = if vsum > 0.0 { 2.0 * ds / vsum } else { 0.0 };
                let mid_t = t + 0.5 * dt;
                for o in &self.moving {
                    if let Some((c, radius_m)) = o.sphere_at(mid_t) {
                        let obstacle = Obstacle { center_m: c, radius_m };
                        weighted += penetration_depth_m(a, b, &obstacle, inflate) * ds / radius_m;
                    }
                }
                t += dt;
            }
        }
        weighted
    }

    /// J and its terms at `x`.
    pub fn terms(&self, x: &[f64]) -> crate::planning::CostTerms {
        let points = self.points(x);
        let sums: Vec<LegSums> = self
            .legs
            .iter()
            .zip(&points)
            .map(|(l, p)| self.problem.leg_terms(p, l.loaded))
            .collect();
        let extra = self.moving_violation(&points);
        self.problem.cost_of_legs(&sums, extra)
    }
}

impl Objective for Remainder<'_> {
    fn evaluate(&self, x: &[f64]) -> f64 {
        self.terms(x).cost
    }
}

/// A map with the known obstacles as static ones where they are predicted
/// at `t_s`, for roadmap routes around them (a map that would not validate,
/// a mission point inside one, gets none).
pub fn snapshot_map(map: &Map, moving: &[Predicted], t_s: f64) -> Map {
    let mut m = map.clone();
    m.moving_obstacles.clear();
    m.obstacles.extend(
        moving
            .iter()
            .filter_map(|o| o.sphere_at(t_s).map(|(c, radius_m)| Obstacle { center_m: c, radius_m })),
    );
    m
}

#[cfg(test)]
#[path = "remainder_tests.rs"]
mod tests;
