//! Exact clearance between the reference polyline (or a flown trajectory) and the obstacles.
//!
//! Uses parry3d's segment-point projection: the distance from a segment to a
//! sphere is the distance from the segment to the centre minus the radius,
//! exactly, so nothing can slip between two samples.

use glam::DVec3;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::Segment;

use super::map::Obstacle;

/// Smallest clearance of any segment of `polyline` to any obstacle inflated by
/// `uav_radius_m`: centre distance - radius - UAV radius (m). Negative means the
/// vehicle's sphere intersects an obstacle. `f64::INFINITY` with no obstacles.
pub fn min_clearance_m(polyline: &[DVec3], obstacles: &[Obstacle], uav_radius_m: f64) -> f64 {
    let mut best = f64::INFINITY;
    for o in obstacles {
        let d = distance_to_polyline_m(polyline, o.center_m);
        best = best.min(d - o.radius_m - uav_radius_m);
    }
    best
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
/// max(radius + inflate - distance(segment, centre), 0) (m). Cheap when far:
/// the segment lies within `half_len_m` of its midpoint, so a centre farther
/// than that plus the inflated radius from the midpoint cannot be reached.
pub fn segment_penetration_m(a: DVec3, b: DVec3, half_len_m: f64, obstacle: &Obstacle, inflate_m: f64) -> f64 {
    let reach = obstacle.radius_m + inflate_m;
    let mid = 0.5 * (a + b);
    let far = reach + half_len_m;
    if mid.distance_squared(obstacle.center_m) >= far * far {
        return 0.0;
    }
    let d = Segment::new(a, b).distance_to_local_point(obstacle.center_m, true);
    (reach - d).max(0.0)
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
        let p = segment_penetration_m(a, b, 5.0, &o, 0.3);
        assert!((p - 0.8).abs() < 1e-12);
        assert!((min_clearance_m(&[a, b], &[o], 0.3) + p).abs() < 1e-12);
        let far = Obstacle {
            center_m: DVec3::new(5.0, 9.0, 0.0),
            radius_m: 1.0,
        };
        assert_eq!(segment_penetration_m(a, b, 5.0, &far, 0.3), 0.0);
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
