//! A mission's items flown through the simulator, as an autopilot flies
//! them: straight lines between waypoints, the corners taken at the speed
//! that an arc inside each waypoint's acceptance radius allows
//! (v^2 <= a_lat r / tan(turn / 2)), and a stop at every item that stops
//! the vehicle (a landing, a take-off's end, a timed wait, the gripper, the
//! last waypoint). A take-off climbs straight up, a landing flies level to
//! above its point and descends, a return to launch flies level to above
//! the home and descends. The payload is picked up at a gripper grab and
//! released at a gripper release; the winch is not modelled (the grab takes
//! the payload). A speed item sets the cruise speed of the legs after it.

use glam::DVec3;

use super::mission::{GRIPPER_GRAB, Item, cmd};
use crate::error::{Error, Result};
use crate::model::VehicleParams;
use crate::planning::Map;
use crate::planning::path::{PathSample, SampledLeg};
use crate::sim::{FlightConfig, FlightReport, MissionReference, PayloadStage, Stage, fly_mission_reference};

/// Spacing of the samples along a straight line (m): the reference is
/// built from samples, so a corner's change of direction spans one.
const SAMPLE_M: f64 = 0.2;
/// Corners closer than this are one (m): positions read back from latitude
/// and longitude differ from the ones written by about a nanometre, and a
/// take-off's or a landing's level part is often nothing at all; a segment
/// of that length would have no meaningful direction.
const MERGE_M: f64 = 1e-3;
/// The speeds a mission may ask for (m/s): the reference's cruise-speed limits.
const SPEEDS_M_S: (f64, f64) = crate::sim::reference::SPEED_ACCEL_RANGE;
/// The longest pause an item may ask for (s): param1 of a waypoint's hold,
/// a loiter or a delay; the same limit as the reference's own pauses.
pub const MAX_PAUSE_S: f64 = 600.0;

/// The legs and pauses of a mission's items, from `home_m`.
pub fn stages(items: &[Item], home_m: DVec3, cruise_speed_m_s: f64) -> Result<Vec<Stage>> {
    let (lo, hi) = SPEEDS_M_S;
    if !(cruise_speed_m_s.is_finite() && (lo..=hi).contains(&cruise_speed_m_s)) {
        return Err(Error::invalid(
            "cruise_speed_m_s",
            format!("must be in [{lo}, {hi}] m/s, got {cruise_speed_m_s:?}"),
        ));
    }
    let mut b = Builder {
        stages: Vec::new(),
        leg: vec![(home_m, 0.0)],
        cruise: cruise_speed_m_s,
        home_m,
    };
    for (k, it) in items.iter().enumerate() {
        let name = || format!("items[{k}]");
        let need = || {
            it.pos_m
                .ok_or_else(|| Error::invalid(name(), format!("command {} needs a position", it.command)))
        };
        match it.command {
            cmd::NAV_WAYPOINT => {
                let p = need()?;
                let hold_s = pause(k, it.params[0])?;
                b.leg.push((p, it.params[1]));
                if hold_s > 0.0 {
                    b.stop();
                    b.stages.push(Stage::Pause(hold_s));
                }
            }
            cmd::NAV_TAKEOFF => {
                let p = need()?;
                let here = b.here();
                b.stop();
                b.leg.push((DVec3::new(here.x, here.y, p.z), 0.0));
                b.leg.push((p, 0.0));
                b.stop();
            }
            cmd::NAV_LAND => {
                let p = need()?;
                let here = b.here();
                b.leg.push((DVec3::new(p.x, p.y, here.z), 0.0));
                b.leg.push((p, 0.0));
                b.stop();
            }
            cmd::NAV_LOITER_TIME => {
                let p = need()?;
                let wait_s = pause(k, it.params[0])?;
                b.leg.push((p, 0.0));
                b.stop();
                b.stages.push(Stage::Pause(wait_s));
            }
            cmd::NAV_DELAY => {
                let wait_s = pause(k, it.params[0])?;
                b.stop();
                b.stages.push(Stage::Pause(wait_s));
            }
            cmd::NAV_RETURN_TO_LAUNCH => {
                let here = b.here();
                let home = b.home_m;
                b.leg.push((DVec3::new(home.x, home.y, here.z), 0.0));
                b.leg.push((home, 0.0));
                b.stop();
            }
            cmd::DO_CHANGE_SPEED => {
                let v = it.params[1];
                let (lo, hi) = SPEEDS_M_S;
                if !(v.is_finite() && (lo..=hi).contains(&v)) {
                    return Err(Error::invalid(
                        format!("{}.param2", name()),
                        format!("speed must be in [{lo}, {hi}] m/s, got {v:?}"),
                    ));
                }
                b.cruise = v;
            }
            cmd::DO_GRIPPER => {
                b.stop();
                b.stages.push(Stage::Payload(if it.params[1] == GRIPPER_GRAB {
                    PayloadStage::Held
                } else {
                    PayloadStage::Released
                }));
            }
            cmd::DO_WINCH => {}
            c => {
                return Err(Error::invalid(
                    format!("{}.command", name()),
                    format!(
                        "MAV_CMD {c} is not flown: the simulator flies waypoints, take-off, landing, loiter time, \
                         delay, return to launch, speed, gripper and winch items"
                    ),
                ));
            }
        }
    }
    b.stop();
    Ok(b.stages)
}

