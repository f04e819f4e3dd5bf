//! No-fly zones: vertical prisms over a simple polygon, between a floor and
//! a ceiling, as a map file states them (`[[no_fly]]`, in local x, y or in
//! latitude and longitude through the map's `[geo]` origin), and the
//! prism's geometry.
//!
//! The signed distance to a point is in closed form: the polygon's own
//! signed distance in the plane (the nearest edge, negative inside)
//! extruded between the floor and the ceiling. For parry3d the polygon is
//! cut into triangles by ear clipping, each a convex triangular prism; the
//! distance from a segment outside the zone is the smallest of parry's GJK
//! distances to them.

use glam::{DVec2, DVec3};
use parry3d_f64::math::Pose;
use parry3d_f64::query;
use parry3d_f64::shape::{ConvexPolyhedron, Segment};
use serde::{Deserialize, Serialize};

use super::polygon::{crossing_edges, ear_clip, twice_area};
use crate::error::{Error, Result, check_coord3};
use crate::geo::{GeoOrigin, Geodetic};

/// The most corners a no-fly polygon may have (its distance costs one
/// test per edge).
pub const MAX_POLYGON_VERTICES: usize = 64;

/// The shortest edge a no-fly polygon may have (m): shorter ones are
/// repeated corners.
pub const MIN_EDGE_M: f64 = 1e-3;

/// A no-fly zone: the space over a polygon between a floor and a ceiling.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoFlyZone {
    /// What it is, for people (a school, a road, an airfield's approach).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Its corners in local x, y (m), in either turning sense.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polygon_xy_m: Option<Vec<DVec2>>,
    /// Its corners as [latitude, longitude] (degrees, WGS84); the map needs a `[geo]` origin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polygon_lat_lon_deg: Option<Vec<[f64; 2]>>,
    /// Its floor (m, world z); the ground when left out.
    #[serde(default)]
    pub floor_m: f64,
    /// Its ceiling (m, world z); left out, it has none (it reaches
    /// [`OPEN_TOP_ABOVE_M`](super::OPEN_TOP_ABOVE_M) above any map's box).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ceiling_m: Option<f64>,
}

impl NoFlyZone {
    /// Its ceiling, or the open ceiling's stand-in above `box_top_m`.
    pub fn ceiling_or_m(&self, box_top_m: f64) -> f64 {
        self.ceiling_m.unwrap_or(box_top_m + super::OPEN_TOP_ABOVE_M)
    }

    /// Its corners in local x, y (m), as written: converted from latitude
    /// and longitude through `geo` where the zone gives those.
    pub fn polygon_m(&self, field: &str, geo: Option<&GeoOrigin>) -> Result<Vec<DVec2>> {
        match (&self.polygon_xy_m, &self.polygon_lat_lon_deg) {
            (Some(xy), None) => Ok(xy.clone()),
            (None, Some(deg)) => {
                let field = format!("{field}.polygon_lat_lon_deg");
                let geo = geo.ok_or_else(|| {
                    Error::invalid(&field, "corners in latitude and longitude need the map's [geo] origin")
                })?;
                deg.iter()
                    .enumerate()
                    .map(|(k, &[lat_deg, lon_deg])| {
                        let corner = GeoOrigin {
                            lat_deg,
                            lon_deg,
                            alt_m: geo.alt_m,
                        };
                        corner.validate(&format!("{field}[{k}]"))?;
                        Ok(geo
                            .to_local(&Geodetic {
                                lat_deg,
                                lon_deg,
                                alt_m: geo.alt_m,
                            })
                            .truncate())
                    })
                    .collect()
            }
            (Some(_), Some(_)) => Err(Error::invalid(
                field,
                "give polygon_xy_m or polygon_lat_lon_deg, not both",
            )),
            (None, None) => Err(Error::invalid(
                field,
                "needs its corners: polygon_xy_m (local metres) or polygon_lat_lon_deg",
            )),
        }
    }

    /// Moves the zone across by `offset_m` (local x, y): corners in
    /// latitude and longitude stay so, each moved through `geo` and back.
    /// A zone whose corners do not convert is left where it is.
    pub fn move_across(&mut self, offset_m: DVec2, geo: Option<&GeoOrigin>) {
        if let Some(xy) = &mut self.polygon_xy_m {
            xy.iter_mut().for_each(|p| *p += offset_m);
        } else if let (Some(deg), Some(geo)) = (&mut self.polygon_lat_lon_deg, geo) {
            for corner in deg.iter_mut() {
                let at = Geodetic {
                    lat_deg: corner[0],
                    lon_deg: corner[1],
                    alt_m: geo.alt_m,
                };
                let moved = geo.to_geodetic(geo.to_local(&at) + offset_m.extend(0.0));
                *corner = [moved.lat_deg, moved.lon_deg];
            }
        }
    }

