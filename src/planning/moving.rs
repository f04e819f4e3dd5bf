//! Obstacles that move or appear: a map's `[[moving_obstacles]]`, the
//! script the world follows (the ground truth that collisions and clearance
//! are measured against), and the exact clearance of a timed trajectory
//! against them.
//!
//! A moving obstacle is a sphere whose centre follows a motion: a constant
//! velocity, a piecewise-linear path of timed keyframes (held before the
//! first and after the last), or a horizontal circle (centre, radius,
//! period, phase). It may appear at a time (`appear_s`), before which it is
//! not there. Without a motion it stands still where it appears (a pop-up
//! obstacle). The vehicle knows none of them at take-off: it senses them in
//! flight (`sim::replan`).
//!
//! The clearance of a trajectory sampled at times t_k is exact for the
//! piecewise-linear motions: between two samples both the vehicle and the
//! obstacle move linearly, so the distance between them is the root of a
//! quadratic whose minimum is closed-form. A circle is not linear: an
//! interval is split until the arc's deviation from its chord is below
//! [`ARC_TOLERANCE_M`], and the chord's distance less that deviation bounds
//! the true one from below. Parts that cannot hold the smallest distance
//! found so far are not split, and no interval is split more than
//! [`MAX_ARC_SPLITS`] times deep: a circle too fast or too small for that
//! (many turns between two samples) is bounded from below by its last
//! chords less their deviation, so the cost per sample stays bounded
//! whatever the obstacle's radius and speed.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::error::{Error, MAX_COORD_M, Result, check_coord3, check_finite3};

/// The most moving obstacles a map may hold.
pub const MAX_MOVING: usize = 64;
/// The most keyframes one path may hold.
pub const MAX_KEYFRAMES: usize = 256;
/// An arc is split until its chord stays within this of it (m).
pub const ARC_TOLERANCE_M: f64 = 1e-9;
/// How deep an interval against a circle is split at most (at most
/// 2^this parts per telemetry interval, far fewer with the pruning).
pub const MAX_ARC_SPLITS: u32 = 16;
/// The fastest motion accepted (m/s).
pub const MAX_SPEED_M_S: f64 = 50.0;
/// The latest appearance accepted (s): the simulator's longest mission.
pub const MAX_APPEAR_S: f64 = 3600.0;

/// One timed position of a keyframed path.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Keyframe {
    /// Time (s).
    pub t_s: f64,
    /// The centre then (m, world).
    pub center_m: DVec3,
}

/// How a moving obstacle's centre moves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Motion {
    /// From `center_m` at t = 0 at a constant velocity.
    Velocity {
        /// Velocity (m/s, world).
        velocity_m_s: DVec3,
    },
    /// Straight between timed keyframes (strictly increasing times); held
    /// at the first before it and at the last after it.
    Keyframes {
        /// The keyframes.
        keyframes: Vec<Keyframe>,
    },
    /// Round a horizontal circle: centre + radius (cos, sin)(2 pi t / period + phase).
    Circle {
        /// The circle's centre (m, world).
        center_m: DVec3,
        /// Its radius (m).
        radius_m: f64,
        /// One turn (s); negative turns clockwise.
        period_s: f64,
        /// Angle at t = 0 (rad, from +x towards +y).
        phase_rad: f64,
    },
}

/// A sphere that moves or appears.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MovingObstacle {
    /// The centre at t = 0 (for a velocity motion, or without a motion) (m, world).
    /// Keyframes and circles set their own positions and ignore it.
    pub center_m: DVec3,
    /// Radius (m).
    pub radius_m: f64,
    /// The motion; none: it stands at `center_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion: Option<Motion>,
    /// It is there from this time on (s); none: from the start.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub appear_s: Option<f64>,
    /// It is gone from this time on (s); none: it stays.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vanish_s: Option<f64>,
}

impl MovingObstacle {
    /// When it appears (s).
    pub fn appear_s(&self) -> f64 {
        self.appear_s.unwrap_or(f64::NEG_INFINITY)
    }

    /// Whether it is there at `t_s`.
    pub fn present(&self, t_s: f64) -> bool {
        t_s >= self.appear_s() && self.vanish_s.is_none_or(|v| t_s < v)
    }

