//! Terrain: a height grid that is the ground where a map has one. A map
//! states it (`[terrain]`: cell size, the local position of the first
//! height, and the heights inline, from a 16-bit grey PNG or from a
//! one-band GeoTIFF); [`Terrain`] is the grid loaded.
//!
//! Between grid points the ground lies on triangles, each cell split along
//! the diagonal from its lower-left (south-west) to its upper-right corner,
//! exactly the triangles of parry3d's `HeightField` built from the grid
//! ([`Terrain::height_field`]); [`Terrain::height_m`] is their height.

use std::path::{Path, PathBuf};

use glam::{DQuat, DVec2, DVec3};
use parry3d_f64::math::Pose;
use parry3d_f64::shape::HeightField;
use serde::{Deserialize, Serialize};

use super::terrain_files::{ImageTop, TerrainFiles};
use crate::error::{Error, Result, check_coord3};

/// The most heights a terrain may hold (a 4096 x 4096 grid).
pub const MAX_TERRAIN_CELLS: usize = 4096 * 4096;

/// The largest height a terrain may give (m, either sign): above Everest,
/// below the Dead Sea's shore by far.
pub const MAX_TERRAIN_HEIGHT_M: f64 = 10_000.0;

/// A map's `[terrain]`: where the grid lies and where its heights come from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainSpec {
    /// Spacing of the grid along x and y (m).
    pub cell_m: f64,
    /// Local x, y of the first height: `heights_m[0][0]`, or an image's
    /// bottom-left (south-west) pixel (m).
    #[serde(default)]
    pub origin_xy_m: DVec2,
    /// The heights inline: rows along +y, each row's heights along +x (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heights_m: Option<Vec<Vec<f64>>>,
    /// A 16-bit (or 8-bit) grey PNG, relative to the map file; its top row is the north.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub png: Option<PathBuf>,
    /// A GeoTIFF of one band (float32, float64, int16 or uint16), relative
    /// to the map file; its top row is the north. Its own georeferencing is
    /// not read: `cell_m` and `origin_xy_m` place it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geotiff: Option<PathBuf>,
    /// Metres per image unit (PNG and GeoTIFF); 1 when left out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_scale_m: Option<f64>,
    /// Which way an image's top row faces (PNG and GeoTIFF): `north` when
    /// left out, so `origin_xy_m` is its bottom-left pixel; `south` for a
    /// grid whose rows run along +y from the top, as MATLAB's `H(y, x)`
    /// indexes SPSO's terrain, so `origin_xy_m` is its top-left pixel.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub image_top: Option<ImageTop>,
    /// Metres added to every height (PNG and GeoTIFF; for a GeoTIFF of
    /// heights above sea level, minus the map origin's altitude); 0 when left out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_offset_m: Option<f64>,
}

/// A terrain loaded: its grid, placed.
#[derive(Clone)]
pub struct Terrain {
    nx: usize,
    ny: usize,
    cell_m: f64,
    origin_xy_m: DVec2,
    /// Row-major, rows along +y: `heights_m[j * nx + i]` stands at origin + (i, j) * cell.
    heights_m: Vec<f64>,
    lowest_m: f64,
    highest_m: f64,
    /// Highest heights over blocks of 2^k x 2^k cells, k = 1, 2, ...: level
    /// k - 1 holds, for each block, the highest of its corner heights.
    peaks: Vec<super::terrain_peaks::Peaks>,
}

impl PartialEq for Terrain {
    fn eq(&self, other: &Self) -> bool {
        (self.nx, self.ny, self.cell_m, self.origin_xy_m) == (other.nx, other.ny, other.cell_m, other.origin_xy_m)
            && self.heights_m == other.heights_m
    }
}

impl std::fmt::Debug for Terrain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Terrain {{ {} x {} heights, cell {} m, from {:?}, {} .. {} m }}",
            self.nx, self.ny, self.cell_m, self.origin_xy_m, self.lowest_m, self.highest_m
        )
    }
}

