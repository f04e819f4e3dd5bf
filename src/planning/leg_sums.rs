//! One planned leg's share of the objective's sums (Eq. 22-28): length,
//! energy and weighted violation of the spline through five waypoints.
//!
//! This is the planner's inner loop (about 80 % of a plan's time with the
//! hybrid). Each chunk of samples (one spline segment's) is bounded by the
//! box of its samples, which rules out about half the chunk-obstacle pairs
//! that the ball of half the chunk's length around the middle of its ends
//! let through (callgrind: 7.8 % fewer instructions for `bench plan` with
//! hho-gwo); the values stay the same bit for bit, because a pair the box
//! rules out is one whose exact measure would have added zero.
//!
//! Layouts tried and measured no faster, all bit-identical (timed in one
//! process against this loop on the legs of a hho-gwo run):
//! - the per-sample arithmetic as a structure of arrays in loops the
//!   compiler vectorises: its extra stores and zeroing cost what SIMD
//!   saved; with each chunk's segment tests made branch-free, 0.89-0.94x;
//! - a second, tighter chunk test after the ball (the chunk lies in the
//!   spheroid with its ends as foci, so within sqrt(L^2 - |b - a|^2) / 2
//!   of its chord), 0.94-0.99x;
//! - two legs at once in the lanes of an SSE2 register (four lanes, with
//!   SSE2 or AVX2, were slower still): pairs 1.15-1.2x faster than the same
//!   code on one lane, but that one-lane form was slower than this loop,
//!   and `bench plan` measured the objective alone at 25.8 ms both before
//!   and after;
//! - every near chunk's exact distances without the segment tests, 0.7x.
//!
//! The values are pinned bit for bit by a test in [`super::objective`].

use glam::{DVec2, DVec3};

use super::map::Obstacle;
use super::path::{HOLD_INDEX, OBJECTIVE_SAMPLES_PER_SEGMENT as PER_SEGMENT, spline_raw_into};
use crate::model::PowerModel;
use crate::world::penetration_depth_m;
use crate::world::{Solid, Terrain};

/// Waypoints of one planned leg (stop, three free, stop).
pub const LEG_POINTS: usize = HOLD_INDEX + 1;
/// Samples of one planned leg (five waypoints, four spline segments).
const LEG_SAMPLES: usize = HOLD_INDEX * PER_SEGMENT + 1;

/// One leg's share of J's sums; J adds the two legs' and combines them, so a
/// leg that several candidates share is measured once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegSums {
    /// Length of the sampled leg (m).
    pub length_m: f64,
    /// Energy times the cruise speed (J m/s): the sum of power times segment length.
    pub energy_x_speed: f64,
    /// Violation times length: depth / the shape's size (a radius, a box's
    /// smallest half extent), plus depth below the ground (z = 0, or the
    /// terrain), per segment length (m).
    pub weighted_violation: f64,
}

