//! Spherical obstacles, and the exact clearance between a polyline (the
//! reference, or a flown trajectory) and them.
//!
//! Uses parry3d's segment-point projection: the distance from a segment to a
//! sphere is the distance from the segment to the centre minus the radius,
//! exactly, so nothing can slip between two samples.

use glam::DVec3;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::Segment;
use serde::{Deserialize, Serialize};

/// A spherical obstacle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Centre (m, world).
    pub center_m: DVec3,
    /// Radius (m).
    pub radius_m: f64,
}

/// Smallest clearance of any segment of `polyline` to any obstacle inflated by
/// `uav_radius_m`: centre distance - radius - UAV radius (m). Negative means the
/// vehicle's sphere intersects an obstacle. `f64::INFINITY` with no obstacles.
///
/// Exact: a segment lies within half its length of its midpoint, so a pair
/// whose lower bound (midpoint distance - half length - radius) cannot beat
/// the best clearance so far skips parry's projection; every other pair is
/// measured exactly.
pub fn min_clearance_m(polyline: &[DVec3], obstacles: &[Obstacle], uav_radius_m: f64) -> f64 {
    if polyline.len() < 2 {
        return obstacles
            .iter()
            .map(|o| distance_to_polyline_m(polyline, o.center_m) - o.radius_m - uav_radius_m)
            .fold(f64::INFINITY, f64::min);
    }
    // `best` is the smallest centre distance - radius found so far.
    let mut best = f64::INFINITY;
    for w in polyline.windows(2) {
        let mid = 0.5 * (w[0] + w[1]);
        let half_m = 0.5 * w[0].distance(w[1]);
        for o in obstacles {
            let bound = best + half_m + o.radius_m;
            if best.is_finite() && bound > 0.0 && mid.distance_squared(o.center_m) >= bound * bound {
                continue;
            }
            let d = Segment::new(w[0], w[1]).distance_to_local_point(o.center_m, true);
            best = best.min(d - o.radius_m);
        }
    }
    best - uav_radius_m
}

/// Exact distance from `point` to the polyline (m).
pub fn distance_to_polyline_m(polyline: &[DVec3], point: DVec3) -> f64 {
    match polyline {
        [] => f64::INFINITY,
        [p] => p.distance(point),
        _ => polyline
            .windows(2)
            .map(|w| Segment::new(w[0], w[1]).distance_to_local_point(point, true))
            .fold(f64::INFINITY, f64::min),
    }
}

/// How deep the segment `a`-`b` reaches into `obstacle` inflated by `inflate_m`:
/// max(radius + inflate - distance(segment, centre), 0) (m), exactly. Callers
/// with many segments cull far pairs first (a segment lies within half its
/// length of its midpoint).
pub fn penetration_depth_m(a: DVec3, b: DVec3, obstacle: &Obstacle, inflate_m: f64) -> f64 {
    let d = Segment::new(a, b).distance_to_local_point(obstacle.center_m, true);
    (obstacle.radius_m + inflate_m - d).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_through_sphere_between_samples_is_caught() {
        let obstacle = Obstacle {
            center_m: DVec3::new(5.0, 0.0, 0.0),
            radius_m: 0.5,
        };
        // Two samples 10 m apart on either side of the sphere.
        let path = [DVec3::ZERO, DVec3::new(10.0, 0.0, 0.0)];
        let c = min_clearance_m(&path, &[obstacle], 0.3);
        assert!((c - (-0.8)).abs() < 1e-12, "{c}");
    }

    #[test]
    fn penetration_agrees_with_clearance() {
        let o = Obstacle {
            center_m: DVec3::new(5.0, 0.5, 0.0),
            radius_m: 1.0,
        };
        let (a, b) = (DVec3::ZERO, DVec3::new(10.0, 0.0, 0.0));
        let p = penetration_depth_m(a, b, &o, 0.3);
        assert!((p - 0.8).abs() < 1e-12);
        assert!((min_clearance_m(&[a, b], &[o], 0.3) + p).abs() < 1e-12);
        let far = Obstacle {
            center_m: DVec3::new(5.0, 9.0, 0.0),
            radius_m: 1.0,
        };
        assert_eq!(penetration_depth_m(a, b, &far, 0.3), 0.0);
    }

    #[test]
    fn pruned_clearance_equals_brute_force() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..50 {
            let mut p = DVec3::ZERO;
            let path: Vec<DVec3> = (0..200)
                .map(|_| {
                    p += DVec3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    );
                    p
                })
                .collect();
            let obstacles: Vec<Obstacle> = (0..7)
                .map(|_| Obstacle {
                    center_m: DVec3::new(
                        rng.random_range(-8.0..8.0),
                        rng.random_range(-8.0..8.0),
                        rng.random_range(-8.0..8.0),
                    ),
                    radius_m: rng.random_range(0.5..3.0),
                })
                .collect();
            let brute = obstacles
                .iter()
                .map(|o| distance_to_polyline_m(&path, o.center_m) - o.radius_m - 0.3)
                .fold(f64::INFINITY, f64::min);
            assert_eq!(min_clearance_m(&path, &obstacles, 0.3), brute);
        }
    }

    #[test]
    fn clearance_of_a_passing_segment() {
        let obstacle = Obstacle {
            center_m: DVec3::new(5.0, 2.0, 0.0),
            radius_m: 1.0,
        };
        let c = min_clearance_m(&[DVec3::ZERO, DVec3::new(10.0, 0.0, 0.0)], &[obstacle], 0.25);
        assert!((c - 0.75).abs() < 1e-12);
    }
}
