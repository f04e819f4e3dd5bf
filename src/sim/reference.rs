//! The time-parameterised reference the controller tracks.
//!
//! Geometry comes from [`crate::planning::path`] (the same curve the planner
//! scores): a vertical climb from the take-off point to waypoint 1, the leg to
//! the hold point, a hover pause (pick-up), the leg to the release point and a
//! hover pause (release). Along each stop-to-stop leg the speed profile is the
//! fastest one under three limits: the cruise speed, the tangential
//! acceleration limit, and v^2 kappa <= the lateral acceleration limit in
//! turns; it starts and ends at rest (forward/backward pass over the samples).
//! Between two samples the tangential acceleration is constant, so position,
//! velocity and acceleration are mutually consistent.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::control::Setpoint;
use crate::error::{Error, Result};
use crate::planning::path::{MISSION_WAYPOINTS, SampledLeg, mission_legs};

/// Speed and timing limits of the reference.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReferenceParams {
    /// Cruise speed (m/s).
    pub cruise_speed_m_s: f64,
    /// Tangential acceleration limit (m/s^2).
    pub max_accel_m_s2: f64,
    /// Lateral (centripetal) acceleration limit in turns (m/s^2).
    pub max_lateral_accel_m_s2: f64,
    /// Hover time at the hold point, payload picked up at its start (s).
    pub hold_pause_s: f64,
    /// Hover time at the release point, payload released at its start (s).
    pub release_pause_s: f64,
}

impl Default for ReferenceParams {
    fn default() -> Self {
        Self {
            cruise_speed_m_s: 1.0,
            max_accel_m_s2: 0.5,
            max_lateral_accel_m_s2: 1.0,
            hold_pause_s: 3.0,
            release_pause_s: 3.0,
        }
    }
}

/// The cruise speed (m/s) and the accelerations (m/s^2) a reference may
/// ask for: slower would only make a flight outlast the simulator's hour.
pub const SPEED_ACCEL_RANGE: (f64, f64) = (0.1, 20.0);

impl ReferenceParams {
    /// Rejects speeds and accelerations outside [`SPEED_ACCEL_RANGE`] and
    /// pauses outside 0..=600 s, naming the field.
    pub fn validate(&self) -> Result<()> {
        let (lo, hi) = SPEED_ACCEL_RANGE;
        for (f, v) in [
            ("cruise_speed_m_s", self.cruise_speed_m_s),
            ("max_accel_m_s2", self.max_accel_m_s2),
            ("max_lateral_accel_m_s2", self.max_lateral_accel_m_s2),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(Error::invalid(f, format!("must be in [{lo}, {hi}], got {v:?}")));
            }
        }
        for (f, v) in [
            ("hold_pause_s", self.hold_pause_s),
            ("release_pause_s", self.release_pause_s),
        ] {
            if !(v.is_finite() && (0.0..=600.0).contains(&v)) {
                return Err(Error::invalid(f, format!("must be in [0, 600] s, got {v}")));
            }
        }
        Ok(())
    }
}

/// One stage of a reference ([`MissionReference::from_stages`]).
#[derive(Clone, Debug)]
pub enum Stage {
    /// A leg flown from rest to rest along its samples.
    Leg {
        /// The sampled geometry (positions, tangents, curvature).
        leg: SampledLeg,
        /// Its cruise speed (m/s).
        cruise_speed_m_s: f64,
    },
    /// A hover where the last leg ended (s).
    Pause(f64),
    /// The payload is picked up or released here.
    Payload(PayloadStage),
}

/// The payload's moments in a reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PayloadStage {
    /// Picked up.
    Held,
    /// Released.
    Released,
}

/// Where a reference is at a time, as a continuation must start: see
/// [`MissionReference::state_at`] and [`MissionReference::joined`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JoinState {
    /// Time (s).
    pub t_s: f64,
    /// Position (m, world).
    pub pos_m: DVec3,
    /// Unit tangent.
    pub tangent: DVec3,
    /// Curvature vector (1/m).
    pub curvature_per_m: DVec3,
    /// Speed along the path (m/s).
    pub speed_m_s: f64,
    /// Tangential acceleration (m/s^2).
    pub accel_m_s2: f64,
}

impl JoinState {
    /// Velocity (m/s, world).
    pub fn vel_m_s(&self) -> DVec3 {
        self.tangent * self.speed_m_s
    }

    /// Acceleration (m/s^2, world): tangential and centripetal.
    pub fn acc_m_s2(&self) -> DVec3 {
        self.tangent * self.accel_m_s2 + self.curvature_per_m * self.speed_m_s * self.speed_m_s
    }
}

