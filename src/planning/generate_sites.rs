//! Seeded benchmark sites for `maps generate --terrain`: a terrain of
//! seeded hills (an inline grid of 1 m cells) under the 20 m box, and
//! vertical cylinders (masts, trees) standing on it, with mission points
//! feasible by construction: every cylinder keeps the start, the hold, the
//! release and the take-off (so the vertical climb) outside its radius
//! grown by the UAV radius and [`KEEP_OUT_M`], horizontally; cylinders do
//! not overlap; the hold stands on the terrain, the start and the release
//! above it.

use glam::{DVec2, DVec3};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::generate::{BOX_M, KEEP_OUT_M, cannot_fit};
use super::map::{Bounds, Map, MissionPoints};
use super::map_notes::Difficulty;
use crate::error::Result;
use crate::world::{Cylinder, TerrainSpec};

/// Hills of a generated site.
const HILLS: usize = 3;
/// Placement attempts per cylinder before the request is declared impossible.
const TRIES_PER_CYLINDER: usize = 2000;
/// Grid heights a side: 1 m cells over the bounds' x and y (-2 .. BOX_M + 2).
const GRID_SIDE: usize = BOX_M as usize + 5;

/// The highest hill of each difficulty (m).
fn hill_height_m(d: Difficulty) -> f64 {
    match d {
        Difficulty::Easy => 2.0,
        Difficulty::Medium => 4.0,
        Difficulty::Hard => 6.0,
    }
}

fn mm_up(v: f64) -> f64 {
    (v * 1000.0).ceil() / 1000.0
}

/// Draws the terrain, cylinders and mission points of one site (no planning).
pub(super) fn draw_site(
    rng: &mut ChaCha8Rng,
    cylinders: usize,
    difficulty: Difficulty,
    (r_lo, r_hi): (f64, f64),
    on_line_share: f64,
    uav_radius_m: f64,
) -> Result<Map> {
    let hills: Vec<(DVec2, f64, f64)> = (0..HILLS)
        .map(|_| {
            let c = DVec2::new(rng.random_range(2.0..BOX_M - 2.0), rng.random_range(2.0..BOX_M - 2.0));
            (
                c,
                rng.random_range(0.3..1.0) * hill_height_m(difficulty),
                rng.random_range(2.5..5.0),
            )
        })
        .collect();
    let origin = DVec2::splat(-2.0);
    let rows: Vec<Vec<f64>> = (0..GRID_SIDE)
        .map(|j| {
            (0..GRID_SIDE)
                .map(|i| {
                    let p = origin + DVec2::new(i as f64, j as f64);
                    let h: f64 = hills
                        .iter()
                        .map(|(c, height, sigma)| height * (-p.distance_squared(*c) / (2.0 * sigma * sigma)).exp())
                        .sum();
                    (h * 1000.0).round() / 1000.0
                })
                .collect()
        })
        .collect();
    let spec = TerrainSpec::inline(1.0, origin, rows);
    let ground = spec.load(std::path::Path::new("."))?;
    let mut xy = |lo: f64, hi: f64| {
        DVec2::new(
            (rng.random_range(lo..hi) * 1000.0_f64).round() / 1000.0,
            (rng.random_range(lo..hi) * 1000.0_f64).round() / 1000.0,
        )
    };
    let (s, h, r) = (xy(0.0, 3.0), xy(8.0, 12.0), xy(15.0, 18.0));
    let above = |p: DVec2, lift: f64| p.extend(mm_up(ground.height_m(p) + lift));
    let mission = MissionPoints {
        start_m: above(s, rng.random_range(8.0..14.0)),
        hold_m: above(h, 0.0),
        release_m: above(r, rng.random_range(6.0..12.0)),
    };
    let keep_out = uav_radius_m + KEEP_OUT_M;
    let keep: [DVec2; 3] = [s, h, r];
    let on_line = (cylinders as f64 * on_line_share).round() as usize;
    let mut placed: Vec<Cylinder> = Vec::with_capacity(cylinders);
    for k in 0..cylinders {
        let mut tries = 0;
        let cylinder = loop {
            tries += 1;
            if tries > TRIES_PER_CYLINDER {
                let what = format!("{cylinders} {} cylinders", difficulty.name());
                return Err(cannot_fit(&what, (r_lo, r_hi), k, TRIES_PER_CYLINDER));
            }
            let radius_m = (rng.random_range(r_lo..r_hi) * 100.0).round() / 100.0;
            let center = if k < on_line && tries <= TRIES_PER_CYLINDER / 4 {
                let (a, b) = if rng.random::<bool>() { (s, h) } else { (h, r) };
                let jitter = DVec2::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5)) * radius_m;
                a.lerp(b, rng.random_range(0.15..0.85)) + jitter
            } else {
                DVec2::new(
                    rng.random_range(radius_m..BOX_M - radius_m),
                    rng.random_range(radius_m..BOX_M - radius_m),
                )
            };
            let center_xy_m = (center * 1000.0).round() / 1000.0;
            let clear = keep.iter().all(|p| p.distance(center_xy_m) >= radius_m + keep_out)
                && placed
                    .iter()
                    .all(|c| c.center_xy_m.distance(center_xy_m) >= c.radius_m + radius_m);
            if clear {
                // A third have no top (as SPSO's threats); the others stand 8-20 m above the ground there.
                let top_m = (rng.random_range(0.0..1.0) >= 1.0 / 3.0)
                    .then(|| mm_up(ground.height_m(center_xy_m) + rng.random_range(8.0..20.0)));
                break Cylinder {
                    center_xy_m,
                    radius_m,
                    bottom_m: None,
                    top_m,
                };
            }
        };
        placed.push(cylinder);
    }
    Ok(Map {
        name: String::new(),
        mission,
        bounds: Bounds {
            min_m: DVec3::new(-2.0, -2.0, 0.0),
            max_m: DVec3::new(BOX_M + 2.0, BOX_M + 2.0, BOX_M + 2.0 + hill_height_m(difficulty)),
        },
        obstacles: Vec::new(),
        cylinders: placed,
        boxes: Vec::new(),
        no_fly: Vec::new(),
        terrain: Some(spec),
        ground: Some(std::sync::Arc::new(ground)),
        paper: Vec::new(),
        best_known: None,
        wind: None,
        generated: None,
        geo: None,
        benchmark: None,
        moving_obstacles: Vec::new(),
    })
}
