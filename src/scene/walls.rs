//! Translucent walls of the shaped solids: a cylinder's side and caps, a
//! box's six faces, a no-fly zone's walls and its floor and ceiling (cut
//! into triangles as the geometry cuts it). Edges are drawn as lines by
//! `solids.rs`; the walls give them body.

use glam::{DVec2, DVec3};

use super::draw::{Mesh, MeshVertex};

/// Segments of a cylinder's side.
const SIDES: usize = 48;

impl Mesh {
    /// Adds a flat polygon (its corners in order, either sense).
    fn polygon(&mut self, corners: &[DVec3], tris: &[[usize; 3]], color: [f32; 4]) {
        let (Some(&a), Some(&b), Some(&c)) = (corners.first(), corners.get(1), corners.get(2)) else {
            return;
        };
        let normal = (b - a).cross(c - a).normalize_or(DVec3::Z).as_vec3().to_array();
        let first = self.vertices.len() as u32;
        self.vertices.extend(corners.iter().map(|p| MeshVertex {
            position_m: p.as_vec3().to_array(),
            normal,
            color,
        }));
        self.indices
            .extend(tris.iter().flat_map(|t| t.map(|k| first + k as u32)));
    }

    /// Adds a quad a-b-c-d.
    fn quad(&mut self, q: [DVec3; 4], color: [f32; 4]) {
        self.polygon(&q, &[[0, 1, 2], [0, 2, 3]], color);
    }

    /// Adds an upright wall over the closed ring `ring` from `floor_m` to
    /// `top_m`, with smooth normals where `smooth` (a cylinder) or flat ones.
    fn upright_walls(&mut self, ring: &[DVec2], floor_m: f64, top_m: f64, smooth: Option<DVec2>, color: [f32; 4]) {
        let n = ring.len();
        for k in 0..n {
            let (p, q) = (ring[k], ring[(k + 1) % n]);
            match smooth {
                None => self.quad(
                    [p.extend(floor_m), q.extend(floor_m), q.extend(top_m), p.extend(top_m)],
                    color,
                ),
                Some(center) => {
                    let first = self.vertices.len() as u32;
                    for (v, z) in [(p, floor_m), (q, floor_m), (q, top_m), (p, top_m)] {
                        let normal = (v - center).normalize_or(DVec2::X).extend(0.0).as_vec3();
                        self.vertices.push(MeshVertex {
                            position_m: v.extend(z).as_vec3().to_array(),
                            normal: normal.to_array(),
                            color,
                        });
                    }
                    self.indices
                        .extend([first, first + 1, first + 2, first, first + 2, first + 3]);
                }
            }
        }
    }
}

/// A vertical cylinder's side and caps (the top one only with `capped`:
/// a cylinder with no top is drawn open up to `top_m`).
pub fn cylinder_walls(
    center_xy_m: DVec2,
    radius_m: f64,
    (bottom_m, top_m): (f64, f64),
    capped: bool,
    color: [f32; 4],
) -> Mesh {
    let ring: Vec<DVec2> = (0..SIDES)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / SIDES as f64;
            center_xy_m + radius_m * DVec2::new(a.cos(), a.sin())
        })
        .collect();
    let mut m = Mesh::default();
    m.upright_walls(&ring, bottom_m, top_m, Some(center_xy_m), color);
    let fan: Vec<[usize; 3]> = (1..SIDES - 1).map(|k| [0, k, k + 1]).collect();
    for z in std::iter::once(bottom_m).chain(capped.then_some(top_m)) {
        let cap: Vec<DVec3> = ring.iter().map(|p| p.extend(z)).collect();
        m.polygon(&cap, &fan, color);
    }
    m
}

/// A box's six faces from its eight corners (bottom four counter-clockwise, then the top four).
pub fn box_walls(corners_m: &[DVec3; 8], color: [f32; 4]) -> Mesh {
    let mut m = Mesh::default();
    let c = corners_m;
    for k in 0..4 {
        let next = (k + 1) % 4;
        m.quad([c[k], c[next], c[next + 4], c[k + 4]], color);
    }
    m.quad([c[0], c[3], c[2], c[1]], color);
    m.quad([c[4], c[5], c[6], c[7]], color);
    m
}

/// A prism's walls, floor and ceiling over the simple polygon `ring` (the
/// ceiling only with `capped`: a zone with none is drawn open at the top).
pub fn prism_walls(ring: &[DVec2], (floor_m, ceiling_m): (f64, f64), capped: bool, color: [f32; 4]) -> Mesh {
    let mut m = Mesh::default();
    m.upright_walls(ring, floor_m, ceiling_m, None, color);
    let tris = crate::world::triangulate_polygon(ring);
    for z in std::iter::once(floor_m).chain(capped.then_some(ceiling_m)) {
        let cap: Vec<DVec3> = ring.iter().map(|p| p.extend(z)).collect();
        m.polygon(&cap, &tris, color);
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// The area of a mesh's triangles (m²).
    fn surface_area_m2(m: &Mesh) -> f64 {
        m.indices
            .chunks_exact(3)
            .map(|t| {
                let p = |k: u32| Vec3::from(m.vertices[k as usize].position_m).as_dvec3();
                0.5 * (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0])).length()
            })
            .sum()
    }

    #[test]
    fn the_walls_enclose_the_shapes_surface() {
        // A 2 x 4 x 3 box: 2 (8 + 6 + 12) = 52 m².
        let b = crate::world::Building {
            center_m: DVec3::new(1.0, 2.0, 1.5),
            half_extents_m: DVec3::new(1.0, 2.0, 1.5),
            yaw_deg: 35.0,
        };
        let m = box_walls(&b.corners_m(), [1.0; 4]);
        assert!((surface_area_m2(&m) - 52.0).abs() < 1e-4, "{}", surface_area_m2(&m));
        // An L of area 3 and perimeter 8, 2 m high, given clockwise: 2 * 3 + 8 * 2 = 22 m².
        let l = [(0.0, 0.0), (0.0, 2.0), (1.0, 2.0), (1.0, 1.0), (2.0, 1.0), (2.0, 0.0)].map(|(x, y)| DVec2::new(x, y));
        let m = prism_walls(&l, (1.0, 3.0), true, [1.0; 4]);
        assert!((surface_area_m2(&m) - 22.0).abs() < 1e-9, "{}", surface_area_m2(&m));
        // A cylinder of radius 1 and height 2, as a 48-gon: within 0.3 % of 2 π r h + 2 π r².
        let m = cylinder_walls(DVec2::ZERO, 1.0, (0.0, 2.0), true, [1.0; 4]);
        let exact = 2.0 * std::f64::consts::PI * 2.0 + 2.0 * std::f64::consts::PI;
        assert!(
            (surface_area_m2(&m) / exact - 1.0).abs() < 3e-3,
            "{}",
            surface_area_m2(&m)
        );
        // Open at the top: one cap of π r² less.
        let open = cylinder_walls(DVec2::ZERO, 1.0, (0.0, 2.0), false, [1.0; 4]);
        let less = surface_area_m2(&m) - surface_area_m2(&open);
        assert!((less / std::f64::consts::PI - 1.0).abs() < 3e-3, "{less}");
        let open = prism_walls(&l, (1.0, 3.0), false, [1.0; 4]);
        assert!(
            (surface_area_m2(&open) - 19.0).abs() < 1e-9,
            "{}",
            surface_area_m2(&open)
        );
        assert!(
            m.vertices
                .iter()
                .all(|v| (Vec3::from(v.normal).length() - 1.0).abs() < 1e-5)
        );
    }
}
