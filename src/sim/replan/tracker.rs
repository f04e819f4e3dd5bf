//! What the vehicle knows of the obstacles that move or appear: it sees one
//! only when its surface is within the sensing range, at the sensor's rate,
//! and predicts where it will be from what it has seen, never from the
//! script. An oracle predictor reads the script instead (the baseline that
//! knew the motions).
//!
//! A track's velocity is a least-squares line through its last
//! observations. Its turn rate comes from three velocities along them (the
//! first, middle and last three observations): when both turns between
//! them agree in axis and rate, the obstacle is taken to turn steadily
//! (a coordinated turn: its velocity rotates at that rate about that axis),
//! otherwise it is predicted straight on. What the chosen model does not
//! explain of the velocity's change is the track's observed acceleration,
//! which widens its predicted sphere (see [`super::remainder::Predicted`]).

use glam::DVec3;

use crate::planning::moving::MovingObstacle;

/// Observations kept per obstacle for its velocity estimate.
const WINDOW: usize = 8;
/// Observations before a track counts (and triggers a replan): one alone
/// gives no velocity, and a plan around where it stood would be replaced
/// at the next reading.
pub const CONFIRM_OBSERVATIONS: usize = 3;

/// How the vehicle foresees the moving obstacles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum Prediction {
    /// Constant velocity from what the vehicle has sensed.
    ConstantVelocity,
    /// A steady turn when the track turns steadily, else constant velocity
    /// (the default).
    TurnRate,
    /// The script itself, sensed or not: an oracle, for comparison.
    Oracle,
}

/// One moving obstacle as the vehicle knows it.
#[derive(Clone, Debug)]
pub struct Track {
    /// Index in the map's `moving_obstacles`.
    pub index: usize,
    /// Radius (m).
    pub radius_m: f64,
    /// When it was first seen (s).
    pub first_seen_s: f64,
    /// The latest observations (t_s, centre), oldest first.
    seen: Vec<(f64, DVec3)>,
    /// Velocity at the last observation (m/s): the least-squares one,
    /// turned on to it by `turn_rad_s`.
    velocity_m_s: DVec3,
    /// The velocity's rotation rate (rad/s, world axis times rate; zero:
    /// straight on).
    turn_rad_s: DVec3,
    /// How much the velocity changed over `seen` (m/s^2): bounds how fast
    /// the constant-velocity prediction drifts from the truth.
    accel_m_s2: f64,
    /// Seen [`CONFIRM_OBSERVATIONS`] times (an oracle's at once): only
    /// confirmed tracks are predicted.
    confirmed: bool,
}

impl Track {
    /// The predicted centre at `t_s` (m): the last observation moved on at
    /// the estimated velocity, turning at the estimated rate.
    pub fn center_at(&self, t_s: f64) -> DVec3 {
        let (t0, c0) = self.seen[self.seen.len() - 1];
        c0 + super::turn::turned_displacement_m(self.velocity_m_s, self.turn_rad_s, t_s - t0)
    }

    /// The predicted velocity at `t_s` (m/s).
    pub fn velocity_at(&self, t_s: f64) -> DVec3 {
        if self.turn_rad_s == DVec3::ZERO {
            return self.velocity_m_s;
        }
        let t0 = self.seen[self.seen.len() - 1].0;
        glam::DQuat::from_scaled_axis(self.turn_rad_s * (t_s - t0)) * self.velocity_m_s
    }

    /// The estimated turn rate (rad/s about a world axis; zero: straight on).
    pub fn turn_rad_s(&self) -> DVec3 {
        self.turn_rad_s
    }

    /// The estimated velocity (m/s).
    pub fn velocity_m_s(&self) -> DVec3 {
        self.velocity_m_s
    }

    /// The observed acceleration's size (m/s^2): the change between the
    /// mean velocities of the older and the newer half of the observations.
    pub fn accel_m_s2(&self) -> f64 {
        self.accel_m_s2
    }

