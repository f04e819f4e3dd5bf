//! SPSO's UAV benchmark (Phung and Ha, *Applied Soft Computing* 107:107376,
//! 2021) as its authors' MATLAB code computes it: the scenario of
//! `CreateModel.m`, the decoding of `SphericalToCart.m` and the cost of
//! `MyCost.m` (with `DistP2S.m`), reproduced operation by operation. It is
//! an objective of its own, beside the paper's J; neither changes the other.
//!
//! The decision vector is the reference's own, interleaved per node:
//! `[r1, psi1, phi1, ..., r10, psi10, phi10]`. Each node steps from the one
//! before by r along inclination psi and azimuth phi (x by
//! `r cos psi sin phi`, y by `r cos psi cos phi`, z by `r sin psi`), and is
//! clipped into the box and the height band in turn, each coordinate as it
//! is made.
//!
//! The cost is `5 J1 + J2 + 10 J3 + J4`: the path's length over the
//! ground's heights at the nodes, the threats' danger zones, the height
//! band, and the turning and climbing angles beyond 45 degrees. What the
//! reference does, this does too:
//! - heights are `H(round(y), round(x))`, 1-based, MATLAB's `round`
//!   (halves away from zero), and in single precision: a node's height
//!   above sea level is `single(z) + H` rounded to single, then widened;
//! - a segment through a threat, or a node below the ground, costs +inf;
//! - threats are infinitely tall (only the x, y projection is tested);
//! - the terrain is checked only at the nodes;
//! - the azimuth range is centred on `atan2(dy, dx)` measured from x, while
//!   the decoding measures phi from y: the range is centred 8.8 degrees off
//!   the start-goal line on Christmas Island;
//! - the smoothness term projects each segment on the ground, reaching back
//!   (and forward) past segments that project to a point.
//!
//! The same model computes the Shehadeh–Kůdela variant (arXiv 2501.14503,
//! 2025) as metaevobox 2.0.2's `uav_numpy.py` does ([`Rules::MetaEvoBox`],
//! on a suite instance's map: [`super::spso_suite`]): numpy's rounding
//! (halves to even) and double-precision heights, a finite penalty where
//! MATLAB gives +inf, and a terrain term J5, the penalty unless 12 points
//! along each segment clear the ground (`spso_terms::path_clear`).

use super::spso_terms::{dist_point_segment, norm3, path_clear, smoothness};
use crate::error::{Error, Result};
use crate::optim::{Objective, SearchSpace};

/// Path nodes between the start and the goal.
pub const NODES: usize = 10;
/// Decision variables: r, psi and phi for each node.
pub const DIMENSION: usize = 3 * NODES;

/// `MyCost.m`'s weights of J1..J4.
const WEIGHTS: [f64; 4] = [5.0, 1.0, 10.0, 1.0];
/// The drone's size and the danger distance beyond a threat (m).
const DRONE_SIZE: f64 = 1.0;
const DANGER_DIST: f64 = 10.0 * DRONE_SIZE;
/// The half range of psi and of phi about its centre (rad).
const ANGLE_RANGE: f64 = std::f64::consts::FRAC_PI_4;

/// A threat: a cylinder of `radius` about (`x`, `y`); its z is unused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Threat {
    /// Centre (grid units).
    pub x: f64,
    /// Centre (grid units).
    pub y: f64,
    /// Radius (grid units).
    pub radius: f64,
}

/// Whose arithmetic the cost follows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rules {
    /// SPSO's MATLAB code: MATLAB's `round`, single-precision heights, +inf
    /// through a threat or below the ground, no terrain term.
    Matlab,
    /// metaevobox 2.0.2's numpy port (the Shehadeh–Kůdela suite): numpy's
    /// rounding, double heights, `penalty` (J_pen) where MATLAB gives +inf,
    /// and J5 = `penalty` unless the path clears the terrain.
    MetaEvoBox {
        /// J_pen (1e4 in the suite).
        penalty: f64,
    },
}