/// A knot of the timed reference.
#[derive(Clone, Copy, Debug)]
struct Knot {
    t_s: f64,
    pos_m: DVec3,
    tangent: DVec3,
    curvature_per_m: DVec3,
    speed_m_s: f64,
    /// Tangential acceleration on the interval to the next knot (m/s^2).
    accel_to_next_m_s2: f64,
    /// 1 / distance to the next knot (1/m); 0 for the last knot and for pauses.
    inv_len_to_next_per_m: f64,
}

/// The timed mission reference.
#[derive(Clone, Debug)]
pub struct MissionReference {
    knots: Vec<Knot>,
    hold_time_s: f64,
    release_time_s: f64,
}

impl MissionReference {
    /// Builds the reference from the take-off point and the nine waypoints.
    pub fn new(takeoff_m: DVec3, waypoints_m: &[DVec3; MISSION_WAYPOINTS], p: &ReferenceParams) -> Result<Self> {
        let climb = SampledLeg::through(&[takeoff_m, waypoints_m[0]]);
        let [to_hold, to_release] = mission_legs(waypoints_m);
        let v = p.cruise_speed_m_s;
        Self::from_stages(
            vec![
                Stage::Leg {
                    leg: climb,
                    cruise_speed_m_s: v,
                },
                Stage::Leg {
                    leg: to_hold,
                    cruise_speed_m_s: v,
                },
                Stage::Payload(PayloadStage::Held),
                Stage::Pause(p.hold_pause_s),
                Stage::Leg {
                    leg: to_release,
                    cruise_speed_m_s: v,
                },
                Stage::Payload(PayloadStage::Released),
                Stage::Pause(p.release_pause_s),
            ],
            p,
        )
    }

    /// Builds a reference from its stages in order: stop-to-stop legs,
    /// pauses, and the moments the payload is picked up and released (a
    /// mission flown from an autopilot's items, say). Speed limits other
    /// than each leg's cruise speed come from `p`. Without a payload stage
    /// the hold and release times are NaN.
    pub fn from_stages(stages: Vec<Stage>, p: &ReferenceParams) -> Result<Self> {
        p.validate()?;
        Self::with_stages(Vec::new(), stages, p, (f64::NAN, f64::NAN), false)
    }

    /// `knots` followed by `stages` (the first leg from the last knot's
    /// speed and acceleration when `from_join`), with the payload times
    /// `held_released` unless a payload stage sets them anew.
    fn with_stages(
        mut knots: Vec<Knot>,
        stages: Vec<Stage>,
        p: &ReferenceParams,
        held_released: (f64, f64),
        mut from_join: bool,
    ) -> Result<Self> {
        let (mut hold_time_s, mut release_time_s) = held_released;
        for stage in stages {
            match stage {
                Stage::Leg { leg, cruise_speed_m_s } => {
                    let limits = ReferenceParams { cruise_speed_m_s, ..*p };
                    limits.validate()?;
                    if std::mem::take(&mut from_join) {
                        push_leg_from_join(&mut knots, &leg, &limits);
                    } else {
                        push_leg(&mut knots, &leg, &limits);
                    }
                }
                Stage::Pause(pause_s) => {
                    if !(pause_s.is_finite() && (0.0..=600.0).contains(&pause_s)) {
                        return Err(Error::invalid(
                            "pause_s",
                            format!("must be in [0, 600] s, got {pause_s}"),
                        ));
                    }
                    from_join = false;
                    push_pause(&mut knots, pause_s);
                }
                Stage::Payload(event) => {
                    let now = knots.last().map_or(0.0, |k: &Knot| k.t_s);
                    match event {
                        PayloadStage::Held => hold_time_s = now,
                        PayloadStage::Released => release_time_s = now,
                    }
                }
            }
        }
        for i in 0..knots.len() {
            let len_m = knots.get(i + 1).map_or(0.0, |b| knots[i].pos_m.distance(b.pos_m));
            knots[i].inv_len_to_next_per_m = if len_m < 1e-12 { 0.0 } else { len_m.recip() };
        }
        Ok(Self {
            knots,
            hold_time_s,
            release_time_s,
        })
    }