impl TerrainSpec {
    /// Reads the heights (files relative to `dir`) and checks every field,
    /// naming it under `terrain`.
    pub fn load(&self, dir: &Path) -> Result<Terrain> {
        self.load_from(TerrainFiles::Folder(dir))
    }

    /// [`Self::load`] with the files from `files`.
    pub fn load_from(&self, files: TerrainFiles<'_>) -> Result<Terrain> {
        if !(self.cell_m.is_finite() && self.cell_m > 0.0 && self.cell_m <= 1000.0) {
            return Err(Error::invalid(
                "terrain.cell_m",
                format!("must be a finite number in (0, 1000] m, got {}", self.cell_m),
            ));
        }
        check_coord3("terrain.origin_xy_m", [self.origin_xy_m.x, self.origin_xy_m.y, 0.0])?;
        let sources = [self.heights_m.is_some(), self.png.is_some(), self.geotiff.is_some()];
        if sources.iter().filter(|&&s| s).count() != 1 {
            return Err(Error::invalid(
                "terrain",
                "give exactly one of heights_m (inline), png or geotiff",
            ));
        }
        let scale = self.height_scale_m.unwrap_or(1.0);
        let offset = self.height_offset_m.unwrap_or(0.0);
        for (field, v) in [("terrain.height_scale_m", scale), ("terrain.height_offset_m", offset)] {
            if !(v.is_finite() && v.abs() <= MAX_TERRAIN_HEIGHT_M) {
                return Err(Error::invalid(field, format!("must be finite, within +-1e4, got {v}")));
            }
        }
        if self.heights_m.is_some() && self.image_top.is_some() {
            return Err(Error::invalid(
                "terrain.image_top",
                "applies to png and geotiff; inline heights_m rows always run along +y",
            ));
        }
        let north_first = self.image_top != Some(ImageTop::South);
        let (nx, ny, rows_north_first, raw, field) = if let Some(rows) = &self.heights_m {
            let nx = rows.first().map_or(0, Vec::len);
            if let Some(j) = rows.iter().position(|r| r.len() != nx) {
                return Err(Error::invalid(
                    format!("terrain.heights_m[{j}]"),
                    format!(
                        "has {} heights, row 0 has {nx}: every row needs the same count",
                        rows[j].len()
                    ),
                ));
            }
            (nx, rows.len(), false, rows.concat(), "terrain.heights_m".to_string())
        } else if let Some(png) = &self.png {
            let (name, bytes) = files.read(png, "terrain.png")?;
            let (nx, ny, raw) = super::terrain_files::read_png(&name, &bytes)?;
            (nx, ny, north_first, raw, "terrain.png".to_string())
        } else {
            let tif = self.geotiff.as_ref().expect("one source, checked above");
            let (name, bytes) = files.read(tif, "terrain.geotiff")?;
            let (nx, ny, raw) = super::terrain_files::read_geotiff(&name, &bytes)?;
            (nx, ny, north_first, raw, "terrain.geotiff".to_string())
        };
        if nx < 2 || ny < 2 || nx.saturating_mul(ny) > MAX_TERRAIN_CELLS {
            return Err(Error::invalid(
                &field,
                format!("needs 2 x 2 to {MAX_TERRAIN_CELLS} heights, got {nx} x {ny}"),
            ));
        }
        let scaled = |v: f64| {
            if self.heights_m.is_some() {
                v
            } else {
                v * scale + offset
            }
        };
        let mut heights_m = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            let src = if rows_north_first { ny - 1 - j } else { j };
            heights_m.extend(raw[src * nx..(src + 1) * nx].iter().map(|&v| scaled(v)));
        }
        if let Some(k) = heights_m
            .iter()
            .position(|h| !(h.is_finite() && h.abs() <= MAX_TERRAIN_HEIGHT_M))
        {
            return Err(Error::invalid(
                &field,
                format!(
                    "the height at column {}, row {} from the south is {} m: heights must be finite, within +-1e4 m",
                    k % nx,
                    k / nx,
                    heights_m[k]
                ),
            ));
        }
        let lowest_m = heights_m.iter().copied().fold(f64::INFINITY, f64::min);
        let highest_m = heights_m.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Ok(Terrain {
            peaks: super::terrain_peaks::peaks(nx, ny, &heights_m),
            nx,
            ny,
            cell_m: self.cell_m,
            origin_xy_m: self.origin_xy_m,
            heights_m,
            lowest_m,
            highest_m,
        })
    }
}

