//! The world's static shapes and every distance to them: spheres,
//! vertical cylinders, boxes and no-fly prisms, each placed as a [`Solid`], with exact
//! signed distances to points and segments through parry3d, and the
//! clearance of a polyline to all of them ([`min_clearance_to_solids`]).
//!
//! This is the ground floor: it imports nothing of `planning`, `sim`,
//! `scene` or `autopilot`; they all measure obstacles through it. Moving
//! obstacles are spheres on a script and keep their space-time clearance in
//! `planning::moving`.

mod polygon;
mod prism;
mod shapes;
mod solid;
mod solid_id;
mod sphere;
mod terrain;
mod terrain_along;
mod terrain_files;
mod terrain_peaks;

pub use polygon::triangulate_polygon;
pub use prism::{MAX_POLYGON_VERTICES, MIN_EDGE_M, NoFlyZone};
pub use shapes::{Building, Cylinder, OPEN_TOP_ABOVE_M};
pub use solid::Solid;
pub use solid_id::SolidId;
pub use sphere::{Obstacle, distance_to_polyline_m, min_clearance_m, penetration_depth_m};
pub use terrain::{MAX_TERRAIN_CELLS, MAX_TERRAIN_HEIGHT_M, Terrain, TerrainSpec};
pub use terrain_along::LANDING_RADIUS_M;
pub use terrain_files::{ImageTop, TerrainFiles, read_geotiff};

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

/// Smallest clearance of `polyline` to the spheres and the solids together
/// (m, UAV radius off; +inf with neither).
pub fn static_clearance_m(polyline: &[DVec3], spheres: &[Obstacle], solids: &[Solid], uav_radius_m: f64) -> f64 {
    let nearest_sphere = min_clearance_m(polyline, spheres, uav_radius_m);
    min_clearance_to_solids(polyline, solids, uav_radius_m)
        .map_or(nearest_sphere, |n| nearest_sphere.min(n.clearance_m))
}

/// [`static_clearance_m`], and, where there are solids, which shape holds
/// it: a solid's id, or a sphere's index in `spheres` as
/// [`SolidId::Obstacle`]. With spheres alone it names none.
pub fn nearest_static(
    polyline: &[DVec3],
    spheres: &[Obstacle],
    solids: &[Solid],
    uav_radius_m: f64,
) -> (f64, Option<SolidId>) {
    let nearest_sphere = min_clearance_m(polyline, spheres, uav_radius_m);
    let Some(n) = min_clearance_to_solids(polyline, solids, uav_radius_m) else {
        return (nearest_sphere, None);
    };
    if n.clearance_m < nearest_sphere {
        return (n.clearance_m, Some(n.id));
    }
    // A sphere holds it: each sphere's own clearance, the smallest named.
    let which = spheres
        .iter()
        .map(|o| min_clearance_m(polyline, std::slice::from_ref(o), uav_radius_m))
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| SolidId::Obstacle(i));
    (nearest_sphere, which)
}

/// The clearance of `polyline` to each sphere and each solid (m, UAV
/// radius off), in the map's order: spheres, then the solids as given.
/// Each is the same exact measure as [`nearest_static`]'s, so the smallest
/// of them is its clearance.
pub fn clearance_by_shape(
    polyline: &[DVec3],
    spheres: &[Obstacle],
    solids: &[Solid],
    uav_radius_m: f64,
) -> Vec<(SolidId, f64)> {
    let to_spheres = spheres.iter().enumerate().map(|(i, o)| {
        (
            SolidId::Obstacle(i),
            min_clearance_m(polyline, std::slice::from_ref(o), uav_radius_m),
        )
    });
    let to_solids = solids.iter().filter_map(|s| {
        min_clearance_to_solids(polyline, std::slice::from_ref(s), uav_radius_m).map(|n| (n.id, n.clearance_m))
    });
    to_spheres.chain(to_solids).collect()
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearest_static_shape_is_named_and_its_clearance_is_the_minimum() {
        let path = [DVec3::new(0.0, 0.0, 1.0), DVec3::new(10.0, 0.0, 1.0)];
        let spheres = [
            Obstacle {
                center_m: DVec3::new(5.0, 4.0, 1.0),
                radius_m: 1.0,
            },
            Obstacle {
                center_m: DVec3::new(5.0, 2.0, 1.0),
                radius_m: 0.5,
            },
        ];
        let mast = Cylinder {
            center_xy_m: glam::DVec2::new(5.0, -3.0),
            radius_m: 0.5,
            bottom_m: None,
            top_m: Some(5.0),
        };
        let solids = [Solid::cylinder(0, &mast, 0.0, 10.0)];
        // Sphere 1 is 1.5 m off the path, the mast 2.5 m, sphere 0 3 m.
        let (c, id) = nearest_static(&path, &spheres, &solids, 0.25);
        assert_eq!(id, Some(SolidId::Obstacle(1)));
        assert_eq!(c, static_clearance_m(&path, &spheres, &solids, 0.25));
        assert!((c - 1.25).abs() < 1e-12, "{c}");
        // Nearer than any sphere, the mast is named; spheres alone name none.
        let near = Cylinder {
            center_xy_m: glam::DVec2::new(5.0, -1.0),
            ..mast
        };
        let (c, id) = nearest_static(&path, &spheres, &[Solid::cylinder(0, &near, 0.0, 10.0)], 0.25);
        assert_eq!(id, Some(SolidId::Cylinder(0)));
        assert!((c - 0.25).abs() < 1e-6, "{c}");
        assert_eq!(nearest_static(&path, &spheres, &[], 0.25).1, None);
    }
}
