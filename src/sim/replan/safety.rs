//! The safety check of a replan's candidates: their predicted clearance
//! against the static obstacles (exact) and the predicted moving ones, the
//! brake to a hover on the committed path, and the steps at a join.

use glam::DVec3;

use super::replanner::Replanner;
use crate::error::Result;
use crate::planning::path::{PathSample, SampledLeg};
use crate::sim::reference::{JoinState, MissionReference, Stage};

/// How long a stopped vehicle hovers before the mission gives up (s).
pub const STOP_HOVER_S: f64 = 600.0;
/// An escape (a remainder predicted to be hit, flown because braking or
/// hovering would be hit worse) must keep this much more clearance (m).
pub(super) const ESCAPE_GAIN_M: f64 = 0.05;
/// A stopped vehicle tries again this often (s).
pub const RETRY_S: f64 = 0.5;

/// The largest difference of position, velocity and acceleration between
/// two references at `t_s` (m, m/s, m/s^2).
pub fn join_jump(a: &MissionReference, b: &MissionReference, t_s: f64) -> f64 {
    let (sa, sb) = (a.sample(t_s), b.sample(t_s));
    (sa.acc_world_m_s2 - sb.acc_world_m_s2)
        .abs()
        .max_element()
        .max(join_jump_pos_vel(a, b, t_s))
}

/// The largest difference of position and velocity between two references at `t_s` (m, m/s).
pub fn join_jump_pos_vel(a: &MissionReference, b: &MissionReference, t_s: f64) -> f64 {
    let (sa, sb) = (a.sample(t_s), b.sample(t_s));
    (sa.pos_world_m - sb.pos_world_m)
        .abs()
        .max_element()
        .max((sa.vel_world_m_s - sb.vel_world_m_s).abs().max_element())
}

impl Replanner<'_> {
    /// Smallest predicted clearance of `r` over [from, to] against the
    /// known moving obstacles as foreseen at `now` (m).
    pub(super) fn predicted_clearance(&self, r: &MissionReference, now: f64, from: f64, to: f64) -> f64 {
        let predicted = self
            .tracker
            .predicted(now, self.cfg.prediction_growth, self.cfg.max_obstacle_accel_m_s2);
        if predicted.is_empty() {
            return f64::INFINITY;
        }
        let uav = self.problem.uav_radius_m();
        let mut best = f64::INFINITY;
        let mut cursor = 0;
        let mut t = from;
        let end = to.min(r.duration_s());
        loop {
            let p = r.position_with_cursor(t, &mut cursor);
            for o in &predicted {
                if let Some((c, radius_m)) = o.sphere_at(t) {
                    best = best.min(p.distance(c) - radius_m - uav);
                }
            }
            if t >= end {
                return best;
            }
            t = (t + 0.05).min(end);
        }
    }
    /// Predicted clearance of the new reference from the join on, against
    /// the static obstacles (exact) and the predicted moving ones (m).
    pub(super) fn remainder_clearance(&self, r: &MissionReference, t_now: f64, join_t_s: f64) -> f64 {
        let uav = self.problem.uav_radius_m();
        let mut cursor = 0;
        let mut path = Vec::new();
        let mut t = join_t_s;
        while t < r.duration_s() {
            path.push(r.position_with_cursor(t, &mut cursor));
            t += 0.05;
        }
        path.push(r.position_with_cursor(r.duration_s(), &mut cursor));
        let fixed = self.problem.map().clearance_m(&path, uav);
        fixed.min(self.predicted_clearance(r, t_now, join_t_s, r.duration_s()))
    }
}

/// The committed reference to the join, then along its own path to a stop
/// at the tangential acceleration limit, then a hover of [`STOP_HOVER_S`].
pub(super) fn brake(
    committed: &MissionReference,
    join: &JoinState,
    p: &crate::sim::ReferenceParams,
) -> Result<MissionReference> {
    let distance = join.speed_m_s * join.speed_m_s / (2.0 * p.max_accel_m_s2) + 0.05;
    let mut samples = vec![PathSample {
        pos_m: join.pos_m,
        tangent: join.tangent,
        curvature_per_m: join.curvature_per_m,
    }];
    let mut t = join.t_s;
    let mut travelled = 0.0;
    let mut cursor = 0;
    while travelled < distance && t < committed.duration_s() {
        t += 0.02;
        let s = committed.sample_with_cursor(t, &mut cursor);
        let last = samples[samples.len() - 1].pos_m;
        let step = s.pos_world_m.distance(last);
        if step < 1e-6 {
            continue;
        }
        travelled += step;
        samples.push(PathSample {
            pos_m: s.pos_world_m,
            tangent: (s.pos_world_m - last) / step,
            curvature_per_m: DVec3::ZERO,
        });
    }
    committed.joined(
        join,
        vec![
            Stage::Leg {
                leg: SampledLeg { samples },
                cruise_speed_m_s: p.cruise_speed_m_s.max(join.speed_m_s),
            },
            Stage::Pause(STOP_HOVER_S),
        ],
        p,
    )
}