impl TerrainSpec {
    /// An inline grid: `rows` along +y from `origin_xy_m`, `cell_m` apart.
    pub fn inline(cell_m: f64, origin_xy_m: DVec2, rows: Vec<Vec<f64>>) -> Self {
        Self {
            cell_m,
            origin_xy_m,
            heights_m: Some(rows),
            png: None,
            geotiff: None,
            height_scale_m: None,
            height_offset_m: None,
            image_top: None,
        }
    }

    /// The same grid moved by `offset_m`: its origin in x, y, its heights in z.
    pub fn translated(&self, offset_m: DVec3) -> Self {
        let mut t = self.clone();
        t.origin_xy_m += offset_m.truncate();
        match &mut t.heights_m {
            Some(rows) => rows.iter_mut().flatten().for_each(|h| *h += offset_m.z),
            None => t.height_offset_m = Some(t.height_offset_m.unwrap_or(0.0) + offset_m.z),
        }
        t
    }
}

impl Terrain {
    /// The same ground moved by `offset_m`.
    pub fn translated(&self, offset_m: DVec3) -> Self {
        let mut t = self.clone();
        t.origin_xy_m += offset_m.truncate();
        t.heights_m.iter_mut().for_each(|h| *h += offset_m.z);
        t.lowest_m += offset_m.z;
        t.highest_m += offset_m.z;
        t.peaks = super::terrain_peaks::peaks(t.nx, t.ny, &t.heights_m);
        t
    }

    /// Its footprint: the south-west and north-east corners (m, local x, y).
    pub fn footprint_m(&self) -> (DVec2, DVec2) {
        let size = DVec2::new((self.nx - 1) as f64, (self.ny - 1) as f64) * self.cell_m;
        (self.origin_xy_m, self.origin_xy_m + size)
    }

