//! Replanning while flying: a receding-horizon replanner on board, in the
//! simulation's own time.
//!
//! The vehicle knows the map's static obstacles at take-off and senses the
//! moving or appearing ones in flight ([`tracker`]). At the check rate it
//! looks ahead along the committed reference over a horizon: a predicted
//! clearance under the safety margin, or an obstacle seen for the first
//! time, (or a period, as an option) triggers a replan. A replan starts at
//! a join point ahead on the committed reference, at t_join = t_now + lead,
//! with the position, velocity and acceleration the committed reference
//! has there (never the noisy state), and re-optimises the remaining free
//! waypoints ([`remainder`]) with the hold and release points and the
//! payload events where they were, warm-started from the committed plan and
//! from roadmap routes around the predicted obstacles, within an evaluation
//! budget. It costs a configured latency of simulated time; a plan that
//! would be ready after its join is late and discarded. A plan is adopted
//! at its join only if its remainder is predicted collision-free and, when
//! the committed one is still clear, better by the hysteresis margin; if
//! none is found clear, the vehicle brakes smoothly to a hover on its
//! reference (a stop) and retries.
//!
//! Time is simulated and deterministic: the same scenario and seeds give
//! the same flight to the bit. The wall-clock time of each replan is read
//! through an injected clock and only reported.

pub mod live;
pub mod remainder;
pub mod scenario;
pub mod stepped;
pub mod study;
pub mod tracker;
pub mod world;

use std::cell::RefCell;
use std::rc::Rc;

use glam::DVec3;
use serde::Serialize;

use self::remainder::{Remainder, RemainderLeg, snapshot_map};
use self::stepped::ReplanSim;
use self::tracker::{Prediction, Tracker};
use self::world::{FlightFeed, ObstacleMove, Unchanged};
use super::mission::{FlightConfig, FlightReport, Reference};
use super::reference::{JoinState, MissionReference, PayloadStage, Stage};
use crate::control::Setpoint;
use crate::error::{Error, Result};
use crate::model::VehicleParams;
use crate::optim::problem::ObjectiveRef;
use crate::optim::{Algorithm, OptimizerConfig, Run};
use crate::planning::collision::min_clearance_m;
use crate::planning::path::{PathSample, SampledLeg};
use crate::planning::roadmap::{RoadmapParams, roadmap_starts};
use crate::planning::{Map, PlanningProblem};

/// The roadmaps of a replan's warm starts: smaller than the planner's, to
/// fit the replan's time.
const REPLAN_ROADMAP: RoadmapParams = RoadmapParams {
    roadmaps: 2,
    uniform_nodes: 60,
    bridge_nodes: 40,
    neighbours: 10,
    bridge_spread_fraction: 0.05,
    crease_nodes: 8,
    crease_offset_m: 0.05,
};

/// How long a stopped vehicle hovers before the mission gives up (s).
pub const STOP_HOVER_S: f64 = 600.0;
/// An escape (a remainder predicted to be hit, flown because braking or
/// hovering would be hit worse) must keep this much more clearance (m).
const ESCAPE_GAIN_M: f64 = 0.05;
/// A stopped vehicle tries again this often (s).
pub const RETRY_S: f64 = 0.5;

/// How the replanner works.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct ReplanConfig {
    /// An obstacle is seen when its surface is this close (m).
    pub sensing_range_m: f64,
    /// Sensor readings per second.
    pub sensor_rate_hz: f64,
    /// Checks of the committed reference per second.
    pub check_rate_hz: f64,
    /// How far ahead a check looks (s).
    pub horizon_s: f64,
    /// The join is this far ahead of the trigger (s).
    pub lead_s: f64,
    /// Simulated time a replan takes (s); at least `lead_s` makes it late.
    pub latency_s: f64,
    /// Objective evaluations per replan.
    pub budget: usize,
    /// A replan is adopted over a committed remainder that is still clear
    /// only if its cost is lower by this fraction.
    pub hysteresis: f64,
    /// Replan also every this many seconds (none: only on triggers).
    pub period_s: Option<f64>,
    /// Replan on the triggers (false: only on the period, a baseline).
    pub triggers: bool,
    /// How the moving obstacles are foreseen.
    pub prediction: Prediction,
    /// A predicted obstacle's radius grows by this fraction of its
    /// estimated speed per second of look-ahead (and by half its observed
    /// acceleration times the look-ahead squared), up to 1.5 m: the
    /// constant-velocity prediction's uncertainty. One standing still does not grow.
    pub prediction_growth: f64,
    /// Clearance beyond the UAV radius a replan keeps from the predicted
    /// obstacles (m); a predicted clearance under the problem's safety
    /// margin triggers one, so a larger value keeps replans from
    /// triggering each other.
    pub moving_margin_m: f64,
    /// Seed of the replans' optimiser (each replan its own stream).
    pub seed: u64,
}

