//! One planned leg's share of the objective's sums (Eq. 22-28): length,
//! energy and weighted violation of the spline through five waypoints,
//! scored one leg at a time or two at once.
//!
//! This is the planner's inner loop (about 80 % of a plan's time with the
//! hybrid). It is written once, on [`super::lanes`]: the planner's batches
//! score their legs in pairs, one leg per lane of an SSE2 register, and a
//! single leg is the same code on one lane. The lanes never mix and every
//! lane performs the one-leg operations in the one-leg order, so a leg's
//! sums have the same bits either way (a test pins it, and a test in
//! [`super::objective`] pins J to the values recorded before lanes existed).
//!
//! Measured in one process on the legs of a hho-gwo run on map 1 (15 030
//! candidates, one thread, 2026-12-17): first legs 845 ns one at a time and
//! 690 ns in pairs; second legs 1.14-1.19x faster in pairs. A plan gains
//! less (the objective alone about 1.06x, `bench plan` about 1.03x), as
//! the legs' share of it is smaller than a loop over legs alone. Four lanes
//! were slower than two (725 ns with two-wide SSE2, no better with
//! four-wide AVX2 chosen at run time), eight slower still. The spline,
//! thrust, length and energy vectorise well (about 250 ns per leg in
//! pairs); most of the rest is the violation's culling tests, branches
//! that differ between legs. Layouts tried
//! before and measured slower, all bit-identical: the structure-of-arrays
//! form with each chunk's segment tests made branch-free, 0.89-0.94x; a
//! second, tighter chunk test (the chunk lies in the spheroid with its ends
//! as foci, so within sqrt(L^2 - |b - a|^2) / 2 of its chord), 0.94-0.99x;
//! every near chunk's exact distances without the segment tests, 0.7x.

use glam::DVec3;

use super::lanes::{F, V};
use super::map::Obstacle;
use super::path::{HOLD_INDEX, OBJECTIVE_SAMPLES_PER_SEGMENT as PER_SEGMENT};
use crate::model::{GRAVITY_M_S2, PowerModel};

/// Waypoints of one planned leg (stop, three free, stop).
pub(super) const LEG_POINTS: usize = HOLD_INDEX + 1;
/// Samples of one planned leg (five waypoints, four spline segments).
const LEG_SAMPLES: usize = HOLD_INDEX * PER_SEGMENT + 1;