    fn observe(&mut self, t_s: f64, c: DVec3, turns: bool) {
        if self.seen.len() == WINDOW {
            self.seen.remove(0);
        }
        self.seen.push((t_s, c));
        let n = self.seen.len() as f64;
        if self.seen.len() < 2 {
            return;
        }
        let tm = self.seen.iter().map(|o| o.0).sum::<f64>() / n;
        let cm = self.seen.iter().map(|o| o.1).sum::<DVec3>() / n;
        let (mut num, mut den) = (DVec3::ZERO, 0.0);
        for (t, c) in &self.seen {
            num += (*c - cm) * (t - tm);
            den += (t - tm) * (t - tm);
        }
        let lsq_m_s = if den > 0.0 { num / den } else { DVec3::ZERO };
        self.velocity_m_s = lsq_m_s;
        self.turn_rad_s = DVec3::ZERO;
        let n = self.seen.len();
        let mean_v = super::turn::mean_velocity;
        if turns && let Some((w, residual_m_s2)) = super::turn::steady_turn(&self.seen) {
            self.turn_rad_s = w;
            self.velocity_m_s = glam::DQuat::from_scaled_axis(w * (self.seen[n - 1].0 - tm)) * lsq_m_s;
            self.accel_m_s2 = residual_m_s2;
            return;
        }
        if n >= 4 {
            let h = n / 2;
            let (v0, t0) = mean_v(self.seen[0], self.seen[h - 1]);
            let (v1, t1) = mean_v(self.seen[h], self.seen[n - 1]);
            self.accel_m_s2 = if t1 > t0 { (v1 - v0).length() / (t1 - t0) } else { 0.0 };
        }
    }
}

/// The vehicle's knowledge of the moving obstacles.
#[derive(Clone, Debug)]
pub struct Tracker {
    /// The sensing range: an obstacle is seen when its surface is this close (m).
    pub range_m: f64,
    prediction: Prediction,
    tracks: Vec<Track>,
    /// The script, for the oracle and for sensing.
    script: Vec<MovingObstacle>,
}

impl Tracker {
    /// A tracker that has seen nothing yet.
    pub fn new(script: &[MovingObstacle], range_m: f64, prediction: Prediction) -> Self {
        Self {
            range_m,
            prediction,
            tracks: Vec::new(),
            script: script.to_vec(),
        }
    }

    /// One sensor reading from `pos_m` at `t_s`: the indices of obstacles
    /// whose tracks were confirmed by it (seen [`CONFIRM_OBSERVATIONS`] times).
    pub fn sense(&mut self, t_s: f64, pos_m: DVec3) -> Vec<usize> {
        let mut new = Vec::new();
        // A track whose obstacle should be in sight but is gone (it vanished,
        // or was moved away) is dropped.
        let (script, range_m) = (&self.script, self.range_m);
        self.tracks.retain(|t| {
            let o = &script[t.index];
            o.present(t_s) || t_s < o.appear_s() || pos_m.distance(t.center_at(t_s)) - o.radius_m > range_m
        });
        for (i, o) in self.script.iter().enumerate() {
            if !o.present(t_s) {
                continue;
            }
            let c = o.center_at(t_s);
            let visible = self.prediction == Prediction::Oracle || pos_m.distance(c) - o.radius_m <= self.range_m;
            if !visible {
                continue;
            }
            let turns = self.prediction == Prediction::TurnRate;
            match self.tracks.iter_mut().find(|t| t.index == i) {
                Some(t) => {
                    t.observe(t_s, c, turns);
                    if t.seen.len() == CONFIRM_OBSERVATIONS && !t.confirmed {
                        t.confirmed = true;
                        new.push(i);
                    }
                }
                None => {
                    let mut t = Track {
                        index: i,
                        radius_m: o.radius_m,
                        first_seen_s: t_s,
                        seen: Vec::with_capacity(WINDOW),
                        velocity_m_s: DVec3::ZERO,
                        turn_rad_s: DVec3::ZERO,
                        accel_m_s2: 0.0,
                        confirmed: false,
                    };
                    t.observe(t_s, c, turns);
                    if self.prediction == Prediction::Oracle {
                        t.confirmed = true;
                        new.push(i);
                    }
                    self.tracks.push(t);
                }
            }
        }
        new
    }

    /// Adds an obstacle to the world it senses (one moved there while
    /// flying); returns its index.
    pub fn push_script(&mut self, o: MovingObstacle) -> usize {
        self.script.push(o);
        self.script.len() - 1
    }

    /// Ends obstacle `index` at `t_s` (it was moved away).
    pub fn end_script(&mut self, index: usize, t_s: f64) {
        if let Some(o) = self.script.get_mut(index) {
            o.vanish_s = Some(t_s);
        }
    }