impl Default for ReplanConfig {
    fn default() -> Self {
        Self {
            sensing_range_m: 8.0,
            sensor_rate_hz: 10.0,
            check_rate_hz: 20.0,
            horizon_s: 6.0,
            lead_s: 0.5,
            latency_s: 0.05,
            budget: 1500,
            hysteresis: 0.05,
            period_s: None,
            triggers: true,
            prediction: Prediction::ConstantVelocity,
            prediction_growth: 0.15,
            moving_margin_m: 0.4,
            seed: 1,
        }
    }
}

impl ReplanConfig {
    /// No replanning at all: the plan is flown blind (and measured against
    /// the moving obstacles), the baseline.
    pub fn off() -> Self {
        Self {
            triggers: false,
            period_s: None,
            ..Self::default()
        }
    }

    /// Whether it replans at all.
    pub fn enabled(&self) -> bool {
        self.triggers || self.period_s.is_some()
    }

    /// Rejects values out of range, naming the field.
    pub fn validate(&self) -> Result<()> {
        let checks = [
            ("sensing_range_m", self.sensing_range_m, 0.0, 1000.0),
            ("sensor_rate_hz", self.sensor_rate_hz, 0.1, 1000.0),
            ("check_rate_hz", self.check_rate_hz, 0.1, 1000.0),
            ("horizon_s", self.horizon_s, 0.1, 600.0),
            ("lead_s", self.lead_s, 0.0, 60.0),
            ("latency_s", self.latency_s, 0.0, 60.0),
            ("hysteresis", self.hysteresis, 0.0, 1.0),
            ("prediction_growth", self.prediction_growth, 0.0, 10.0),
            ("moving_margin_m", self.moving_margin_m, 0.0, 10.0),
        ];
        for (name, v, lo, hi) in checks {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(Error::invalid(
                    format!("replan.{name}"),
                    format!("must be in [{lo}, {hi}], got {v}"),
                ));
            }
        }
        if !(100..=1_000_000).contains(&self.budget) {
            return Err(Error::invalid(
                "replan.budget",
                format!("need 100..=1000000 evaluations, got {}", self.budget),
            ));
        }
        if let Some(p) = self.period_s
            && !(p.is_finite() && p >= 0.1)
        {
            return Err(Error::invalid("replan.period_s", format!("must be >= 0.1 s, got {p}")));
        }
        Ok(())
    }
}

/// One replan.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct ReplanEvent {
    /// When it was triggered (s, simulated).
    pub t_s: f64,
    /// Why: `clearance`, `new_obstacle`, `period` or `retry` (after a stop).
    pub trigger: String,
    /// Objective evaluations spent.
    pub evaluations: usize,
    /// Wall-clock time it took (ms).
    pub wall_ms: f64,
    /// Where the new reference starts (s).
    pub join_t_s: f64,
    /// Where the new reference starts (m).
    pub join_m: [f64; 3],
    /// It would have been ready after its join: discarded.
    pub late: bool,
    /// What became of it: `adopted`, `kept` (not better by the hysteresis
    /// margin), `stop` (nothing clear found: braking to a hover), `failed`
    /// (nothing clear found while stopped), `escape` (nothing clear found,
    /// but braking or hovering would be predicted to be hit worse: the
    /// remainder keeping the most clearance is flown) or `late`.
    pub outcome: String,
    /// Predicted clearance of the new remainder (m); +inf (null) with nothing predicted.
    #[serde(with = "crate::serde_inf")]
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub predicted_clearance_m: f64,
    /// Adopted: the largest step at the join between the committed and the
    /// new reference in position, velocity and acceleration (m, m/s, m/s^2);
    /// from a hover, in position and velocity (see `from_hover`).
    pub join_jump: f64,
    /// The join is in a hover (after a stop): the new reference leaves it
    /// at the acceleration limit, a step in the acceleration feed-forward
    /// as at every departure from a pause, which `join_jump` leaves out.
    pub from_hover: bool,
}