/// The scenario: the ground's heights and `CreateModel.m`'s fields.
#[derive(Clone, Debug)]
pub struct SpsoModel {
    /// `H(y, x)`, row y (from 1, the image's top row) by column x (from 1);
    /// under [`Rules::Matlab`] single-precision values, negatives set to 0.
    pub(super) heights: Vec<f64>,
    /// Columns (x) and rows (y) of `H`.
    pub(super) size: (usize, usize),
    /// Whose arithmetic the cost follows.
    pub rules: Rules,
    /// Start and goal: x, y, and z above the ground.
    pub start: [f64; 3],
    /// The goal.
    pub end: [f64; 3],
    /// The box: x in 1..=columns, y in 1..=rows, z in this band above the ground.
    pub z_band: (f64, f64),
    /// The threats of `CreateModel.m`.
    pub threats: Vec<Threat>,
}

/// One path: the nodes x, y, z (z above the ground) after decoding.
pub type Nodes = [[f64; 3]; NODES];

impl SpsoModel {
    /// `CreateModel.m`'s scenario on the DEM given as its samples, row by
    /// row from the image's top (`columns` x `rows` of them).
    pub fn christmas_island(columns: usize, rows: usize, samples: &[f32]) -> Result<Self> {
        if columns < 801 || rows < 801 || samples.len() != columns * rows {
            return Err(Error::invalid(
                "terrain",
                format!(
                    "SPSO's scenario needs its DEM (1045 x 879); got {columns} x {rows} and {} samples",
                    samples.len()
                ),
            ));
        }
        let threat = |x: f64, y: f64, radius: f64| Threat { x, y, radius };
        Ok(Self {
            heights: samples
                .iter()
                .map(|&h| f64::from(if h < 0.0 { 0.0 } else { h }))
                .collect(),
            size: (columns, rows),
            rules: Rules::Matlab,
            start: [200.0, 100.0, 150.0],
            end: [800.0, 800.0, 150.0],
            z_band: (100.0, 200.0),
            threats: vec![
                threat(400.0, 500.0, 80.0),
                threat(600.0, 200.0, 70.0),
                threat(500.0, 350.0, 80.0),
                threat(350.0, 200.0, 70.0),
                threat(700.0, 550.0, 70.0),
                threat(650.0, 750.0, 80.0),
            ],
        })
    }

    /// `CreateModel.m`'s scenario on its GeoTIFF (`ChrismasTerrain.tif`'s bytes).
    pub fn christmas_island_tiff(bytes: &[u8]) -> Result<Self> {
        let (columns, rows, samples) = crate::world::read_geotiff("ChrismasTerrain.tif", bytes)?;
        let singles: Vec<f32> = samples.iter().map(|&h| h as f32).collect();
        if singles.iter().zip(&samples).any(|(&s, &d)| f64::from(s) != d) {
            return Err(Error::invalid(
                "terrain",
                "SPSO's DEM is float32: a sample does not fit",
            ));
        }
        Self::christmas_island(columns, rows, &singles)
    }

    /// `CreateModel.m`'s scenario on a map's terrain laid out as SPSO reads
    /// its DEM (`maps/sites/spso-christmas-island.toml`): one unit a cell,
    /// the first grid point at (1, 1), so grid point (i, j) is `H(j + 1, i + 1)`.
    /// A map with a `[benchmark]` table is a Shehadeh–Kůdela instance
    /// ([`super::spso_suite`]).
    pub fn from_map(map: &super::Map) -> Result<Self> {
        if let Some(spec) = &map.benchmark {
            return super::spso_suite::model(map, spec);
        }
        Self::check_layout(map)?;
        let t = map.ground.as_ref().expect("checked by check_layout");
        let (columns, rows) = t.size();
        let heights: Vec<f32> = (0..rows)
            .flat_map(|j| (0..columns).map(move |i| (i, j)))
            .map(|(i, j)| t.grid_height_m(i, j) as f32)
            .collect();
        Self::christmas_island(columns, rows, &heights)
    }

