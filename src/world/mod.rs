//! The world's static shapes and every distance to them: spheres,
//! vertical cylinders and boxes, each placed as a [`Solid`], with exact
//! signed distances to points and segments through parry3d, and the
//! clearance of a polyline to all of them ([`min_clearance_to_solids`]).
//!
//! This is the ground floor: it imports nothing of `planning`, `sim`,
//! `scene` or `autopilot`; they all measure obstacles through it. Moving
//! obstacles are spheres on a script and keep their space-time clearance in
//! `planning::moving`.

mod shapes;
mod solid;
mod sphere;

pub use shapes::{Building, Cylinder, OPEN_TOP_ABOVE_M};
pub use solid::{Solid, SolidId};
pub use sphere::{Obstacle, distance_to_polyline_m, min_clearance_m, penetration_depth_m};

use glam::DVec3;

/// The smallest clearance of a polyline to a set of solids, and which one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NearestSolid {
    /// Signed distance to the solid minus the UAV radius (m): negative
    /// where the vehicle's sphere reaches into it.
    pub clearance_m: f64,
    /// Which solid.
    pub id: SolidId,
}

/// Smallest clearance of any segment of `polyline` (a single point counts
/// as one) to any of `solids`, minus `uav_radius_m`; `None` without solids.
/// A solid's box rules it out of a segment only where the segment's box
/// lies farther than the best clearance so far.
pub fn min_clearance_to_solids(polyline: &[DVec3], solids: &[Solid], uav_radius_m: f64) -> Option<NearestSolid> {
    let mut best: Option<NearestSolid> = None;
    let pairs: Vec<(DVec3, DVec3)> = match polyline {
        [] => return None,
        [p] => vec![(*p, *p)],
        _ => polyline.windows(2).map(|w| (w[0], w[1])).collect(),
    };
    for s in solids {
        for &(a, b) in &pairs {
            let far = best.map_or(f64::INFINITY, |n| n.clearance_m + uav_radius_m);
            if far.is_finite() && far >= 0.0 && !s.may_reach_box(a.min(b), a.max(b), far) {
                continue;
            }
            let d = if a == b {
                s.signed_distance_to_point_m(a)
            } else {
                s.signed_distance_to_segment_m(a, b)
            } - uav_radius_m;
            if best.is_none_or(|n| d < n.clearance_m) {
                best = Some(NearestSolid {
                    clearance_m: d,
                    id: s.id,
                });
            }
        }
    }
    best
}
