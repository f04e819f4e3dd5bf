//! The replanner's settings, validated by field, and the bound every flight
//! with replanning (or flown blind through moving obstacles) ends within:
//! a mission-time limit, a cap on replans a second, and a wall-clock
//! watchdog on each replan (see [`super::bound`]).

use serde::Serialize;

use super::tracker::Prediction;
use crate::error::{Error, Result};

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
    /// The largest acceleration assumed of a moving obstacle away from its
    /// prediction (m/s^2): its predicted sphere grows as a reachable tube,
    /// by half this times the look-ahead squared, the look-ahead held to
    /// [`super::remainder::Predicted::TUBE_S`] (and by at most
    /// [`super::remainder::Predicted::MAX_GROWTH_M`] in all). Default 0: on
    /// `bench replan`'s families more made pop-ups worse and helped little
    /// else (docs/how-to/replanning.md).
    #[serde(default = "default_max_obstacle_accel")]
    pub max_obstacle_accel_m_s2: f64,
    /// A flight ends (`timeout`) this long after the end of the reference
    /// it took off with (s), and never later than the simulator's limit
    /// ([`crate::sim::mission::MAX_MISSION_S`]).
    #[serde(default = "default_overtime")]
    pub overtime_s: f64,
    /// A flight ends (`replan_limit`) when it has replanned (retries and
    /// late replans included) more than this many times a second on
    /// average over the last [`super::bound::REPLAN_WINDOW_S`] of flight.
    #[serde(default = "default_max_replans_per_s")]
    pub max_replans_per_s: f64,
    /// One replan's optimisation stops after this much wall-clock time
    /// with the best point found so far (ms); its event says so.
    #[serde(default = "default_watchdog_ms")]
    pub replan_watchdog_ms: f64,
}

fn default_max_obstacle_accel() -> f64 {
    ReplanConfig::default().max_obstacle_accel_m_s2
}
fn default_overtime() -> f64 {
    ReplanConfig::default().overtime_s
}
fn default_max_replans_per_s() -> f64 {
    ReplanConfig::default().max_replans_per_s
}
fn default_watchdog_ms() -> f64 {
    ReplanConfig::default().replan_watchdog_ms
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
            prediction: Prediction::TurnRate,
            prediction_growth: 0.15,
            moving_margin_m: 0.4,
            seed: 1,
            max_obstacle_accel_m_s2: 0.0,
            overtime_s: 300.0,
            max_replans_per_s: 4.0,
            replan_watchdog_ms: 2000.0,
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
            ("max_obstacle_accel_m_s2", self.max_obstacle_accel_m_s2, 0.0, 100.0),
            ("overtime_s", self.overtime_s, 0.0, crate::sim::mission::MAX_MISSION_S),
            ("max_replans_per_s", self.max_replans_per_s, 0.1, 1000.0),
            ("replan_watchdog_ms", self.replan_watchdog_ms, 1.0, 600_000.0),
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
            && !(p.is_finite() && (0.05..=3600.0).contains(&p))
        {
            return Err(Error::invalid(
                "replan.period_s",
                format!("must be 0.05..3600 s (the check rate is 20 Hz), got {p}"),
            ));
        }
        Ok(())
    }
}
