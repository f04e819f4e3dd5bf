//! Seeded moving-obstacle scenarios of every family `bench replan` flies:
//! not only spheres crossing at constant velocity (what the tracker's
//! constant-velocity prediction expects), but orbits, zig-zags, reversals,
//! obstacles that park on the path, pop-ups, several at once and large slow
//! sweeps.
//!
//! Each family is feasible by construction: no draw may sit within a metre
//! of a mission point while the vehicle must be there, or touch the take-off
//! climb ([`super::scenario`]'s check), and an orbit round the hold or the
//! release leaves the column above and below the point free (its inner
//! radius is over a metre beyond the sphere's). So there is always a way
//! round, over, or a gap to wait for: a failure is the planner's.
//!
//! A scenario's speed is its obstacles' fastest instantaneous speed: a
//! zig-zag's net speed towards the path is less.

use std::f64::consts::TAU;

use glam::DVec3;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::scenario::{
    APPROACH_M, MAX_TRIES, RADIUS_RANGE_M, SPEED_RANGE_M_S, blocks_mission, crossing_obstacle, draw_time,
    flown_windows, rng_for,
};
use crate::error::{Error, Result};
use crate::planning::Map;
use crate::planning::moving::{Keyframe, Motion, MovingObstacle};
use crate::sim::{MissionReference, ReferenceParams};

/// A kind of encounter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// A sphere crossing a flown leg at constant velocity.
    Crossing,
    /// Orbiting the hold point, low over the ground.
    OrbitHold,
    /// Orbiting beside the release point, above or below it.
    OrbitRelease,
    /// Orbiting across a flown leg.
    OrbitLeg,
    /// Zig-zagging towards a leg on keyframes.
    #[serde(rename = "zigzag")]
    ZigZag,
    /// Coming at a leg, turning back, and coming again.
    Reversal,
    /// Coming onto a leg, parking on it, and leaving.
    StopAndLeave,
    /// Appearing inside the sensing range, a few metres ahead of the vehicle.
    PopUp,
    /// Two or three spheres converging on one point of a leg.
    Multi,
    /// A large sphere sweeping slowly across a leg.
    Sweep,
}

impl Family {
    /// Every family, in the order the bench reports them.
    pub const ALL: [Family; 10] = [
        Family::Crossing,
        Family::OrbitHold,
        Family::OrbitRelease,
        Family::OrbitLeg,
        Family::ZigZag,
        Family::Reversal,
        Family::StopAndLeave,
        Family::PopUp,
        Family::Multi,
        Family::Sweep,
    ];

    /// The name on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Self::Crossing => "crossing",
            Self::OrbitHold => "orbit_hold",
            Self::OrbitRelease => "orbit_release",
            Self::OrbitLeg => "orbit_leg",
            Self::ZigZag => "zigzag",
            Self::Reversal => "reversal",
            Self::StopAndLeave => "stop_and_leave",
            Self::PopUp => "pop_up",
            Self::Multi => "multi",
            Self::Sweep => "sweep",
        }
    }

    /// The family named `name`.
    pub fn from_name(name: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name).ok_or_else(|| {
            let names: Vec<&str> = Self::ALL.iter().map(|f| f.name()).collect();
            Error::invalid(
                "family",
                format!("unknown family {name:?}; one of {}", names.join(", ")),
            )
        })
    }
}

/// A family's scenario: `map` with its obstacles added, named for the
/// family, index and speed; and that speed (m/s, instantaneous, the fastest
/// of its obstacles). The same (`seed`, `index`) draws the same scenario;
/// the crossing family's are [`super::scenario::crossing_scenario`]'s.
pub fn family_scenario(
    map: &Map,
    waypoints_m: &[DVec3; 9],
    params: &ReferenceParams,
    family: Family,
    seed: u64,
    index: usize,
) -> Result<(Map, f64)> {
    let reference = MissionReference::new(map.takeoff_m(), waypoints_m, params)?;
    let obstacles = match family {
        Family::Crossing => vec![crossing_obstacle(&reference, params, map, seed, index, None)?],
        _ => draw(
            &reference,
            params,
            map,
            family,
            &mut rng_for(seed ^ family_salt(family), index),
            index,
        )?,
    };
    let speed_m_s = obstacles.iter().map(max_speed_m_s).fold(0.0, f64::max);
    let mut out = map.clone();
    out.name = format!("{}, {} {:02} at {speed_m_s:.2} m/s", map.name, family.name(), index + 1);
    out.moving_obstacles.extend(obstacles);
    out.paper.clear();
    Ok((out, speed_m_s))
}