    /// The reference's state at `t_s` (clamped to its span): what a
    /// reference that continues from there must start with so that the
    /// position, velocity and acceleration do not jump.
    pub fn state_at(&self, t_s: f64) -> JoinState {
        let mut cursor = 0;
        let Some(at) = self.locate(t_s, &mut cursor) else {
            return JoinState::default();
        };
        let a = at.from;
        match at.to {
            Some(b) => JoinState {
                t_s: t_s.clamp(0.0, self.duration_s()),
                pos_m: at.pos_m(),
                tangent: a.tangent.lerp(b.tangent, at.fraction).normalize_or(a.tangent),
                curvature_per_m: a.curvature_per_m.lerp(b.curvature_per_m, at.fraction),
                speed_m_s: (a.speed_m_s + a.accel_to_next_m_s2 * at.tau_s).max(0.0),
                accel_m_s2: a.accel_to_next_m_s2,
            },
            None => JoinState {
                t_s: t_s.clamp(0.0, self.duration_s()),
                pos_m: a.pos_m,
                tangent: a.tangent,
                curvature_per_m: DVec3::ZERO,
                speed_m_s: 0.0,
                accel_m_s2: 0.0,
            },
        }
    }

    /// This reference up to `join.t_s` (a state of [`Self::state_at`]), then
    /// `stages` from there: the first leg starts at the join with its speed
    /// and tangential acceleration (its own first sample, at the join's
    /// position, gives way to the join), so position, velocity and
    /// acceleration continue without a step. A payload time before the join
    /// is kept; one in the stages is set anew.
    pub fn joined(&self, join: &JoinState, stages: Vec<Stage>, p: &ReferenceParams) -> Result<Self> {
        p.validate()?;
        let mut knots: Vec<Knot> = self.knots.iter().copied().take_while(|k| k.t_s < join.t_s).collect();
        knots.push(Knot {
            t_s: join.t_s,
            pos_m: join.pos_m,
            tangent: join.tangent,
            curvature_per_m: join.curvature_per_m,
            speed_m_s: join.speed_m_s,
            accel_to_next_m_s2: join.accel_m_s2,
            inv_len_to_next_per_m: 0.0,
        });
        let keep = |t: f64| if t <= join.t_s { t } else { f64::NAN };
        Self::with_stages(
            knots,
            stages,
            p,
            (keep(self.hold_time_s), keep(self.release_time_s)),
            true,
        )
    }

    /// Time at which the reference arrives at the hold point (s).
    pub fn hold_time_s(&self) -> f64 {
        self.hold_time_s
    }

    /// Time at which the reference arrives at the release point (s).
    pub fn release_time_s(&self) -> f64 {
        self.release_time_s
    }

    /// The payload on board at `t_s`: picked up at the hold time, dropped
    /// at the release time (the events a flight of this reference makes).
    pub fn payload_at(&self, t_s: f64) -> super::mission::PayloadEvent {
        use super::mission::PayloadEvent;
        if t_s >= self.release_time_s {
            PayloadEvent::Released
        } else if t_s >= self.hold_time_s {
            PayloadEvent::Held
        } else {
            PayloadEvent::None
        }
    }

    /// End of the reference, after the release pause (s).
    pub fn duration_s(&self) -> f64 {
        self.knots.last().map_or(0.0, |k| k.t_s)
    }

    /// The reference's knots as a polyline (climb included).
    pub fn polyline_m(&self) -> Vec<DVec3> {
        let mut out: Vec<DVec3> = Vec::with_capacity(self.knots.len());
        for k in &self.knots {
            if out.last() != Some(&k.pos_m) {
                out.push(k.pos_m);
            }
        }
        out
    }

    /// Position, velocity and acceleration at time `t_s` (clamped to the reference's span).
    pub fn sample(&self, t_s: f64) -> Setpoint {
        let mut cursor = 0;
        self.sample_with_cursor(t_s, &mut cursor)
    }

    /// [`Self::sample`] for a caller that walks forward in time: `cursor` keeps
    /// the last knot index, so a step costs O(1) instead of a binary search.
    pub fn sample_with_cursor(&self, t_s: f64, cursor: &mut usize) -> Setpoint {
        let Some(at) = self.locate(t_s, cursor) else {
            return Setpoint::default();
        };
        let (a, Some(b)) = (at.from, at.to) else {
            return still(at.from.pos_m);
        };
        let speed = (a.speed_m_s + a.accel_to_next_m_s2 * at.tau_s).max(0.0);
        let tangent = a.tangent.lerp(b.tangent, at.fraction).normalize_or(a.tangent);
        let curvature = a.curvature_per_m.lerp(b.curvature_per_m, at.fraction);
        Setpoint {
            pos_world_m: at.pos_m(),
            vel_world_m_s: tangent * speed,
            acc_world_m_s2: tangent * a.accel_to_next_m_s2 + curvature * speed * speed,
            yaw_rad: 0.0,
        }
    }

    /// Only the position of [`Self::sample_with_cursor`] (the same value), for
    /// the per-step tracking error between the controller's setpoint updates.
    pub fn position_with_cursor(&self, t_s: f64, cursor: &mut usize) -> DVec3 {
        self.locate(t_s, cursor).map_or(DVec3::ZERO, |at| at.pos_m())
    }

