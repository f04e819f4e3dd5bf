//! A plan as an autopilot mission: MAVLink mission items in the local frame,
//! with waypoints placed along the planned curve so that the straight lines
//! an autopilot flies between them keep the plan's safety margin.
//!
//! The mission: take-off to the start waypoint's height; a speed item at the
//! cruise speed; waypoints along the leg to the hold point; the pick-up
//! (on the ground: a waypoint above the hold point, a landing, the gripper's
//! grab, a timed wait, a take-off; above the ground: a waypoint there, the
//! winch lowered, the grab, a timed hover, the winch raised); waypoints
//! along the leg to the release point; a waypoint there, the gripper's
//! release, a timed hover; the end (hover there, land below, or return to
//! launch).
//!
//! Waypoints are chosen greedily among the dense reference's samples: from
//! each, the farthest sample that the straight line reaches with an exact
//! clearance (the project's collision code, UAV radius included) of at least
//! the margin, staying within [`MAX_DEVIATION_M`] of the curve in between.
//! The whole exported path, climbs, descents and the end included, is then
//! measured exactly; a plan that cannot keep the margin is refused with the
//! reason. Each waypoint's acceptance radius is the largest ball around it,
//! up to [`MAX_ACCEPTANCE_M`] and half of each adjacent segment, that keeps
//! the margin, so the corner an autopilot cuts inside it stays clear.

use glam::DVec3;

use crate::error::{Error, Result};
use crate::planning::Map;
use crate::planning::path::{HOLD_INDEX, MISSION_WAYPOINTS, mission_legs};
use crate::sim::ReferenceParams;
use crate::world::distance_to_polyline_m;

pub use super::mavlink::{GRIPPER_GRAB, GRIPPER_RELEASE, WINCH_RELATIVE_LENGTH, cmd, frame};

/// How far the exported lines may stray from the planned curve (m).
pub const MAX_DEVIATION_M: f64 = 0.25;
/// The largest acceptance radius given to a waypoint (m).
pub const MAX_ACCEPTANCE_M: f64 = 1.0;
/// The smallest acceptance radius given (m): a waypoint that sits exactly on
/// the margin still gets one (autopilots read 0 as "use the default").
pub const MIN_ACCEPTANCE_M: f64 = 0.01;
/// A hold point lower than this is on the ground: the vehicle lands there (m).
pub const GROUND_HOLD_M: f64 = 0.05;
/// Acceptance radius at the stops (hold and release points) (m).
pub const STOP_ACCEPTANCE_M: f64 = 0.1;

/// One mission item, with its position in the map's local frame (m,
/// east-north-up) when it has one; `params` are MAVLink's param1-4.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Item {
    /// MAV_CMD.
    pub command: u16,
    /// param1-4 (NaN where MAVLink means "unchanged" or "default", as a yaw).
    pub params: [f64; 4],
    /// Where (local, m); `None` for items without a position (DO_*, RTL, a delay).
    pub pos_m: Option<DVec3>,
}

impl Item {
    /// The MAVLink frame of the item: relative altitude with a position, none without.
    pub fn frame(&self) -> u8 {
        if self.pos_m.is_some() {
            frame::GLOBAL_RELATIVE_ALT
        } else {
            frame::MISSION
        }
    }

    pub(super) fn at(command: u16, params: [f64; 4], pos_m: DVec3) -> Self {
        Self {
            command,
            params,
            pos_m: Some(pos_m),
        }
    }

    pub(super) fn action(command: u16, params: [f64; 4]) -> Self {
        Self {
            command,
            params,
            pos_m: None,
        }
    }
}

/// How a mission ends after the release.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    /// Hover at the release point (the autopilot loiters; the default).
    Hover,
    /// Land straight below the release point.
    Land,
    /// Return to launch: straight to above the take-off point at the
    /// release point's height, then down.
    ReturnToLaunch,
}

impl std::str::FromStr for End {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "hover" => Ok(End::Hover),
            "land" => Ok(End::Land),
            "rtl" => Ok(End::ReturnToLaunch),
            _ => Err(Error::invalid("end", format!("use hover, land or rtl, got {s:?}"))),
        }
    }
}

