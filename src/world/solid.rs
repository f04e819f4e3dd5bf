//! [`Solid`]: every static shape of a map behind one type, placed, with
//! its exact signed distance to a point and to a segment.
//!
//! A sphere's distances are in closed form (the distance from the segment
//! to its centre minus its radius, as the planner always measured it). A
//! cylinder is parry3d's `Cylinder` turned upright (its axis is parry's
//! local y), a box a [`Cuboid`] turned by its yaw. Their distance to a
//! point is in closed form; a segment's outside them is parry's GJK
//! distance; where a segment reaches inside, and for the planner's
//! penetration depth, it is the smallest signed distance along the segment,
//! found by golden section (the signed distance to a convex solid is convex
//! along a line). A closed-form test skips the segments that cannot come
//! near. A signed distance is negative inside: minus the depth.

use glam::{DQuat, DVec2, DVec3};
use parry3d_f64::math::Pose;
use parry3d_f64::query::{self, PointQuery};
use parry3d_f64::shape::{Cuboid, Cylinder as ParryCylinder, Segment, Shape};

use super::prism::{NoFlyZone, Prism};
use super::shapes::{Building, Cylinder};
use super::{Obstacle, SolidId};

/// One static shape of a map, placed: what every distance to it is measured on.
#[derive(Clone, Debug)]
pub struct Solid {
    /// Which one.
    pub id: SolidId,
    form: Form,
    /// Its axis-aligned bounding box (m, world).
    lo_m: DVec3,
    hi_m: DVec3,
    /// Its size for the objective's violation, depth / size (m).
    size_m: f64,
}

#[derive(Clone, Debug)]
enum Form {
    Sphere { center_m: DVec3, radius_m: f64 },
    Convex { pose: Pose, shape: ConvexShape },
    Prism(Box<Prism>),
}

#[derive(Clone, Debug)]
enum ConvexShape {
    Cylinder(ParryCylinder),
    Cuboid(Cuboid),
}

impl ConvexShape {
    fn shape(&self) -> &dyn Shape {
        match self {
            Self::Cylinder(c) => c,
            Self::Cuboid(c) => c,
        }
    }

    /// Signed distance from `p` to the shape placed at `pose` (m), in
    /// closed form: an upright cylinder's radial and vertical excesses, a
    /// box's excesses over its half extents in its own axes; combined as
    /// a length outside, the nearer face inside.
    fn signed_distance_m(&self, pose: &Pose, p: DVec3) -> f64 {
        let excess = match self {
            Self::Cylinder(c) => {
                let d = p - pose.translation;
                DVec2::new(d.truncate().length() - c.radius, d.z.abs() - c.half_height).extend(f64::NEG_INFINITY)
            }
            Self::Cuboid(c) => (pose.rotation.inverse() * (p - pose.translation)).abs() - c.half_extents,
        };
        let outside = excess.max(DVec3::ZERO).length();
        if outside > 0.0 { outside } else { excess.max_element() }
    }

    /// Whether the segment `a`-`b` can come within `reach_m` of the shape
    /// placed at `pose`, in closed form (never a false "no"): for an
    /// upright cylinder, its height and the distance of the segment's
    /// ground track from the axis; for a box, the segment against the box
    /// grown by `reach_m` on every side, in the box's own axes.
    fn may_reach_segment(&self, pose: &Pose, a: DVec3, b: DVec3, reach_m: f64) -> bool {
        let reach_m = reach_m + 1e-9;
        match self {
            Self::Cylinder(c) => {
                let (z_lo, z_hi) = (pose.translation.z - c.half_height, pose.translation.z + c.half_height);
                if a.z.min(b.z) > z_hi + reach_m || a.z.max(b.z) < z_lo - reach_m {
                    return false;
                }
                let axis = pose.translation.truncate();
                let (a2, d2) = (a.truncate() - axis, (b - a).truncate());
                let t = if d2.length_squared() > 0.0 {
                    (-a2.dot(d2) / d2.length_squared()).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (a2 + t * d2).length() < c.radius + reach_m
            }
            Self::Cuboid(c) => {
                let to_local = pose.rotation.inverse();
                let (la, lb) = (to_local * (a - pose.translation), to_local * (b - pose.translation));
                segment_meets_centered_box(la, lb, c.half_extents + DVec3::splat(reach_m))
            }
        }
    }
}

/// Whether the segment `la`-`lb` meets the box of half extents `half`
/// about the origin (its faces included), by slabs: the part of the
/// segment, t in 0..1, between each pair of faces.
fn segment_meets_centered_box(la: DVec3, lb: DVec3, half: DVec3) -> bool {
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for axis in 0..3 {
        let (p, d) = (la[axis], lb[axis] - la[axis]);
        if d == 0.0 {
            if p.abs() > half[axis] {
                return false;
            }
            continue;
        }
        let (u, v) = ((-half[axis] - p) / d, (half[axis] - p) / d);
        t0 = t0.max(u.min(v));
        t1 = t1.min(u.max(v));
        if t0 > t1 {
            return false;
        }
    }
    true
}

/// The smallest of `f` on `lo`..`hi` where it is convex, by golden
/// section (to 1e-10 of the interval).
fn golden_min(f: &dyn Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    const INV_PHI: f64 = 0.618_033_988_749_894_9;
    let mut x1 = hi - INV_PHI * (hi - lo);
    let mut x2 = lo + INV_PHI * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    // 0.618^48 < 1e-10.
    for _ in 0..48 {
        if f1 <= f2 {
            hi = x2;
            (x2, f2) = (x1, f1);
            x1 = hi - INV_PHI * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            (x1, f1) = (x2, f2);
            x2 = lo + INV_PHI * (hi - lo);
            f2 = f(x2);
        }
    }
    f1.min(f2)
}

impl Solid {
    /// A sphere.
    pub fn sphere(index: usize, o: &Obstacle) -> Self {
        let r = DVec3::splat(o.radius_m);
        Self {
            id: SolidId::Obstacle(index),
            form: Form::Sphere {
                center_m: o.center_m,
                radius_m: o.radius_m,
            },
            lo_m: o.center_m - r,
            hi_m: o.center_m + r,
            size_m: o.radius_m,
        }
    }

