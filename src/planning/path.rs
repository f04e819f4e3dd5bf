//! The reference curve through waypoints: the one geometry that is planned, drawn and flown.
//!
//! Each leg between two stops is a natural cubic spline through its waypoints,
//! parameterised by chord length: it passes through every waypoint, is C2
//! (continuous curvature, so the speed profile has no jumps), and its
//! derivatives are analytic, so curvature for the speed profile is exact.
//! Every segment is sampled at [`SAMPLES_PER_SEGMENT`] points; the sampled
//! polyline is the reference: its length is the planned length and its exact
//! clearance is what makes a plan collision-free. The planner's objective
//! scores the same spline at [`OBJECTIVE_SAMPLES_PER_SEGMENT`].

use glam::DVec3;

/// Samples per spline segment (between two consecutive waypoints) of the
/// reference that is flown, drawn, reported and checked exactly.
pub const SAMPLES_PER_SEGMENT: usize = 32;
/// Samples per spline segment when the planner's objective scores the same
/// spline: about five times coarser, which keeps one evaluation near 3 us.
/// On a 4.5 m segment the step is 0.75 m, whose chord leaves a turn of
/// radius 2.6 m (a 2 m obstacle plus the UAV radius) by Δs^2 / 8R ≈ 3 cm,
/// far inside the objective's 0.2 m safety margin; the dense polyline is what
/// the exact clearance check sees.
pub const OBJECTIVE_SAMPLES_PER_SEGMENT: usize = 6;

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
    visit_spline(points, per_segment, &mut |cubic, raw| visit(cubic.sample(raw)));
}

/// Position and the first two derivatives of the spline with respect to a
/// segment's parameter u in [0, 1] (not arc length): what the objective needs
/// to get tangent and curvature its own, cheaper way.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawSample {
    /// Position (m, world).
    pub pos_m: DVec3,
    /// dS/du (m).
    pub d1_m: DVec3,
    /// d2S/du2 (m).
    pub d2_m: DVec3,
}

impl RawSample {
    /// Unit tangent and curvature vector dT/ds (1/m), or `None` where the
    /// parametric speed vanishes (a cusp: no tangent).
    #[inline]
    pub fn tangent_curvature(&self) -> Option<(DVec3, DVec3)> {
        let speed2 = self.d1_m.length_squared();
        if speed2 < 1e-24 {
            return None;
        }
        let inv_speed2 = speed2.recip();
        // (d2 - T (d2 . T)) / |d1|^2 with T = d1 / |d1|, without the square root.
        let curvature = (self.d2_m - self.d1_m * (self.d1_m.dot(self.d2_m) * inv_speed2)) * inv_speed2;
        Some((self.d1_m * inv_speed2.sqrt(), curvature))
    }
}

/// [`spline_into`] with the raw derivatives in u (same samples, same order).
pub fn spline_raw_into(points: &[DVec3], per_segment: usize, visit: &mut impl FnMut(RawSample)) {
    visit_spline(points, per_segment, &mut |_, raw| visit(raw));
}

fn visit_spline(points: &[DVec3], per_segment: usize, visit: &mut impl FnMut(&Cubic, RawSample)) {
    // Mission legs have five points: keep the work on the stack for them.
    const STACK: usize = 8;
    if points.len() <= STACK {
        let mut buf = [[DVec3::ZERO; STACK]; 2];
        let mut h = [0.0; STACK];
        let [pts, m] = &mut buf;
        spline_with_scratch(points, per_segment, pts, m, &mut h, visit);
    } else {
        let n = points.len();
        let (mut pts, mut m, mut h) = (vec![DVec3::ZERO; n], vec![DVec3::ZERO; n], vec![0.0; n]);
        spline_with_scratch(points, per_segment, &mut pts, &mut m, &mut h, visit);
    }
}

fn spline_with_scratch(
    points: &[DVec3],
    per_segment: usize,
    pts: &mut [DVec3],
    m: &mut [DVec3],
    h: &mut [f64],
    visit: &mut impl FnMut(&Cubic, RawSample),
) {
    let mut n = 0;
    for &p in points {
        if n == 0 || pts[n - 1].distance_squared(p) > 1e-18 {
            pts[n] = p;
            n += 1;
        }
    }
    if n < 2 {
        if n == 1 {
            // A single point: a still cubic whose sample is that point with tangent +z.
            let p = pts[0];
            let still = Cubic::of_segment(p, p, DVec3::ZERO, DVec3::ZERO, 0.0);
            visit(&still, still.raw_at_start());
        }
        return;
    }
    let (pts, m, h) = (&pts[..n], &mut m[..n], &mut h[..n - 1]);
    for i in 0..n - 1 {
        h[i] = pts[i].distance(pts[i + 1]);
    }
    natural_second_derivatives(pts, h, m);
    let per = per_segment.max(1);
    let du = 1.0 / per as f64;
    for seg in 0..n - 1 {
        let cubic = Cubic::of_segment(pts[seg], pts[seg + 1], m[seg], m[seg + 1], h[seg]);
        let last = if seg == n - 2 { per } else { per - 1 };
        let mut walk = cubic.walk(du);
        for _ in 0..=last {
            visit(&cubic, walk.next_sample());
        }
    }
}