/// What scoring a leg needs from the problem.
#[derive(Clone, Copy, Debug)]
pub(super) struct LegScorer<'a> {
    /// The airframe's power model.
    pub power: &'a PowerModel,
    /// The map's obstacles.
    pub obstacles: &'a [Obstacle],
    /// The map's other static shapes (cylinders, boxes, no-fly zones).
    pub solids: &'a [Solid],
    /// The map's terrain, where the ground is not flat (z = 0), and the
    /// stops on it (local x, y): a terrain is inflated like a shape except
    /// within the inflation of a stop on the ground, where the vehicle lands.
    pub ground: Option<(&'a Terrain, &'a [DVec2])>,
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
        // Pass 3: violation. A chunk of samples (one spline segment's) and
        // the polyline between them lie in the box of the samples; only
        // pairs of chunk and obstacle that the box cannot rule out are
        // tested segment by segment (a segment lies within half its length
        // of its midpoint), and only segments those tests keep are measured
        // exactly.
        let mut start = 0;
        while start + 1 < n {
            let end = (start + PER_SEGMENT).min(n - 1);
            let bound = SampleBox::of(&pos[start..=end]);
            for o in self.obstacles {
                let reach = o.radius_m + inflate;
                if !bound.may_reach(o.center_m, reach) {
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
            for solid in self.solids {
                if !solid.may_reach_box(bound.lo, bound.hi, inflate) {
                    continue;
                }
                let mut depth_x_len = 0.0;
                for k in start + 1..=end {
                    let (lo, hi) = (pos[k - 1].min(pos[k]), pos[k - 1].max(pos[k]));
                    if solid.may_reach_box(lo, hi, inflate) {
                        depth_x_len += solid.penetration_depth_m(pos[k - 1], pos[k], inflate) * ds[k];
                    }
                }
                weighted_violation += depth_x_len / solid.size_m();
            }
            match self.ground {
                None if bound.may_dip_below_ground() => {
                    for k in start + 1..=end {
                        weighted_violation += (-pos[k - 1].z.min(pos[k].z)).max(0.0) * ds[k];
                    }
                }
                None => {}
                Some((t, stops))
                    if bound.lo.z < t.highest_within_m(bound.lo.truncate(), bound.hi.truncate()) + inflate =>
                {
                    let landing = |p: DVec3| {
                        stops
                            .iter()
                            .any(|s| s.distance_squared(p.truncate()) < inflate * inflate)
                    };
                    for k in start + 1..=end {
                        let (a, b) = (pos[k - 1], pos[k]);
                        let floor = if landing(a) || landing(b) { 0.0 } else { inflate };
                        weighted_violation += t.depth_below_along_m(a, b, floor) * ds[k];
                    }
                }
                Some(_) => {}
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

/// How far the exact measure must clear a chunk's box before the box may
/// rule the pair out (m): far above the rounding of coordinates of a few
/// hundred metres (about 1e-13 m), so a pair it rules out would have
/// measured a distance beyond the reach and added an exact zero.
const BOX_MARGIN_M: f64 = 1e-9;

/// The box of a chunk of samples, which holds the polyline between them.
/// Measured on the legs of hho-gwo runs on maps 1-3, it leaves 4.5-5.0
/// chunk-obstacle pairs per leg to test, where the ball of half the chunk's
/// length around the middle of its ends (|p - a| + |p - b| <= L) left
/// 9.7-10.5, and it let through none that the ball ruled out. (A leg with a
/// non-finite sample has a NaN length, and so a NaN J, whatever its box.)
struct SampleBox {
    lo: DVec3,
    hi: DVec3,
}

impl SampleBox {
    #[inline]
    fn of(samples: &[DVec3]) -> Self {
        let (lo, hi) = samples[1..]
            .iter()
            .fold((samples[0], samples[0]), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        Self { lo, hi }
    }

    /// Whether the chunk may come within `reach_m` of `center`.
    #[inline]
    fn may_reach(&self, center: DVec3, reach_m: f64) -> bool {
        let clear = reach_m + BOX_MARGIN_M;
        // The box's closest point to `center` (glam's `clamp`, without its check that lo <= hi).
        center.max(self.lo).min(self.hi).distance_squared(center) < clear * clear
    }

    /// Whether the chunk may reach below the ground (z < 0).
    #[inline]
    fn may_dip_below_ground(&self) -> bool {
        self.lo.z < 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::VehicleParams;
    use crate::planning::Map;
    use rand::{Rng, SeedableRng};

    /// A pair the box rules out is clear of the obstacle: every segment of
    /// the chunk measures beyond the reach, so it would have added zero.
    #[test]
    fn a_chunk_box_rules_out_only_pairs_that_are_clear() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let mut ruled_out = 0;
        for _ in 0..20_000 {
            let start = DVec3::new(rng.random(), rng.random(), rng.random()) * 10.0;
            let mut chunk = [start; PER_SEGMENT + 1];
            for k in 1..chunk.len() {
                chunk[k] = chunk[k - 1] + (DVec3::new(rng.random(), rng.random(), rng.random()) - 0.5) * 2.0;
            }
            let bound = SampleBox::of(&chunk);
            let center = DVec3::new(rng.random(), rng.random(), rng.random()) * 12.0 - 1.0;
            let obstacle = Obstacle {
                center_m: center,
                radius_m: 1.0,
            };
            let reach = 1.0 + 0.45;
            if !bound.may_reach(center, reach) {
                ruled_out += 1;
                for w in chunk.windows(2) {
                    assert_eq!(
                        penetration_depth_m(w[0], w[1], &obstacle, 0.45),
                        0.0,
                        "{chunk:?} {center}"
                    );
                }
            }
        }
        assert!(ruled_out > 5_000, "{ruled_out}");
    }

    #[test]
    fn a_leg_with_a_non_finite_point_scores_nan_without_panicking() {
        let params = VehicleParams::default();
        let power = PowerModel::new(&params);
        let map = Map::builtin(1, params.uav_radius_m()).unwrap();
        let scorer = LegScorer {
            power: &power,
            obstacles: &map.obstacles,
            solids: &[],
            ground: None,
            inflate_m: 0.45,
            cruise_speed_m_s: 1.0,
        };
        let (a, b) = (DVec3::new(1.0, 2.0, 3.0), DVec3::new(6.0, 5.0, 1.0));
        for bad in [f64::INFINITY, f64::NEG_INFINITY, 1e300] {
            let sums = scorer.sums(&[a, DVec3::new(bad, 1.0, 1.0), b, a, b], 3.0);
            assert!(!sums.length_m.is_finite(), "{bad}: {sums:?}");
        }
    }
}
