//! The bound every flight with replanning (or flown blind through moving
//! obstacles) ends within, and the name it gives when it is cut short.
//!
//! Three limits, each a setting of [`super::ReplanConfig`]:
//! - a mission-time limit: the flight ends (`timeout`) at the end of the
//!   reference it took off with plus `overtime_s`, and never past
//!   [`crate::sim::mission::MAX_MISSION_S`];
//! - a cap on replans: more than `max_replans_per_s` a second (plus the
//!   periodic replans' own 1 / `period_s`, when set) on average over the
//!   last [`REPLAN_WINDOW_S`] of flight (retries and late replans included)
//!   ends it (`replan_limit`);
//! - a wall-clock watchdog on each replan's optimisation
//!   (`replan_watchdog_ms`): past it, the replan goes on with the best
//!   point found by then.
//!
//! So a flight simulates at most `(planned + overtime_s)` seconds, replans
//! at most `max_replans_per_s` times for each of them (at least one window's
//! worth), and each replan's search takes at most `replan_watchdog_ms` and
//! one more iteration.

use std::collections::VecDeque;

use serde::Serialize;

use super::ReplanConfig;
use crate::sim::mission::MAX_MISSION_S;

/// The window over which replans are counted (s).
pub const REPLAN_WINDOW_S: f64 = 10.0;

/// Why a flight was cut short by its bound.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum FlightStop {
    /// It reached its mission-time limit.
    Timeout,
    /// It replanned more often than the cap allows.
    ReplanLimit,
}

impl FlightStop {
    /// The name in JSON and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Timeout => "timeout",
            Self::ReplanLimit => "replan_limit",
        }
    }

    /// What the limit is, for a message.
    pub fn cause(self) -> &'static str {
        match self {
            Self::Timeout => "it flew past its planned end plus the replanner's overtime_s without completing",
            Self::ReplanLimit => "it replanned more often than the replanner's max_replans_per_s allows",
        }
    }
}

/// A flight's bound, checked at every step.
#[derive(Clone, Debug)]
pub struct FlightBound {
    /// The flight ends here (s).
    pub end_s: f64,
    /// Most replans within a window.
    pub max_in_window: usize,
    /// Times of the replans within the last window (s).
    recent: VecDeque<f64>,
}

impl FlightBound {
    /// The bound of a flight whose reference at take-off lasts `planned_s`.
    pub fn new(cfg: &ReplanConfig, planned_s: f64) -> Self {
        Self {
            end_s: (planned_s + cfg.overtime_s).min(MAX_MISSION_S),
            max_in_window: ((cfg.max_replans_per_s + cfg.period_s.map_or(0.0, f64::recip)) * REPLAN_WINDOW_S).ceil()
                as usize,
            recent: VecDeque::new(),
        }
    }

    /// A replan was triggered at `t_s`.
    pub fn replanned(&mut self, t_s: f64) {
        self.recent.push_back(t_s);
    }

    /// Whether the flight must end at `t_s`, and why.
    pub fn check(&mut self, t_s: f64) -> Option<FlightStop> {
        while self.recent.front().is_some_and(|&t| t <= t_s - REPLAN_WINDOW_S) {
            self.recent.pop_front();
        }
        if self.recent.len() > self.max_in_window {
            Some(FlightStop::ReplanLimit)
        } else if t_s >= self.end_s {
            Some(FlightStop::Timeout)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flight_ends_at_its_time_limit_or_on_too_many_replans() {
        let cfg = ReplanConfig::default();
        let mut b = FlightBound::new(&cfg, 60.0);
        assert_eq!(b.end_s, 60.0 + cfg.overtime_s);
        assert_eq!(b.check(359.9), None);
        assert_eq!(b.check(360.0), Some(FlightStop::Timeout));
        let mut b = FlightBound::new(&cfg, 1e9);
        assert_eq!(b.end_s, MAX_MISSION_S, "never past the simulator's limit");
        // Replans spread at the cap's rate never trip it; a burst does.
        let per_window = b.max_in_window;
        let dt = REPLAN_WINDOW_S / per_window as f64;
        for k in 0..10 * per_window {
            b.replanned(k as f64 * dt);
            assert_eq!(b.check(k as f64 * dt), None, "replan {k}");
        }
        let t = 10.0 * REPLAN_WINDOW_S;
        for _ in 0..=per_window {
            b.replanned(t);
        }
        assert_eq!(b.check(t), Some(FlightStop::ReplanLimit));
    }
}