/// Second derivatives `m` at the knots of the natural cubic spline with
/// chord-length parameter (tridiagonal system, Thomas algorithm, in place).
fn natural_second_derivatives(p: &[DVec3], h: &[f64], m: &mut [DVec3]) {
    let n = p.len();
    m.fill(DVec3::ZERO);
    if n < 3 {
        return;
    }
    // Rows i = 1..n-2: h[i-1] M[i-1] + 2 (h[i-1] + h[i]) M[i] + h[i] M[i+1] = rhs[i].
    // The forward sweep keeps its modified diagonal in `diag` and right-hand side in `m`.
    let mut diag = [0.0; 16];
    let mut diag_heap = Vec::new();
    let diag: &mut [f64] = if n <= diag.len() {
        &mut diag[..n]
    } else {
        diag_heap.resize(n, 0.0);
        &mut diag_heap
    };
    for i in 1..n - 1 {
        diag[i] = 2.0 * (h[i - 1] + h[i]);
        m[i] = 6.0 * ((p[i + 1] - p[i]) / h[i] - (p[i] - p[i - 1]) / h[i - 1]);
    }
    for i in 2..n - 1 {
        let w = h[i - 1] / diag[i - 1];
        diag[i] -= w * h[i - 1];
        let prev = m[i - 1];
        m[i] -= prev * w;
    }
    m[n - 1] = DVec3::ZERO;
    for i in (1..n - 1).rev() {
        let next = m[i + 1];
        m[i] = (m[i] - next * h[i]) / diag[i];
    }
}

/// One spline segment in power basis over u in [0, 1]: S(u) = a + b u + c u^2 + d u^3.
struct Cubic {
    a: DVec3,
    b: DVec3,
    c: DVec3,
    d: DVec3,
    chord: DVec3,
}

impl Cubic {
    /// From the knots p0, p1, their second derivatives m0, m1 (per chord length squared) and the chord length h.
    fn of_segment(p0: DVec3, p1: DVec3, m0: DVec3, m1: DVec3, h: f64) -> Self {
        let k = h * h / 6.0;
        Self {
            a: p0,
            b: p1 - p0 - (2.0 * k) * m0 - k * m1,
            c: (3.0 * k) * m0,
            d: k * (m1 - m0),
            chord: p1 - p0,
        }
    }

    /// Position and derivatives at u = 0.
    fn raw_at_start(&self) -> RawSample {
        RawSample {
            pos_m: self.a,
            d1_m: self.b,
            d2_m: 2.0 * self.c,
        }
    }

    /// Samples at u = 0, h, 2h, ... by forward differences: six vector
    /// additions per sample instead of evaluating the three polynomials
    /// (exact in exact arithmetic; the rounding over a few dozen steps is
    /// around 1e-15 of the segment's size).
    fn walk(&self, h: f64) -> CubicWalk {
        let (h2, h3) = (h * h, h * h * h);
        CubicWalk {
            next: self.raw_at_start(),
            pos_step: self.b * h + self.c * h2 + self.d * h3,
            pos_step2: self.c * (2.0 * h2) + self.d * (6.0 * h3),
            pos_step3: self.d * (6.0 * h3),
            d1_step: self.c * (2.0 * h) + self.d * (3.0 * h2),
            d1_step2: self.d * (6.0 * h2),
            d2_step: self.d * (6.0 * h),
        }
    }

    /// Position, unit tangent and curvature vector from the derivatives in u.
    /// Curvature is invariant to the parameter's scale, so derivatives in u serve.
    fn sample(&self, raw: RawSample) -> PathSample {
        match raw.tangent_curvature() {
            Some((tangent, curvature_per_m)) => PathSample {
                pos_m: raw.pos_m,
                tangent,
                curvature_per_m,
            },
            None => PathSample {
                pos_m: raw.pos_m,
                tangent: self.chord.normalize_or(DVec3::Z),
                curvature_per_m: DVec3::ZERO,
            },
        }
    }
}

/// Forward-difference state of [`Cubic::walk`].
struct CubicWalk {
    next: RawSample,
    pos_step: DVec3,
    pos_step2: DVec3,
    pos_step3: DVec3,
    d1_step: DVec3,
    d1_step2: DVec3,
    d2_step: DVec3,
}

impl CubicWalk {
    /// The current sample; advances by one step.
    #[inline]
    fn next_sample(&mut self) -> RawSample {
        let out = self.next;
        self.next.pos_m += self.pos_step;
        self.pos_step += self.pos_step2;
        self.pos_step2 += self.pos_step3;
        self.next.d1_m += self.d1_step;
        self.d1_step += self.d1_step2;
        self.next.d2_m += self.d2_step;
        out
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