/// One leg's share of J's sums; J adds the two legs' and combines them, so a
/// leg that several candidates share is measured once.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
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
    /// flown with `mass_kg` on board. Consecutive repeated points count
    /// once, as in the flown spline; a leg of one point scores zero.
    pub fn sums(&self, points: &[DVec3; LEG_POINTS], mass_kg: f64) -> LegSums {
        let (distinct, n) = distinct_points(points);
        let legs = [distinct];
        match n {
            LEG_POINTS => self.sums_lanes::<1, LEG_POINTS>(&legs, mass_kg)[0],
            4 => self.sums_lanes::<1, 4>(&legs, mass_kg)[0],
            3 => self.sums_lanes::<1, 3>(&legs, mass_kg)[0],
            2 => self.sums_lanes::<1, 2>(&legs, mass_kg)[0],
            _ => LegSums::default(),
        }
    }

    /// [`Self::sums`] of two legs flown with the same `mass_kg`, at once.
    pub fn sums_pair(&self, legs: &[[DVec3; LEG_POINTS]; 2], mass_kg: f64) -> [LegSums; 2] {
        if legs.iter().all(all_distinct) {
            self.sums_lanes::<2, LEG_POINTS>(legs, mass_kg)
        } else {
            legs.map(|l| self.sums(&l, mass_kg))
        }
    }

    /// The sums of `N` legs through their first `P` points (distinct, at least two).
    #[inline(always)]
    fn sums_lanes<const N: usize, const P: usize>(
        &self,
        legs: &[[DVec3; LEG_POINTS]; N],
        mass_kg: f64,
    ) -> [LegSums; N] {
        let points: [V<N>; LEG_POINTS] = std::array::from_fn(|j| V::gather(std::array::from_fn(|i| legs[i][j])));
        let n = (P - 1) * PER_SEGMENT + 1;
        let (pos, thrust_sq) = self.sample_spline::<N, P>(&points, mass_kg);
        // Length and energy (Eq. 22-23); segment k joins samples k-1 and k.
        let mut ds = [F::splat(0.0); LEG_SAMPLES];
        let mut mid = [V::ZERO; LEG_SAMPLES];
        for k in 1..n {
            ds[k] = pos[k - 1].distance(pos[k]);
            mid[k] = (pos[k - 1] + pos[k]).scale(F::splat(0.5));
        }
        let (mut length, mut energy_x_v) = (F::splat(0.0), F::splat(0.0));
        for k in 1..n {
            length = length + ds[k];
            energy_x_v = energy_x_v + thrust_sq[k].map(|t| self.power.shared_thrust_w(t)) * ds[k];
        }
        let weighted = self.weighted_violation(&pos, &ds, &mid, n);
        std::array::from_fn(|i| LegSums {
            length_m: length.0[i],
            energy_x_speed: energy_x_v.0[i],
            weighted_violation: weighted.0[i],
        })
    }

    /// Positions and squared thrusts at the samples of the spline through
    /// the first `P` of `p`: the natural spline of [`super::path`]
    /// (chord-length knots, forward differences along each segment), and
    /// the thrust of [`PowerModel::required_thrust_n`] for the curve's
    /// centripetal acceleration at the cruise speed (a cusp has no tangent:
    /// hover thrust).
    #[inline(always)]
    fn sample_spline<const N: usize, const P: usize>(
        &self,
        p: &[V<N>; LEG_POINTS],
        mass_kg: f64,
    ) -> ([V<N>; LEG_SAMPLES], [F<N>; LEG_SAMPLES]) {
        let np = P;
        let mut h = [F::splat(0.0); LEG_POINTS];
        for i in 0..np - 1 {
            h[i] = p[i].distance(p[i + 1]);
        }
        // Second derivatives at the knots: the tridiagonal system by the
        // Thomas algorithm, as `path::natural_second_derivatives`.
        let mut m = [V::ZERO; LEG_POINTS];
        let mut diag = [F::splat(0.0); LEG_POINTS];
        for i in 1..np - 1 {
            diag[i] = F::splat(2.0) * (h[i - 1] + h[i]);
            m[i] = ((p[i + 1] - p[i]).over(h[i]) - (p[i] - p[i - 1]).over(h[i - 1])).scale(F::splat(6.0));
        }
        for i in 2..np - 1 {
            let w = h[i - 1] / diag[i - 1];
            diag[i] = diag[i] - w * h[i - 1];
            let prev = m[i - 1];
            m[i] = m[i] - prev.scale(w);
        }
        for i in (1..np - 1).rev() {
            let next = m[i + 1];
            m[i] = (m[i] - next.scale(h[i])).over(diag[i]);
        }

        let v = self.cruise_speed_m_s;
        let drag = self.power.drag_n_s_per_m();
        let mass = F::splat(mass_kg);
        let du = 1.0 / PER_SEGMENT as f64;
        let (h1, h2, h3) = (F::splat(du), F::splat(du * du), F::splat(du * du * du));
        let mut pos = [V::ZERO; LEG_SAMPLES];
        let mut thrust_sq = [F::splat(0.0); LEG_SAMPLES];
        let mut n = 0;
        for seg in 0..np - 1 {
            // The segment's cubic a + b u + c u^2 + d u^3 (`Cubic::of_segment`) and its walk.
            let k = h[seg] * h[seg] / F::splat(6.0);
            let (m0, m1) = (m[seg], m[seg + 1]);
            let b = p[seg + 1] - p[seg] - m0.scale(F::splat(2.0) * k) - m1.scale(k);
            let c = m0.scale(F::splat(3.0) * k);
            let d = (m1 - m0).scale(k);
            let (mut at, mut d1, mut d2) = (p[seg], b, c.scale(F::splat(2.0)));
            let mut pos_step = b.scale(h1) + c.scale(h2) + d.scale(h3);
            let mut pos_step2 = c.scale(F::splat(2.0) * h2) + d.scale(F::splat(6.0) * h3);
            let pos_step3 = d.scale(F::splat(6.0) * h3);
            let mut d1_step = c.scale(F::splat(2.0) * h1) + d.scale(F::splat(3.0) * h2);
            let d1_step2 = d.scale(F::splat(6.0) * h2);
            let d2_step = d.scale(F::splat(6.0) * h1);
            let last = if seg == np - 2 { PER_SEGMENT } else { PER_SEGMENT - 1 };
            for _ in 0..=last {
                // Tangent times v and curvature times v^2 (`RawSample::tangent_curvature`).
                let speed2 = d1.length_squared();
                let cusp = speed2.lt(F::splat(1e-24));
                let inv_speed2 = F::splat(1.0) / speed2;
                let curvature = (d2 - d1.scale(d1.dot(d2) * inv_speed2)).scale(inv_speed2);
                let vel = d1.scale(inv_speed2.sqrt()).scale(F::splat(v)).zero_where(cusp);
                let acc = curvature.scale(F::splat(v * v)).zero_where(cusp);
                // m (a + g) + K_d v.
                let thrust = V {
                    x: mass * (acc.x + F::splat(0.0)) + F::splat(drag.x) * vel.x,
                    y: mass * (acc.y + F::splat(0.0)) + F::splat(drag.y) * vel.y,
                    z: mass * (acc.z + F::splat(GRAVITY_M_S2)) + F::splat(drag.z) * vel.z,
                };
                pos[n] = at;
                thrust_sq[n] = thrust.length_squared();
                n += 1;
                at = at + pos_step;
                pos_step = pos_step + pos_step2;
                pos_step2 = pos_step2 + pos_step3;
                d1 = d1 + d1_step;
                d1_step = d1_step + d1_step2;
                d2 = d2 + d2_step;
            }
        }
        (pos, thrust_sq)
    }

    /// Weighted violation (Eq. 24-28, times length) of the sampled legs with
    /// positions `pos`, segment lengths `ds[k]` and midpoints `mid[k]` (of
    /// samples k-1 and k; index 0 unused), of which the first `n` are set.
    ///
    /// A segment lies within half its length of its midpoint; a spline
    /// segment's chunk of samples, of arc length L between ends a and b, lies
    /// in the ball of radius L/2 around (a + b)/2 (|p - a| + |p - b| <= L).
    /// Only pairs that these balls cannot rule out are measured exactly. A
    /// lane whose test rules a pair out adds zeros, which leaves its sum
    /// (never negative) as it is.
    #[inline(always)]
    fn weighted_violation<const N: usize>(
        &self,
        pos: &[V<N>; LEG_SAMPLES],
        ds: &[F<N>; LEG_SAMPLES],
        mid: &[V<N>; LEG_SAMPLES],
        n: usize,
    ) -> F<N> {
        let half = F::splat(0.5);
        let mut weighted = F::splat(0.0);
        let mut start = 0;
        while start + 1 < n {
            let end = (start + PER_SEGMENT).min(n - 1);
            let mut chunk_len = F::splat(-0.0);
            for d in &ds[start + 1..=end] {
                chunk_len = chunk_len + *d;
            }
            let chunk_half_m = half * chunk_len;
            let chunk_mid = (pos[start] + pos[end]).scale(half);
            for o in self.obstacles {
                let reach = F::splat(o.radius_m + self.inflate_m);
                let far = reach + chunk_half_m;
                // Written as a skip when `d^2 >= far^2`, so NaN is never ruled out.
                let near = chunk_mid.distance_squared_to(o.center_m).ge(far * far).not();
                if !near.any() {
                    continue;
                }
                let mut depth_x_len = F::splat(0.0);
                for k in start + 1..=end {
                    let far = reach + half * ds[k];
                    let close = near.and(mid[k].distance_squared_to(o.center_m).lt(far * far));
                    if close.any() {
                        // `collision::penetration_depth_m`: max(radius + inflate - distance, 0).
                        let depth = (reach - segment_distance_m(pos[k - 1], pos[k], o.center_m)).map(|x| x.max(0.0));
                        depth_x_len = depth_x_len + close.select(depth * ds[k]);
                    }
                }
                weighted = weighted + near.select(depth_x_len / F::splat(o.radius_m));
            }
            let low = (chunk_mid.z - chunk_half_m).lt(F::splat(0.0));
            if low.any() {
                for k in start + 1..=end {
                    let mut below = [0.0; N];
                    for (i, b) in below.iter_mut().enumerate() {
                        *b = (-pos[k - 1].z.0[i].min(pos[k].z.0[i])).max(0.0);
                    }
                    weighted = weighted + low.select(F(below) * ds[k]);
                }
            }
            start = end;
        }
        weighted
    }
}

