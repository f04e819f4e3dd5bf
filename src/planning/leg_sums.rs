//! One planned leg's share of the objective's sums (Eq. 22-28): length,
//! energy and weighted violation of the spline through five waypoints.
//!
//! This is the planner's inner loop (about 70 % of a plan's time with the
//! hybrid). A structure-of-arrays version of it, with the per-sample
//! arithmetic in loops the compiler vectorises, gave the same bits but was
//! no faster on the 2-core development host (its extra stores
//! and zeroing cost what SIMD saved), so the fused form stays. Tried again
//! on 2026-12-17, timed in one process against this loop on the legs of a
//! hho-gwo run, all bit-identical: the structure-of-arrays form with each
//! chunk's segment tests made branch-free, 0.89-0.94x; a second, tighter
//! chunk test (the chunk lies in the spheroid with its ends as foci, so
//! within sqrt(L^2 - |b - a|^2) / 2 of its chord), 0.94-0.99x. The values
//! are pinned bit for bit by a test in [`super::objective`].

use glam::DVec3;

use super::collision::penetration_depth_m;
use super::map::Obstacle;
use super::path::{HOLD_INDEX, OBJECTIVE_SAMPLES_PER_SEGMENT as PER_SEGMENT, spline_raw_into};
use crate::model::PowerModel;

/// Waypoints of one planned leg (stop, three free, stop).
pub(super) const LEG_POINTS: usize = HOLD_INDEX + 1;
/// Samples of one planned leg (five waypoints, four spline segments).
const LEG_SAMPLES: usize = HOLD_INDEX * PER_SEGMENT + 1;

/// One leg's share of J's sums; J adds the two legs' and combines them, so a
/// leg that several candidates share is measured once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct LegSums {
    /// Length of the sampled leg (m).
    pub length_m: f64,
    /// Energy times the cruise speed (J m/s): the sum of power times segment length.
    pub energy_x_speed: f64,
    /// Violation times length: depth / obstacle radius, plus depth below ground, per segment length (m).
    pub weighted_violation: f64,
}

/// What scoring a leg needs from the problem.
#[derive(Clone, Copy, Debug)]
pub(super) struct LegScorer<'a> {
    /// The airframe's power model.
    pub power: &'a PowerModel,
    /// The map's obstacles.
    pub obstacles: &'a [Obstacle],
    /// UAV radius plus safety margin (m): how far every obstacle is inflated.
    pub inflate_m: f64,
    /// The cruise speed along the curve (m/s).
    pub cruise_speed_m_s: f64,
}

impl LegScorer<'_> {
    /// Length, energy and weighted violation of the leg through `points`,
    /// flown with `mass_kg` on board.
    pub fn sums(&self, points: &[DVec3; LEG_POINTS], mass_kg: f64) -> LegSums {
        let inflate = self.inflate_m;
        let v = self.cruise_speed_m_s;
        let (mut length, mut energy_x_v, mut weighted_violation) = (0.0, 0.0, 0.0);
        // Per sample k: position, squared thrust; per segment k (samples k-1, k): length, midpoint.
        let mut pos = [DVec3::ZERO; LEG_SAMPLES];
        let mut thrust_sq = [0.0; LEG_SAMPLES];
        let mut ds = [0.0; LEG_SAMPLES];
        let mut mid = [DVec3::ZERO; LEG_SAMPLES];
        // Pass 1: sample the leg; the thrust for the curve's centripetal
        // acceleration at the cruise speed (a cusp has no tangent: hover thrust).
        let mut n = 0;
        spline_raw_into(points, PER_SEGMENT, &mut |s| {
            let (vel, acc) = match s.tangent_curvature() {
                Some((tangent, curvature)) => (tangent * v, curvature * (v * v)),
                None => (DVec3::ZERO, DVec3::ZERO),
            };
            pos[n] = s.pos_m;
            thrust_sq[n] = self.power.required_thrust_n(mass_kg, vel, acc).length_squared();
            n += 1;
        });
        // Pass 2: length and energy (Eq. 22-23), independent per sample so the square roots overlap.
        for k in 1..n {
            ds[k] = pos[k - 1].distance(pos[k]);
            mid[k] = 0.5 * (pos[k - 1] + pos[k]);
        }
        for k in 1..n {
            length += ds[k];
            energy_x_v += self.power.shared_thrust_w(thrust_sq[k]) * ds[k];
        }
        // Pass 3: violation. A segment lies within half its length of its
        // midpoint; a spline segment's chunk of samples, of arc length L
        // between ends a and b, lies in the ball of radius L/2 around
        // (a + b)/2 (|p - a| + |p - b| <= L). Only pairs that these balls
        // cannot rule out are measured exactly.
        let mut start = 0;
        while start + 1 < n {
            let end = (start + PER_SEGMENT).min(n - 1);
            let chunk_half_m = 0.5 * ds[start + 1..=end].iter().sum::<f64>();
            let chunk_mid = 0.5 * (pos[start] + pos[end]);
            for o in self.obstacles {
                let reach = o.radius_m + inflate;
                let far = reach + chunk_half_m;
                if chunk_mid.distance_squared(o.center_m) >= far * far {
                    continue;
                }
                let mut depth_x_len = 0.0;
                for k in start + 1..=end {
                    let far = reach + 0.5 * ds[k];
                    if mid[k].distance_squared(o.center_m) < far * far {
                        depth_x_len += penetration_depth_m(pos[k - 1], pos[k], o, inflate) * ds[k];
                    }
                }
                weighted_violation += depth_x_len / o.radius_m;
            }
            if chunk_mid.z - chunk_half_m < 0.0 {
                for k in start + 1..=end {
                    weighted_violation += (-pos[k - 1].z.min(pos[k].z)).max(0.0) * ds[k];
                }
            }
            start = end;
        }
        LegSums {
            length_m: length,
            energy_x_speed: energy_x_v,
            weighted_violation,
        }
    }
}
