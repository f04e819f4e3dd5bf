//! Seeded benchmark maps beyond the paper's three: spheres of seeded centres
//! and radii in a 20 m box, and mission points that are feasible by
//! construction. Every obstacle keeps the start, hold and release points, the
//! take-off point and the vertical climb to the start outside its radius
//! grown by the UAV radius and [`KEEP_OUT_M`]; obstacles do not overlap each
//! other, so a box holds only so many, and asking for more is an error.
//!
//! The difficulty is chosen by name (radii, and the share of obstacles put on
//! the straight start-hold-release line) and then **measured** and written
//! into the map: the share of that straight line blocked by the inflated
//! obstacles, and the detour of the best path found (the best of
//! [`BEST_OF`] runs of the recommended planner, also stored as the map's
//! `[best_known]`) over the straight line, its lower bound.

use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::map::{Bounds, Map, MissionPoints, Obstacle};
pub use super::map_notes::Difficulty;
use super::map_notes::{BestKnown, Generated};
use super::objective::{ObjectiveWeights, PlanningProblem};
use super::planner::plan;
use crate::error::{Error, Result};
use crate::model::VehicleParams;
use crate::optim::{Algorithm, OptimizerConfig};

/// Side of the generated box (m).
pub const BOX_M: f64 = 20.0;
/// Clearance beyond the UAV radius kept around mission points and the climb (m):
/// the planner's 0.2 m safety margin plus 0.1 m.
pub const KEEP_OUT_M: f64 = 0.3;
/// Runs of the recommended planner behind each map's best path.
pub const BEST_OF: u64 = 4;
/// Most obstacles a generated map may ask for.
pub const MAX_GENERATED_OBSTACLES: usize = 64;
/// Placement attempts per obstacle before the request is declared impossible.
const TRIES_PER_OBSTACLE: usize = 2000;
/// Maps drawn (with the next sub-seed) when a draw has no collision-free path.
const REDRAWS: u64 = 20;

/// The generator's settings of each difficulty.
trait Settings {
    fn radii_m(self) -> (f64, f64);
    fn on_line_share(self) -> f64;
    fn code(self) -> u64;
}

impl Settings for Difficulty {
    fn radii_m(self) -> (f64, f64) {
        match self {
            Difficulty::Easy => (1.0, 1.8),
            Difficulty::Medium => (1.5, 2.5),
            Difficulty::Hard => (2.0, 3.0),
        }
    }

    fn on_line_share(self) -> f64 {
        match self {
            Difficulty::Easy => 0.2,
            Difficulty::Medium => 0.5,
            Difficulty::Hard => 0.8,
        }
    }

    fn code(self) -> u64 {
        match self {
            Difficulty::Easy => 1,
            Difficulty::Medium => 2,
            Difficulty::Hard => 3,
        }
    }
}

fn round_mm(v: DVec3) -> DVec3 {
    (v * 1000.0).round() / 1000.0
}

/// Distance from `p` to the segment `a`-`b`.
fn segment_distance(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 {
        ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + ab * t)
}

/// The share of the straight start-hold-release line inside an obstacle
/// grown by `inflate_m` (a sphere, a cylinder, a box, a no-fly zone, or the
/// terrain away from the hold), sampled every 5 cm.
pub fn blocked_fraction(map: &Map, inflate_m: f64) -> f64 {
    let m = &map.mission;
    let solids = map.shaped_solids();
    let (mut inside, mut total) = (0usize, 0usize);
    for (a, b) in [(m.start_m, m.hold_m), (m.hold_m, m.release_m)] {
        let n = ((a.distance(b) / 0.05).ceil() as usize).max(1);
        for k in 0..n {
            let p = a.lerp(b, (k as f64 + 0.5) / n as f64);
            total += 1;
            inside += usize::from(
                map.obstacles
                    .iter()
                    .any(|o| p.distance(o.center_m) < o.radius_m + inflate_m)
                    || shaped_blocked(map, &solids, p, inflate_m),
            );
        }
    }
    inside as f64 / total.max(1) as f64
}

/// Whether `p` is within `inflate_m` of a cylinder, box or no-fly zone, or
/// of the terrain away from the hold (where the line lands on it).
fn shaped_blocked(map: &Map, solids: &[crate::world::Solid], p: DVec3, inflate_m: f64) -> bool {
    let landing = p.truncate().distance(map.mission.hold_m.truncate()) < inflate_m;
    solids.iter().any(|s| s.signed_distance_to_point_m(p) < inflate_m)
        || map
            .ground
            .as_ref()
            .is_some_and(|t| !landing && t.height_above_m(p) < inflate_m)
}

