//! The reference curve through waypoints: the one geometry that is planned, drawn and flown.
//!
//! Each leg between two stops is a natural cubic spline through its waypoints,
//! parameterised by chord length: it passes through every waypoint, is C2
//! (continuous curvature, so the speed profile has no jumps), and its
//! derivatives are analytic, so curvature for the speed profile is exact.
//! Every segment is sampled at [`SAMPLES_PER_SEGMENT`] points; the sampled
//! polyline is the reference: its length is the planned length and its exact
//! clearance is what makes a plan collision-free.

use glam::DVec3;

/// Samples per spline segment (between two consecutive waypoints).
pub const SAMPLES_PER_SEGMENT: usize = 32;

/// One point of the sampled curve with its local geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathSample {
    /// Position (m, world).
    pub pos_m: DVec3,
    /// Unit tangent.
    pub tangent: DVec3,
    /// Curvature vector dT/ds (1/m): points to the centre of the turn, length 1/radius.
    pub curvature_per_m: DVec3,
}

/// A sampled stop-to-stop leg of the reference.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SampledLeg {
    /// Samples, first at the leg's first waypoint, last at its last.
    pub samples: Vec<PathSample>,
}

impl SampledLeg {
    /// Spline through `points` (at least two, consecutive points distinct).
    pub fn through(points: &[DVec3]) -> Self {
        let mut samples = Vec::new();
        spline_into(points, SAMPLES_PER_SEGMENT, &mut |s| samples.push(s));
        Self { samples }
    }

    /// Length of the sampled polyline (m).
    pub fn length_m(&self) -> f64 {
        self.samples.windows(2).map(|w| w[0].pos_m.distance(w[1].pos_m)).sum()
    }

    /// Sample positions.
    pub fn positions(&self) -> impl Iterator<Item = DVec3> + '_ {
        self.samples.iter().map(|s| s.pos_m)
    }
}

/// Visits the samples of the spline through `points`, `per_segment` per segment,
/// without allocating (the planner's objective calls this in its inner loop).
/// Consecutive duplicate points are skipped; fewer than two distinct points
/// yield that single point.
pub fn spline_into(points: &[DVec3], per_segment: usize, visit: &mut impl FnMut(PathSample)) {
    let mut pts: Vec<DVec3> = Vec::with_capacity(points.len());
    for &p in points {
        if pts.last().is_none_or(|q: &DVec3| q.distance(p) > 1e-9) {
            pts.push(p);
        }
    }
    if pts.len() < 2 {
        if let Some(&p) = pts.first() {
            visit(PathSample {
                pos_m: p,
                tangent: DVec3::Z,
                curvature_per_m: DVec3::ZERO,
            });
        }
        return;
    }
    let n = pts.len();
    let h: Vec<f64> = pts.windows(2).map(|w| w[0].distance(w[1])).collect();
    let m = natural_second_derivatives(&pts, &h);
    let per = per_segment.max(1);
    for seg in 0..n - 1 {
        let last = if seg == n - 2 { per } else { per - 1 };
        for k in 0..=last {
            let tau = h[seg] * k as f64 / per as f64;
            visit(cubic_sample(pts[seg], pts[seg + 1], m[seg], m[seg + 1], h[seg], tau));
        }
    }
}

/// Second derivatives at the knots of the natural cubic spline with
/// chord-length parameter (tridiagonal system, Thomas algorithm).
fn natural_second_derivatives(p: &[DVec3], h: &[f64]) -> Vec<DVec3> {
    let n = p.len();
    let mut m = vec![DVec3::ZERO; n];
    if n < 3 {
        return m;
    }
    // Rows i = 1..n-2: h[i-1] M[i-1] + 2 (h[i-1] + h[i]) M[i] + h[i] M[i+1] = rhs[i].
    let mut diag = vec![0.0; n];
    let mut rhs = vec![DVec3::ZERO; n];
    for i in 1..n - 1 {
        diag[i] = 2.0 * (h[i - 1] + h[i]);
        rhs[i] = 6.0 * ((p[i + 1] - p[i]) / h[i] - (p[i] - p[i - 1]) / h[i - 1]);
    }
    for i in 2..n - 1 {
        let w = h[i - 1] / diag[i - 1];
        diag[i] -= w * h[i - 1];
        rhs[i] = rhs[i] - rhs[i - 1] * w;
    }
    for i in (1..n - 1).rev() {
        m[i] = (rhs[i] - m[i + 1] * h[i]) / diag[i];
    }
    m
}

