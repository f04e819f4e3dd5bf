//! The turn model of a track: a steady turn found in its observations (the
//! velocities along its first, middle and last three agree in axis and
//! rate), and where a body turning steadily goes.

use glam::DVec3;

/// Turn rates below this are straight on (rad/s).
const MIN_TURN_RAD_S: f64 = 1e-3;
/// Turn rates are held to this (rad/s): faster is a corner, not a turn.
const MAX_TURN_RAD_S: f64 = 1.5;
/// Slower than this, a velocity has no heading to turn (m/s).
const MIN_TURN_SPEED_M_S: f64 = 0.05;

/// The mean velocity between two timed observations (m/s), and its time (s).
pub(super) fn mean_velocity(a: (f64, DVec3), b: (f64, DVec3)) -> (DVec3, f64) {
    ((b.1 - a.1) / (b.0 - a.0), 0.5 * (a.0 + b.0))
}

/// A steady turn in `seen` (timed centres, oldest first; at least six):
/// its rate (rad/s about a world axis) and what it does not explain of the
/// velocity's change (m/s^2). None when the turns from the first three
/// observations to the middle three and from those to the last three
/// differ in axis or by more than 1.5x in rate, or the turn is below
/// [`MIN_TURN_RAD_S`] or above [`MAX_TURN_RAD_S`].
pub(super) fn steady_turn(seen: &[(f64, DVec3)]) -> Option<(DVec3, f64)> {
    let n = seen.len();
    if n < 6 {
        return None;
    }
    let (va, ta) = mean_velocity(seen[0], seen[2]);
    let (vb, tb) = mean_velocity(seen[n / 2 - 1], seen[n / 2 + 1]);
    let (vc, tc) = mean_velocity(seen[n - 3], seen[n - 1]);
    let ab = turn_between(va, vb, tb - ta)?;
    let bc = turn_between(vb, vc, tc - tb)?;
    let ac = turn_between(va, vc, tc - ta)?;
    let (wab, wbc) = (ab.length(), bc.length());
    let steady = ab.dot(bc) > 0.9 * wab * wbc && wab.max(wbc) <= 1.5 * wab.min(wbc);
    if !(steady && ac.length() >= MIN_TURN_RAD_S && ac.length() <= MAX_TURN_RAD_S) {
        return None;
    }
    let residual_m_s2 = (vc - glam::DQuat::from_scaled_axis(ac * (tc - ta)) * va).length() / (tc - ta);
    Some((ac, residual_m_s2))
}

/// The rotation (rad/s about a world axis) that turns velocity `a` into `b`
/// over `dt_s`, when both have a heading.
fn turn_between(a: DVec3, b: DVec3, dt_s: f64) -> Option<DVec3> {
    if a.length() < MIN_TURN_SPEED_M_S || b.length() < MIN_TURN_SPEED_M_S || dt_s <= 0.0 {
        return None;
    }
    let axis = a.cross(b);
    let angle = axis.length().atan2(a.dot(b));
    Some(axis.normalize_or_zero() * angle / dt_s)
}

/// How far a body moving at `velocity_m_s` goes in `dt_s` while its
/// velocity turns at `turn_rad_s` (m): straight on when it does not turn.
pub fn turned_displacement_m(velocity_m_s: DVec3, turn_rad_s: DVec3, dt_s: f64) -> DVec3 {
    let w = turn_rad_s.length();
    if w == 0.0 {
        return velocity_m_s * dt_s;
    }
    let axis = turn_rad_s / w;
    let along = axis * velocity_m_s.dot(axis);
    let across = velocity_m_s - along;
    let wt = w * dt_s;
    along * dt_s + across * (wt.sin() / w) + axis.cross(across) * ((1.0 - wt.cos()) / w)
}

#[cfg(test)]
mod tests {
    use super::super::tracker::{Prediction, Tracker};
    use crate::planning::moving::{Motion, MovingObstacle};
    use glam::DVec3;

    #[test]
    fn an_orbiting_obstacle_is_predicted_round_its_circle_and_a_zigzag_straight_on() {
        let orbit = MovingObstacle {
            center_m: DVec3::new(3.0, 0.0, 5.0),
            radius_m: 0.5,
            motion: Some(Motion::Circle {
                center_m: DVec3::new(0.0, 0.0, 5.0),
                radius_m: 2.0,
                period_s: 12.0,
                phase_rad: 0.0,
            }),
            appear_s: None,
            vanish_s: None,
        };
        let error_at = |prediction: Prediction, ahead_s: f64| {
            let mut t = Tracker::new(std::slice::from_ref(&orbit), 8.0, prediction);
            for k in 0..=30 {
                t.sense(k as f64 * 0.1, DVec3::new(0.0, 0.0, 5.0));
            }
            let track = &t.tracks()[0];
            t.predict(track, 3.0 + ahead_s).distance(orbit.center_at(3.0 + ahead_s))
        };
        // A quarter of a turn ahead: the turn model stays on the circle, the straight line leaves it.
        assert!(
            error_at(Prediction::TurnRate, 3.0) < 0.05,
            "{}",
            error_at(Prediction::TurnRate, 3.0)
        );
        assert!(error_at(Prediction::ConstantVelocity, 3.0) > 0.8);
        let mut t = Tracker::new(std::slice::from_ref(&orbit), 8.0, Prediction::TurnRate);
        for k in 0..=30 {
            t.sense(k as f64 * 0.1, DVec3::new(0.0, 0.0, 5.0));
        }
        let w = t.tracks()[0].turn_rad_s();
        assert!(
            (w - DVec3::new(0.0, 0.0, std::f64::consts::TAU / 12.0)).length() < 1e-3,
            "{w}"
        );
        // A corner (a zig-zag's reversal) is not a steady turn.
        let zig = MovingObstacle {
            center_m: DVec3::ZERO,
            radius_m: 0.5,
            motion: Some(Motion::Keyframes {
                keyframes: vec![
                    crate::planning::moving::Keyframe {
                        t_s: 0.0,
                        center_m: DVec3::new(0.0, 0.0, 5.0),
                    },
                    crate::planning::moving::Keyframe {
                        t_s: 0.5,
                        center_m: DVec3::new(0.5, 0.5, 5.0),
                    },
                    crate::planning::moving::Keyframe {
                        t_s: 1.0,
                        center_m: DVec3::new(1.0, 0.0, 5.0),
                    },
                ],
            }),
            appear_s: None,
            vanish_s: None,
        };
        let mut t = Tracker::new(std::slice::from_ref(&zig), 8.0, Prediction::TurnRate);
        for k in 0..=8 {
            t.sense(k as f64 * 0.1, DVec3::new(0.0, 0.0, 5.0));
        }
        assert_eq!(t.tracks()[0].turn_rad_s(), DVec3::ZERO);
    }
}