/// A flight with replanning and what it measured.
#[derive(Clone, Debug)]
pub struct ReplanFlight {
    /// The flight's figures and telemetry; its clearance and collision are
    /// measured against the static and the moving obstacles alike.
    pub report: FlightReport,
    /// Every replan, in order.
    pub replans: Vec<ReplanEvent>,
    /// Times the vehicle braked to a hover.
    pub stops: usize,
    /// Exact clearance of the flown trajectory against the moving obstacles
    /// (their script), UAV radius included (m); +inf with none.
    pub moving_clearance_m: f64,
    /// Against the static ones (m).
    pub static_clearance_m: f64,
    /// The payload was picked up and released, without a collision.
    pub completed: bool,
    /// The reference as it ended (the committed one after the last replan).
    pub final_reference: MissionReference,
    /// The obstacles moved while flying (a live flight's drags), stamped
    /// with the steps they were made at.
    pub moves: Vec<ObstacleMove>,
}

impl ReplanFlight {
    /// Replans adopted, escapes included (stops not counted).
    pub fn adopted(&self) -> usize {
        self.replans
            .iter()
            .filter(|e| e.outcome == "adopted" || e.outcome == "escape")
            .count()
    }

    /// The largest step at an adopted join or stop (m, m/s, m/s^2).
    pub fn max_join_jump(&self) -> f64 {
        self.replans.iter().map(|e| e.join_jump).fold(0.0, f64::max)
    }
}

/// The largest difference of position, velocity and acceleration between
/// two references at `t_s` (m, m/s, m/s^2).
pub fn join_jump(a: &MissionReference, b: &MissionReference, t_s: f64) -> f64 {
    let (sa, sb) = (a.sample(t_s), b.sample(t_s));
    (sa.acc_world_m_s2 - sb.acc_world_m_s2)
        .abs()
        .max_element()
        .max(join_jump_pos_vel(a, b, t_s))
}

/// The largest difference of position and velocity between two references at `t_s` (m, m/s).
pub fn join_jump_pos_vel(a: &MissionReference, b: &MissionReference, t_s: f64) -> f64 {
    let (sa, sb) = (a.sample(t_s), b.sample(t_s));
    (sa.pos_world_m - sb.pos_world_m)
        .abs()
        .max_element()
        .max((sa.vel_world_m_s - sb.vel_world_m_s).abs().max_element())
}

/// The reference the flight follows, replaced at each adopted replan.
struct Committed(RefCell<MissionReference>);

impl Reference for Committed {
    fn sample(&self, t_s: f64, cursor: &mut usize) -> Setpoint {
        self.0.borrow().sample_with_cursor(t_s, cursor)
    }
    fn position(&self, t_s: f64, cursor: &mut usize) -> DVec3 {
        self.0.borrow().position_with_cursor(t_s, cursor)
    }
    fn duration_s(&self) -> f64 {
        self.0.borrow().duration_s()
    }
}

/// A replan waiting for its join.
struct Pending {
    join_t_s: f64,
    reference: MissionReference,
    stop: bool,
}

/// The replanner's state between steps.
struct Replanner<'a> {
    cfg: ReplanConfig,
    flight: FlightConfig,
    problem: PlanningProblem,
    tracker: Tracker,
    committed: Rc<Committed>,
    pending: Option<Pending>,
    next_sensor_s: f64,
    next_check_s: f64,
    next_period_s: f64,
    seen_new: bool,
    stopped: bool,
    next_retry_s: f64,
    climb_end_s: f64,
    events: Vec<ReplanEvent>,
    stops: usize,
    clock_ms: Box<dyn Fn() -> f64 + 'a>,
}