/// An item's param1 as a pause (s): finite, 0..=[`MAX_PAUSE_S`].
fn pause(k: usize, param1: f64) -> Result<f64> {
    if param1.is_finite() && (0.0..=MAX_PAUSE_S).contains(&param1) {
        Ok(param1)
    } else {
        Err(Error::invalid(
            format!("items[{k}].param1"),
            format!("a wait must be 0..{MAX_PAUSE_S} s, got {param1}"),
        ))
    }
}

struct Builder {
    stages: Vec<Stage>,
    /// The current leg's corners with their acceptance radii (m).
    leg: Vec<(DVec3, f64)>,
    cruise: f64,
    home_m: DVec3,
}

impl Builder {
    fn here(&self) -> DVec3 {
        self.leg.last().map_or(self.home_m, |(p, _)| *p)
    }

    /// Ends the current leg (the vehicle stops at its last corner) and starts the next there.
    fn stop(&mut self) {
        let here = self.here();
        if self.leg.len() > 1 {
            let corners = std::mem::take(&mut self.leg);
            self.stages.push(Stage::Leg {
                leg: straight_leg(&corners),
                cruise_speed_m_s: self.cruise,
            });
        }
        self.leg = vec![(here, 0.0)];
    }
}

/// A leg along straight lines through `corners`, sampled every
/// [`SAMPLE_M`]; at an inner corner of turn angle theta and acceptance
/// radius r the curvature is tan(theta / 2) / r, the arc that fits the
/// radius, which sets the corner's speed limit.
fn straight_leg(corners: &[(DVec3, f64)]) -> SampledLeg {
    let pts: Vec<(DVec3, f64)> = corners.iter().copied().fold(Vec::new(), |mut v: Vec<(DVec3, f64)>, c| {
        if v.last().is_none_or(|l| l.0.distance(c.0) > MERGE_M) {
            v.push(c);
        }
        v
    });
    let mut samples = Vec::new();
    if pts.len() < 2 {
        if let Some(&(p, _)) = pts.first() {
            samples.push(PathSample {
                pos_m: p,
                tangent: DVec3::Z,
                curvature_per_m: DVec3::ZERO,
            });
        }
        return SampledLeg { samples };
    }
    for i in 0..pts.len() - 1 {
        let (a, b) = (pts[i].0, pts[i + 1].0);
        let dir = (b - a).normalize();
        // The corner at `a`: its turn, for the curvature at its sample.
        let corner = if i > 0 {
            let before = (a - pts[i - 1].0).normalize();
            let cos = before.dot(dir).clamp(-1.0, 1.0);
            let theta = cos.acos();
            let r = pts[i].1.max(1e-3);
            let normal = (dir - before).normalize_or_zero();
            normal * ((0.5 * theta).tan() / r)
        } else {
            DVec3::ZERO
        };
        let n = ((a.distance(b) / SAMPLE_M).ceil() as usize).max(1);
        for s in 0..n {
            samples.push(PathSample {
                pos_m: a.lerp(b, s as f64 / n as f64),
                tangent: dir,
                curvature_per_m: if s == 0 { corner } else { DVec3::ZERO },
            });
        }
        if i + 2 == pts.len() {
            samples.push(PathSample {
                pos_m: b,
                tangent: dir,
                curvature_per_m: DVec3::ZERO,
            });
        }
    }
    SampledLeg { samples }
}

/// Flies a mission's local items on `map` from its take-off point: the
/// reference of [`stages`] with `cfg`'s limits, flown and measured as any
/// mission (clearance against the map's obstacles included).
pub fn fly_items(
    vehicle: &VehicleParams,
    map: &Map,
    items: &[Item],
    cruise_speed_m_s: f64,
    cfg: &FlightConfig,
) -> Result<(FlightReport, MissionReference)> {
    let reference = MissionReference::from_stages(stages(items, map.takeoff_m(), cruise_speed_m_s)?, &cfg.reference)?;
    let report = fly_mission_reference(vehicle, map, &reference, cfg)?;
    Ok((report, reference))
}