/// What a mission is built from besides the waypoints.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Clearance the exported path must keep beyond the UAV radius (m).
    pub margin_m: f64,
    /// The UAV's collision radius (m).
    pub uav_radius_m: f64,
    /// Speeds and pauses (the cruise speed and the pick-up and release times).
    pub reference: ReferenceParams,
    /// The end.
    pub end: End,
}

/// A mission and what its export measured.
#[derive(Clone, Debug)]
pub struct Mission {
    /// The items, in order.
    pub items: Vec<Item>,
    /// The take-off point on the ground (local, m): the mission's home.
    pub home_m: DVec3,
    /// Cruise speed (m/s).
    pub cruise_speed_m_s: f64,
    /// The path the items fly, as straight lines (local, m), from the home.
    pub path_m: Vec<DVec3>,
    /// Exact clearance of that path: centre distance - radius - UAV radius (m).
    pub clearance_m: f64,
    /// The margin it was built to keep (m).
    pub margin_m: f64,
    /// Exact clearance of the planned curve the waypoints were taken from (m).
    pub plan_clearance_m: f64,
    /// Smallest and largest acceptance radius given (m).
    pub acceptance_m: (f64, f64),
}

impl Mission {
    /// Number of NAV_WAYPOINT items.
    pub fn waypoint_count(&self) -> usize {
        self.items.iter().filter(|i| i.command == cmd::NAV_WAYPOINT).count()
    }
}

/// Whether the lines through `corners` keep `need_m` of clearance, stay above
/// the ground, and pass within [`MAX_DEVIATION_M`] of every sample in `between`.
fn keeps(corners: &[DVec3], between: &[DVec3], map: &Map, o: &Options) -> bool {
    super::ground_lines::above_ground(corners, map, o)
        && map.clearance_m(corners, o.uav_radius_m) >= o.margin_m
        && between
            .iter()
            .all(|p| distance_to_polyline_m(corners, *p) <= MAX_DEVIATION_M)
}

/// The samples of `curve` (from `curve[0]`, which is taken) that straight
/// lines join while keeping the margin: greedy, each time the farthest
/// sample reachable before the first that is not. Fails when even the next
/// sample is out of reach: the curve itself breaks the margin there.
fn along(curve: &[DVec3], map: &Map, o: &Options) -> Result<Vec<DVec3>> {
    let mut out = vec![curve[0]];
    let mut i = 0;
    while i + 1 < curve.len() {
        let mut best = None;
        for j in i + 1..curve.len() {
            if keeps(&[curve[i], curve[j]], &curve[i + 1..j], map, o) {
                best = Some(j);
            } else if best.is_some() {
                break;
            }
        }
        let Some(j) = best else {
            if !super::ground_lines::above_ground(&curve[i..=i + 1], map, o) {
                return Err(Error::invalid(
                    "plan",
                    format!(
                        "the planned curve near ({:.2}, {:.2}, {:.2}) m comes closer to the terrain than the UAV radius \
                         and the margin ({:.3} m): plan again or export with a smaller margin",
                        curve[i].x,
                        curve[i].y,
                        curve[i].z,
                        o.uav_radius_m + o.margin_m
                    ),
                ));
            }
            let c = map.clearance_m(&curve[i..=i + 1], o.uav_radius_m);
            return Err(Error::invalid(
                "plan",
                format!(
                    "the planned curve near ({:.2}, {:.2}, {:.2}) m keeps {c:.3} m of clearance, less than the \
                     margin of {:.3} m a mission must keep: plan again (cma-es keeps it) or export with a smaller margin",
                    curve[i].x, curve[i].y, curve[i].z, o.margin_m
                ),
            ));
        };
        out.push(curve[j]);
        i = j;
    }
    Ok(out)
}