impl Replanner<'_> {
    fn on_step(&mut self, t: f64, pos_m: DVec3) {
        if t >= self.next_sensor_s {
            self.next_sensor_s += 1.0 / self.cfg.sensor_rate_hz;
            self.seen_new |= !self.tracker.sense(t, pos_m).is_empty();
        }
        if self.pending.as_ref().is_some_and(|p| t >= p.join_t_s)
            && let Some(p) = self.pending.take()
        {
            self.stopped = p.stop;
            *self.committed.0.borrow_mut() = p.reference;
        }
        if t < self.next_check_s {
            return;
        }
        self.next_check_s += 1.0 / self.cfg.check_rate_hz;
        if self.pending.is_some() {
            return;
        }
        let clearance = self.predicted_clearance(&self.committed.0.borrow(), t, t, t + self.cfg.horizon_s);
        let blocked = clearance < self.problem.safety_margin_m();
        let periodic = self.cfg.period_s.is_some_and(|_| t >= self.next_period_s);
        let trigger = if self.cfg.triggers && self.seen_new {
            Some("new_obstacle")
        } else if self.stopped && t >= self.next_retry_s {
            self.next_retry_s = t + RETRY_S;
            Some("retry")
        } else if self.cfg.triggers && blocked && !self.stopped {
            Some("clearance")
        } else if periodic {
            Some("period")
        } else {
            None
        };
        if let Some(p) = self.cfg.period_s
            && periodic
        {
            self.next_period_s = t + p;
        }
        if let Some(trigger) = trigger {
            self.seen_new = false;
            self.replan(t, trigger, blocked);
        }
    }

    /// Smallest predicted clearance of `r` over [from, to] against the
    /// known moving obstacles as foreseen at `now` (m).
    fn predicted_clearance(&self, r: &MissionReference, now: f64, from: f64, to: f64) -> f64 {
        let predicted = self.tracker.predicted(now, self.cfg.prediction_growth);
        if predicted.is_empty() {
            return f64::INFINITY;
        }
        let uav = self.problem.uav_radius_m();
        let mut best = f64::INFINITY;
        let mut cursor = 0;
        let mut t = from;
        let end = to.min(r.duration_s());
        loop {
            let p = r.position_with_cursor(t, &mut cursor);
            for o in &predicted {
                if let Some((c, radius_m)) = o.sphere_at(t) {
                    best = best.min(p.distance(c) - radius_m - uav);
                }
            }
            if t >= end {
                return best;
            }
            t = (t + 0.05).min(end);
        }
    }

    fn replan(&mut self, t_now: f64, trigger: &str, must_change: bool) {
        let committed = self.committed.0.borrow().clone();
        let p = &self.flight.reference;
        let hold_end_s = committed.hold_time_s() + p.hold_pause_s;
        let mut join_t_s = (t_now + self.cfg.lead_s).max(self.climb_end_s);
        if committed.release_time_s() <= join_t_s {
            return; // the release is under way: nothing left to replan
        }
        if committed.hold_time_s() <= join_t_s && join_t_s < hold_end_s {
            join_t_s = hold_end_s; // the pick-up finishes first
        }
        let join = committed.state_at(join_t_s);
        let mut event = ReplanEvent {
            t_s: t_now,
            trigger: trigger.to_string(),
            evaluations: 0,
            wall_ms: 0.0,
            join_t_s,
            join_m: join.pos_m.to_array(),
            late: false,
            outcome: String::new(),
            predicted_clearance_m: f64::INFINITY,
            join_jump: 0.0,
            from_hover: false,
        };
        if self.cfg.latency_s >= join_t_s - t_now {
            event.late = true;
            event.outcome = "late".into();
            self.events.push(event);
            return;
        }
        let map = self.problem.map();
        let after_hold = committed.hold_time_s() <= join_t_s;
        // Moving, or at rest but already accelerating along the committed
        // path: the new leg leaves along its tangent (with a lead-in point).
        let moving_fast = join.speed_m_s > 1e-6 || join.accel_m_s2 > 1e-9;
        let mut fixed = vec![join.pos_m];
        if moving_fast {
            fixed.push(join.pos_m + join.tangent * (0.5 * join.speed_m_s).max(0.1));
        }
        let mut legs = vec![RemainderLeg {
            fixed,
            stop: if after_hold {
                map.mission.release_m
            } else {
                map.mission.hold_m
            },
            loaded: after_hold,
            pause_before_s: 0.0,
        }];
        if !after_hold {
            legs.push(RemainderLeg {
                fixed: vec![map.mission.hold_m],
                stop: map.mission.release_m,
                loaded: true,
                pause_before_s: p.hold_pause_s,
            });
        }
        let moving = self.tracker.predicted(t_now, self.cfg.prediction_growth);
        let rem = Remainder {
            problem: &self.problem,
            legs,
            t0_s: join_t_s,
            params: *p,
            join_speed_m_s: join.speed_m_s,
            moving,
            moving_margin_m: self.cfg.moving_margin_m,
        };
        let t0_ms = (self.clock_ms)();
        let (best, committed_x, evaluations) = match self.optimise(&rem, &committed, &join, trigger) {
            Ok(v) => v,
            Err(_) => return,
        };
        event.evaluations = evaluations;
        let new_ref = self.remainder_reference(&rem, &committed, &join, &best);
        event.wall_ms = (self.clock_ms)() - t0_ms;
        let clear = new_ref
            .as_ref()
            .map_or(f64::NEG_INFINITY, |r| self.remainder_clearance(r, t_now, join_t_s));
        event.predicted_clearance_m = clear;
        let must_change = must_change
            || self.stopped
            || trigger == "new_obstacle" && {
                let c = self.predicted_clearance(&committed, t_now, join_t_s, committed.duration_s());
                c < self.problem.safety_margin_m()
            };
        let better = rem.evaluate_checked(&best) < (1.0 - self.cfg.hysteresis) * rem.evaluate_checked(&committed_x);
        let jump = |r: &MissionReference| {
            if moving_fast {
                join_jump(&committed, r, join_t_s)
            } else {
                join_jump_pos_vel(&committed, r, join_t_s)
            }
        };
        event.from_hover = !moving_fast;
        // Nothing clear: hovering on (stopped) or braking to a hover would
        // be predicted to be hit too; then the remainder that keeps the
        // most clearance is flown instead (an escape), if it keeps more.
        let fallback = if self.stopped {
            Ok(None)
        } else {
            brake(&committed, &join, p).map(Some)
        };
        let fallback_clear = match &fallback {
            Ok(Some(b)) => self.remainder_clearance(b, t_now, join_t_s),
            Ok(None) => self.predicted_clearance(&committed, t_now, join_t_s, committed.duration_s()),
            Err(_) => f64::NEG_INFINITY,
        };
        let chosen = match new_ref {
            Ok(r) if clear >= 0.0 && (must_change || better) => Some(("adopted", r, false)),
            Ok(_) if clear >= 0.0 => {
                event.outcome = "kept".into();
                None
            }
            Ok(r) if must_change && fallback_clear < 0.0 && clear > fallback_clear + ESCAPE_GAIN_M => {
                Some(("escape", r, false))
            }
            _ if self.stopped || !must_change => {
                event.outcome = if self.stopped { "failed" } else { "kept" }.into();
                None
            }
            _ => {
                event.outcome = "stop".into();
                match fallback {
                    Ok(Some(r)) => {
                        self.stops += 1;
                        Some(("stop", r, true))
                    }
                    _ => None,
                }
            }
        };
        if let Some((outcome, reference, stop)) = chosen {
            event.outcome = outcome.into();
            event.join_jump = jump(&reference);
            self.pending = Some(Pending {
                join_t_s,
                reference,
                stop,
            });
        }
        self.events.push(event);
    }

    /// Runs the optimiser on the remainder: the best point, the committed
    /// remainder's point (for the hysteresis) and the evaluations spent.
    fn optimise(
        &self,
        rem: &Remainder<'_>,
        committed: &MissionReference,
        join: &JoinState,
        _trigger: &str,
    ) -> Result<(Vec<f64>, Vec<f64>, usize)> {
        let mut space = rem.space()?;
        let committed_x = committed_points(rem, committed, join);
        let straight = straight_points(rem);
        // Roadmap routes around the obstacles where they will be in a while.
        if rem.legs.len() == 2 {
            let mut snap = snapshot_map(self.problem.map(), &rem.moving, join.t_s + 2.0);
            snap.mission.start_m = *rem.legs[0].fixed.last().unwrap_or(&join.pos_m);
            let routes = roadmap_starts(&snap, self.problem.inflate_m(), &REPLAN_ROADMAP, self.cfg.seed);
            let skip = 3 * (3 - rem.legs[0].free());
            let starts: Vec<Vec<f64>> = routes
                .into_iter()
                .map(|r| r[skip..].to_vec())
                .map(|mut x| {
                    space.clamp(&mut x);
                    x
                })
                .collect();
            space = space.with_starts(starts)?;
        }
        let agents = 10;
        let config = OptimizerConfig::new(Algorithm::Cmaes)
            .agents(agents)
            .iterations(self.cfg.budget / agents - 1)
            .seed(
                self.cfg
                    .seed
                    .wrapping_mul(1_000_003)
                    .wrapping_add(self.events.len() as u64),
            )
            .parallel(false);
        let initial = vec![committed_x.clone(), straight];
        let state = Run::with_ref(ObjectiveRef::Borrowed(rem), space, config, Some(&initial))?.run();
        Ok((state.best_position, committed_x, state.evaluations))
    }

    /// The committed reference continued at the join with the remainder of `x`.
    fn remainder_reference(
        &self,
        rem: &Remainder<'_>,
        committed: &MissionReference,
        join: &JoinState,
        x: &[f64],
    ) -> Result<MissionReference> {
        let p = &self.flight.reference;
        let mut stages = Vec::new();
        for (k, (leg, points)) in rem.legs.iter().zip(rem.points(x)).enumerate() {
            if k > 0 {
                stages.push(Stage::Pause(leg.pause_before_s));
            }
            stages.push(Stage::Leg {
                leg: SampledLeg::through(&points),
                cruise_speed_m_s: p.cruise_speed_m_s,
            });
            stages.push(Stage::Payload(if leg.loaded {
                PayloadStage::Released
            } else {
                PayloadStage::Held
            }));
        }
        stages.push(Stage::Pause(p.release_pause_s));
        committed.joined(join, stages, p)
    }

    /// Predicted clearance of the new reference from the join on, against
    /// the static obstacles (exact) and the predicted moving ones (m).
    fn remainder_clearance(&self, r: &MissionReference, t_now: f64, join_t_s: f64) -> f64 {
        let uav = self.problem.uav_radius_m();
        let mut cursor = 0;
        let mut path = Vec::new();
        let mut t = join_t_s;
        while t < r.duration_s() {
            path.push(r.position_with_cursor(t, &mut cursor));
            t += 0.05;
        }
        path.push(r.position_with_cursor(r.duration_s(), &mut cursor));
        let fixed = min_clearance_m(&path, &self.problem.map().obstacles, uav);
        fixed.min(self.predicted_clearance(r, t_now, join_t_s, r.duration_s()))
    }
}