    /// The knot interval containing `t_s` (clamped to the span), the time
    /// into it and the fraction of its length travelled.
    #[inline]
    fn locate(&self, t_s: f64, cursor: &mut usize) -> Option<Located<'_>> {
        let n = self.knots.len();
        if n == 0 {
            return None;
        }
        let t = t_s.clamp(0.0, self.duration_s());
        let last = n.saturating_sub(2);
        let mut i = (*cursor).min(last);
        if self.knots[i].t_s > t {
            i = self.knots.partition_point(|k| k.t_s <= t).saturating_sub(1).min(last);
        }
        while i < last && self.knots[i + 1].t_s <= t {
            i += 1;
        }
        *cursor = i;
        let a = &self.knots[i];
        let tau_s = (t - a.t_s).max(0.0);
        let s_m = a.speed_m_s * tau_s + 0.5 * a.accel_to_next_m_s2 * tau_s * tau_s;
        Some(Located {
            from: a,
            // The last knot and pauses (zero length) have nowhere to move to.
            to: self.knots.get(i + 1).filter(|_| a.inv_len_to_next_per_m > 0.0),
            tau_s,
            fraction: (s_m * a.inv_len_to_next_per_m).clamp(0.0, 1.0),
        })
    }
}

/// Where a time falls on the knots.
struct Located<'a> {
    from: &'a Knot,
    /// The next knot, `None` when standing still at `from`.
    to: Option<&'a Knot>,
    tau_s: f64,
    fraction: f64,
}

impl Located<'_> {
    fn pos_m(&self) -> DVec3 {
        match self.to {
            Some(b) => self.from.pos_m.lerp(b.pos_m, self.fraction),
            None => self.from.pos_m,
        }
    }
}

fn still(pos_world_m: DVec3) -> Setpoint {
    Setpoint {
        pos_world_m,
        ..Setpoint::default()
    }
}

fn push_pause(knots: &mut Vec<Knot>, pause_s: f64) {
    if let Some(last) = knots.last().copied()
        && pause_s > 0.0
    {
        knots.push(Knot {
            t_s: last.t_s + pause_s,
            ..last
        });
    }
}

/// Each sample's speed limit (m/s): the cruise speed, or less where the
/// curvature would ask more than the lateral acceleration limit.
fn curve_speeds(samples: &[crate::planning::path::PathSample], p: &ReferenceParams) -> Vec<f64> {
    samples
        .iter()
        .map(|s| {
            let k = s.curvature_per_m.length();
            if k > 1e-9 {
                p.cruise_speed_m_s.min((p.max_lateral_accel_m_s2 / k).sqrt())
            } else {
                p.cruise_speed_m_s
            }
        })
        .collect()
}

/// Appends a stop-to-stop leg with its speed profile, continuing the clock.
fn push_leg(knots: &mut Vec<Knot>, leg: &SampledLeg, p: &ReferenceParams) {
    let samples = &leg.samples;
    let n = samples.len();
    if n < 2 {
        return;
    }
    let ds: Vec<f64> = samples.windows(2).map(|w| w[0].pos_m.distance(w[1].pos_m)).collect();
    let mut v = curve_speeds(samples, p);
    v[0] = 0.0;
    v[n - 1] = 0.0;
    for i in 1..n {
        v[i] = v[i].min((v[i - 1] * v[i - 1] + 2.0 * p.max_accel_m_s2 * ds[i - 1]).sqrt());
    }
    for i in (0..n - 1).rev() {
        v[i] = v[i].min((v[i + 1] * v[i + 1] + 2.0 * p.max_accel_m_s2 * ds[i]).sqrt());
    }
    let mut t = knots.last().map_or(0.0, |k| k.t_s);
    // The leg's first sample coincides with the previous leg's last knot: replace it.
    if knots.last().is_some_and(|k| k.pos_m.distance(samples[0].pos_m) < 1e-9) {
        knots.pop();
    }
    for i in 0..n {
        let accel = if i + 1 < n && ds[i] > 0.0 {
            (v[i + 1] * v[i + 1] - v[i] * v[i]) / (2.0 * ds[i])
        } else {
            0.0
        };
        knots.push(Knot {
            t_s: t,
            pos_m: samples[i].pos_m,
            tangent: samples[i].tangent,
            curvature_per_m: samples[i].curvature_per_m,
            speed_m_s: v[i],
            accel_to_next_m_s2: accel,
            inv_len_to_next_per_m: 0.0, // set once all legs are in
        });
        if i + 1 < n {
            let vsum = v[i] + v[i + 1];
            t += if vsum > 0.0 { 2.0 * ds[i] / vsum } else { 0.0 };
        }
    }
}