    /// The world it senses, as it stands now (the ground truth).
    pub fn script(&self) -> &[MovingObstacle] {
        &self.script
    }

    /// The obstacles seen so far (confirmed or not).
    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    /// Where known obstacle `track` will be at `t_s` (m), as this tracker foresees it.
    pub fn predict(&self, track: &Track, t_s: f64) -> DVec3 {
        match self.prediction {
            Prediction::ConstantVelocity | Prediction::TurnRate => track.center_at(t_s),
            Prediction::Oracle => self.script[track.index].center_at(t_s),
        }
    }

    /// The known obstacles as the replanner's predictions, from `t_s` on,
    /// their radii growing by `growth` times their speed per second of
    /// look-ahead and by the reachable tube of their observed acceleration
    /// plus `max_accel_m_s2` (not an oracle's).
    pub fn predicted(&self, t_s: f64, growth: f64, max_accel_m_s2: f64) -> Vec<super::remainder::Predicted> {
        let oracle = self.prediction == Prediction::Oracle;
        self.tracks
            .iter()
            .filter(|tr| tr.confirmed)
            .map(|tr| {
                // A steady turn is predicted as such: its speed's share of
                // the growth is the straight-on prediction's error, and
                // what its turn does not explain joins the tube.
                let turning = tr.turn_rad_s != DVec3::ZERO;
                super::remainder::Predicted {
                    radius_m: tr.radius_m,
                    c0_m: tr.center_at(t_s),
                    velocity_m_s: tr.velocity_at(t_s),
                    turn_rad_s: tr.turn_rad_s,
                    t0_s: t_s,
                    appear_s: self.script[tr.index].appear_s(),
                    script: oracle.then(|| self.script[tr.index].clone()),
                    growth_m_s: if oracle || turning {
                        0.0
                    } else {
                        growth * tr.velocity_m_s.length()
                    },
                    accel_m_s2: if oracle || turning { 0.0 } else { tr.accel_m_s2 },
                    tube_accel_m_s2: match (oracle, turning) {
                        (true, _) => 0.0,
                        (false, true) => tr.accel_m_s2 + max_accel_m_s2,
                        (false, false) => max_accel_m_s2,
                    },
                }
            })
            .collect()
    }

    /// The confirmed tracks' obstacle indices, in the order of [`Self::predicted`].
    pub fn confirmed_indices(&self) -> Vec<usize> {
        self.tracks
            .iter()
            .filter(|tr| tr.confirmed)
            .map(|tr| tr.index)
            .collect()
    }

    /// Whether known obstacle `track` will be there at `t_s` (an appearing
    /// obstacle the oracle knows of early is not there before its time).
    pub fn present(&self, track: &Track, t_s: f64) -> bool {
        self.script[track.index].present(t_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::moving::Motion;

    #[test]
    fn a_crossing_obstacle_is_seen_in_range_and_its_velocity_estimated() {
        let o = MovingObstacle {
            center_m: DVec3::new(20.0, 0.0, 5.0),
            radius_m: 1.0,
            motion: Some(Motion::Velocity {
                velocity_m_s: DVec3::new(-1.0, 0.5, 0.0),
            }),
            appear_s: None,
            vanish_s: None,
        };
        let mut t = Tracker::new(&[o], 8.0, Prediction::ConstantVelocity);
        let mut seen_at = None;
        for k in 0..200 {
            let ts = k as f64 * 0.1;
            if !t.sense(ts, DVec3::new(0.0, 0.0, 5.0)).is_empty() {
                seen_at = Some(ts);
            }
        }
        // The surface comes within 8 m when the centre is 9 m away: |(20 - t, 0.5 t)| = 9.
        let seen_at = seen_at.expect("seen");
        let c = DVec3::new(20.0 - seen_at, 0.5 * seen_at, 5.0);
        assert!(c.distance(DVec3::new(0.0, 0.0, 5.0)) <= 9.0 + 1e-9);
        let track = &t.tracks()[0];
        assert!((track.velocity_m_s() - DVec3::new(-1.0, 0.5, 0.0)).length() < 1e-9);
        assert!((t.predict(track, 30.0) - DVec3::new(-10.0, 15.0, 5.0)).length() < 1e-6);
    }
}
