//! The terrain as a lit triangle mesh coloured by height, with the contour
//! interval its shader draws lines at. Level of detail: a grid larger than
//! the side asked for (at most [`MAX_MESH_SIDE`] points) is thinned to
//! every k-th point (its last row and column kept), and the side is chosen
//! by the terrain's size on screen ([`mesh_side_for_px`]): no cell is drawn
//! narrower than [`MIN_CELL_PX`] pixels, so a 4096 x 4096 grid draws as
//! cheaply as a 256 x 256 one, and a far one cheaper. The renderer meshes a
//! terrain once per level, not each frame.

use glam::{DVec2, Vec3};

use super::draw::{Mesh, MeshVertex};
use super::palette;
use crate::world::Terrain;

/// The most grid points of the drawn mesh along each side.
pub const MAX_MESH_SIDE: usize = 256;
/// The fewest (a terrain of fewer points is drawn whole).
pub const MIN_MESH_SIDE: usize = 32;
/// The narrowest a drawn cell may be on screen (px).
pub const MIN_CELL_PX: f32 = 3.0;

/// The mesh side for a terrain `footprint_px` across on screen: a power of
/// two from [`MIN_MESH_SIDE`] to [`MAX_MESH_SIDE`], cells at least
/// [`MIN_CELL_PX`] wide.
pub fn mesh_side_for_px(footprint_px: f32) -> usize {
    let wanted = footprint_px / MIN_CELL_PX;
    if !(wanted.is_finite() && wanted < MAX_MESH_SIDE as f32) {
        return MAX_MESH_SIDE;
    }
    (wanted.max(1.0).ceil() as usize)
        .next_power_of_two()
        .clamp(MIN_MESH_SIDE, MAX_MESH_SIDE)
}

/// The grid indices drawn along a side of `n` points: every k-th, and the last.
fn picks(n: usize, most: usize) -> Vec<usize> {
    let step = (n - 1).div_ceil(most - 1).max(1);
    let mut v: Vec<usize> = (0..n).step_by(step).collect();
    if v.last() != Some(&(n - 1)) {
        v.push(n - 1);
    }
    v
}

/// The terrain's mesh of at most `side` points a side: one vertex per
/// drawn grid point, at the grid's height, with its normal from the
/// neighbouring drawn points and its colour by height; two triangles a
/// cell, split south-west to north-east as the geometry's triangles are.
pub fn terrain_mesh(t: &Terrain, side: usize) -> Mesh {
    let (nx, ny) = t.size();
    let (lo, _) = t.footprint_m();
    let (low_m, high_m) = t.height_range_m();
    let side = side.max(2);
    let (xs, ys) = (picks(nx, side), picks(ny, side));
    let at = |i: usize, j: usize| -> Vec3 {
        (lo + DVec2::new(i as f64, j as f64) * t.cell_m())
            .extend(t.grid_height_m(i, j))
            .as_vec3()
    };
    let mut vertices = Vec::with_capacity(xs.len() * ys.len());
    for (b, &j) in ys.iter().enumerate() {
        for (a, &i) in xs.iter().enumerate() {
            let (w, e) = (xs[a.saturating_sub(1)], xs[(a + 1).min(xs.len() - 1)]);
            let (s, n) = (ys[b.saturating_sub(1)], ys[(b + 1).min(ys.len() - 1)]);
            let normal = (at(e, j) - at(w, j)).cross(at(i, n) - at(i, s)).normalize_or(Vec3::Z);
            let h = t.grid_height_m(i, j);
            let share = if high_m > low_m {
                (h - low_m) / (high_m - low_m)
            } else {
                0.0
            };
            vertices.push(MeshVertex {
                position_m: at(i, j).to_array(),
                normal: normal.to_array(),
                color: palette::terrain(share as f32),
            });
        }
    }
    let row = xs.len() as u32;
    let mut indices = Vec::with_capacity(6 * (xs.len() - 1) * (ys.len() - 1));
    for b in 0..ys.len() as u32 - 1 {
        for a in 0..row - 1 {
            let (ll, lr) = (b * row + a, b * row + a + 1);
            let (ul, ur) = (ll + row, lr + row);
            indices.extend([ll, lr, ur, ll, ur, ul]);
        }
    }
    Mesh { vertices, indices }
}