impl Remainder<'_> {
    /// J at `x`, NaN as +inf.
    fn evaluate_checked(&self, x: &[f64]) -> f64 {
        let j = crate::optim::Objective::evaluate(self, x);
        if j.is_nan() { f64::INFINITY } else { j }
    }
}

/// The committed reference's positions where the remainder's free points
/// would sit: evenly in time between the join (or the leg's start) and the
/// leg's stop; a leg the committed reference does not reach gets its straight line.
fn committed_points(rem: &Remainder<'_>, committed: &MissionReference, join: &JoinState) -> Vec<f64> {
    let straight = straight_points(rem);
    let ends = [committed.hold_time_s(), committed.release_time_s()];
    let mut out = Vec::with_capacity(rem.dim());
    let mut k = 0;
    let first_leg_loaded = rem.legs.first().is_some_and(|l| l.loaded);
    for (i, leg) in rem.legs.iter().enumerate() {
        let end = ends[usize::from(first_leg_loaded) + i];
        let start = if i == 0 {
            join.t_s
        } else {
            ends[0] + rem.legs[i].pause_before_s
        };
        let n = leg.free();
        for j in 1..=n {
            if end.is_finite() && end > start {
                let t = start + (end - start) * j as f64 / (n + 1) as f64;
                out.extend(committed.sample(t).pos_world_m.to_array());
            } else {
                out.extend_from_slice(&straight[3 * k..3 * k + 3]);
            }
            k += 1;
        }
    }
    out
}