/// Keeps the families' streams apart.
fn family_salt(family: Family) -> u64 {
    (Family::ALL.iter().position(|&f| f == family).unwrap_or(0) as u64 + 1).wrapping_mul(0xD1B5_4A32_D192_ED03)
}

/// The fastest instantaneous speed of `o` (m/s).
fn max_speed_m_s(o: &MovingObstacle) -> f64 {
    match &o.motion {
        None => 0.0,
        Some(Motion::Velocity { velocity_m_s }) => velocity_m_s.length(),
        Some(Motion::Circle { radius_m, period_s, .. }) => TAU * radius_m / period_s.abs(),
        Some(Motion::Keyframes { keyframes }) => keyframes
            .windows(2)
            .map(|w| w[1].center_m.distance(w[0].center_m) / (w[1].t_s - w[0].t_s))
            .fold(0.0, f64::max),
    }
}

fn draw(
    reference: &MissionReference,
    params: &ReferenceParams,
    map: &Map,
    family: Family,
    rng: &mut ChaCha8Rng,
    index: usize,
) -> Result<Vec<MovingObstacle>> {
    let windows = flown_windows(reference, params, map)?;
    for _ in 0..MAX_TRIES {
        let speed_m_s = match family {
            Family::Sweep => rng.random_range(0.25..=0.6),
            _ => rng.random_range(SPEED_RANGE_M_S.0..=SPEED_RANGE_M_S.1),
        };
        let t_s = draw_time(rng, &windows);
        let drawn = match family {
            Family::OrbitHold => super::orbits::orbit_point(
                reference,
                map.mission.hold_m,
                reference.hold_time_s(),
                speed_m_s,
                rng,
                false,
            ),
            Family::OrbitRelease => super::orbits::orbit_point(
                reference,
                map.mission.release_m,
                reference.release_time_s(),
                speed_m_s,
                rng,
                true,
            ),
            Family::OrbitLeg => super::orbits::orbit_leg(reference, t_s, speed_m_s, rng),
            Family::Multi => {
                let n = rng.random_range(2..=3);
                (0..n)
                    .map(|_| {
                        let v = rng.random_range(SPEED_RANGE_M_S.0..=speed_m_s.max(SPEED_RANGE_M_S.0));
                        let dt = rng.random_range(-1.0..=1.0);
                        let r = rng.random_range(RADIUS_RANGE_M.0..=RADIUS_RANGE_M.1);
                        line_obstacle(reference, t_s + dt, v, r, APPROACH_M, rng)
                    })
                    .collect()
            }
            _ => {
                let r = match family {
                    Family::Sweep => rng.random_range(2.0..=3.0),
                    _ => rng.random_range(RADIUS_RANGE_M.0..=RADIUS_RANGE_M.1),
                };
                let approach_m = if family == Family::Sweep {
                    APPROACH_M + r
                } else {
                    APPROACH_M
                };
                let mut o = line_obstacle(reference, t_s, speed_m_s, r, approach_m, rng);
                shape(&mut o, family, reference, t_s, speed_m_s, rng);
                vec![o]
            }
        };
        let ok = !drawn.is_empty()
            && drawn.iter().enumerate().all(|(k, o)| {
                o.validate(&format!("moving_obstacles[{k}]")).is_ok() && !blocks_mission(o, reference, params, map)
            });
        if ok {
            return Ok(drawn);
        }
    }
    Err(Error::invalid(
        "scenario",
        format!(
            "no {} scenario found in {MAX_TRIES} draws (scenario {index})",
            family.name()
        ),
    ))
}

/// A sphere of radius `r` crossing the reference at `t_s` at `speed_m_s`,
/// perpendicular to it, missing its centre line by at most half its radius,
/// there from `approach_m` before the crossing point.
fn line_obstacle(
    reference: &MissionReference,
    t_s: f64,
    speed_m_s: f64,
    r: f64,
    approach_m: f64,
    rng: &mut ChaCha8Rng,
) -> MovingObstacle {
    let s = reference.sample(t_s);
    let along = s.vel_world_m_s.normalize_or(DVec3::Z);
    let side = along.any_orthonormal_vector();
    let up = along.cross(side);
    let angle = rng.random_range(0.0..TAU);
    let dir = side * angle.cos() + up * angle.sin();
    let miss = (side * rng.random_range(-1.0..1.0) + up * rng.random_range(-1.0..1.0)) * 0.5 * r;
    let velocity_m_s = dir * speed_m_s;
    MovingObstacle {
        center_m: s.pos_world_m + miss - velocity_m_s * t_s,
        radius_m: r,
        motion: Some(Motion::Velocity { velocity_m_s }),
        appear_s: Some((t_s - approach_m / speed_m_s).max(0.0)),
        vanish_s: None,
    }
}

