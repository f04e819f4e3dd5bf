//! The terrain cut into square tiles of [`TILE_CELLS`] grid cells, each
//! drawn at its own level of detail and only where the camera sees it.
//!
//! A tile's step (every k-th grid point, k a power of two up to
//! [`TILE_CELLS`]) is chosen by its area on screen, so that a drawn cell
//! covers at least [`MIN_CELL_PX`] squared pixels (about [`MIN_CELL_PX`]
//! across): the tiles near a low camera are drawn from every grid point,
//! the far ones and those seen edge-on from few. A tile wholly
//! outside the view frustum is not drawn. Where a neighbour is drawn
//! coarser, the finer tile's points along their shared edge are put on the
//! coarser one's straight edge (its height there, interpolated), so the two
//! meet without a slit (up to the T-junctions' rounding).

use glam::{DVec2, Mat4, Vec3, Vec4};

use super::camera::OrbitCamera;
use super::draw::{Mesh, MeshVertex};
use super::palette;
use crate::world::Terrain;

/// Grid cells along a tile's side (the last tiles of a row or column may be narrower).
pub const TILE_CELLS: usize = 64;
/// The narrowest a drawn cell may be on screen (px): 4 keeps a screen filled
/// with terrain under about 115 000 triangles (57 600 cells of 16 px²).
pub const MIN_CELL_PX: f32 = 4.0;

/// One tile at one step: tile (`ti`, `tj`) covers grid points
/// `ti * TILE_CELLS ..= (ti + 1) * TILE_CELLS` along x (fewer at the
/// last), and likewise along y, drawn from every `step`-th of them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TileKey {
    /// Tile column, along x.
    pub ti: usize,
    /// Tile row, along y.
    pub tj: usize,
    /// Grid points between drawn points (1, 2, 4, ... up to [`TILE_CELLS`]).
    pub step: usize,
    /// The steps its edges are drawn at, south, north, west and east: a
    /// coarser neighbour's where there is one in view, else its own.
    pub edges: [usize; 4],
}

/// A terrain's tiles and the height range of each: made once per terrain.
#[derive(Clone, Debug)]
pub struct TerrainTiles {
    /// Tiles along x and along y.
    pub count: (usize, usize),
    /// Lowest and highest grid height of each tile (m), row by row.
    ranges_m: Vec<(f64, f64)>,
}

impl TerrainTiles {
    /// The tiles of `t` and their height ranges (one scan of the grid).
    pub fn new(t: &Terrain) -> Self {
        let (nx, ny) = t.size();
        let count = ((nx - 1).div_ceil(TILE_CELLS), (ny - 1).div_ceil(TILE_CELLS));
        let mut ranges_m = Vec::with_capacity(count.0 * count.1);
        for tj in 0..count.1 {
            for ti in 0..count.0 {
                let (xs, ys) = (span(ti, nx), span(tj, ny));
                let heights = ys.flat_map(|j| xs.clone().map(move |i| (i, j)));
                let range = heights.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (i, j)| {
                    let h = t.grid_height_m(i, j);
                    (lo.min(h), hi.max(h))
                });
                ranges_m.push(range);
            }
        }
        Self { count, ranges_m }
    }

    /// The box of tile (`ti`, `tj`) (m, world).
    fn bounds_m(&self, t: &Terrain, ti: usize, tj: usize) -> (Vec3, Vec3) {
        let (nx, ny) = t.size();
        let (origin, _) = t.footprint_m();
        let (xs, ys) = (span(ti, nx), span(tj, ny));
        let corner = |i: usize, j: usize| origin + DVec2::new(i as f64, j as f64) * t.cell_m();
        let (lo, hi) = (corner(*xs.start(), *ys.start()), corner(*xs.end(), *ys.end()));
        let (low, high) = self.ranges_m[tj * self.count.0 + ti];
        (lo.extend(low).as_vec3(), hi.extend(high).as_vec3())
    }

    /// The tiles a `width` x `height` view from `camera` shows, each at
    /// the step its area on screen asks for, its edges at the coarser of
    /// its own and its neighbour's; the others are left out.
    pub fn visible(&self, t: &Terrain, camera: &OrbitCamera, width: u32, height: u32) -> Vec<TileKey> {
        let view_proj = camera.view_proj(width.max(1) as f32 / height.max(1) as f32);
        let (cx, cy) = self.count;
        // Each tile's step, 0 where it is out of view.
        let mut steps = vec![0usize; cx * cy];
        for tj in 0..cy {
            for ti in 0..cx {
                let (lo, hi) = self.bounds_m(t, ti, tj);
                if outside_frustum(&view_proj, lo, hi) {
                    continue;
                }
                let cells = ((hi.x - lo.x) * (hi.y - lo.y) / (t.cell_m() * t.cell_m()) as f32).max(1.0);
                let cell_px = match screen_area_px(&view_proj, lo, hi, (width, height)) {
                    Some(area_px) => (area_px / cells).sqrt(),
                    // A corner behind the eye: as wide as the tile's sphere looks.
                    None => {
                        let (center, radius) = (0.5 * (lo + hi), 0.5 * (hi - lo).length());
                        2.0 * camera.projected_radius_px(center, radius, height) / cells.sqrt()
                    }
                };
                steps[tj * cx + ti] = step_for(cell_px);
            }
        }
        let step_at = |ti: Option<usize>, tj: Option<usize>| match (ti, tj) {
            (Some(i), Some(j)) if i < cx && j < cy => steps[j * cx + i],
            _ => 0,
        };
        let mut out = Vec::new();
        for tj in 0..cy {
            for ti in 0..cx {
                let step = steps[tj * cx + ti];
                if step == 0 {
                    continue;
                }
                let neighbours = [
                    step_at(Some(ti), tj.checked_sub(1)),
                    step_at(Some(ti), Some(tj + 1)),
                    step_at(ti.checked_sub(1), Some(tj)),
                    step_at(Some(ti + 1), Some(tj)),
                ];
                out.push(TileKey {
                    ti,
                    tj,
                    step,
                    edges: neighbours.map(|n| n.max(step)),
                });
            }
        }
        out
    }
}

