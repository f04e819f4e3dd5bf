//! Seeded moving-obstacle scenarios: a map and a plan, and one sphere that
//! crosses the plan's flown reference at a chosen speed, on a collision
//! course (what `bench replan` flies and `maps generate --moving` writes).
//!
//! The crossing time is drawn on the two flown legs, away from the climb,
//! the hold and the release; the direction is drawn perpendicular to the
//! reference's velocity there; the sphere appears [`APPROACH_M`] before the
//! crossing point and keeps its velocity after it. A draw is refused and
//! drawn again when the sphere would sit on the hold or release point while
//! the vehicle must be there (the start point at the climb's end, the hold
//! point during the pick-up, the release point: no plan of the waypoints
//! can avoid that), or come within a metre of the vehicle on the take-off
//! climb (which is not replanned).

use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};
use crate::planning::Map;
use crate::planning::moving::{Motion, MovingObstacle};
use crate::sim::{MissionReference, ReferenceParams};

/// How far before the crossing point the sphere appears (m).
pub const APPROACH_M: f64 = 10.0;
/// The slowest and fastest crossing speeds drawn (m/s).
pub const SPEED_RANGE_M_S: (f64, f64) = (0.25, 2.0);
/// Radii drawn (m).
pub const RADIUS_RANGE_M: (f64, f64) = (0.5, 1.0);
/// Draws tried before a scenario is refused.
pub(super) const MAX_TRIES: usize = 200;

/// Seeds of scenario `index` of a series: one stream each, so a scenario is
/// the same whatever else is drawn.
pub(super) fn rng_for(seed: u64, index: usize) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// A sphere crossing `reference` at `speed_m_s` (drawn when none), from
/// stream (`seed`, `index`). `hold_m` and `release_m` are the mission's points.
pub fn crossing_obstacle(
    reference: &MissionReference,
    params: &ReferenceParams,
    map: &Map,
    seed: u64,
    index: usize,
    speed_m_s: Option<f64>,
) -> Result<MovingObstacle> {
    let mut rng = rng_for(seed, index);
    let speed_m_s = speed_m_s.unwrap_or_else(|| rng.random_range(SPEED_RANGE_M_S.0..=SPEED_RANGE_M_S.1));
    if !(speed_m_s.is_finite() && speed_m_s > 0.0 && speed_m_s <= crate::planning::moving::MAX_SPEED_M_S) {
        return Err(Error::invalid(
            "speed_m_s",
            format!("must be in (0, 50] m/s, got {speed_m_s}"),
        ));
    }
    let windows = flown_windows(reference, params, map)?;
    for _ in 0..MAX_TRIES {
        let radius_m = rng.random_range(RADIUS_RANGE_M.0..=RADIUS_RANGE_M.1);
        let t_cross_s = draw_time(&mut rng, &windows);
        let s = reference.sample(t_cross_s);
        let along = s.vel_world_m_s.normalize_or(DVec3::Z);
        // A direction perpendicular to the velocity, at a drawn angle round it.
        let side = along.any_orthonormal_vector();
        let up = along.cross(side);
        let angle = rng.random_range(0.0..std::f64::consts::TAU);
        let dir = side * angle.cos() + up * angle.sin();
        // Aimed at the path, missing its centre line by at most half its radius.
        let miss = (side * rng.random_range(-1.0..1.0) + up * rng.random_range(-1.0..1.0)) * 0.5 * radius_m;
        let velocity_m_s = dir * speed_m_s;
        let appear_s = t_cross_s - APPROACH_M / speed_m_s;
        let center_m = s.pos_world_m + miss - velocity_m_s * t_cross_s;
        let o = MovingObstacle {
            center_m,
            radius_m,
            motion: Some(Motion::Velocity { velocity_m_s }),
            appear_s: Some(appear_s.max(0.0)),
            vanish_s: None,
        };
        let blocks_points = blocks_mission(&o, reference, params, map);
        if !blocks_points && o.validate("moving_obstacles[0]").is_ok() {
            return Ok(o);
        }
    }
    Err(Error::invalid(
        "scenario",
        format!("no crossing found in {MAX_TRIES} draws (scenario {index})"),
    ))
}

/// The times on the two flown legs an encounter may be drawn at: away from
/// the climb, the hold and the release.
pub(super) fn flown_windows(
    reference: &MissionReference,
    params: &ReferenceParams,
    map: &Map,
) -> Result<[(f64, f64); 2]> {
    let (hold_s, release_s) = (reference.hold_time_s(), reference.release_time_s());
    let climb_s = map.mission.start_m.distance(map.takeoff_m()) / params.cruise_speed_m_s;
    let hold_end_s = hold_s + params.hold_pause_s;
    let windows = [(climb_s + 3.0, hold_s - 4.0), (hold_end_s + 4.0, release_s - 3.0)];
    if windows.iter().map(|(a, b)| (b - a).max(0.0)).sum::<f64>() <= 0.0 {
        return Err(Error::invalid("reference", "no flown leg long enough to cross"));
    }
    Ok(windows)
}

