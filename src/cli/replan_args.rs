//! The replanning options `fly`, `robust` and `bench replan` share, and
//! the JSON a flight with replanning adds.

use anyhow::{Result, bail};
use serde::Serialize;

use quadplan::sim::replan::tracker::Prediction;
use quadplan::sim::replan::{ReplanConfig, ReplanEvent, ReplanFlight};

/// Replanning while flying.
#[derive(Debug, Clone, clap::Args)]
pub struct ReplanArgs {
    /// Replan in flight around the map's moving obstacles, sensed within
    /// --sensing-range (without it the plan is flown blind and measured
    /// against them).
    #[arg(long)]
    pub replan: bool,
    /// Sensing range: an obstacle is seen when its surface is this close (m).
    #[arg(long, value_name = "M", default_value_t = ReplanConfig::default().sensing_range_m)]
    pub sensing_range: f64,
    /// Objective evaluations per replan.
    #[arg(long, value_name = "N", default_value_t = ReplanConfig::default().budget)]
    pub replan_budget: usize,
    /// Simulated time a replan takes (ms); one that is not ready by its join is late and discarded.
    #[arg(long, value_name = "L", default_value_t = ReplanConfig::default().latency_s * 1e3)]
    pub latency_ms: f64,
    /// Replan also every S seconds of flight (0.05..3600; the checks run at 20 Hz).
    #[arg(long, value_name = "S")]
    pub replan_period: Option<f64>,
    /// How the moving obstacles are predicted: turn-rate (a steady turn
    /// when the track turns steadily, else straight on), constant-velocity,
    /// or oracle (the script itself, for comparison).
    #[arg(long, value_name = "P", default_value = "turn-rate")]
    pub prediction: String,
    /// The largest acceleration assumed of a moving obstacle (m/s^2): its
    /// predicted sphere grows as a reachable tube by half this times the
    /// look-ahead squared (look-ahead held to 2.5 s).
    #[arg(long, value_name = "A", default_value_t = ReplanConfig::default().max_obstacle_accel_m_s2)]
    pub obstacle_accel: f64,
    /// A flight ends (`timeout`) this long after its planned end (s).
    #[arg(long, value_name = "S", default_value_t = ReplanConfig::default().overtime_s)]
    pub overtime: f64,
}

/// The prediction named on the command line.
fn prediction(name: &str) -> Result<Prediction> {
    Ok(match name {
        "turn-rate" => Prediction::TurnRate,
        "constant-velocity" => Prediction::ConstantVelocity,
        "oracle" => Prediction::Oracle,
        other => bail!("--prediction {other:?}: one of turn-rate, constant-velocity, oracle"),
    })
}

impl ReplanArgs {
    /// The configuration, or none without --replan (then no replanning option may be given).
    pub fn config(&self) -> Result<Option<ReplanConfig>> {
        let d = ReplanConfig::default();
        if !self.replan {
            let given = [
                (self.sensing_range != d.sensing_range_m, "--sensing-range"),
                (self.replan_budget != d.budget, "--replan-budget"),
                (self.latency_ms != d.latency_s * 1e3, "--latency-ms"),
                (self.replan_period.is_some(), "--replan-period"),
                (self.prediction != "turn-rate", "--prediction"),
                (self.obstacle_accel != d.max_obstacle_accel_m_s2, "--obstacle-accel"),
                (self.overtime != d.overtime_s, "--overtime"),
            ];
            if let Some((_, name)) = given.iter().find(|g| g.0) {
                bail!("{name} applies only with --replan");
            }
            return Ok(None);
        }
        let cfg = ReplanConfig {
            sensing_range_m: self.sensing_range,
            budget: self.replan_budget,
            latency_s: self.latency_ms * 1e-3,
            period_s: self.replan_period,
            prediction: prediction(&self.prediction)?,
            max_obstacle_accel_m_s2: self.obstacle_accel,
            overtime_s: self.overtime,
            ..d
        };
        cfg.validate()?;
        Ok(Some(cfg))
    }
}

/// What replanning did in one flight (`fly --json`'s `replan`).
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct ReplanJson {
    /// Replanning was on (false: flown blind, measured against the moving obstacles).
    pub enabled: bool,
    /// The replanner's settings.
    pub config: ReplanConfig,
    /// The map's moving obstacles.
    pub moving_obstacles: usize,
    /// Every replan, in order.
    pub events: Vec<ReplanEvent>,
    /// Replans adopted.
    pub adopted: usize,
    /// Replans that would have been ready after their join (discarded).
    pub late: usize,
    /// Times the vehicle braked to a hover.
    pub stops: usize,
    /// Largest step of position, velocity or acceleration at an adopted join (m, m/s, m/s^2).
    pub max_join_jump: f64,
    /// Exact clearance of the flown state against the moving obstacles, UAV radius included (m); null with none.
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub moving_clearance_m: f64,
    /// Against the static obstacles (m); null with none.
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub static_clearance_m: f64,
    /// The payload was picked up and released, with no collision.
    pub completed: bool,
    /// Why the flight was cut short by its bound (`timeout`, `replan_limit`); null when it was not.
    pub stopped_by: Option<quadplan::sim::replan::FlightStop>,
    /// Median wall-clock time of a replan (ms); null without replans.
    pub wall_ms_p50: Option<f64>,
    /// Obstacles moved while flying (a replayed live flight's drags), with
    /// the simulated time of the step each was made at.
    pub moves: Vec<quadplan::sim::replan::world::ObstacleMove>,
}

impl ReplanJson {
    /// The figures of a flight with (or without) replanning.
    pub fn of(f: &ReplanFlight, cfg: &ReplanConfig, enabled: bool, moving_obstacles: usize) -> Self {
        let mut walls: Vec<f64> = f.replans.iter().filter(|e| !e.late).map(|e| e.wall_ms).collect();
        walls.sort_by(f64::total_cmp);
        Self {
            enabled,
            config: cfg.clone(),
            moving_obstacles,
            events: f.replans.clone(),
            adopted: f.adopted(),
            late: f.replans.iter().filter(|e| e.late).count(),
            stops: f.stops,
            max_join_jump: f.max_join_jump(),
            moving_clearance_m: f.moving_clearance_m,
            static_clearance_m: f.static_clearance_m,
            completed: f.completed,
            stopped_by: f.stopped_by,
            wall_ms_p50: (!walls.is_empty()).then(|| walls[walls.len() / 2]),
            moves: f.moves.clone(),
        }
    }
}