/// Reshapes a crossing `o` (at the reference at `t_s`) into its family's motion.
fn shape(o: &mut MovingObstacle, family: Family, reference: &MissionReference, t_s: f64, v: f64, rng: &mut ChaCha8Rng) {
    let Some(Motion::Velocity { velocity_m_s }) = o.motion.clone() else {
        return;
    };
    let dir = velocity_m_s.normalize();
    let p = o.center_m + velocity_m_s * t_s;
    let key = |t_s: f64, center_m: DVec3| Keyframe { t_s, center_m };
    let keyframes = match family {
        Family::ZigZag => {
            // Legs at `v` at an angle of 35-60 degrees either side of the
            // direction: the net speed towards the path is v cos(angle).
            let angle = rng.random_range(35f64.to_radians()..=60f64.to_radians());
            let leg_s = rng.random_range(0.8..=1.6);
            let lateral = dir.any_orthonormal_vector();
            let lateral = glam::DQuat::from_axis_angle(dir, rng.random_range(0.0..TAU)) * lateral;
            let net = v * angle.cos();
            let amp = 0.5 * v * angle.sin() * leg_s;
            let before = ((APPROACH_M / net) / leg_s).ceil() as i64;
            (-before..=8)
                .map(|k| {
                    let t = t_s + k as f64 * leg_s;
                    let sign = if k.rem_euclid(2) == 0 { 1.0 } else { -1.0 };
                    key(t, p + dir * net * (t - t_s) + lateral * amp * (sign - 1.0))
                })
                .collect()
        }
        Family::Reversal => {
            // Turns back 1.5-3 m short of the path, retreats for 0.8-1.5 s, comes again.
            let short_m = rng.random_range(1.5..=3.0);
            let back_s = rng.random_range(0.8..=1.5);
            let t_r = t_s - short_m / v;
            let t_back = t_r + back_s;
            let t_cross = t_back + (short_m + v * back_s) / v;
            vec![
                key(t_s - APPROACH_M / v, p - dir * APPROACH_M),
                key(t_r, p - dir * short_m),
                key(t_back, p - dir * (short_m + v * back_s)),
                key(t_cross, p),
                key(t_cross + APPROACH_M / v, p + dir * APPROACH_M),
            ]
        }
        Family::StopAndLeave => {
            // On the path 2-4 s before the vehicle would be, parked for 3-8 s, then off another way.
            let early_s = rng.random_range(2.0..=4.0);
            let park_s = rng.random_range(3.0..=8.0);
            let along = reference.sample(t_s).vel_world_m_s.normalize_or(DVec3::Z);
            let away = (glam::DQuat::from_axis_angle(along, rng.random_range(0.5..(TAU - 0.5))) * dir).normalize();
            let t_on = t_s - early_s;
            vec![
                key(t_on - APPROACH_M / v, p - dir * APPROACH_M),
                key(t_on, p),
                key(t_on + park_s, p),
                key(t_on + park_s + APPROACH_M / v, p + away * APPROACH_M),
            ]
        }
        Family::PopUp => {
            // Appears on the path 2.5-3.5 m ahead of the vehicle (its surface
            // within the sensing range), crossing at `v`.
            let ahead_m = rng.random_range(2.5..=3.5);
            let speed = reference.sample(t_s).vel_world_m_s.length().max(0.1);
            o.appear_s = Some((t_s - ahead_m / speed).max(0.0));
            return;
        }
        _ => return,
    };
    let first = keyframes[0];
    o.center_m = first.center_m;
    o.appear_s = Some(first.t_s.max(0.0));
    o.motion = Some(Motion::Keyframes { keyframes });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_family_draws_seeded_scenarios_that_keep_off_the_mission_points() {
        let (map, wps, p, r) = super::super::scenario::map1_hybrid();
        for family in Family::ALL {
            for index in 0..6 {
                let (m, speed) = family_scenario(&map, &wps, &p, family, 3, index).unwrap();
                let again = family_scenario(&map, &wps, &p, family, 3, index).unwrap();
                assert_eq!(m.moving_obstacles, again.0.moving_obstacles, "{family:?} seeded");
                assert!(speed > 0.0 && speed <= 2.0 + 1e-9, "{family:?} {index}: {speed}");
                for o in &m.moving_obstacles {
                    assert!(!blocks_mission(o, &r, &p, &map), "{family:?} {index}");
                }
            }
        }
    }
}