/// Appends a leg that starts at the last knot (a join, moving or already
/// accelerating from rest): the leg's
/// first sample is that knot's position and gives way to it; the first
/// interval keeps the join's tangential acceleration, and the rest of the
/// speed profile is the usual one from the speed that gives.
fn push_leg_from_join(knots: &mut Vec<Knot>, leg: &SampledLeg, p: &ReferenceParams) {
    let Some(join) = knots.last().copied() else {
        return push_leg(knots, leg, p);
    };
    let samples = &leg.samples;
    if samples.len() < 2 || (join.speed_m_s <= 0.0 && join.accel_to_next_m_s2 <= 0.0) {
        return push_leg(knots, leg, p);
    }
    let n = samples.len();
    let pos = |i: usize| if i == 0 { join.pos_m } else { samples[i].pos_m };
    let ds: Vec<f64> = (0..n - 1).map(|i| pos(i).distance(pos(i + 1))).collect();
    let mut v = curve_speeds(samples, p);
    v[0] = join.speed_m_s;
    v[1] = (join.speed_m_s * join.speed_m_s + 2.0 * join.accel_to_next_m_s2 * ds[0])
        .max(0.0)
        .sqrt();
    v[n - 1] = 0.0;
    for i in 2..n {
        v[i] = v[i].min((v[i - 1] * v[i - 1] + 2.0 * p.max_accel_m_s2 * ds[i - 1]).sqrt());
    }
    for i in (2..n - 1).rev() {
        v[i] = v[i].min((v[i + 1] * v[i + 1] + 2.0 * p.max_accel_m_s2 * ds[i]).sqrt());
    }
    let mut t = join.t_s;
    for i in 0..n {
        let accel = if i == 0 {
            join.accel_to_next_m_s2
        } else if i + 1 < n && ds[i] > 0.0 {
            (v[i + 1] * v[i + 1] - v[i] * v[i]) / (2.0 * ds[i])
        } else {
            0.0
        };
        if i > 0 {
            knots.push(Knot {
                t_s: t,
                pos_m: samples[i].pos_m,
                tangent: samples[i].tangent,
                curvature_per_m: samples[i].curvature_per_m,
                speed_m_s: v[i],
                accel_to_next_m_s2: accel,
                inv_len_to_next_per_m: 0.0,
            });
        }
        if i + 1 < n {
            let vsum = v[i] + v[i + 1];
            t += if vsum > 0.0 { 2.0 * ds[i] / vsum } else { 0.0 };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table2_hybrid() -> [DVec3; 9] {
        let m = crate::planning::Map::builtin(1, 0.377).unwrap();
        let w = &m.paper_result("hho-gwo").unwrap().waypoints_m;
        std::array::from_fn(|i| w[i])
    }

    #[test]
    fn reference_visits_the_stops_and_respects_limits() {
        let p = ReferenceParams::default();
        let wps = table2_hybrid();
        let r = MissionReference::new(DVec3::ZERO, &wps, &p).unwrap();
        assert!(r.sample(0.0).pos_world_m.length() < 1e-12);
        assert!(r.sample(r.hold_time_s()).pos_world_m.distance(wps[4]) < 1e-9);
        assert!(r.sample(r.release_time_s()).pos_world_m.distance(wps[8]) < 1e-9);
        assert!(r.release_time_s() > r.hold_time_s() + p.hold_pause_s);
        let mut t = 0.0;
        while t < r.duration_s() {
            let s = r.sample(t);
            assert!(s.vel_world_m_s.length() <= p.cruise_speed_m_s + 1e-9);
            let lateral = s.acc_world_m_s2
                - s.vel_world_m_s.normalize_or_zero() * s.acc_world_m_s2.dot(s.vel_world_m_s.normalize_or_zero());
            assert!(
                lateral.length() <= p.max_lateral_accel_m_s2 * 1.3,
                "t={t} lateral {}",
                lateral.length()
            );
            t += 0.01;
        }
    }

    #[test]
    fn velocity_is_the_derivative_of_position() {
        let r = MissionReference::new(DVec3::ZERO, &table2_hybrid(), &ReferenceParams::default()).unwrap();
        let h = 1e-4;
        for t in [5.0, 20.0, 30.0, 45.0] {
            let fd = (r.sample(t + h).pos_world_m - r.sample(t - h).pos_world_m) / (2.0 * h);
            assert!((fd - r.sample(t).vel_world_m_s).length() < 0.05, "t={t}");
        }
    }
}