/// Each leg's free points on the straight line from its last fixed point to its stop.
fn straight_points(rem: &Remainder<'_>) -> Vec<f64> {
    let mut out = Vec::with_capacity(rem.dim());
    for leg in &rem.legs {
        let a = *leg.fixed.last().unwrap_or(&leg.stop);
        let n = leg.free();
        for j in 1..=n {
            out.extend(a.lerp(leg.stop, j as f64 / (n + 1) as f64).to_array());
        }
    }
    out
}

/// The committed reference to the join, then along its own path to a stop
/// at the tangential acceleration limit, then a hover of [`STOP_HOVER_S`].
fn brake(committed: &MissionReference, join: &JoinState, p: &super::ReferenceParams) -> Result<MissionReference> {
    let distance = join.speed_m_s * join.speed_m_s / (2.0 * p.max_accel_m_s2) + 0.05;
    let mut samples = vec![PathSample {
        pos_m: join.pos_m,
        tangent: join.tangent,
        curvature_per_m: join.curvature_per_m,
    }];
    let mut t = join.t_s;
    let mut travelled = 0.0;
    let mut cursor = 0;
    while travelled < distance && t < committed.duration_s() {
        t += 0.02;
        let s = committed.sample_with_cursor(t, &mut cursor);
        let last = samples[samples.len() - 1].pos_m;
        let step = s.pos_world_m.distance(last);
        if step < 1e-6 {
            continue;
        }
        travelled += step;
        samples.push(PathSample {
            pos_m: s.pos_world_m,
            tangent: (s.pos_world_m - last) / step,
            curvature_per_m: DVec3::ZERO,
        });
    }
    committed.joined(
        join,
        vec![
            Stage::Leg {
                leg: SampledLeg { samples },
                cruise_speed_m_s: p.cruise_speed_m_s.max(join.speed_m_s),
            },
            Stage::Pause(STOP_HOVER_S),
        ],
        p,
    )
}

