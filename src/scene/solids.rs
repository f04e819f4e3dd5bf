//! Cylinders, boxes and no-fly zones: translucent walls (`walls.rs`) and
//! their edges as lines: rings and uprights for a cylinder, the twelve
//! edges of a box, in the obstacles' colour; a no-fly zone's floor,
//! ceiling and corners in the no-fly colour.

use glam::DVec3;

use super::build::SceneBuilder;
use super::{palette, walls};
use crate::planning::Map;

/// Width of a solid's edges (physical pixels at scale 1).
const EDGE_PX: f32 = 2.0;
/// Uprights drawn around a cylinder.
const UPRIGHTS: usize = 8;
/// Segments of a cylinder's rings.
const RING_SEGMENTS: usize = 32;

impl SceneBuilder {
    /// The map's cylinders and boxes; a cylinder with no top is drawn up to
    /// the top of the map's box.
    pub fn solids(&mut self, map: &Map) {
        let edge = palette::solid_edge();
        for c in &map.cylinders {
            let top = c.top_m.unwrap_or(map.bounds.max_m.z);
            let at = |k: usize, z: f64| {
                let a = std::f64::consts::TAU * k as f64 / RING_SEGMENTS as f64;
                DVec3::new(
                    c.center_xy_m.x + c.radius_m * a.cos(),
                    c.center_xy_m.y + c.radius_m * a.sin(),
                    z,
                )
            };
            let bottom = map.cylinder_bottom_m(c);
            self.data.translucent_meshes.push(walls::cylinder_walls(
                c.center_xy_m,
                c.radius_m,
                bottom,
                top,
                palette::solid_wall(),
            ));
            for z in [bottom, top] {
                let ring: Vec<DVec3> = (0..=RING_SEGMENTS).map(|k| at(k, z)).collect();
                self.polyline(&ring, EDGE_PX, edge);
            }
            for k in (0..RING_SEGMENTS).step_by(RING_SEGMENTS / UPRIGHTS) {
                self.line(at(k, bottom), at(k, top), EDGE_PX, edge, edge);
            }
        }
        for b in &map.boxes {
            let p = b.corners_m();
            self.data
                .translucent_meshes
                .push(walls::box_walls(&p, palette::solid_wall()));
            for k in 0..4 {
                let next = (k + 1) % 4;
                for (u, v) in [(k, next), (k + 4, next + 4), (k, k + 4)] {
                    self.line(p[u], p[v], EDGE_PX, edge, edge);
                }
            }
        }
        let zone_edge = palette::no_fly_edge();
        for (i, z) in map.no_fly.iter().enumerate() {
            let Ok(ring) = z.polygon_m(&format!("no_fly[{i}]"), map.geo.as_ref()) else {
                continue;
            };
            let top = z.ceiling_m.unwrap_or(map.bounds.max_m.z);
            self.data
                .translucent_meshes
                .push(walls::prism_walls(&ring, z.floor_m, top, palette::no_fly_wall()));
            for height in [z.floor_m, top] {
                let closed: Vec<DVec3> = ring.iter().chain(ring.first()).map(|p| p.extend(height)).collect();
                self.polyline(&closed, EDGE_PX, zone_edge);
            }
            for p in &ring {
                self.line(p.extend(z.floor_m), p.extend(top), EDGE_PX, zone_edge, zone_edge);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{Building, Cylinder};

    #[test]
    fn a_box_has_twelve_edges_and_a_cylinder_two_rings_and_its_uprights() {
        let mut map = Map::builtin(1, 0.377).unwrap();
        map.boxes.push(Building {
            center_m: DVec3::new(5.0, 5.0, 2.0),
            half_extents_m: DVec3::new(1.0, 2.0, 2.0),
            yaw_deg: 30.0,
        });
        let mut b = SceneBuilder::new(1.0);
        b.solids(&map);
        assert_eq!(b.clone().finish().lines.len(), 12);
        map.boxes.clear();
        map.cylinders.push(Cylinder {
            center_xy_m: glam::DVec2::new(3.0, 3.0),
            radius_m: 0.5,
            bottom_m: None,
            top_m: None,
        });
        let mut b = SceneBuilder::new(1.0);
        b.solids(&map);
        let lines = b.finish().lines;
        assert_eq!(lines.len(), 2 * RING_SEGMENTS + UPRIGHTS);
        let top = lines.iter().map(|l| l.a_m[2].max(l.b_m[2])).fold(f32::MIN, f32::max);
        assert_eq!(top, map.bounds.max_m.z as f32, "an open top is drawn to the box's top");
    }
}