    /// Refuses, by field, a map whose terrain is not laid out as `H(y, x)`.
    pub(super) fn check_layout(map: &super::Map) -> Result<()> {
        let t = map.ground.as_ref().ok_or_else(|| {
            Error::invalid(
                "terrain",
                "the SPSO objective needs SPSO's terrain (maps/sites/spso-christmas-island.toml)",
            )
        })?;
        // An image's rows must run along +y from its top, as H's do, and its
        // heights be the file's own (an inline grid's rows always run so).
        if let Some(spec) = &map.terrain {
            let flipped = spec.heights_m.is_none() && spec.image_top != Some(crate::world::ImageTop::South);
            let scaled =
                spec.height_scale_m.is_some_and(|s| s != 1.0) || spec.height_offset_m.is_some_and(|o| o != 0.0);
            if flipped || scaled {
                return Err(Error::invalid(
                    "terrain.image_top",
                    "the SPSO objective reads the DEM as MATLAB's H(y, x): image_top = \"south\", no height scale or offset",
                ));
            }
        }
        let (origin, _) = t.footprint_m();
        if t.cell_m() != 1.0 || origin != glam::DVec2::ONE {
            return Err(Error::invalid(
                "terrain",
                format!(
                    "the SPSO objective reads the grid as MATLAB's H(y, x): cell_m = 1 and origin_xy_m = [1, 1], not {} and {origin}",
                    t.cell_m()
                ),
            ));
        }
        Ok(())
    }

    /// `H(round(y), round(x))` (numpy: `H[round(y) - 1, round(x) - 1]`):
    /// `None` outside the grid (MATLAB would stop with an index error; the
    /// cost is then +inf).
    fn height(&self, x: f64, y: f64) -> Option<f64> {
        let (c, r) = match self.rules {
            Rules::Matlab => (x.round(), y.round()),
            Rules::MetaEvoBox { .. } => (x.round_ties_even(), y.round_ties_even()),
        };
        let (columns, rows) = self.size;
        if !(c >= 1.0 && r >= 1.0 && c <= columns as f64 && r <= rows as f64) {
            return None;
        }
        Some(self.heights[(r as usize - 1) * columns + (c as usize - 1)])
    }

    /// The objective's name and formula: `("spso", "SPSO's objective (5 J1
    /// + J2 + 10 J3 + J4)")`, or the Shehadeh–Kůdela suite's.
    pub fn objective_name(&self) -> (&'static str, &'static str) {
        match self.rules {
            Rules::Matlab => ("spso", "SPSO's objective (5 J1 + J2 + 10 J3 + J4)"),
            Rules::MetaEvoBox { .. } => (
                "shehadeh-kudela",
                "Shehadeh-Kudela's objective (5 J1 + J2 + 10 J3 + J4 + J5)",
            ),
        }
    }

    /// The reference's bounds, interleaved: r in [0, 2 |SE| / n], psi
    /// within ±pi/4, phi within phi0 ± pi/4 where phi0 = atan2(dy, dx).
    pub fn search_space(&self) -> SearchSpace {
        let d = [0, 1, 2].map(|k| self.end[k] - self.start[k]);
        let r_max = 2.0 * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() / NODES as f64;
        let phi0 = d[1].atan2(d[0]);
        let lo = [0.0, -ANGLE_RANGE, phi0 - ANGLE_RANGE];
        let hi = [r_max, ANGLE_RANGE, phi0 + ANGLE_RANGE];
        SearchSpace::new(
            (0..NODES).flat_map(|_| lo).collect(),
            (0..NODES).flat_map(|_| hi).collect(),
        )
        .expect("finite bounds, lower below upper")
    }

    /// `SphericalToCart.m`: each node from the one before, each coordinate
    /// clipped into its range as it is made.
    pub fn decode(&self, v: &[f64]) -> Nodes {
        let (columns, rows) = self.size;
        let ranges = [(1.0, columns as f64), (1.0, rows as f64), self.z_band];
        let clip = |k: usize, value: f64| {
            let (lo, hi) = ranges[k];
            // The reference's two ifs: above the top, then below the bottom (NaN passes).
            let value = if value > hi { hi } else { value };
            if value < lo { lo } else { value }
        };
        let mut nodes = [[0.0; 3]; NODES];
        let mut at = self.start;
        for (i, node) in nodes.iter_mut().enumerate() {
            let (r, psi, phi) = (v[3 * i], v[3 * i + 1], v[3 * i + 2]);
            at[0] = clip(0, at[0] + r * psi.cos() * phi.sin());
            at[1] = clip(1, at[1] + r * psi.cos() * phi.cos());
            at[2] = clip(2, at[2] + r * psi.sin());
            *node = at;
        }
        nodes
    }