/// Flies the mission through `waypoints_m` on `map` with replanning: the
/// map's moving obstacles are sensed and avoided as described in the module
/// docs. `clock_ms` reads the wall clock (ms) for the replans' timing only.
pub fn fly_replanning(
    vehicle: &VehicleParams,
    problem: &PlanningProblem,
    waypoints_m: &[DVec3],
    flight: &FlightConfig,
    cfg: &ReplanConfig,
    clock_ms: &dyn Fn() -> f64,
) -> Result<ReplanFlight> {
    fly_replanning_fed(vehicle, problem, waypoints_m, flight, cfg, clock_ms, &mut Unchanged)
}

/// [`fly_replanning`] in a world that `feed` changes as it flies (obstacles
/// moved: see [`world`]); `feed` sees the flight so far at every step.
pub fn fly_replanning_fed(
    vehicle: &VehicleParams,
    problem: &PlanningProblem,
    waypoints_m: &[DVec3],
    flight: &FlightConfig,
    cfg: &ReplanConfig,
    clock_ms: &dyn Fn() -> f64,
    feed: &mut dyn FlightFeed,
) -> Result<ReplanFlight> {
    let mut sim = ReplanSim::new(vehicle, problem, waypoints_m, flight, cfg, Box::new(clock_ms))?;
    while sim.step(feed) {}
    Ok(sim.finish())
}

/// What a flight with replanning leaves to draw: its replans, the
/// reference it ended with, and the sensing range it flew with.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplanTrace {
    /// Every replan, in order.
    pub replans: Vec<ReplanEvent>,
    /// The final committed reference, sampled every 0.1 s (m).
    pub reference_m: Vec<DVec3>,
    /// The sensing range flown with (m).
    pub sensing_range_m: f64,
    /// Stops (brakes to a hover).
    pub stops: usize,
}

impl ReplanFlight {
    /// The trace to draw of this flight, flown with `cfg`.
    pub fn trace(&self, cfg: &ReplanConfig) -> ReplanTrace {
        ReplanTrace {
            replans: self.replans.clone(),
            reference_m: sample_reference(&self.final_reference),
            sensing_range_m: cfg.sensing_range_m,
            stops: self.stops,
        }
    }
}

/// `r` sampled every 0.1 s, its end included (m): to draw.
pub fn sample_reference(r: &MissionReference) -> Vec<DVec3> {
    let mut cursor = 0;
    let n = (r.duration_s() / 0.1).ceil() as usize;
    (0..=n)
        .map(|k| r.position_with_cursor((k as f64 * 0.1).min(r.duration_s()), &mut cursor))
        .collect()
}

/// Flies `waypoints_m` on `map` as the app and the screenshots do: a map
/// with moving obstacles is flown with the default replanner (and its
/// trace returned), any other with [`super::fly_mission`].
pub fn fly_plan(
    vehicle: &VehicleParams,
    map: &Map,
    waypoints_m: &[DVec3],
    flight: &FlightConfig,
    clock_ms: &dyn Fn() -> f64,
) -> Result<(FlightReport, Option<ReplanTrace>)> {
    if map.moving_obstacles.is_empty() {
        return Ok((super::fly_mission(vehicle, map, waypoints_m, flight)?, None));
    }
    let problem = PlanningProblem::new(
        map.clone(),
        vehicle,
        flight.reference.cruise_speed_m_s,
        crate::planning::ObjectiveWeights::default(),
    )?;
    let cfg = ReplanConfig::default();
    let f = fly_replanning(vehicle, &problem, waypoints_m, flight, &cfg, clock_ms)?;
    let trace = f.trace(&cfg);
    Ok((f.report, Some(trace)))
}