/// The smallest step (a power of two, at most [`TILE_CELLS`]) at which a
/// cell `cell_px` pixels across is drawn at least [`MIN_CELL_PX`] wide.
pub fn step_for(cell_px: f32) -> usize {
    let wanted = MIN_CELL_PX / cell_px;
    if wanted.is_nan() || wanted <= 1.0 {
        return 1;
    }
    if !wanted.is_finite() || wanted >= TILE_CELLS as f32 {
        return TILE_CELLS; // edge-on, or a speck
    }
    (wanted.ceil() as usize).next_power_of_two().min(TILE_CELLS)
}

/// The grid points of tile `k` along a side of `n` points.
fn span(k: usize, n: usize) -> std::ops::RangeInclusive<usize> {
    k * TILE_CELLS..=((k + 1) * TILE_CELLS).min(n - 1)
}

/// The screen area (px²) of the tile's footprint at its mid height, seen
/// through `view_proj` in a `width` x `height` view: its four corners
/// projected, so a tile seen at a grazing angle counts as the thin sliver
/// it is; `None` when a corner lies behind the eye.
fn screen_area_px(view_proj: &Mat4, lo: Vec3, hi: Vec3, (width, height): (u32, u32)) -> Option<f32> {
    let z = 0.5 * (lo.z + hi.z);
    let mut px = [(0.0f32, 0.0f32); 4];
    for (k, (x, y)) in [(lo.x, lo.y), (hi.x, lo.y), (hi.x, hi.y), (lo.x, hi.y)]
        .into_iter()
        .enumerate()
    {
        let c = *view_proj * Vec4::new(x, y, z, 1.0);
        if c.w <= 1e-3 {
            return None;
        }
        px[k] = (0.5 * c.x / c.w * width as f32, 0.5 * c.y / c.w * height as f32);
    }
    let twice: f32 = (0..4)
        .map(|k| {
            let (a, b) = (px[k], px[(k + 1) % 4]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum();
    Some(0.5 * twice.abs())
}

/// True when the box `lo`..`hi` lies wholly beyond one plane of the frustum.
fn outside_frustum(view_proj: &Mat4, lo: Vec3, hi: Vec3) -> bool {
    let corners: Vec<Vec4> = (0..8)
        .map(|k| {
            let pick = |bit: usize, a: f32, b: f32| if k & bit == 0 { a } else { b };
            *view_proj * Vec4::new(pick(1, lo.x, hi.x), pick(2, lo.y, hi.y), pick(4, lo.z, hi.z), 1.0)
        })
        .collect();
    let beyond = |test: &dyn Fn(&Vec4) -> bool| corners.iter().all(test);
    beyond(&|c| c.x < -c.w)
        || beyond(&|c| c.x > c.w)
        || beyond(&|c| c.y < -c.w)
        || beyond(&|c| c.y > c.w)
        || beyond(&|c| c.z < 0.0)
        || beyond(&|c| c.z > c.w)
}

/// The drawn grid indices of tile `k` along a side of `n` points at `step`: every step-th, and the last.
fn picks(k: usize, n: usize, step: usize) -> Vec<usize> {
    let s = span(k, n);
    let mut v: Vec<usize> = s.clone().step_by(step).collect();
    if v.last() != Some(s.end()) {
        v.push(*s.end());
    }
    v
}

/// The mesh of one tile: a vertex per drawn grid point at its height,
/// its normal from the drawn points around it (across the tile's edge
/// too), its colour by height within the whole terrain's range; two
/// triangles a cell, split south-west to north-east as the geometry's
/// are. Along an edge drawn coarser than the tile (`key.edges`), a point
/// between the coarser points takes the height of the straight line
/// between them, as the coarser neighbour draws it.
pub fn tile_mesh(t: &Terrain, key: TileKey) -> Mesh {
    let (nx, ny) = t.size();
    let (origin, _) = t.footprint_m();
    let (low_m, high_m) = t.height_range_m();
    let step = key.step.max(1);
    let (xs, ys) = (picks(key.ti, nx, step), picks(key.tj, ny, step));
    let at = |i: usize, j: usize| -> Vec3 {
        (origin + DVec2::new(i as f64, j as f64) * t.cell_m())
            .extend(t.grid_height_m(i, j))
            .as_vec3()
    };
    let [south, north, west, east] = key.edges;
    let (first_i, last_i) = (xs[0], xs[xs.len() - 1]);
    let (first_j, last_j) = (ys[0], ys[ys.len() - 1]);
    // The height drawn at grid point (i, j): on a coarser edge, the line's.
    let drawn_height = |i: usize, j: usize| -> f64 {
        let along_x = |coarse: usize| edge_height(&picks(key.ti, nx, coarse), i, |g| t.grid_height_m(g, j));
        let along_y = |coarse: usize| edge_height(&picks(key.tj, ny, coarse), j, |g| t.grid_height_m(i, g));
        match () {
            () if j == first_j && south > step => along_x(south),
            () if j == last_j && north > step => along_x(north),
            () if i == first_i && west > step => along_y(west),
            () if i == last_i && east > step => along_y(east),
            () => t.grid_height_m(i, j),
        }
    };
    let vertex = |(i, j): (usize, usize)| {
        let (w, e) = (i.saturating_sub(step), (i + step).min(nx - 1));
        let (s, n) = (j.saturating_sub(step), (j + step).min(ny - 1));
        let normal = (at(e, j) - at(w, j)).cross(at(i, n) - at(i, s)).normalize_or(Vec3::Z);
        let h = drawn_height(i, j);
        let share = if high_m > low_m {
            (h - low_m) / (high_m - low_m)
        } else {
            0.0
        };
        let p = origin + DVec2::new(i as f64, j as f64) * t.cell_m();
        MeshVertex {
            position_m: p.extend(h).as_vec3().to_array(),
            normal: normal.to_array(),
            color: palette::terrain(share as f32),
        }
    };
    let vertices: Vec<MeshVertex> = ys
        .iter()
        .flat_map(|&j| xs.iter().map(move |&i| (i, j)))
        .map(vertex)
        .collect();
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

/// The height at grid index `g` of the straight edge through the grid
/// points `coarse` (heights by `height`): linear between the two around it.
fn edge_height(coarse: &[usize], g: usize, height: impl Fn(usize) -> f64) -> f64 {
    let k = coarse.partition_point(|&c| c <= g).clamp(1, coarse.len() - 1);
    let (a, b) = (coarse[k - 1], coarse[k]);
    if g <= a || b == a {
        return height(a);
    }
    if g >= b {
        return height(b); // the last coarse point itself, exactly
    }
    let u = (g - a) as f64 / (b - a) as f64;
    height(a) + u * (height(b) - height(a))
}

#[cfg(test)]
#[path = "terrain_tiles_tests.rs"]
mod tests;