    /// A cylinder from `ground_m` where its bottom is left out; an open
    /// top stands [`OPEN_TOP_ABOVE_M`](super::OPEN_TOP_ABOVE_M) above `ceiling_m`.
    pub fn cylinder(index: usize, c: &Cylinder, ground_m: f64, ceiling_m: f64) -> Self {
        let top = c.top_or_m(ceiling_m);
        let bottom = c.bottom_or_m(ground_m);
        let half_height = 0.5 * (top - bottom);
        let center = DVec3::new(c.center_xy_m.x, c.center_xy_m.y, 0.5 * (top + bottom));
        let upright = DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2);
        let r = DVec3::new(c.radius_m, c.radius_m, half_height);
        Self {
            id: SolidId::Cylinder(index),
            form: Form::Convex {
                pose: Pose::from_parts(center, upright),
                shape: ConvexShape::Cylinder(ParryCylinder::new(half_height, c.radius_m)),
            },
            lo_m: center - r,
            hi_m: center + r,
            size_m: c.radius_m,
        }
    }

    /// A box.
    pub fn building(index: usize, b: &Building) -> Self {
        let corners = b.corners_m();
        let (lo, hi) = corners
            .iter()
            .fold((corners[0], corners[0]), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        Self {
            id: SolidId::Box(index),
            form: Form::Convex {
                pose: Pose::from_parts(b.center_m, b.rotation()),
                shape: ConvexShape::Cuboid(Cuboid::new(b.half_extents_m)),
            },
            lo_m: lo,
            hi_m: hi,
            size_m: b.half_extents_m.min_element(),
        }
    }

    /// A no-fly zone over `ring` (its corners in local x, y, from
    /// [`NoFlyZone::polygon_m`]); an open ceiling stands
    /// [`OPEN_TOP_ABOVE_M`](super::OPEN_TOP_ABOVE_M) above `box_top_m`.
    pub fn no_fly(index: usize, zone: &NoFlyZone, ring: &[DVec2], box_top_m: f64) -> Self {
        let prism = Prism::new(ring, zone.floor_m, zone.ceiling_or_m(box_top_m));
        let (lo_m, hi_m) = prism.aabb_m();
        Self {
            id: SolidId::NoFly(index),
            size_m: prism.size_m(),
            form: Form::Prism(Box::new(prism)),
            lo_m,
            hi_m,
        }
    }

    /// The size the objective divides a depth by (m): a sphere's or a
    /// cylinder's radius, a box's smallest half extent, a no-fly zone's
    /// 2 area / perimeter or half its height.
    pub fn size_m(&self) -> f64 {
        self.size_m
    }

    /// Its axis-aligned bounding box (m, world): lower and upper corner.
    pub fn aabb_m(&self) -> (DVec3, DVec3) {
        (self.lo_m, self.hi_m)
    }

    /// How far along the ray from `origin` in the unit direction `dir` it
    /// first meets the solid (m), within `max_m` (0 from inside): what the
    /// view picks under the pointer.
    pub fn ray_hit_m(&self, origin: DVec3, dir: DVec3, max_m: f64) -> Option<f64> {
        use parry3d_f64::query::{Ray, RayCast};
        let ray = Ray::new(origin, dir);
        match &self.form {
            Form::Sphere { center_m, radius_m } => {
                parry3d_f64::shape::Ball::new(*radius_m).cast_ray(&Pose::from_translation(*center_m), &ray, max_m, true)
            }
            Form::Convex { pose, shape } => shape.shape().cast_ray(pose, &ray, max_m, true),
            Form::Prism(prism) => prism.ray_hit(&ray, max_m),
        }
    }

    /// Signed distance from `p` to the solid (m): negative inside.
    pub fn signed_distance_to_point_m(&self, p: DVec3) -> f64 {
        match &self.form {
            Form::Sphere { center_m, radius_m } => p.distance(*center_m) - radius_m,
            Form::Convex { pose, shape } => shape.signed_distance_m(pose, p),
            Form::Prism(prism) => prism.signed_distance_m(p),
        }
    }

    /// Signed distance from the segment `a`-`b` to the solid (m): the
    /// smallest signed distance of any of its points, so negative where it
    /// reaches inside, by the depth of its deepest point. Exact for a
    /// sphere; to parry's GJK tolerance outside the others (micrometres at
    /// worst, on a cylinder's rim), and inside them to a golden-section
    /// search's (nanometres).
    pub fn signed_distance_to_segment_m(&self, a: DVec3, b: DVec3) -> f64 {
        match &self.form {
            Form::Sphere { center_m, radius_m } => {
                Segment::new(a, b).distance_to_local_point(*center_m, true) - radius_m
            }
            Form::Convex { pose, shape } => {
                // A query between two convex shapes is always supported.
                let gap = query::distance(&Pose::IDENTITY, &Segment::new(a, b), pose, shape.shape())
                    .map_or(0.0, |d| d.distance);
                if gap > 0.0 { gap } else { self.deepest_along_m(a, b) }
            }
            Form::Prism(prism) => {
                let gap = prism.gap_to_segment_m(a, b);
                if gap > 0.0 { gap } else { self.deepest_along_m(a, b) }
            }
        }
    }

    /// The smallest signed distance along the segment `a`-`b` (m). The
    /// signed distance to a convex solid is a convex function of the
    /// point, so a golden-section search along the segment finds it.
    /// For a no-fly zone over a polygon that is not convex the function
    /// may dip more than once: 64 even samples, and a golden-section
    /// search between the neighbours of every sample lower than both of
    /// them and lower than one (a dip narrower than a sample step can be
    /// missed).
    fn deepest_along_m(&self, a: DVec3, b: DVec3) -> f64 {
        let at = |t: f64| self.signed_distance_to_point_m(a.lerp(b, t));
        let ends = at(0.0).min(at(1.0));
        match &self.form {
            Form::Prism(prism) if !prism.is_convex() => {
                const SAMPLES: usize = 64;
                let step = 1.0 / SAMPLES as f64;
                let f: Vec<f64> = (0..=SAMPLES).map(|k| at(k as f64 * step)).collect();
                let mut best = f.iter().copied().fold(ends, f64::min);
                for k in 0..=SAMPLES {
                    let (prev, next) = (k.checked_sub(1).map(|j| f[j]), f.get(k + 1).copied());
                    let below = |g: Option<f64>| g.is_none_or(|g| f[k] <= g);
                    let dips = |g: Option<f64>| g.is_some_and(|g| f[k] < g);
                    // A flat run (the floor or the ceiling nearest) needs no search.
                    if below(prev) && below(next) && (dips(prev) || dips(next)) {
                        let (lo, hi) = ((k as f64 - 1.0).max(0.0) * step, ((k + 1) as f64 * step).min(1.0));
                        best = best.min(golden_min(&at, lo, hi));
                    }
                }
                best
            }
            _ => golden_min(&at, 0.0, 1.0).min(ends),
        }
    }

    /// How deep the segment reaches into the solid inflated by `inflate_m`
    /// (m, never negative).
    pub fn penetration_depth_m(&self, a: DVec3, b: DVec3, inflate_m: f64) -> f64 {
        match &self.form {
            // The sphere's sums in the order the planner always made them.
            Form::Sphere { center_m, radius_m } => {
                (radius_m + inflate_m - Segment::new(a, b).distance_to_local_point(*center_m, true)).max(0.0)
            }
            Form::Convex { pose, shape } => {
                if !shape.may_reach_segment(pose, a, b, inflate_m) {
                    return 0.0;
                }
                // The closed-form search, cheaper than GJK on the planner's
                // short segments, and as exact.
                (inflate_m - self.deepest_along_m(a, b)).max(0.0)
            }
            Form::Prism(_) => {
                let grow = DVec3::splat(inflate_m + 1e-9);
                let (lo, hi) = (self.lo_m - grow, self.hi_m + grow);
                let center = 0.5 * (lo + hi);
                if !segment_meets_centered_box(a - center, b - center, 0.5 * (hi - lo)) {
                    return 0.0;
                }
                (inflate_m - self.deepest_along_m(a, b)).max(0.0)
            }
        }
    }

    /// Whether anything within `reach_m` of the solid may lie in the box
    /// `lo`..`hi` (a cheap test before an exact one; never a false "no").
    pub fn may_reach_box(&self, lo: DVec3, hi: DVec3, reach_m: f64) -> bool {
        let gap = (self.lo_m - hi).max(lo - self.hi_m).max(DVec3::ZERO);
        gap.length_squared() < (reach_m + 1e-9) * (reach_m + 1e-9)
    }
}
