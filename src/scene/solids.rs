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
    /// The map's cylinders and boxes; a cylinder with no top is drawn open
    /// up to the top of the map's box, its uprights fading out there.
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
            let capped = c.top_m.is_some();
            self.data.translucent_meshes.push(walls::cylinder_walls(
                c.center_xy_m,
                c.radius_m,
                (bottom, top),
                capped,
                palette::solid_wall(),
            ));
            for z in std::iter::once(bottom).chain(capped.then_some(top)) {
                let ring: Vec<DVec3> = (0..=RING_SEGMENTS).map(|k| at(k, z)).collect();
                self.polyline(&ring, EDGE_PX, edge);
            }
            // With no top, the uprights fade out where the drawing stops.
            let top_edge = if capped { edge } else { fade(edge) };
            for k in (0..RING_SEGMENTS).step_by(RING_SEGMENTS / UPRIGHTS) {
                self.line(at(k, bottom), at(k, top), EDGE_PX, edge, top_edge);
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
            let (top, capped) = (z.ceiling_m.unwrap_or(map.bounds.max_m.z), z.ceiling_m.is_some());
            self.data.translucent_meshes.push(walls::prism_walls(
                &ring,
                (z.floor_m, top),
                capped,
                palette::no_fly_wall(),
            ));
            for height in std::iter::once(z.floor_m).chain(capped.then_some(top)) {
                let closed: Vec<DVec3> = ring.iter().chain(ring.first()).map(|p| p.extend(height)).collect();
                self.polyline(&closed, EDGE_PX, zone_edge);
            }
            let top_edge = if capped { zone_edge } else { fade(zone_edge) };
            for p in &ring {
                self.line(p.extend(z.floor_m), p.extend(top), EDGE_PX, zone_edge, top_edge);
            }
        }
    }
}

/// `color`, fully transparent: where an open shape's edges fade to.
fn fade(color: [f32; 4]) -> [f32; 4] {
    [color[0], color[1], color[2], 0.0]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{Building, Cylinder};

    #[test]
    fn a_box_has_twelve_edges_and_a_cylinder_its_rings_and_uprights() {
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
        let open = b.finish();
        // Open: the bottom ring, and uprights fading out at the box's top.
        assert_eq!(open.lines.len(), RING_SEGMENTS);
        assert_eq!(open.translucent_lines.len(), UPRIGHTS);
        let top = open
            .translucent_lines
            .iter()
            .map(|l| l.a_m[2].max(l.b_m[2]))
            .fold(f32::MIN, f32::max);
        assert_eq!(top, map.bounds.max_m.z as f32, "an open top is drawn to the box's top");
        map.cylinders[0].top_m = Some(4.0);
        let mut b = SceneBuilder::new(1.0);
        b.solids(&map);
        assert_eq!(
            b.finish().lines.len(),
            2 * RING_SEGMENTS + UPRIGHTS,
            "capped: two rings"
        );
    }
}