    /// Checks every field, naming it under `field` (`no_fly[1]`): 3 to
    /// [`MAX_POLYGON_VERTICES`] corners, finite, no edge shorter than
    /// [`MIN_EDGE_M`], no two edges crossing, a ceiling above the floor.
    pub fn validate(&self, field: &str, geo: Option<&GeoOrigin>) -> Result<()> {
        let ring = self.polygon_m(field, geo)?;
        let corners = if self.polygon_xy_m.is_some() {
            format!("{field}.polygon_xy_m")
        } else {
            format!("{field}.polygon_lat_lon_deg")
        };
        if !(3..=MAX_POLYGON_VERTICES).contains(&ring.len()) {
            return Err(Error::invalid(
                &corners,
                format!("needs 3 to {MAX_POLYGON_VERTICES} corners, got {}", ring.len()),
            ));
        }
        for (k, p) in ring.iter().enumerate() {
            check_coord3(&format!("{corners}[{k}]"), [p.x, p.y, 0.0])?;
        }
        for k in 0..ring.len() {
            let next = (k + 1) % ring.len();
            if ring[k].distance(ring[next]) < MIN_EDGE_M {
                return Err(Error::invalid(
                    &corners,
                    format!("corners {k} and {next} are closer than {MIN_EDGE_M} m: a repeated corner"),
                ));
            }
        }
        if let Some((i, j)) = crossing_edges(&ring) {
            return Err(Error::invalid(
                &corners,
                format!("edges {i} and {j} cross: the polygon must be simple (list its corners in order)"),
            ));
        }
        check_coord3(&format!("{field}.floor_m"), [0.0, 0.0, self.floor_m])?;
        if let Some(ceiling) = self.ceiling_m {
            check_coord3(&format!("{field}.ceiling_m"), [0.0, 0.0, ceiling])?;
            if ceiling <= self.floor_m {
                return Err(Error::invalid(
                    format!("{field}.ceiling_m"),
                    format!("the ceiling {ceiling} m must be above the floor {} m", self.floor_m),
                ));
            }
        }
        Ok(())
    }
}

/// A no-fly zone placed: its polygon counter-clockwise, its floor and
/// ceiling, and its convex pieces for parry.
#[derive(Clone, Debug)]
pub(super) struct Prism {
    ring: Vec<DVec2>,
    floor_m: f64,
    ceiling_m: f64,
    pieces: Vec<(ConvexPolyhedron, DVec3, DVec3)>,
    convex: bool,
}

impl Prism {
    /// A prism over `ring` (a simple polygon in either sense) from `floor_m` to `ceiling_m`.
    pub(super) fn new(ring: &[DVec2], floor_m: f64, ceiling_m: f64) -> Self {
        let mut ring = ring.to_vec();
        if twice_area(&ring) < 0.0 {
            ring.reverse();
        }
        let n = ring.len();
        let convex =
            (0..n).all(|k| (ring[(k + 1) % n] - ring[k]).perp_dot(ring[(k + 2) % n] - ring[(k + 1) % n]) >= 0.0);
        let pieces = ear_clip(&ring)
            .into_iter()
            .filter_map(|tri| {
                let corners: Vec<DVec3> = [floor_m, ceiling_m]
                    .iter()
                    .flat_map(|&z| tri.iter().map(move |&k| (k, z)))
                    .map(|(k, z)| ring[k].extend(z))
                    .collect();
                let (lo, hi) = corners
                    .iter()
                    .fold((corners[0], corners[0]), |(lo, hi), &p| (lo.min(p), hi.max(p)));
                ConvexPolyhedron::from_convex_hull(&corners).map(|c| (c, lo, hi))
            })
            .collect();
        Self {
            ring,
            floor_m,
            ceiling_m,
            pieces,
            convex,
        }
    }

    /// Whether the polygon is convex (then the signed distance is convex along any line).
    pub(super) fn is_convex(&self) -> bool {
        self.convex
    }