/// The error of a draw that cannot place its next shape: `what` (e.g. "8
/// hard obstacles") of radii `r_lo`-`r_hi`, `placed` of them after `tries`.
pub(super) fn cannot_fit(what: &str, (r_lo, r_hi): (f64, f64), placed: usize, tries: usize) -> Error {
    Error::invalid(
        "obstacles",
        format!(
            "cannot fit {what} (radius {r_lo}-{r_hi} m) in the {BOX_M} m box clear of the mission: only {placed} \
             placed after {tries} tries for the next; ask for fewer"
        ),
    )
}

/// Draws the obstacles and mission points of one map (no planning).
fn draw_map(rng: &mut ChaCha8Rng, obstacles: usize, difficulty: Difficulty, uav_radius_m: f64) -> Result<Map> {
    let mut point = |lo: [f64; 3], hi: [f64; 3]| {
        round_mm(DVec3::new(
            rng.random_range(lo[0]..hi[0]),
            rng.random_range(lo[1]..hi[1]),
            rng.random_range(lo[2]..hi[2]),
        ))
    };
    let start = point([0.0, 0.0, 8.0], [3.0, 3.0, 16.0]);
    let hold = point([8.0, 8.0, 0.0], [12.0, 12.0, 6.0]);
    let release = point([15.0, 15.0, 8.0], [18.0, 18.0, 16.0]);
    let mission = MissionPoints {
        start_m: start,
        hold_m: hold,
        release_m: release,
    };
    let takeoff = mission.takeoff_m();
    let keep_out = uav_radius_m + KEEP_OUT_M;
    let (r_lo, r_hi) = difficulty.radii_m();
    let on_line = (obstacles as f64 * difficulty.on_line_share()).round() as usize;
    let mut placed: Vec<Obstacle> = Vec::with_capacity(obstacles);
    for k in 0..obstacles {
        let mut tries = 0;
        loop {
            tries += 1;
            if tries > TRIES_PER_OBSTACLE {
                let what = format!("{obstacles} {} obstacles", difficulty.name());
                return Err(cannot_fit(&what, (r_lo, r_hi), k, TRIES_PER_OBSTACLE));
            }
            let radius_m = (rng.random_range(r_lo..r_hi) * 100.0).round() / 100.0;
            // An obstacle meant for the line goes anywhere once the line is full.
            let center = if k < on_line && tries <= TRIES_PER_OBSTACLE / 4 {
                // On the straight line, jittered by up to half a radius.
                let (a, b) = if rng.random::<bool>() {
                    (start, hold)
                } else {
                    (hold, release)
                };
                let t: f64 = rng.random_range(0.15..0.85);
                let jitter = DVec3::new(
                    rng.random_range(-0.5..0.5),
                    rng.random_range(-0.5..0.5),
                    rng.random_range(-0.5..0.5),
                ) * radius_m;
                a.lerp(b, t) + jitter
            } else {
                DVec3::new(
                    rng.random_range(radius_m..BOX_M - radius_m),
                    rng.random_range(radius_m..BOX_M - radius_m),
                    rng.random_range(radius_m..BOX_M - radius_m),
                )
            };
            let center_m = round_mm(center);
            let clear = [start, hold, release]
                .iter()
                .all(|p| p.distance(center_m) >= radius_m + keep_out)
                && segment_distance(center_m, takeoff, start) >= radius_m + keep_out
                && center_m.z - radius_m > 0.0
                && placed
                    .iter()
                    .all(|o| o.center_m.distance(center_m) >= o.radius_m + radius_m);
            if clear {
                placed.push(Obstacle { center_m, radius_m });
                break;
            }
        }
    }
    Ok(Map {
        name: String::new(),
        mission,
        bounds: Bounds {
            min_m: DVec3::new(-2.0, -2.0, 0.0),
            max_m: DVec3::splat(BOX_M + 2.0),
        },
        obstacles: placed,
        cylinders: Vec::new(),
        boxes: Vec::new(),
        no_fly: Vec::new(),
        terrain: None,
        ground: None,
        paper: Vec::new(),
        best_known: None,
        wind: None,
        generated: None,
        geo: None,
        benchmark: None,
        moving_obstacles: Vec::new(),
    })
}

/// Map `index` of the series `seed` / `difficulty` with `obstacles`
/// spheres, with its measured difficulty and its best path found.
pub fn generate(
    seed: u64,
    index: usize,
    obstacles: usize,
    difficulty: Difficulty,
    vehicle: &VehicleParams,
) -> Result<Map> {
    generate_any(seed, index, obstacles, difficulty, vehicle, false)
}