/// The points of `points` without consecutive repeats (closer than 1e-9 m,
/// or not finite), as the flown spline drops them, and their number.
fn distinct_points(points: &[DVec3; LEG_POINTS]) -> ([DVec3; LEG_POINTS], usize) {
    let mut out = [DVec3::ZERO; LEG_POINTS];
    let mut n = 0;
    for &p in points {
        if n == 0 || out[n - 1].distance_squared(p) > 1e-18 {
            out[n] = p;
            n += 1;
        }
    }
    (out, n)
}

/// True when no point of `points` repeats the one before it (see [`distinct_points`]).
#[inline]
fn all_distinct(points: &[DVec3; LEG_POINTS]) -> bool {
    points.windows(2).all(|w| w[0].distance_squared(w[1]) > 1e-18)
}

/// Distance (m) from the segments `a`-`b` to `point`, lane by lane: parry's
/// `Segment::distance_to_local_point` (solid), the same operations in the
/// same order, so the same bits as [`super::collision::penetration_depth_m`]'s.
#[inline(always)]
fn segment_distance_m<const N: usize>(a: V<N>, b: V<N>, point: DVec3) -> F<N> {
    let p = V::splat(point);
    let ab = b - a;
    let ab_ap = ab.dot(p - a);
    let sqnab = ab.length_squared();
    let inner = a + ab.scale(ab_ap / sqnab);
    let proj = V::select_or(ab_ap.le(F::splat(0.0)), a, V::select_or(ab_ap.ge(sqnab), b, inner));
    (p - proj).length_squared().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::VehicleParams;
    use crate::planning::Map;
    use crate::planning::path::spline_raw_into;
    use rand::{Rng, SeedableRng};

    fn bits(s: &LegSums) -> [u64; 3] {
        [s.length_m, s.energy_x_speed, s.weighted_violation].map(f64::to_bits)
    }

    fn scorer<'a>(power: &'a PowerModel, map: &'a Map) -> LegScorer<'a> {
        LegScorer {
            power,
            obstacles: &map.obstacles,
            inflate_m: 0.45,
            cruise_speed_m_s: 1.3,
        }
    }

    /// Random legs in and around each built-in map (many through obstacles,
    /// some below the ground, some with repeated points), scored in pairs
    /// and one at a time.
    #[test]
    fn legs_scored_in_pairs_equal_legs_scored_alone_bit_for_bit() {
        let power = PowerModel::new(&VehicleParams::default());
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (mut violating, mut below) = (0, 0);
        for map_id in 1..=3 {
            let map = Map::builtin(map_id, 0.25).unwrap();
            let scorer = scorer(&power, &map);
            let (lo, hi) = (map.bounds.min_m, map.bounds.max_m);
            for trial in 0..3000 {
                let mut point = || lo + (hi - lo) * DVec3::new(rng.random(), rng.random(), rng.random());
                let mut legs: [[DVec3; LEG_POINTS]; 2] = std::array::from_fn(|_| std::array::from_fn(|_| point()));
                match trial % 10 {
                    0 => legs[0][2].z = -1.0,
                    1 => legs[1][3] = legs[1][2],
                    2 => legs[0] = [legs[0][0]; LEG_POINTS],
                    _ => {}
                }
                let mass = if trial % 2 == 0 { 3.0 } else { 4.0 };
                let pair = scorer.sums_pair(&legs, mass);
                for (leg, sums) in legs.iter().zip(&pair) {
                    let alone = scorer.sums(leg, mass);
                    assert_eq!(bits(sums), bits(&alone), "map {map_id}, trial {trial}");
                    violating += usize::from(alone.weighted_violation > 0.0);
                }
                below += usize::from(trial % 10 == 0 && pair[0].weighted_violation > 0.0);
            }
        }
        // The violation's exact distances and the ground term were exercised.
        assert!(violating > 2000 && below > 200, "{violating} {below}");
    }

    /// The samples are those of the flown spline, and the thrust is the
    /// power model's, bit for bit.
    #[test]
    fn samples_are_the_splines_and_the_thrust_the_power_models() {
        let params = VehicleParams::default();
        let power = PowerModel::new(&params);
        let map = Map::builtin(2, 0.25).unwrap();
        let scorer = scorer(&power, &map);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for _ in 0..200 {
            let leg: [DVec3; LEG_POINTS] =
                std::array::from_fn(|_| DVec3::new(rng.random(), rng.random(), rng.random()) * 10.0);
            let (pos, thrust_sq) = scorer.sample_spline::<1, LEG_POINTS>(&leg.map(|p| V::gather([p])), 4.0);
            let mut k = 0;
            spline_raw_into(&leg, PER_SEGMENT, &mut |s| {
                assert_eq!(pos[k].lane(0), s.pos_m, "sample {k}");
                let (vel, acc) = s
                    .tangent_curvature()
                    .map_or((DVec3::ZERO, DVec3::ZERO), |(t, c)| (t * 1.3, c * (1.3 * 1.3)));
                let thrust = power.required_thrust_n(4.0, vel, acc).length_squared();
                assert_eq!(thrust_sq[k].0[0].to_bits(), thrust.to_bits(), "sample {k}");
                k += 1;
            });
            assert_eq!(k, LEG_SAMPLES);
        }
    }

    #[test]
    fn a_leg_of_one_point_scores_zero_and_repeats_count_once() {
        let power = PowerModel::new(&VehicleParams::default());
        let map = Map::builtin(1, 0.25).unwrap();
        let scorer = scorer(&power, &map);
        let (a, b, c) = (
            DVec3::new(1.0, 2.0, 3.0),
            DVec3::new(4.0, 1.0, 2.0),
            DVec3::new(6.0, 5.0, 1.0),
        );
        assert_eq!(scorer.sums(&[a; LEG_POINTS], 3.0), LegSums::default());
        let repeated = scorer.sums(&[a, a, b, c, c], 3.0);
        let straight = (b - a).length() + (c - b).length();
        assert!(
            repeated.length_m >= straight && repeated.length_m < straight * 1.2,
            "{repeated:?}"
        );
        assert_eq!(bits(&repeated), bits(&scorer.sums(&[a, b, b, b, c], 3.0)));
    }
}