    /// Its bounding box (m, world).
    pub(super) fn aabb_m(&self) -> (DVec3, DVec3) {
        let (lo, hi) = self
            .ring
            .iter()
            .fold((self.ring[0], self.ring[0]), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        (lo.extend(self.floor_m), hi.extend(self.ceiling_m))
    }

    /// The size the objective divides a depth by (m): the polygon's
    /// inradius-like 2 area / perimeter (a disc's radius, a square's half
    /// side), or half the height where that is smaller.
    pub(super) fn size_m(&self) -> f64 {
        let n = self.ring.len();
        let perimeter: f64 = (0..n).map(|k| self.ring[k].distance(self.ring[(k + 1) % n])).sum();
        (twice_area(&self.ring) / perimeter).min(0.5 * (self.ceiling_m - self.floor_m))
    }

    /// Signed distance from `p` (m): the polygon's own in the plane,
    /// extruded between floor and ceiling; negative inside.
    pub(super) fn signed_distance_m(&self, p: DVec3) -> f64 {
        let q = p.truncate();
        let n = self.ring.len();
        let mut nearest = f64::INFINITY;
        let mut inside = false;
        for k in 0..n {
            let (a, b) = (self.ring[k], self.ring[(k + 1) % n]);
            let ab = b - a;
            let t = ((q - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
            nearest = nearest.min(q.distance(a + t * ab));
            // Crossings of a ray towards +x.
            if (a.y > q.y) != (b.y > q.y) && q.x < a.x + (q.y - a.y) / (b.y - a.y) * ab.x {
                inside = !inside;
            }
        }
        let plane = if inside { -nearest } else { nearest };
        let height = (self.floor_m - p.z).max(p.z - self.ceiling_m);
        let outside = DVec2::new(plane.max(0.0), height.max(0.0)).length();
        if outside > 0.0 { outside } else { plane.max(height) }
    }

    /// Distance from the segment `a`-`b` to the prism where it stays
    /// outside (m), parry's GJK to the nearest piece; 0 where it touches
    /// or enters.
    pub(super) fn gap_to_segment_m(&self, a: DVec3, b: DVec3) -> f64 {
        let segment = Segment::new(a, b);
        let (s_lo, s_hi) = (a.min(b), a.max(b));
        let mut best = f64::INFINITY;
        for (piece, lo, hi) in &self.pieces {
            let apart = (*lo - s_hi).max(s_lo - *hi).max(DVec3::ZERO).length();
            if apart >= best {
                continue;
            }
            // A query between two convex shapes is always supported.
            let d = query::distance(&Pose::IDENTITY, &segment, &Pose::IDENTITY, piece).map_or(0.0, |d| d.distance);
            best = best.min(d);
            if best <= 0.0 {
                return 0.0;
            }
        }
        best
    }

    /// Where `ray` first meets one of the pieces (its parameter), within `max_m`.
    pub(super) fn ray_hit(&self, ray: &parry3d_f64::query::Ray, max_m: f64) -> Option<f64> {
        use parry3d_f64::query::RayCast;
        self.pieces
            .iter()
            .filter_map(|(piece, _, _)| piece.cast_ray(&Pose::IDENTITY, ray, max_m, true))
            .min_by(f64::total_cmp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ell() -> Vec<DVec2> {
        // An L: 10 x 10 with the 5 x 5 upper-right quarter cut out, clockwise.
        [
            (0.0, 0.0),
            (0.0, 10.0),
            (5.0, 10.0),
            (5.0, 5.0),
            (10.0, 5.0),
            (10.0, 0.0),
        ]
        .map(|(x, y)| DVec2::new(x, y))
        .to_vec()
    }

    #[test]
    fn an_l_is_cut_into_triangles_that_cover_its_area() {
        let p = Prism::new(&ell(), 0.0, 20.0);
        assert!(!p.is_convex());
        let tris = ear_clip(&p.ring);
        assert_eq!(tris.len(), 4);
        let area: f64 = tris.iter().map(|t| twice_area(&t.map(|k| p.ring[k]))).sum();
        assert!((area - 2.0 * 75.0).abs() < 1e-9, "{area}");
    }

    #[test]
    fn the_signed_distance_of_an_l_in_the_notch_inside_and_above() {
        let p = Prism::new(&ell(), 0.0, 20.0);
        // In the notch, 3 m from both of its walls.
        assert!((p.signed_distance_m(DVec3::new(8.0, 8.0, 10.0)) - 3.0).abs() < 1e-12);
        // Off the L's outer corner (10, 5), diagonally.
        assert!((p.signed_distance_m(DVec3::new(13.0, 9.0, 10.0)) - 5.0).abs() < 1e-12);
        // Inside, 1 m from the nearest wall.
        assert!((p.signed_distance_m(DVec3::new(1.0, 3.0, 10.0)) + 1.0).abs() < 1e-12);
        // Above the ceiling by 2 m, over the inside.
        assert!((p.signed_distance_m(DVec3::new(2.0, 2.0, 22.0)) - 2.0).abs() < 1e-12);
        // A segment across the notch comes within 2 m of its walls, at its ends.
        let d = p.gap_to_segment_m(DVec3::new(7.0, 10.0, 10.0), DVec3::new(10.0, 7.0, 10.0));
        assert!((d - 2.0).abs() < 1e-6, "{d}");
        // One that enters the L touches it.
        assert_eq!(
            p.gap_to_segment_m(DVec3::new(-1.0, 3.0, 10.0), DVec3::new(3.0, 3.0, 10.0)),
            0.0
        );
    }

    #[test]
    fn crossing_edges_are_found_and_a_simple_polygon_passes() {
        assert_eq!(crossing_edges(&ell()), None);
        let bow = [(0.0, 0.0), (10.0, 10.0), (10.0, 0.0), (0.0, 10.0)].map(|(x, y)| DVec2::new(x, y));
        assert_eq!(crossing_edges(&bow), Some((0, 2)));
    }
}