    /// Its centre at `t_s` (whether or not it is there yet).
    pub fn center_at(&self, t_s: f64) -> DVec3 {
        match &self.motion {
            None => self.center_m,
            Some(Motion::Velocity { velocity_m_s }) => self.center_m + *velocity_m_s * t_s,
            Some(Motion::Keyframes { keyframes }) => {
                let k = keyframes.partition_point(|f| f.t_s <= t_s);
                match (k.checked_sub(1).and_then(|i| keyframes.get(i)), keyframes.get(k)) {
                    (Some(a), Some(b)) => a.center_m.lerp(b.center_m, (t_s - a.t_s) / (b.t_s - a.t_s)),
                    (Some(a), None) => a.center_m,
                    (None, Some(b)) => b.center_m,
                    (None, None) => self.center_m,
                }
            }
            Some(Motion::Circle {
                center_m,
                radius_m,
                period_s,
                phase_rad,
            }) => {
                let angle = std::f64::consts::TAU * t_s / period_s + phase_rad;
                *center_m + DVec3::new(angle.cos(), angle.sin(), 0.0) * *radius_m
            }
        }
    }

    /// Times in (a, b) where its motion changes its velocity: keyframes.
    fn breaks_in(&self, a: f64, b: f64, out: &mut Vec<f64>) {
        if let Some(Motion::Keyframes { keyframes }) = &self.motion {
            out.extend(keyframes.iter().map(|f| f.t_s).filter(|t| *t > a && *t < b));
        }
        let ap = self.appear_s();
        if ap > a && ap < b {
            out.push(ap);
        }
        if let Some(v) = self.vanish_s
            && v > a
            && v < b
        {
            out.push(v);
        }
    }

    /// Checks every field; `field` names it (`moving_obstacles[2]`).
    pub fn validate(&self, field: &str) -> Result<()> {
        check_coord3(&format!("{field}.center_m"), self.center_m.to_array())?;
        if !(self.radius_m.is_finite() && self.radius_m > 0.0 && self.radius_m <= MAX_COORD_M) {
            return Err(Error::invalid(
                format!("{field}.radius_m"),
                format!("must be in (0, {MAX_COORD_M:e}] m, got {}", self.radius_m),
            ));
        }
        if let Some(t) = self.appear_s
            && !(t.is_finite() && (0.0..=MAX_APPEAR_S).contains(&t))
        {
            return Err(Error::invalid(
                format!("{field}.appear_s"),
                format!("must be a time in [0, 3600] s, got {t}"),
            ));
        }
        if let Some(t) = self.vanish_s
            && !(t.is_finite() && t <= MAX_APPEAR_S && t > self.appear_s.unwrap_or(0.0))
        {
            return Err(Error::invalid(
                format!("{field}.vanish_s"),
                format!("must be a time after appear_s and at most 3600 s, got {t}"),
            ));
        }
        let m = format!("{field}.motion");
        match &self.motion {
            None => {}
            Some(Motion::Velocity { velocity_m_s }) => {
                check_finite3(&format!("{m}.velocity_m_s"), velocity_m_s.to_array())?;
                if velocity_m_s.length() > MAX_SPEED_M_S {
                    return Err(Error::invalid(
                        format!("{m}.velocity_m_s"),
                        format!("a speed of at most {MAX_SPEED_M_S} m/s, got {}", velocity_m_s.length()),
                    ));
                }
            }
            Some(Motion::Keyframes { keyframes }) => {
                if keyframes.is_empty() || keyframes.len() > MAX_KEYFRAMES {
                    return Err(Error::invalid(
                        format!("{m}.keyframes"),
                        format!("need 1..={MAX_KEYFRAMES} keyframes, got {}", keyframes.len()),
                    ));
                }
                for (i, f) in keyframes.iter().enumerate() {
                    let k = format!("{m}.keyframes[{i}]");
                    check_coord3(&format!("{k}.center_m"), f.center_m.to_array())?;
                    if !(f.t_s.is_finite() && (0.0..=MAX_APPEAR_S).contains(&f.t_s)) {
                        return Err(Error::invalid(
                            format!("{k}.t_s"),
                            format!("must be a time in [0, {MAX_APPEAR_S}] s, got {}", f.t_s),
                        ));
                    }
                    if i > 0 {
                        let prev = &keyframes[i - 1];
                        if f.t_s <= prev.t_s {
                            return Err(Error::invalid(
                                format!("{k}.t_s"),
                                format!("times must increase: {} after {}", f.t_s, prev.t_s),
                            ));
                        }
                        let speed = f.center_m.distance(prev.center_m) / (f.t_s - prev.t_s);
                        if speed > MAX_SPEED_M_S {
                            return Err(Error::invalid(
                                format!("{k}.center_m"),
                                format!("moves at {speed:.1} m/s from the keyframe before, more than {MAX_SPEED_M_S}"),
                            ));
                        }
                    }
                }
            }
            Some(Motion::Circle {
                center_m,
                radius_m,
                period_s,
                phase_rad,
            }) => {
                check_coord3(&format!("{m}.center_m"), center_m.to_array())?;
                if !(radius_m.is_finite() && (0.0..=MAX_COORD_M).contains(radius_m)) {
                    return Err(Error::invalid(
                        format!("{m}.radius_m"),
                        format!("must be in [0, {MAX_COORD_M:e}] m, got {radius_m}"),
                    ));
                }
                if !(period_s.is_finite() && *period_s != 0.0) {
                    return Err(Error::invalid(
                        format!("{m}.period_s"),
                        format!("must be finite and not 0, got {period_s}"),
                    ));
                }
                let speed = std::f64::consts::TAU * radius_m / period_s.abs();
                if speed > MAX_SPEED_M_S {
                    return Err(Error::invalid(
                        format!("{m}.period_s"),
                        format!("moves at {speed:.1} m/s, more than {MAX_SPEED_M_S}"),
                    ));
                }
                if !phase_rad.is_finite() {
                    return Err(Error::invalid(format!("{m}.phase_rad"), "must be finite"));
                }
            }
        }
        Ok(())
    }
}

