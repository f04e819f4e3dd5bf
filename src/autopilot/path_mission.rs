//! A benchmark's path as an autopilot mission: the straight lines through
//! its points (SPSO's start, nodes and goal, as `plan --objective spso`
//! finds them), flown as they are. The mission: take-off from the ground
//! straight below the first point (the mission's home) up to it; a speed item at the cruise speed; a
//! waypoint at each further point; the end (hover at the last point, land
//! below it, or return to launch). No pick-up or release: a benchmark path
//! has none.
//!
//! The lines are checked as a nine-waypoint mission's are: an exact
//! clearance (UAV radius included) of at least the margin to every shape,
//! and the UAV radius and the margin above the terrain along every line. A
//! path that breaks either is refused with the segment: SPSO's cost checks
//! the terrain at the nodes only, so its best path may cut a hill between
//! two of them.

use glam::DVec3;

use super::mission::{End, Item, Mission, Options, cmd, set_acceptance_radii};
use crate::error::{Error, Result};
use crate::planning::Map;

/// The mission through `points` (at least two) on `map`.
pub fn through_points(map: &Map, points: &[DVec3], o: &Options) -> Result<Mission> {
    if !(o.margin_m.is_finite() && o.margin_m >= 0.0) {
        return Err(Error::invalid("margin_m", format!("must be >= 0, got {}", o.margin_m)));
    }
    o.reference.validate()?;
    if points.len() < 2 || points.iter().any(|p| !p.is_finite()) {
        return Err(Error::invalid("path", "needs at least two finite points"));
    }
    let plan_clearance_m = map.clearance_m(points, o.uav_radius_m);
    for (i, w) in points.windows(2).enumerate() {
        let clear = map.clearance_m(w, o.uav_radius_m);
        if clear < o.margin_m || !super::ground_lines::above_ground(w, map, o) {
            let why = if clear < o.margin_m {
                format!(
                    "keeps {clear:.3} m of clearance to the shapes, less than the margin of {:.3} m",
                    o.margin_m
                )
            } else {
                format!(
                    "comes closer to the terrain than the UAV radius and the margin ({:.3} m)",
                    o.uav_radius_m + o.margin_m
                )
            };
            return Err(Error::invalid(
                "path",
                format!(
                    "the line from point {} ({:.1}, {:.1}, {:.1}) to point {} {why}",
                    i + 1,
                    w[0].x,
                    w[0].y,
                    w[0].z,
                    i + 2
                ),
            ));
        }
    }
    let home = DVec3::new(points[0].x, points[0].y, map.ground_height_m(points[0].truncate()));
    let (first, last) = (points[0], points[points.len() - 1]);
    let p = &o.reference;
    let mut items = vec![
        // param1 pitch 0, param4 yaw unchanged.
        Item::at(cmd::NAV_TAKEOFF, [0.0, 0.0, 0.0, f64::NAN], first),
        // param1 speed type 1 (ground speed), param2 the speed, param3 throttle unchanged.
        Item::action(cmd::DO_CHANGE_SPEED, [1.0, p.cruise_speed_m_s, -1.0, 0.0]),
    ];
    // param1 hold time 0, param2 acceptance radius (set below), param3 pass radius 0, param4 yaw unchanged.
    items.extend(
        points[1..]
            .iter()
            .map(|w| Item::at(cmd::NAV_WAYPOINT, [0.0, 0.0, 0.0, f64::NAN], *w)),
    );
    let mut path = vec![home];
    path.extend_from_slice(points);
    match o.end {
        End::Hover => {}
        End::Land => {
            let below = DVec3::new(last.x, last.y, map.ground_height_m(last.truncate()));
            items.push(Item::at(cmd::NAV_LAND, [0.0, 0.0, 0.0, f64::NAN], below));
            path.push(below);
        }
        End::ReturnToLaunch => {
            items.push(Item::action(cmd::NAV_RETURN_TO_LAUNCH, [0.0; 4]));
            path.extend([DVec3::new(home.x, home.y, last.z), home]);
        }
    }
    let clearance_m = map.clearance_m(&path, o.uav_radius_m);
    if clearance_m < o.margin_m || !super::ground_lines::above_ground(&path[points.len()..], map, o) {
        return Err(Error::invalid(
            "end",
            format!(
                "the mission's path keeps {clearance_m:.3} m of clearance (margin {:.3} m), or its end's lines \
                 cross the ground: end with --end hover",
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
