//! The orbits of `bench replan`'s orbit families: a sphere circling round
//! the hold or the release point (the column through the point left free)
//! or across a flown leg, timed to meet the vehicle there.

use std::f64::consts::TAU;

use glam::DVec3;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::planning::moving::{Motion, MovingObstacle};
use crate::sim::MissionReference;

/// An orbit round `point_m` (reached at `at_s`): its plane where the
/// reference crosses near the point (below or above the release, low over
/// the hold), its radius at least the sphere's plus 1.2 m, so the column
/// through the point stays free; timed to meet the reference there.
pub(super) fn orbit_point(
    reference: &MissionReference,
    point_m: DVec3,
    at_s: f64,
    v: f64,
    rng: &mut ChaCha8Rng,
    release: bool,
) -> Vec<MovingObstacle> {
    let r = rng.random_range(0.4..=0.7);
    let dz = if release {
        let below = rng.random_bool(0.7);
        rng.random_range(0.8..=1.5) * if below { -1.0 } else { 1.0 }
    } else {
        rng.random_range((r + 0.5)..=3.0)
    };
    let z = point_m.z + dz;
    // Where the reference approaching the point passes the orbit's height.
    let mut t = at_s;
    while t > at_s - 15.0 && (reference.sample(t).pos_world_m.z - z).signum() == (point_m.z - z).signum() {
        t -= 0.05;
    }
    let pass = reference.sample(t).pos_world_m;
    let d = (pass - point_m).truncate().length();
    let radius = (d + rng.random_range(-0.3..=0.3)).clamp(r + 1.2, r + 2.5);
    vec![orbit(point_m.with_z(z), radius, r, v, t, pass, rng)]
}

/// An orbit across the leg the reference flies at `t_s`.
pub(super) fn orbit_leg(reference: &MissionReference, t_s: f64, v: f64, rng: &mut ChaCha8Rng) -> Vec<MovingObstacle> {
    let p = reference.sample(t_s).pos_world_m;
    let radius = rng.random_range(1.5..=3.0);
    let off = rng.random_range(0.3..=1.0) * radius;
    let a = rng.random_range(0.0..TAU);
    let centre = p + DVec3::new(a.cos(), a.sin(), 0.0) * off;
    vec![orbit(centre, radius, rng.random_range(0.4..=0.8), v, t_s, p, rng)]
}

/// A sphere of radius `r` round the horizontal circle (`centre_m`,
/// `radius_m`) at `v`, either way, where `meet_m` is (by angle, give or take
/// 0.3 rad) at `t_s`.
fn orbit(
    centre_m: DVec3,
    radius_m: f64,
    r: f64,
    v: f64,
    t_s: f64,
    meet_m: DVec3,
    rng: &mut ChaCha8Rng,
) -> MovingObstacle {
    let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
    let period_s = sign * TAU * radius_m / v;
    let to = meet_m - centre_m;
    let at = to.y.atan2(to.x) + rng.random_range(-0.3..=0.3);
    let phase_rad = (at - TAU * t_s / period_s).rem_euclid(TAU);
    MovingObstacle {
        center_m: centre_m + DVec3::new(radius_m * phase_rad.cos(), radius_m * phase_rad.sin(), 0.0),
        radius_m: r,
        motion: Some(Motion::Circle {
            center_m: centre_m,
            radius_m,
            period_s,
            phase_rad,
        }),
        appear_s: None,
        vanish_s: None,
    }
}