/// Site `index` of the series `seed` / `difficulty`: a terrain of seeded
/// hills with `cylinders` masts standing on it (drawn in
/// `generate_sites.rs`), with its measured difficulty and its best path
/// found.
pub fn generate_terrain(
    seed: u64,
    index: usize,
    cylinders: usize,
    difficulty: Difficulty,
    vehicle: &VehicleParams,
) -> Result<Map> {
    generate_any(seed, index, cylinders, difficulty, vehicle, true)
}

/// Sub-seeds of terrain sites start here, apart from the sphere maps'.
const TERRAIN_SEEDS: u64 = 1 << 40;

fn generate_any(
    seed: u64,
    index: usize,
    obstacles: usize,
    difficulty: Difficulty,
    vehicle: &VehicleParams,
    terrain: bool,
) -> Result<Map> {
    if !(1..=MAX_GENERATED_OBSTACLES).contains(&obstacles) {
        return Err(Error::invalid(
            "obstacles",
            format!("need 1..={MAX_GENERATED_OBSTACLES} obstacles, got {obstacles}"),
        ));
    }
    let uav_radius_m = vehicle.uav_radius_m();
    let weights = ObjectiveWeights::default();
    for draw in 0..REDRAWS {
        let sub_seed = seed
            .wrapping_mul(1_000_003)
            .wrapping_add(difficulty.code() * 1_000_000 + index as u64 * 1000 + draw);
        let mut map = if terrain {
            let mut rng = ChaCha8Rng::seed_from_u64(sub_seed.wrapping_add(TERRAIN_SEEDS));
            // Masts and trees: half the spheres' radii.
            let (r_lo, r_hi) = difficulty.radii_m();
            let (radii, share) = ((0.5 * r_lo, 0.5 * r_hi), difficulty.on_line_share());
            super::generate_sites::draw_site(&mut rng, obstacles, difficulty, radii, share, uav_radius_m)?
        } else {
            let mut rng = ChaCha8Rng::seed_from_u64(sub_seed);
            draw_map(&mut rng, obstacles, difficulty, uav_radius_m)?
        };
        let kind = if terrain { "terrain " } else { "" };
        map.name = format!("Generated {kind}{} {:02} (seed {seed})", difficulty.name(), index + 1);
        map.validate(uav_radius_m)?;
        let problem = PlanningProblem::new(map.clone(), vehicle, 1.0, weights)?;
        let best = (1..=BEST_OF)
            .map(|s| {
                plan(
                    &problem,
                    OptimizerConfig::new(Algorithm::RECOMMENDED).seed(s).parallel(false),
                    None,
                )
            })
            .collect::<Result<Vec<_>>>()?
            .into_iter()
            .filter(|o| o.summary.collision_free)
            .min_by(|a, b| a.summary.length_m.total_cmp(&b.summary.length_m));
        let Some(best) = best else { continue };
        let m = &map.mission;
        let straight = m.start_m.distance(m.hold_m) + m.hold_m.distance(m.release_m);
        let s = &best.summary;
        map.best_known = Some(BestKnown {
            length_m: s.length_m,
            cost: s.terms.cost,
            min_clearance_m: s.min_clearance_m,
            safety_margin_m: weights.safety_margin_m,
            uav_radius_m,
            method: format!(
                "quadplan maps generate: the shortest collision-free plan of {BEST_OF} cma-es runs (seeds 1-{BEST_OF}, \
                 30 agents x 500 iterations)"
            ),
            waypoints_m: s.waypoints_m.to_vec(),
        });
        map.generated = Some(Generated {
            seed,
            index,
            draw,
            difficulty,
            straight_length_m: straight,
            blocked_fraction: blocked_fraction(&map, uav_radius_m + weights.safety_margin_m),
            detour_ratio: s.length_m / straight,
        });
        return Ok(map);
    }
    Err(Error::invalid(
        "difficulty",
        format!(
            "no collision-free path found on {REDRAWS} draws of a {} map with {obstacles} obstacles; ask for fewer",
            difficulty.name()
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocked_fraction_of_a_line_through_one_ball() {
        let mut map = Map::builtin(1, 0.0).unwrap();
        map.mission.start_m = DVec3::new(0.0, 0.0, 10.0);
        map.mission.hold_m = DVec3::new(10.0, 0.0, 10.0);
        map.mission.release_m = DVec3::new(20.0, 0.0, 10.0);
        map.obstacles = vec![Obstacle {
            center_m: DVec3::new(5.0, 0.0, 10.0),
            radius_m: 1.0,
        }];
        // A 2 m chord (grown by 0.5 m: 3 m) of a 20 m line.
        assert!((blocked_fraction(&map, 0.0) - 0.1).abs() < 0.005);
        assert!((blocked_fraction(&map, 0.5) - 0.15).abs() < 0.005);
    }
}