/// Position and derivatives on one spline segment at chord parameter `tau` in [0, h].
fn cubic_sample(p0: DVec3, p1: DVec3, m0: DVec3, m1: DVec3, h: f64, tau: f64) -> PathSample {
    let a = h - tau;
    let c0 = p0 / h - m0 * (h / 6.0);
    let c1 = p1 / h - m1 * (h / 6.0);
    let pos = m0 * (a * a * a / (6.0 * h)) + m1 * (tau * tau * tau / (6.0 * h)) + c0 * a + c1 * tau;
    let d1 = -m0 * (a * a / (2.0 * h)) + m1 * (tau * tau / (2.0 * h)) - c0 + c1;
    let d2 = m0 * (a / h) + m1 * (tau / h);
    let speed = d1.length();
    if speed < 1e-12 {
        return PathSample {
            pos_m: pos,
            tangent: (p1 - p0).normalize_or(DVec3::Z),
            curvature_per_m: DVec3::ZERO,
        };
    }
    let t = d1 / speed;
    PathSample {
        pos_m: pos,
        tangent: t,
        curvature_per_m: (d2 - t * d2.dot(t)) / (speed * speed),
    }
}

/// Number of waypoints of a mission: start, 3 free, hold, 3 free, release.
pub const MISSION_WAYPOINTS: usize = 9;
/// Index of the hold waypoint (waypoint 5).
pub const HOLD_INDEX: usize = 4;

/// The two planned legs of a mission: waypoint 1 to 5 (to the hold) and 5 to 9
/// (to the release). The vehicle stops at the hold, so the curve may turn
/// sharply there.
pub fn mission_legs(waypoints_m: &[DVec3; MISSION_WAYPOINTS]) -> [SampledLeg; 2] {
    [
        SampledLeg::through(&waypoints_m[..=HOLD_INDEX]),
        SampledLeg::through(&waypoints_m[HOLD_INDEX..]),
    ]
}

/// The planned reference (waypoint 1 to 9) as one dense polyline.
pub fn planned_polyline(waypoints_m: &[DVec3; MISSION_WAYPOINTS]) -> Vec<DVec3> {
    let [a, b] = mission_legs(waypoints_m);
    a.positions().chain(b.positions().skip(1)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_through_waypoints_and_is_not_shorter_than_chords() {
        let pts = [
            DVec3::ZERO,
            DVec3::new(3.0, 0.0, 0.0),
            DVec3::new(3.0, 4.0, 1.0),
            DVec3::new(6.0, 4.0, 0.0),
        ];
        let leg = SampledLeg::through(&pts);
        assert_eq!(leg.samples.len(), 3 * SAMPLES_PER_SEGMENT + 1);
        for (i, p) in pts.iter().enumerate() {
            assert!(leg.samples[i * SAMPLES_PER_SEGMENT].pos_m.distance(*p) < 1e-12);
        }
        let chords: f64 = pts.windows(2).map(|w| w[0].distance(w[1])).sum();
        assert!(
            leg.length_m() >= chords - 1e-9 && leg.length_m() < chords * 1.2,
            "{}",
            leg.length_m()
        );
    }

    #[test]
    fn straight_line_has_zero_curvature() {
        let leg = SampledLeg::through(&[DVec3::ZERO, DVec3::new(0.0, 0.0, 15.0)]);
        assert!((leg.length_m() - 15.0).abs() < 1e-9);
        assert!(leg.samples.iter().all(|s| s.curvature_per_m.length() < 1e-9));
    }

    #[test]
    fn circle_like_curvature_is_about_one_over_radius() {
        // Points on a unit circle: the spline's curvature stays near 1/m.
        let pts: Vec<DVec3> = (0..9)
            .map(|i| {
                let a = i as f64 * std::f64::consts::FRAC_PI_4;
                DVec3::new(a.cos(), a.sin(), 0.0)
            })
            .collect();
        let leg = SampledLeg::through(&pts);
        // Away from the natural (zero-curvature) ends the curvature is close to 1/m.
        let mid = &leg.samples[4 * SAMPLES_PER_SEGMENT];
        assert!(
            (mid.curvature_per_m.length() - 1.0).abs() < 0.15,
            "{}",
            mid.curvature_per_m.length()
        );
        let inward = -mid.pos_m.normalize();
        assert!(mid.curvature_per_m.normalize().dot(inward) > 0.99);
    }
}
