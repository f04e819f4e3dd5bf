//! The world changing while a flight with replanning flies: static
//! obstacles moved (dragged in the app during a live flight, or read back
//! from a saved one), and the feed that hands those moves to the flight step
//! by step and watches it fly.
//!
//! A move at `t_s` takes the obstacle away from where it stood and puts it
//! at its new centre from then on. The vehicle still believes in the map it
//! took off with (the obstacle where it was), and sees the obstacle at its
//! new place only as it senses any appearing one: within its sensing range,
//! at the sensor's rate. The ground truth the flight is measured against is
//! where the obstacle really was, when.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::ReplanEvent;
use super::tracker::Tracker;
use crate::error::{Error, Result};
use crate::planning::moving::MovingObstacle;
use crate::planning::{Map, Obstacle};
use crate::sim::FlightReport;
use crate::sim::reference::MissionReference;
use crate::world::SolidId;

/// A static obstacle moved while flying: from `t_s` on, the map's obstacle
/// number `obstacle` (0-based) stands at `center_m`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct ObstacleMove {
    /// When (s, simulated): the step it was made at.
    pub t_s: f64,
    /// Which of the map's `obstacles` (0-based).
    pub obstacle: usize,
    /// Where it stands from then on (m, world).
    #[cfg_attr(feature = "schema", schemars(with = "[f64; 3]"))]
    pub center_m: DVec3,
}

/// Checks moves against `map`: known obstacles, finite centres, times
/// finite, >= 0 and in order. Fields are named
/// `moves[i].t_s` and so on.
pub fn validate_moves(map: &Map, moves: &[ObstacleMove]) -> Result<()> {
    let mut last = 0.0;
    for (i, m) in moves.iter().enumerate() {
        let field = |f: &str| format!("moves[{i}].{f}");
        if !(m.t_s.is_finite() && m.t_s >= last) {
            return Err(Error::invalid(
                field("t_s"),
                format!("must be a time >= 0 s, in order (after {last}), got {}", m.t_s),
            ));
        }
        last = m.t_s;
        if m.obstacle >= map.obstacles.len() {
            return Err(Error::invalid(
                field("obstacle"),
                format!(
                    "the map has {} obstacles, got number {}",
                    map.obstacles.len(),
                    m.obstacle
                ),
            ));
        }
        if !m.center_m.is_finite() {
            return Err(Error::invalid(field("center_m"), "must be finite"));
        }
    }
    Ok(())
}

/// What the flight so far looks like, handed to [`FlightFeed::progress`] each step.
pub struct FlightProgress<'a> {
    /// The step's time (s, simulated).
    pub t_s: f64,
    /// The figures so far and the telemetry recorded so far.
    pub report: &'a FlightReport,
    /// The replans so far.
    pub replans: &'a [ReplanEvent],
    /// The stops so far.
    pub stops: usize,
    /// The reference flown now.
    pub committed: &'a MissionReference,
    /// The moves applied so far.
    pub moves: &'a [ObstacleMove],
    /// The predicted tube of each tracked obstacle now (computed when called).
    pub tubes: &'a dyn Fn() -> Vec<super::remainder::PredictedTube>,
}

/// Hands moves to a flight with replanning and watches it fly. A live
/// flight's feed waits for the playback clock and passes on the drags; a
/// replay's reads them back.
pub trait FlightFeed {
    /// Appends to `out` the moves made at the step at `t_s`, in order; the
    /// flight stamps them with `t_s`.
    fn moves_at(&mut self, t_s: f64, out: &mut Vec<ObstacleMove>);
    /// Sees the flight so far, once per step.
    fn progress(&mut self, _progress: &FlightProgress<'_>) {}
}

/// Nothing moves.
pub struct Unchanged;

impl FlightFeed for Unchanged {
    fn moves_at(&mut self, _t_s: f64, _out: &mut Vec<ObstacleMove>) {}
}

/// Nothing moves, and every `every_s` of flight the predicted tubes a live
/// flight would publish then are kept: what a picture of one moment of a
/// finished flight draws ([`TubeRecorder::at`]).
pub struct TubeRecorder {
    every_s: f64,
    next_s: f64,
    kept: Vec<(f64, Vec<super::remainder::PredictedTube>)>,
}

impl TubeRecorder {
    /// A recorder keeping the tubes every `every_s` (s) of flight.
    pub fn new(every_s: f64) -> Self {
        Self {
            every_s,
            next_s: 0.0,
            kept: Vec::new(),
        }
    }

    /// The tubes kept last at or before `t_s` (none before the first).
    pub fn at(&self, t_s: f64) -> Vec<super::remainder::PredictedTube> {
        self.kept
            .iter()
            .take_while(|(t, _)| *t <= t_s)
            .last()
            .map(|(_, tubes)| tubes.clone())
            .unwrap_or_default()
    }
}

impl FlightFeed for TubeRecorder {
    fn moves_at(&mut self, _t_s: f64, _out: &mut Vec<ObstacleMove>) {}