/// A contour interval for heights spanning `range_m`: 1, 2 or 5 times a
/// power of ten, about fifteen lines over the range (0 on a flat terrain).
pub fn contour_interval_m(range_m: f64) -> f32 {
    if !(range_m.is_finite() && range_m > 0.0) {
        return 0.0;
    }
    let rough = range_m / 15.0;
    let decade = 10f64.powf(rough.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|k| k * decade)
        .find(|&s| s >= rough)
        .unwrap_or(10.0 * decade);
    step as f32
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::TerrainSpec;

    fn grid(n: usize, height: impl Fn(usize, usize) -> f64) -> Terrain {
        let rows = (0..n).map(|j| (0..n).map(|i| height(i, j)).collect()).collect();
        TerrainSpec::inline(2.0, DVec2::new(-3.0, 5.0), rows)
            .load(std::path::Path::new("."))
            .unwrap()
    }

    #[test]
    fn a_small_grid_is_meshed_whole_at_its_heights_and_a_large_one_thinned() {
        let t = grid(5, |i, j| (i + 10 * j) as f64);
        let m = terrain_mesh(&t, MAX_MESH_SIDE);
        assert_eq!(m.vertices.len(), 25);
        assert_eq!(m.indices.len(), 6 * 16);
        // Vertex (i, j) stands at the grid point, at its height.
        let v = m.vertices[2 * 5 + 3];
        assert_eq!(v.position_m, [-3.0 + 6.0, 5.0 + 4.0, 23.0]);
        // A plane z = x / 2 + 5 y: its normal is (-1/2, -5, 1) normalised everywhere.
        let n = Vec3::new(-0.5, -5.0, 1.0).normalize();
        assert!(m.vertices.iter().all(|v| Vec3::from(v.normal).distance(n) < 1e-5));
        // Lowest and highest ends of the colour ramp.
        assert_eq!(m.vertices[0].color, palette::terrain(0.0));
        assert_eq!(m.vertices[24].color, palette::terrain(1.0));
        let big = grid(1000, |i, j| ((i * j) % 7) as f64);
        let m = terrain_mesh(&big, MAX_MESH_SIDE);
        assert!(
            m.vertices.len() <= MAX_MESH_SIDE * MAX_MESH_SIDE,
            "{}",
            m.vertices.len()
        );
        assert!(m.vertices.len() > (MAX_MESH_SIDE / 2).pow(2));
        // The far corner is kept.
        assert_eq!(
            m.vertices.last().unwrap().position_m[..2],
            [-3.0 + 1998.0, 5.0 + 1998.0]
        );
        assert!(m.indices.iter().all(|&k| (k as usize) < m.vertices.len()));
    }

    #[test]
    fn the_side_follows_the_size_on_screen() {
        assert_eq!(mesh_side_for_px(2000.0), MAX_MESH_SIDE);
        assert_eq!(mesh_side_for_px(f32::INFINITY), MAX_MESH_SIDE);
        assert_eq!(mesh_side_for_px(600.0), 256);
        assert_eq!(mesh_side_for_px(300.0), 128);
        assert_eq!(mesh_side_for_px(10.0), MIN_MESH_SIDE);
        assert_eq!(mesh_side_for_px(f32::NAN), MAX_MESH_SIDE);
        // A far terrain is drawn from fewer points.
        let big = grid(1000, |i, j| ((i + j) % 5) as f64);
        let near = terrain_mesh(&big, mesh_side_for_px(900.0));
        let far = terrain_mesh(&big, mesh_side_for_px(200.0));
        assert!(
            far.vertices.len() * 3 < near.vertices.len(),
            "{} vs {}",
            far.vertices.len(),
            near.vertices.len()
        );
        assert!(far.vertices.len() <= 128 * 128);
    }

    #[test]
    fn contour_intervals_are_round_and_about_fifteen_to_the_range() {
        assert_eq!(contour_interval_m(247.0), 20.0);
        assert_eq!(contour_interval_m(17.0), 2.0);
        assert_eq!(contour_interval_m(1.5), 0.1);
        assert_eq!(contour_interval_m(0.0), 0.0);
        assert_eq!(contour_interval_m(f64::NAN), 0.0);
    }
}