    /// `MyCost.m` on decoded nodes: `5 J1 + J2 + 10 J3 + J4`, +inf where
    /// the reference gives it; the port adds `+ J5`.
    pub fn cost(&self, nodes: &Nodes) -> f64 {
        self.terms(nodes).map_or(f64::INFINITY, |j| {
            let spso = WEIGHTS[0] * j[0] + WEIGHTS[1] * j[1] + WEIGHTS[2] * j[2] + WEIGHTS[3] * j[3];
            match self.rules {
                Rules::Matlab => spso,
                Rules::MetaEvoBox { .. } => spso + j[4],
            }
        })
    }

    /// The whole path, start, nodes and goal, with each point's height above
    /// sea level as `MyCost.m` takes it: `single(z) + H(round(y),
    /// round(x))`, in single precision, widened (the port: `z + H`, double);
    /// `None` where a height falls outside the grid.
    pub fn path_above_sea(&self, nodes: &Nodes) -> Option<Vec<[f64; 3]>> {
        std::iter::once(self.start)
            .chain(nodes.iter().copied())
            .chain(std::iter::once(self.end))
            .map(|p| {
                self.height(p[0], p[1]).map(|h| match self.rules {
                    Rules::Matlab => [p[0], p[1], f64::from(p[2] as f32 + h as f32)],
                    Rules::MetaEvoBox { .. } => [p[0], p[1], p[2] + h],
                })
            })
            .collect()
    }

    /// No term at the penalty (or +inf): the path misses every threat by
    /// the drone's size, its nodes stand above the ground, and (under the
    /// port's rules) it clears the terrain.
    pub fn feasible(&self, nodes: &Nodes) -> bool {
        let worst = match self.rules {
            Rules::Matlab => f64::INFINITY,
            Rules::MetaEvoBox { penalty } => penalty,
        };
        self.terms(nodes)
            .is_some_and(|j| j[1] < worst && j[2] < worst && j[4] == 0.0)
    }

    /// J1..J4 of `MyCost.m` and the port's J5 (0 under [`Rules::Matlab`]);
    /// `None` where a height falls outside the grid.
    pub fn terms(&self, nodes: &Nodes) -> Option<[f64; 5]> {
        let worst = match self.rules {
            Rules::Matlab => f64::INFINITY,
            Rules::MetaEvoBox { penalty } => penalty,
        };
        let path: Vec<[f64; 3]> = std::iter::once(self.start)
            .chain(nodes.iter().copied())
            .chain(std::iter::once(self.end))
            .collect();
        let z_abs: Vec<f64> = self.path_above_sea(nodes)?.iter().map(|p| p[2]).collect();
        let n = path.len();
        let j1: f64 = (0..n - 1)
            .map(|i| {
                norm3([
                    path[i + 1][0] - path[i][0],
                    path[i + 1][1] - path[i][1],
                    z_abs[i + 1] - z_abs[i],
                ])
            })
            .sum();
        let mut j2 = 0.0;
        for t in &self.threats {
            for i in 0..n - 1 {
                let numpy = matches!(self.rules, Rules::MetaEvoBox { .. });
                let dist = dist_point_segment(
                    [t.x, t.y],
                    [path[i][0], path[i][1]],
                    [path[i + 1][0], path[i + 1][1]],
                    numpy,
                );
                j2 += if dist > t.radius + DRONE_SIZE + DANGER_DIST {
                    0.0
                } else if dist < t.radius + DRONE_SIZE {
                    worst
                } else {
                    (t.radius + DRONE_SIZE + DANGER_DIST) - dist
                };
            }
        }
        let (zmin, zmax) = self.z_band;
        let j3: f64 = nodes
            .iter()
            .map(|p| {
                if p[2] < 0.0 {
                    worst
                } else {
                    (p[2] - (zmax + zmin) / 2.0).abs()
                }
            })
            .sum();
        let j5 = match self.rules {
            Rules::Matlab => 0.0,
            Rules::MetaEvoBox { penalty } => {
                if path_clear(&self.heights, self.size.0, &path, &z_abs) {
                    0.0
                } else {
                    penalty
                }
            }
        };
        Some([j1, j2, j3, smoothness(&path, &z_abs), j5])
    }
}

/// The SPSO cost of a decision vector: decode, then cost. A vector of the
/// wrong length costs +inf.
impl Objective for SpsoModel {
    fn evaluate(&self, x: &[f64]) -> f64 {
        if x.len() != DIMENSION {
            return f64::INFINITY;
        }
        self.cost(&self.decode(x))
    }
}