/// Where a leg meets a stop on the ground vertically: among the curve's
/// samples going away from the stop (`away[0]` is the stop), the farthest
/// one `p` such that the stop, the point above it at `p`'s height and `p`
/// keep the margin. Returns that point above the stop and the index of `p`.
fn vertical_at_stop(away: &[DVec3], map: &Map, o: &Options) -> Result<(DVec3, usize)> {
    let stop = away[0];
    let mut best = None;
    for j in 1..away.len() {
        let above = DVec3::new(stop.x, stop.y, away[j].z);
        if keeps(&[stop, above, away[j]], &away[1..j], map, o) {
            best = Some((above, j));
        } else if best.is_some() {
            break;
        }
    }
    best.ok_or_else(|| {
        Error::invalid(
            "plan",
            format!(
                "no vertical line from the hold point ({:.2}, {:.2}, {:.2}) m keeps the margin of {:.3} m",
                stop.x, stop.y, stop.z, o.margin_m
            ),
        )
    })
}

fn waypoint(pos_m: DVec3) -> Item {
    // param1 hold time 0, param2 acceptance radius (set later), param3 pass radius 0, param4 yaw: unchanged.
    Item::at(cmd::NAV_WAYPOINT, [0.0, 0.0, 0.0, f64::NAN], pos_m)
}

/// The mission of nine waypoints on `map` (the first, fifth and ninth at
/// the map's start, hold and release points).
pub fn build(map: &Map, waypoints_m: &[DVec3; MISSION_WAYPOINTS], o: &Options) -> Result<Mission> {
    if !(o.margin_m.is_finite() && o.margin_m >= 0.0) {
        return Err(Error::invalid("margin_m", format!("must be >= 0, got {}", o.margin_m)));
    }
    o.reference.validate()?;
    let [to_hold, to_release] = mission_legs(waypoints_m);
    // The samples at the stops are the stops themselves (the spline's last
    // sample lands on its waypoint only to rounding).
    let snapped = |leg: &crate::planning::path::SampledLeg, first: DVec3, last: DVec3| -> Vec<DVec3> {
        let mut v: Vec<DVec3> = leg.positions().collect();
        v[0] = first;
        if let Some(l) = v.last_mut() {
            *l = last;
        }
        v
    };
    let leg1 = snapped(&to_hold, waypoints_m[0], waypoints_m[HOLD_INDEX]);
    let leg2 = snapped(&to_release, waypoints_m[HOLD_INDEX], waypoints_m[MISSION_WAYPOINTS - 1]);
    let curve: Vec<DVec3> = leg1.iter().chain(leg2.iter().skip(1)).copied().collect();
    let plan_clearance_m = map.clearance_m(&curve, o.uav_radius_m);
    let (start, hold, release) = (
        waypoints_m[0],
        waypoints_m[HOLD_INDEX],
        waypoints_m[MISSION_WAYPOINTS - 1],
    );
    let home = map.takeoff_m();
    let p = &o.reference;
    let mut items = vec![
        // param1 pitch 0, param4 yaw unchanged.
        Item::at(cmd::NAV_TAKEOFF, [0.0, 0.0, 0.0, f64::NAN], start),
        // param1 speed type 1 (ground speed), param2 the speed, param3 throttle unchanged.
        Item::action(cmd::DO_CHANGE_SPEED, [1.0, p.cruise_speed_m_s, -1.0, 0.0]),
    ];
    let mut path = vec![home, start];
    let on_ground = hold.z < GROUND_HOLD_M;
    // Leg 1, to the hold point.
    if on_ground {
        let back: Vec<DVec3> = leg1.iter().rev().copied().collect();
        let (above, k) = vertical_at_stop(&back, map, o)?;
        let wps = along(&leg1[..leg1.len() - k], map, o)?;
        for w in &wps[1..] {
            items.push(waypoint(*w));
        }
        items.push(waypoint(above));
        // param4 yaw unchanged; the landing point is the hold point.
        items.push(Item::at(cmd::NAV_LAND, [0.0, 0.0, 0.0, f64::NAN], hold));
        path.extend_from_slice(&wps[1..]);
        path.extend([above, hold]);
        items.push(Item::action(cmd::DO_GRIPPER, [1.0, GRIPPER_GRAB, 0.0, 0.0]));
        items.push(Item::action(cmd::NAV_DELAY, [p.hold_pause_s, -1.0, -1.0, -1.0]));
    } else {
        let wps = along(&leg1, map, o)?;
        for w in &wps[1..] {
            items.push(waypoint(*w));
        }
        path.extend_from_slice(&wps[1..]);
        items.push(Item::action(cmd::DO_WINCH, [1.0, WINCH_RELATIVE_LENGTH, hold.z, 0.0]));
        items.push(Item::action(cmd::DO_GRIPPER, [1.0, GRIPPER_GRAB, 0.0, 0.0]));
        items.push(Item::at(cmd::NAV_LOITER_TIME, [p.hold_pause_s, 0.0, 0.0, 0.0], hold));
        items.push(Item::action(cmd::DO_WINCH, [1.0, WINCH_RELATIVE_LENGTH, -hold.z, 0.0]));
    }
    // Leg 2, to the release point.
    let from = if on_ground {
        let (above, k) = vertical_at_stop(&leg2, map, o)?;
        items.push(Item::at(cmd::NAV_TAKEOFF, [0.0, 0.0, 0.0, f64::NAN], above));
        path.push(above);
        k
    } else {
        0
    };
    let wps = along(&leg2[from..], map, o)?;
    let skip = usize::from(!on_ground); // above the ground, the hold point was the last waypoint
    for w in &wps[skip..] {
        items.push(waypoint(*w));
        path.push(*w);
    }
    items.push(Item::action(cmd::DO_GRIPPER, [1.0, GRIPPER_RELEASE, 0.0, 0.0]));
    items.push(Item::at(
        cmd::NAV_LOITER_TIME,
        [p.release_pause_s, 0.0, 0.0, 0.0],
        release,
    ));
    match o.end {
        End::Hover => {}
        End::Land => {
            let below = DVec3::new(release.x, release.y, 0.0);
            items.push(Item::at(cmd::NAV_LAND, [0.0, 0.0, 0.0, f64::NAN], below));
            path.push(below);
        }
        End::ReturnToLaunch => {
            items.push(Item::action(cmd::NAV_RETURN_TO_LAUNCH, [0.0; 4]));
            path.extend([DVec3::new(home.x, home.y, release.z), home]);
        }
    }
    let clearance_m = map.clearance_m(&path, o.uav_radius_m);
    if clearance_m < o.margin_m {
        return Err(Error::invalid(
            "end",
            format!(
                "the mission's path keeps {clearance_m:.3} m of clearance, less than the margin of {:.3} m \
                 (the end's straight lines cross an obstacle): end with --end hover",
                o.margin_m
            ),
        ));
    }
    let acceptance_m = set_acceptance_radii(&mut items, map, o);
    Ok(Mission {
        items,
        home_m: home,
        cruise_speed_m_s: p.cruise_speed_m_s,
        path_m: path,
        clearance_m,
        margin_m: o.margin_m,
        plan_clearance_m,
        acceptance_m,
    })
}

