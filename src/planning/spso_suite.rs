//! The Shehadeh–Kůdela suite (arXiv 2501.14503, 2025): SPSO's problem on
//! generated terrains with 15 or 30 threats, a terrain term J5 and finite
//! penalties, as metaevobox 2.0.2's `uav_numpy.py` (`Terrain.func`)
//! computes it. An instance is a map (`maps/suite-sk/`) whose `[benchmark]`
//! table ([`BenchmarkSpec`]) carries what the generator drew beside the
//! terrain and the cylinders: the start and the goal, the height band, the
//! penalty, and the seed and roughness that made it.
//!
//! The map's terrain is laid out as SPSO's (`H(y, x)`: one unit a cell, the
//! first height at (1, 1), `image_top = "south"`), its cylinders are the
//! threats (their tops unused: threats are infinitely tall), and its
//! mission is quadplan's own, for flying the paths found.

use serde::{Deserialize, Serialize};

use super::spso::{Rules, SpsoModel, Threat};
use crate::error::{Error, Result};

/// The suites a map's `[benchmark]` may name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Suite {
    /// Shehadeh and Kůdela's, as metaevobox 2.0.2 computes it.
    ShehadehKudela,
}

/// A map's `[benchmark]`: the instance as the suite's generator drew it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BenchmarkSpec {
    /// The suite: `"shehadeh-kudela"`.
    pub suite: Suite,
    /// The seed of numpy's `RandomState` that drew the terrain and the threats.
    pub seed: u64,
    /// The generator's roughness `r` and roughness variation `rr`.
    pub roughness: [f64; 2],
    /// The start: x, y (grid units) and z above the ground (m).
    pub start: [f64; 3],
    /// The goal, as the start.
    pub goal: [f64; 3],
    /// The band above the ground each node is clipped into (m): zmin, zmax.
    pub z_band_m: [f64; 2],
    /// J_pen: the cost of a collision with a threat, and J5's when the path
    /// does not clear the terrain (1e4 in the suite).
    pub penalty: f64,
}

impl BenchmarkSpec {
    /// Refuses, by field, what the cost could not use.
    pub fn validate(&self) -> Result<()> {
        let finite = |field: &str, v: &[f64]| {
            if v.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(Error::invalid(field, "needs finite numbers"))
            }
        };
        finite("benchmark.roughness", &self.roughness)?;
        finite("benchmark.start", &self.start)?;
        finite("benchmark.goal", &self.goal)?;
        finite("benchmark.z_band_m", &self.z_band_m)?;
        let d: f64 = (0..3).map(|k| (self.goal[k] - self.start[k]).powi(2)).sum();
        if d == 0.0 {
            return Err(Error::invalid(
                "benchmark.goal",
                "lies on the start: the step length's range, 2 |SE| / 10, would be empty",
            ));
        }
        if self.z_band_m[0] >= self.z_band_m[1] {
            return Err(Error::invalid(
                "benchmark.z_band_m",
                format!("zmin {} must lie below zmax {}", self.z_band_m[0], self.z_band_m[1]),
            ));
        }
        if !(self.penalty.is_finite() && self.penalty > 0.0) {
            return Err(Error::invalid(
                "benchmark.penalty",
                format!("needs a finite positive penalty, got {}", self.penalty),
            ));
        }
        Ok(())
    }
}

/// The suite's model of `map`: its terrain as `H` in double precision, its
/// cylinders as the threats, the spec's start, goal, band and penalty.
pub(super) fn model(map: &super::Map, spec: &BenchmarkSpec) -> Result<SpsoModel> {
    spec.validate()?;
    SpsoModel::check_layout(map)?;
    let t = map.ground.as_ref().expect("checked by check_layout");
    let (columns, rows) = t.size();
    for (field, p) in [("benchmark.start", spec.start), ("benchmark.goal", spec.goal)] {
        if !(p[0] >= 1.0 && p[1] >= 1.0 && p[0] <= columns as f64 && p[1] <= rows as f64) {
            return Err(Error::invalid(
                field,
                format!(
                    "({}, {}) lies outside the grid, 1..={columns} by 1..={rows}",
                    p[0], p[1]
                ),
            ));
        }
    }
    let others = [
        ("obstacles", map.obstacles.len()),
        ("boxes", map.boxes.len()),
        ("no_fly", map.no_fly.len()),
        ("moving_obstacles", map.moving_obstacles.len()),
    ];
    if let Some((field, _)) = others.iter().find(|(_, n)| *n > 0) {
        return Err(Error::invalid(
            *field,
            "a Shehadeh–Kůdela instance's threats are its cylinders; it has no other shapes",
        ));
    }
    Ok(SpsoModel {
        heights: (0..rows)
            .flat_map(|j| (0..columns).map(move |i| t.grid_height_m(i, j)))
            .collect(),
        size: (columns, rows),
        rules: Rules::MetaEvoBox { penalty: spec.penalty },
        start: spec.start,
        end: spec.goal,
        z_band: (spec.z_band_m[0], spec.z_band_m[1]),
        threats: map
            .cylinders
            .iter()
            .map(|c| Threat {
                x: c.center_xy_m.x,
                y: c.center_xy_m.y,
                radius: c.radius_m,
            })
            .collect(),
    })
}