    fn progress(&mut self, p: &FlightProgress<'_>) {
        if p.t_s >= self.next_s {
            self.kept.push((p.t_s, (p.tubes)()));
            self.next_s = p.t_s + self.every_s;
        }
    }
}

/// Moves read back (a saved live flight): each handed over at the first
/// step at or after its time, so a replay makes them at the steps the live
/// flight did.
pub struct Replay<'a> {
    moves: &'a [ObstacleMove],
    next: usize,
}

impl<'a> Replay<'a> {
    /// A replay of `moves` (in time order: see [`validate_moves`]).
    pub fn new(moves: &'a [ObstacleMove]) -> Self {
        Self { moves, next: 0 }
    }
}

impl FlightFeed for Replay<'_> {
    fn moves_at(&mut self, t_s: f64, out: &mut Vec<ObstacleMove>) {
        while let Some(m) = self.moves.get(self.next).filter(|m| m.t_s <= t_s) {
            out.push(*m);
            self.next += 1;
        }
    }
}

/// The ground truth of the static obstacles as the moves change it.
pub(super) struct World {
    statics: Vec<Obstacle>,
    /// The map's cylinders and boxes (they never move).
    solids: Vec<crate::world::Solid>,
    /// Per static obstacle: the tracker's script entry where it stands now,
    /// once moved.
    current: Vec<Option<usize>>,
    /// Moved obstacles where they stood before their first move (gone from then on).
    before: Vec<MovingObstacle>,
    /// The moves applied, stamped with their step's time.
    pub moves: Vec<ObstacleMove>,
}

impl World {
    pub fn new(map: &Map) -> Self {
        Self {
            statics: map.obstacles.clone(),
            solids: map.shaped_solids(),
            current: vec![None; map.obstacles.len()],
            before: Vec::new(),
            moves: Vec::new(),
        }
    }

    /// Applies `m` at `t_s` (an unknown obstacle or a centre that is not
    /// finite is ignored: [`validate_moves`] refuses them in a file).
    pub fn apply(&mut self, m: ObstacleMove, t_s: f64, tracker: &mut Tracker) {
        let Some(o) = self.statics.get(m.obstacle).copied() else {
            return;
        };
        if !m.center_m.is_finite() {
            return;
        }
        match self.current[m.obstacle] {
            None => self.before.push(MovingObstacle {
                center_m: o.center_m,
                radius_m: o.radius_m,
                motion: None,
                appear_s: None,
                vanish_s: Some(t_s),
            }),
            Some(k) => tracker.end_script(k, t_s),
        }
        let k = tracker.push_script(MovingObstacle {
            center_m: m.center_m,
            radius_m: o.radius_m,
            motion: None,
            appear_s: Some(t_s),
            vanish_s: None,
        });
        self.current[m.obstacle] = Some(k);
        self.moves.push(ObstacleMove { t_s, ..m });
    }

    /// Clearance of `path` to the static shapes as they stand at the end:
    /// the spheres never moved, the cylinders and boxes (m, UAV radius
    /// off); and which one holds it where the map has cylinders, boxes or no-fly zones:
    /// a sphere by its index in the map, or one of them.
    pub fn nearest_static(&self, path: &[DVec3], uav_radius_m: f64) -> (f64, Option<SolidId>) {
        let (clearance_m, id) = crate::world::nearest_static(path, &self.unmoved(), &self.solids, uav_radius_m);
        // `unmoved` skips the moved spheres: back to the map's numbering.
        let in_map = |k: usize| (0..self.statics.len()).filter(|&i| self.current[i].is_none()).nth(k);
        let id = match id {
            Some(SolidId::Obstacle(k)) => in_map(k).map(SolidId::Obstacle),
            other => other,
        };
        (clearance_m, id)
    }

    /// [`Self::nearest_static`], and each static shape's own clearance as
    /// [`crate::planning::Map::clearance_by_shape`] gives it (the moved
    /// spheres left out), where there are cylinders, boxes, no-fly zones or a terrain.
    pub fn clearance_by_shape(&self, path: &[DVec3], uav_radius_m: f64, terrain: bool) -> (f64, Vec<(SolidId, f64)>) {
        if self.solids.is_empty() && !terrain {
            return (self.nearest_static(path, uav_radius_m).0, Vec::new());
        }
        let in_map: Vec<usize> = (0..self.statics.len()).filter(|&i| self.current[i].is_none()).collect();
        let each: Vec<(SolidId, f64)> =
            crate::world::clearance_by_shape(path, &self.unmoved(), &self.solids, uav_radius_m)
                .into_iter()
                .map(|(id, c)| match id {
                    SolidId::Obstacle(k) => (SolidId::Obstacle(in_map[k]), c),
                    other => (other, c),
                })
                .collect();
        (each.iter().map(|s| s.1).fold(f64::INFINITY, f64::min), each)
    }

    /// The static spheres that never moved.
    pub fn unmoved(&self) -> Vec<Obstacle> {
        self.statics
            .iter()
            .zip(&self.current)
            .filter(|(_, c)| c.is_none())
            .map(|(o, _)| *o)
            .collect()
    }

    /// Everything that moved or appeared, as it really did: the map's moving
    /// obstacles, the moved ones at each place they stood, when.
    pub fn moving_truth(&self, tracker: &Tracker) -> Vec<MovingObstacle> {
        tracker.script().iter().chain(&self.before).cloned().collect()
    }
}