/// A time drawn uniformly over `windows`.
pub(super) fn draw_time(rng: &mut ChaCha8Rng, windows: &[(f64, f64); 2]) -> f64 {
    let total: f64 = windows.iter().map(|(a, b)| (b - a).max(0.0)).sum();
    let mut u = rng.random_range(0.0..total);
    for &(a, b) in windows {
        let len = (b - a).max(0.0);
        if u <= len {
            return a + u;
        }
        u -= len;
    }
    windows[0].0
}

/// Whether `o` would sit within a metre of where the vehicle must be when
/// it must be there (the start point at the climb's end, the hold point
/// during the pick-up, the release point), or come within a metre of the
/// take-off climb (which is not replanned): no plan could avoid it.
pub(super) fn blocks_mission(
    o: &MovingObstacle,
    reference: &MissionReference,
    params: &ReferenceParams,
    map: &Map,
) -> bool {
    let m = &map.mission;
    let (hold_s, release_s) = (reference.hold_time_s(), reference.release_time_s());
    let climb_s = m.start_m.distance(map.takeoff_m()) / params.cruise_speed_m_s;
    let hold_end_s = hold_s + params.hold_pause_s;
    let keep_off = o.radius_m + 1.0;
    let near = |p: DVec3, from: f64, to: f64| {
        let mut t = from.max(o.appear_s());
        while t <= to {
            if o.present(t) && o.center_at(t).distance(p) < keep_off {
                return true;
            }
            t += 0.1;
        }
        false
    };
    let mut on_climb = false;
    let mut t = o.appear_s().max(0.0);
    while t <= climb_s + 1.0 {
        on_climb |= o.present(t) && o.center_at(t).distance(reference.sample(t).pos_world_m) < keep_off;
        t += 0.1;
    }
    on_climb
        || near(m.start_m, climb_s - 3.0, climb_s + 4.0)
        || near(m.hold_m, hold_s - 3.0, hold_end_s + 3.0)
        || near(m.release_m, release_s - 3.0, release_s + params.release_pause_s)
}

/// `map` with a crossing sphere added to its moving obstacles, named for its
/// index and speed.
pub fn crossing_scenario(
    map: &Map,
    waypoints_m: &[DVec3; 9],
    params: &ReferenceParams,
    seed: u64,
    index: usize,
    speed_m_s: Option<f64>,
) -> Result<Map> {
    let reference = MissionReference::new(map.takeoff_m(), waypoints_m, params)?;
    let o = crossing_obstacle(&reference, params, map, seed, index, speed_m_s)?;
    let mut out = map.clone();
    let speed = match &o.motion {
        Some(Motion::Velocity { velocity_m_s }) => velocity_m_s.length(),
        _ => 0.0,
    };
    out.name = format!("{}, crossing {:02} at {speed:.2} m/s", map.name, index + 1);
    out.moving_obstacles.push(o);
    out.paper.clear();
    Ok(out)
}

/// Map 1, its stored hybrid waypoints, the default speed profile and its
/// reference: what the scenario tests draw against.
#[cfg(test)]
pub(super) fn map1_hybrid() -> (Map, [DVec3; 9], ReferenceParams, MissionReference) {
    let map = Map::builtin(1, 0.377).unwrap();
    let wps: [DVec3; 9] = map
        .paper_result("hho-gwo")
        .unwrap()
        .waypoints_m
        .clone()
        .try_into()
        .unwrap();
    let p = ReferenceParams::default();
    let r = MissionReference::new(map.takeoff_m(), &wps, &p).unwrap();
    (map, wps, p, r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_crossing_meets_the_reference_where_and_when_drawn() {
        let (map, _, p, r) = map1_hybrid();
        for index in 0..20 {
            let o = crossing_obstacle(&r, &p, &map, 7, index, None).unwrap();
            // Some time on the reference, the centre is within half a radius of it.
            let mut closest = f64::INFINITY;
            let mut t = o.appear_s();
            while t < r.duration_s() {
                closest = closest.min(o.center_at(t).distance(r.sample(t).pos_world_m));
                t += 0.01;
            }
            assert!(
                closest <= 0.5 * o.radius_m * 2f64.sqrt() + 0.02,
                "scenario {index}: {closest}"
            );
            let again = crossing_obstacle(&r, &p, &map, 7, index, None).unwrap();
            assert_eq!(o, again, "seeded");
        }
    }
}