/// Gives each waypoint the largest acceptance radius, up to
/// [`MAX_ACCEPTANCE_M`] and half of each adjacent segment, whose ball keeps
/// the margin (at least [`MIN_ACCEPTANCE_M`]); a waypoint where the vehicle
/// stops (the next item is not a waypoint) gets [`STOP_ACCEPTANCE_M`].
/// Returns the smallest and largest given.
pub(super) fn set_acceptance_radii(items: &mut [Item], map: &Map, o: &Options) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    let mut prev: Option<DVec3> = None;
    for i in 0..items.len() {
        let Some(p) = items[i].pos_m else { continue };
        if items[i].command == cmd::NAV_WAYPOINT {
            let next = items
                .get(i + 1)
                .filter(|it| it.command == cmd::NAV_WAYPOINT)
                .and_then(|it| it.pos_m);
            let r = match next {
                None => STOP_ACCEPTANCE_M,
                Some(next) => {
                    let half = 0.5 * next.distance(p).min(prev.map_or(f64::INFINITY, |q| q.distance(p)));
                    let ball = map.clearance_m(&[p], o.uav_radius_m) - o.margin_m;
                    MAX_ACCEPTANCE_M.min(half).min(ball).max(MIN_ACCEPTANCE_M)
                }
            };
            items[i].params[1] = r;
            lo = lo.min(r);
            hi = hi.max(r);
        }
        prev = Some(p);
    }
    (lo, hi)
}
