//! The terrain as a wire mesh in the ground grid's colour: lines along x
//! and along y through the grid's points, thinned to at most
//! [`MAX_LINES`] each way and [`MAX_POINTS`] points a line, so a 4096 x
//! 4096 grid draws as cheaply as a small one. (Shaded terrain is still to
//! come; the renderer draws spheres and lines.)

use glam::DVec2;

use super::build::SceneBuilder;
use super::palette;
use crate::world::Terrain;

/// The most lines drawn along each axis.
pub const MAX_LINES: usize = 80;
/// The most points of one line.
pub const MAX_POINTS: usize = 400;
/// Width of the mesh's lines (physical pixels at scale 1).
const LINE_PX: f32 = 1.0;

impl SceneBuilder {
    /// The terrain's wire mesh.
    pub fn terrain(&mut self, t: &Terrain) {
        let (nx, ny) = t.size();
        let (lo, _) = t.footprint_m();
        let cell = t.cell_m();
        let g = palette::grid();
        let at = |i: usize, j: usize| (lo + DVec2::new(i as f64, j as f64) * cell).extend(t.grid_height_m(i, j));
        let picks = |n: usize, most: usize| -> Vec<usize> {
            let step = n.div_ceil(most).max(1);
            let mut v: Vec<usize> = (0..n).step_by(step).collect();
            if v.last() != Some(&(n - 1)) {
                v.push(n - 1);
            }
            v
        };
        let (xs_line, ys_line) = (picks(nx, MAX_LINES), picks(ny, MAX_LINES));
        let (xs_pts, ys_pts) = (picks(nx, MAX_POINTS), picks(ny, MAX_POINTS));
        for &j in &ys_line {
            let line: Vec<_> = xs_pts.iter().map(|&i| at(i, j)).collect();
            self.polyline(&line, LINE_PX, g);
        }
        for &i in &xs_line {
            let line: Vec<_> = ys_pts.iter().map(|&j| at(i, j)).collect();
            self.polyline(&line, LINE_PX, g);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::TerrainSpec;

    #[test]
    fn a_large_grid_is_thinned_and_a_small_one_drawn_whole() {
        let spec = |n: usize| TerrainSpec::inline(1.0, DVec2::ZERO, vec![vec![1.0; n]; n]);
        let small = spec(5).load(std::path::Path::new(".")).unwrap();
        let mut b = SceneBuilder::new(1.0);
        b.terrain(&small);
        // Five lines each way of four segments each.
        assert_eq!(b.finish().lines.len(), 2 * 5 * 4);
        let big = spec(1000).load(std::path::Path::new(".")).unwrap();
        let mut b = SceneBuilder::new(1.0);
        b.terrain(&big);
        let lines = b.finish().lines;
        assert!(lines.len() <= 2 * (MAX_LINES + 1) * MAX_POINTS, "{}", lines.len());
        assert!(lines.iter().all(|l| l.a_m[2] == 1.0 && l.b_m[2] == 1.0));
    }
}