    /// Grid size: heights along x and along y.
    pub fn size(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// Spacing of the grid (m).
    pub fn cell_m(&self) -> f64 {
        self.cell_m
    }

    /// Its lowest and highest heights (m).
    pub fn height_range_m(&self) -> (f64, f64) {
        (self.lowest_m, self.highest_m)
    }

    /// The height at grid point (i, j) (m).
    pub fn grid_height_m(&self, i: usize, j: usize) -> f64 {
        self.heights_m[j * self.nx + i]
    }

    /// The ground's height below `xy` (m): on the cell's triangles; beyond
    /// the footprint, the height at its nearest edge.
    pub fn height_m(&self, xy: DVec2) -> f64 {
        let g = ((xy - self.origin_xy_m) / self.cell_m)
            .clamp(DVec2::ZERO, DVec2::new((self.nx - 1) as f64, (self.ny - 1) as f64));
        // g is clamped to 0.. (or NaN, which casts to 0): the cast is its floor,
        // without the call to libm's floor a baseline x86-64 build makes.
        let i = (g.x as usize).min(self.nx - 2);
        let j = (g.y as usize).min(self.ny - 2);
        let (u, v) = (g.x - i as f64, g.y - j as f64);
        let ll = self.grid_height_m(i, j);
        let lr = self.grid_height_m(i + 1, j);
        let ul = self.grid_height_m(i, j + 1);
        let ur = self.grid_height_m(i + 1, j + 1);
        if v > u {
            ll + v * (ul - ll) + u * (ur - ul)
        } else {
            ll + u * (lr - ll) + v * (ur - lr)
        }
    }

    /// How far `p` is above the ground below it (m, negative below).
    pub fn height_above_m(&self, p: DVec3) -> f64 {
        p.z - self.height_m(p.truncate())
    }

    /// The ground below `xy` as a point (m).
    pub fn ground_below_m(&self, xy: DVec2) -> DVec3 {
        xy.extend(self.height_m(xy))
    }

    /// The highest ground within the box `lo`..`hi` of local x, y (m), or
    /// a little more (never less): from the pyramid level whose blocks are
    /// at least half as large as the box, the highest of the at most 3 x 3
    /// blocks it touches; beyond the footprint, the edge's.
    pub fn highest_within_m(&self, lo: DVec2, hi: DVec2) -> f64 {
        let top = DVec2::new((self.nx - 1) as f64, (self.ny - 1) as f64);
        let a = ((lo - self.origin_xy_m) / self.cell_m).clamp(DVec2::ZERO, top);
        let b = ((hi - self.origin_xy_m) / self.cell_m).clamp(DVec2::ZERO, top);
        if !(a.cmple(b).all()) {
            return self.highest_m;
        }
        // Cells i0..=i1, j0..=j1 (cell i spans grid points i and i + 1).
        let cells = |v: f64, n: usize| (v as usize).min(n - 2);
        let (i0, i1) = (cells(a.x, self.nx), cells(b.x, self.nx));
        let (j0, j1) = (cells(a.y, self.ny), cells(b.y, self.ny));
        super::terrain_peaks::highest_in_cells(&self.peaks, (i0, i1), (j0, j1)).unwrap_or(self.highest_m)
    }

    /// The lowest grid height of the cells that the box `lo`..`hi` of local
    /// x, y touches (m): never above the ground anywhere in the box, since
    /// the ground is flat between grid heights; beyond the footprint, the
    /// edge's. A scan of those cells: for a shape's footing, not per candidate.
    pub fn lowest_within_m(&self, lo: DVec2, hi: DVec2) -> f64 {
        let top = DVec2::new((self.nx - 1) as f64, (self.ny - 1) as f64);
        let a = ((lo - self.origin_xy_m) / self.cell_m).clamp(DVec2::ZERO, top);
        let b = ((hi - self.origin_xy_m) / self.cell_m).clamp(DVec2::ZERO, top);
        if !(a.cmple(b).all()) {
            return self.lowest_m;
        }
        let (i0, i1) = (a.x.floor() as usize, (b.x.ceil() as usize).min(self.nx - 1));
        let (j0, j1) = (a.y.floor() as usize, (b.y.ceil() as usize).min(self.ny - 1));
        (j0..=j1)
            .flat_map(|j| (i0..=i1).map(move |i| (i, j)))
            .map(|(i, j)| self.grid_height_m(i, j))
            .fold(f64::INFINITY, f64::min)
    }

    /// The same grid as parry3d's `HeightField` and where it stands: its
    /// triangles are the ones [`Self::height_m`] lies on.
    pub fn height_field(&self) -> (HeightField, Pose) {
        // parry's field is y up, rows along z, centred on its pose; turned a
        // quarter about x, its y is world z and its z world -y, so its rows
        // run from the north.
        let heights =
            parry3d_f64::utils::Array2::from_fn(self.ny, self.nx, |r, c| self.grid_height_m(c, self.ny - 1 - r));
        let (lo, hi) = self.footprint_m();
        let scale = DVec3::new(hi.x - lo.x, 1.0, hi.y - lo.y);
        let pose = Pose::from_parts(
            (0.5 * (lo + hi)).extend(0.0),
            DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2),
        );
        (HeightField::new(heights, scale), pose)
    }
}

#[cfg(test)]
#[path = "terrain_tests.rs"]
mod tests;
