//! The replanner's state between steps and its choice at each check: what
//! triggers a replan, where it joins, and which of its outcomes (adopted,
//! kept, stop, escape, late, failed) the flight takes.

use std::cell::RefCell;
use std::rc::Rc;

use glam::DVec3;

use super::remainder::{Remainder, RemainderLeg};
/// A replan never joins this close before the hold or the release point
/// (s along the committed reference, or [`FINAL_APPROACH_M`]): the last stretch of an approach is
/// too short for a new leg (its lead-in would overshoot the point, into
/// the ground at a hold on it), so the approach and the pick-up finish first.
pub const FINAL_APPROACH_S: f64 = 1.0;
/// Nor this close to them (m, straight from the join).
pub const FINAL_APPROACH_M: f64 = 1.5;
use super::safety::{ESCAPE_GAIN_M, RETRY_S, brake, join_jump, join_jump_pos_vel};
use super::tracker::Tracker;
use super::{ReplanConfig, ReplanEvent};
use crate::control::Setpoint;
use crate::planning::PlanningProblem;
use crate::sim::mission::{FlightConfig, Reference};
use crate::sim::reference::MissionReference;

/// The reference the flight follows, replaced at each adopted replan.
pub(super) struct Committed(pub(super) RefCell<MissionReference>);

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
pub(super) struct Pending {
    pub(super) join_t_s: f64,
    pub(super) reference: MissionReference,
    pub(super) stop: bool,
}

/// The replanner's state between steps.
pub(super) struct Replanner<'a> {
    pub(super) cfg: ReplanConfig,
    pub(super) flight: FlightConfig,
    pub(super) problem: PlanningProblem,
    pub(super) tracker: Tracker,
    pub(super) committed: Rc<Committed>,
    pub(super) pending: Option<Pending>,
    pub(super) next_sensor_s: f64,
    pub(super) next_check_s: f64,
    pub(super) next_period_s: f64,
    pub(super) seen_new: bool,
    pub(super) stopped: bool,
    pub(super) next_retry_s: f64,
    pub(super) climb_end_s: f64,
    pub(super) events: Vec<ReplanEvent>,
    pub(super) stops: usize,
    pub(super) clock_ms: Box<dyn Fn() -> f64 + 'a>,
}

impl Replanner<'_> {
    pub(super) fn on_step(&mut self, t: f64, pos_m: DVec3) {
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

    fn replan(&mut self, t_now: f64, trigger: &str, must_change: bool) {
        let committed = self.committed.0.borrow().clone();
        let p = &self.flight.reference;
        let hold_end_s = committed.hold_time_s() + p.hold_pause_s;
        let mut join_t_s = (t_now + self.cfg.lead_s).max(self.climb_end_s);
        let map = self.problem.map();
        let near = |t_s: f64, point_m: DVec3| {
            t_s - FINAL_APPROACH_S <= join_t_s
                || committed.state_at(join_t_s).pos_m.distance(point_m) < FINAL_APPROACH_M
        };
        if near(committed.release_time_s(), map.mission.release_m) {
            return; // the release is under way: nothing left to replan
        }
        if join_t_s < hold_end_s && near(committed.hold_time_s(), map.mission.hold_m) {
            join_t_s = hold_end_s; // the pick-up, and the approach to it, finish first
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
            watchdog: false,
        };
        if self.cfg.latency_s >= join_t_s - t_now {
            event.late = true;
            event.outcome = "late".into();
            self.events.push(event);
            return;
        }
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
        let moving = self
            .tracker
            .predicted(t_now, self.cfg.prediction_growth, self.cfg.max_obstacle_accel_m_s2);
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
        let Ok(found) = self.optimise(&rem, &committed, &join, trigger) else {
            return;
        };
        let (best, committed_x) = (found.best, found.committed);
        event.evaluations = found.evaluations;
        event.watchdog = found.watchdog;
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
}

impl Replanner<'_> {
    /// The predicted tube of each confirmed track from `t_s` over the
    /// replanner's horizon, as its checks see them.
    pub fn tubes(&self, t_s: f64) -> Vec<super::remainder::PredictedTube> {
        let predicted = self
            .tracker
            .predicted(t_s, self.cfg.prediction_growth, self.cfg.max_obstacle_accel_m_s2);
        self.tracker
            .confirmed_indices()
            .into_iter()
            .zip(&predicted)
            .map(|(i, o)| super::remainder::PredictedTube::of(i, o, t_s, self.cfg.horizon_s))
            .collect()
    }
}