/// Distance from `p` to the obstacle's centre, smallest over the interval
/// where both move linearly: `p` from `pa` (at `ta`) to `pb` (at `tb`), the
/// centre from `ca` to `cb`.
fn linear_min_distance(pa: DVec3, pb: DVec3, ca: DVec3, cb: DVec3) -> f64 {
    let r0 = pa - ca;
    let dr = (pb - cb) - r0;
    let dd = dr.length_squared();
    let u = if dd > 0.0 {
        (-r0.dot(dr) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (r0 + dr * u).length()
}

/// The smallest clearance (centre distance - radius - UAV radius, m) of a
/// trajectory sampled at increasing times `t_s` at positions `p_m`
/// (straight between samples) against the moving obstacles, each counted
/// only while it is there. +inf with none.
pub fn min_clearance_moving_m(t_s: &[f64], p_m: &[DVec3], obstacles: &[MovingObstacle], uav_radius_m: f64) -> f64 {
    let mut best = f64::INFINITY;
    let mut breaks = Vec::new();
    for o in obstacles {
        for k in 0..t_s.len() {
            let (ta, pa) = (t_s[k], p_m[k]);
            if k + 1 == t_s.len() {
                if o.present(ta) {
                    best = best.min(pa.distance(o.center_at(ta)) - o.radius_m);
                }
                continue;
            }
            let (tb, pb) = (t_s[k + 1], p_m[k + 1]);
            // Split the interval where the motion turns or the obstacle appears.
            breaks.clear();
            breaks.push(ta);
            o.breaks_in(ta, tb, &mut breaks);
            breaks.push(tb);
            breaks.sort_by(f64::total_cmp);
            for w in breaks.windows(2) {
                let (a, b) = (w[0], w[1]);
                if !o.present(0.5 * (a + b)) || b <= a {
                    continue;
                }
                let at = |t: f64| pa.lerp(pb, (t - ta) / (tb - ta));
                let mut nearest = best + o.radius_m;
                interval_min(o, a, b, at(a), at(b), &mut nearest, MAX_ARC_SPLITS);
                best = best.min(nearest - o.radius_m);
            }
        }
    }
    best - uav_radius_m
}

/// Lowers `nearest` to the smallest centre distance over [a, b] (vehicle
/// straight from `pa` to `pb`) where that is below it: exact for linear
/// motions, within [`ARC_TOLERANCE_M`] (from below) for a circle split at
/// most `splits` times deeper. A part whose lower bound cannot go under
/// `nearest` is not split: it cannot hold the minimum.
fn interval_min(o: &MovingObstacle, a: f64, b: f64, pa: DVec3, pb: DVec3, nearest: &mut f64, splits: u32) {
    let (ca, cb) = (o.center_at(a), o.center_at(b));
    let chord = linear_min_distance(pa, pb, ca, cb);
    let Some(Motion::Circle { radius_m, period_s, .. }) = &o.motion else {
        *nearest = nearest.min(chord);
        return;
    };
    // The arc lies within its sagitta of its chord.
    let half_angle = std::f64::consts::PI * (b - a) / period_s.abs();
    let sagitta = radius_m * (1.0 - half_angle.min(std::f64::consts::PI).cos());
    let lower = (chord - sagitta).max(0.0);
    if lower >= *nearest {
        return;
    }
    if sagitta <= ARC_TOLERANCE_M || splits == 0 {
        *nearest = lower;
        return;
    }
    let m = 0.5 * (a + b);
    let pm = 0.5 * (pa + pb);
    interval_min(o, a, m, pa, pm, nearest, splits - 1);
    interval_min(o, m, b, pm, pb, nearest, splits - 1);
}

#[cfg(test)]
#[path = "moving_tests.rs"]
mod tests;
