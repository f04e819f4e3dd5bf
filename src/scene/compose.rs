//! Whole frames for the stages a user looks at: the map, the swarm mid-run,
//! the plan, and the flight at a given time.

use glam::DVec3;

use super::build::{MapStyle, SceneBuilder};
use super::draw::DrawData;
use crate::error::{Error, Result};
use crate::model::VehicleParams;
use crate::optim::State;
use crate::planning::path::{OBJECTIVE_SAMPLES_PER_SEGMENT, spline_into};
use crate::planning::{Map, PlanSummary, PlanningProblem};
use crate::sim::FlightReport;
use crate::sim::replan::ReplanTrace;

/// What a frame shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Obstacles, mission markers, grid.
    Scene,
    /// The optimiser's population mid-run: every agent's path, leaders highlighted.
    Swarm,
    /// The planned path and its waypoints.
    Path,
    /// The quadcopter at a time of the flight, with its trail.
    Flight,
    /// The planned curve beside the straight lines of its exported mission.
    Mission,
}

impl std::str::FromStr for Stage {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "scene" => Ok(Stage::Scene),
            "swarm" => Ok(Stage::Swarm),
            "path" => Ok(Stage::Path),
            "flight" => Ok(Stage::Flight),
            "mission" => Ok(Stage::Mission),
            _ => Err(Error::invalid(
                "stage",
                format!("unknown stage {s:?}; use scene, swarm, path, flight or mission"),
            )),
        }
    }
}

/// Error above which the trail is drawn fully red (m).
pub const TRAIL_RED_AT_M: f64 = 0.15;
/// The quadcopter is drawn this many times life size so it reads in the scene.
pub const QUAD_DRAW_SCALE: f64 = 3.0;

/// A polyline of the spline through nine waypoints at the objective's resolution (cheap, for swarms).
pub fn coarse_path(waypoints_m: &[DVec3; 9]) -> Vec<DVec3> {
    let mut out = Vec::with_capacity(65);
    for leg in [&waypoints_m[..=4], &waypoints_m[4..]] {
        let skip_first = !out.is_empty();
        let mut first = true;
        spline_into(leg, OBJECTIVE_SAMPLES_PER_SEGMENT, &mut |s| {
            if !(first && skip_first) {
                out.push(s.pos_m);
            }
            first = false;
        });
    }
    out
}

/// The map alone (its static obstacles: a frame with a time places the moving ones).
pub fn scene_frame(map: &Map, uav_radius_m: f64, px_scale: f32) -> SceneBuilder {
    let mut b = SceneBuilder::new(px_scale);
    b.map(map, uav_radius_m, MapStyle::default());
    b
}

/// The swarm of `state` on `problem`'s map.
pub fn swarm_frame(problem: &PlanningProblem, state: &State, px_scale: f32) -> DrawData {
    let mut b = scene_frame(problem.map(), problem.uav_radius_m(), px_scale);
    add_swarm(&mut b, problem, state);
    b.finish()
}

/// Adds every agent's path of `state`, leaders highlighted.
pub fn add_swarm(b: &mut SceneBuilder, problem: &PlanningProblem, state: &State) {
    let agents: Vec<Vec<DVec3>> = state
        .population
        .positions
        .iter()
        .map(|x| coarse_path(&problem.waypoints(x)))
        .collect();
    let leaders: Vec<Vec<DVec3>> = state
        .leaders
        .positions()
        .iter()
        .map(|x| coarse_path(&problem.waypoints(x)))
        .collect();
    b.swarm(&agents, &leaders);
}

/// The plan on its map.
pub fn path_frame(map: &Map, uav_radius_m: f64, plan: &PlanSummary, px_scale: f32) -> DrawData {
    let mut b = scene_frame(map, uav_radius_m, px_scale);
    b.planned_path(&plan.reference_m, &plan.waypoints_m);
    b.finish()
}

/// The plan (faint) and the straight lines an autopilot flies for it
/// (`mission_path_m`, from the take-off point), their waypoints as balls.
pub fn mission_frame(
    map: &Map,
    uav_radius_m: f64,
    plan: &PlanSummary,
    mission_path_m: &[DVec3],
    px_scale: f32,
) -> DrawData {
    let mut b = scene_frame(map, uav_radius_m, px_scale);
    b.polyline(&plan.reference_m, 3.0, super::palette::srgb(33, 102, 172, 0.6));
    b.polyline(mission_path_m, 4.0, super::palette::mission());
    for p in mission_path_m {
        b.ball(*p, 0.16, super::palette::mission());
    }
    b.finish()
}

/// The flight at `t_s`: the plan faint, the trail so far coloured by error,
/// the quadcopter at its pose and the payload while held; the moving
/// obstacles where they are then, and with replanning its `trace`.
pub fn flight_frame(
    map: &Map,
    vehicle: &VehicleParams,
    plan: &PlanSummary,
    flight: &FlightReport,
    trace: Option<&ReplanTrace>,
    t_s: f64,
    px_scale: f32,
) -> DrawData {
    let mut b = scene_frame(map, vehicle.uav_radius_m(), px_scale);
    // The plan as a faint guide, so the trail reads on top of it.
    let guide = super::palette::srgb(33, 102, 172, 0.35);
    b.polyline(&plan.reference_m, 2.0, guide);
    b.moving_obstacles(&map.moving_obstacles, t_s, vehicle.uav_radius_m());
    if let Some(trace) = trace {
        add_replan(&mut b, trace, flight, t_s);
    }
    add_flight(&mut b, vehicle, flight, t_s);
    b.finish()
}

/// Adds what replanning did up to `t_s`: the committed reference (the one
/// the flight ended with, or flies now when live), a marker at the join of
/// each replan triggered by then (teal adopted, red a stop, small grey
/// kept, failed or late), the sensing range around the vehicle, and (live)
/// each tracked obstacle's predicted tube: its predicted centres as a line
/// and faint spheres of its predicted size every half second.
pub fn add_replan(b: &mut SceneBuilder, trace: &ReplanTrace, flight: &FlightReport, t_s: f64) {
    b.polyline(&trace.reference_m, 2.5, super::palette::replanned());
    for tube in &trace.tubes {
        let centres: Vec<DVec3> = tube.spheres_m.iter().map(|s| s.0).collect();
        b.polyline(&centres, 2.0, super::palette::predicted_tube_line());
        for &(c, r) in tube.spheres_m.iter().skip(1) {
            b.shell(c, r, super::palette::predicted_tube());
        }
    }
    for e in trace.replans.iter().filter(|e| e.t_s <= t_s) {
        let (color, radius_m) = match e.outcome.as_str() {
            "adopted" | "escape" => (super::palette::replanned(), 0.18),
            "stop" => (super::palette::stop(), 0.18),
            // Kept (not better by the margin), failed or late: a small grey mark.
            _ => (super::palette::srgb(120, 120, 120, 1.0), 0.1),
        };
        b.ball(DVec3::from_array(e.join_m), radius_m, color);
    }
    if let Some(row) = flight.telemetry.iter().take_while(|r| r.t_s <= t_s).last() {
        b.shell(row.pos_m, trace.sensing_range_m, super::palette::sensing_range());
    }
}

/// Adds the trail up to `t_s` coloured by tracking error, and the quadcopter
/// at its pose then (with the payload while held).
pub fn add_flight(b: &mut SceneBuilder, vehicle: &VehicleParams, flight: &FlightReport, t_s: f64) {
    let rows: Vec<_> = flight.telemetry.iter().take_while(|r| r.t_s <= t_s).collect();
    let points: Vec<DVec3> = rows.iter().map(|r| r.pos_m).collect();
    let errors: Vec<f64> = rows.iter().map(|r| r.pos_m.distance(r.ref_m)).collect();
    b.trail(&points, &errors, TRAIL_RED_AT_M);
    if let Some(last) = rows.last() {
        let held = last.mass_kg > vehicle.mass_properties(false).mass_kg + 1e-9;
        b.quadcopter(vehicle, last.pos_m, last.world_from_body, held, QUAD_DRAW_SCALE);
    }
}

/// The wind arrow: just above the middle of what the map draws (its
/// obstacles and mission points), pointing where the air goes, 0.5 m long
/// per m/s (at least 1 m, at most 40 % of that extent's width),
/// with a head in the horizontal plane. Nothing for still air. Returns the
/// arrow's tail and tip (m).
pub fn add_wind_arrow(b: &mut SceneBuilder, map: &Map, wind_world_m_s: DVec3) -> Option<(DVec3, DVec3)> {
    let speed = wind_world_m_s.length();
    if speed.is_nan() || speed <= 1e-6 {
        return None;
    }
    let (lo, hi) = super::camera::map_extent(map);
    let (lo, hi) = (lo.as_dvec3(), hi.as_dvec3());
    let width = (hi - lo).truncate().length();
    let length = (0.5 * speed).clamp(1.0, (0.4 * width).max(1.0));
    let dir = wind_world_m_s / speed;
    let centre = DVec3::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), hi.z + 1.5);
    let (tail, tip) = (centre - 0.5 * length * dir, centre + 0.5 * length * dir);
    let color = super::palette::wind();
    b.polyline(&[tail, tip], 5.0, color);
    // The head: two strokes 25 degrees off the shaft, a quarter of its length.
    let side = dir.cross(DVec3::Z).try_normalize().unwrap_or(DVec3::Y);
    let back = -dir * (0.25 * length * 25f64.to_radians().cos());
    let across = side * (0.25 * length * 25f64.to_radians().sin());
    b.polyline(&[tip + back + across, tip, tip + back - across], 5.0, color);
    Some((tail, tip))
}

#[cfg(test)]
mod wind_arrow_tests {
    use super::*;

    #[test]
    fn the_wind_arrow_points_downwind_and_scales_with_speed() {
        let map = Map::builtin(1, 0.3).unwrap();
        let mut b = SceneBuilder::new(1.0);
        assert!(
            add_wind_arrow(&mut b, &map, DVec3::ZERO).is_none(),
            "no arrow in still air"
        );
        let (tail, tip) = add_wind_arrow(&mut b, &map, DVec3::new(0.0, 6.0, 0.0)).unwrap();
        let shaft = tip - tail;
        assert!(
            (shaft.normalize() - DVec3::Y).length() < 1e-12,
            "points where the air goes"
        );
        assert!((shaft.length() - 3.0).abs() < 1e-12, "0.5 m per m/s");
        let (_, hi) = crate::scene::map_extent(&map);
        assert!(tail.z > f64::from(hi.z), "above the map");
        assert_eq!(b.finish().lines.len(), 3, "a shaft and two head strokes");
    }
}

#[cfg(test)]
mod replan_drawing_tests {
    use super::*;
    use crate::scene::palette;
    use crate::sim::replan::ReplanEvent;

    fn trace() -> ReplanTrace {
        let event = |t_s: f64, outcome: &str, x: f64| ReplanEvent {
            t_s,
            trigger: "new_obstacle".into(),
            evaluations: 10,
            wall_ms: 1.0,
            join_t_s: t_s + 0.5,
            join_m: [x, 0.0, 5.0],
            late: false,
            outcome: outcome.into(),
            predicted_clearance_m: 1.0,
            join_jump: 0.0,
            from_hover: false,
            watchdog: false,
        };
        ReplanTrace {
            replans: vec![
                event(1.0, "adopted", 1.0),
                event(2.0, "stop", 2.0),
                event(9.0, "adopted", 3.0),
            ],
            reference_m: vec![DVec3::ZERO, DVec3::new(0.0, 0.0, 5.0), DVec3::new(4.0, 0.0, 5.0)],
            sensing_range_m: 8.0,
            stops: 1,
            tubes: Vec::new(),
        }
    }

    #[test]
    fn a_replanning_flight_draws_its_reference_joins_stops_and_sensing_range() {
        let mut flight = crate::sim::FlightReport::empty();
        flight.telemetry.push(crate::sim::TelemetryRow {
            t_s: 0.0,
            pos_m: DVec3::new(0.5, 0.0, 5.0),
            vel_m_s: DVec3::ZERO,
            ref_m: DVec3::ZERO,
            mass_kg: 3.0,
            world_from_body: glam::DQuat::IDENTITY,
            motor_rad_s: [0.0; 4],
            energy_j: 0.0,
            hover_thrust: None,
        });
        let mut b = SceneBuilder::new(1.0);
        add_replan(&mut b, &trace(), &flight, 5.0);
        let d = b.finish();
        let teal = palette::replanned();
        assert_eq!(
            d.lines.iter().filter(|l| l.color_a == teal).count(),
            2,
            "the reference's two segments"
        );
        // Triggered by 5 s: the adopted one (teal) and the stop (red); not the one at 9 s.
        let balls: Vec<_> = d.opaque_spheres.iter().map(|s| (s.center_m[0], s.color)).collect();
        assert_eq!(balls, vec![(1.0, teal), (2.0, palette::stop())]);
        let range: Vec<_> = d.translucent_spheres.iter().collect();
        assert_eq!(range.len(), 1);
        assert_eq!(
            (range[0].radius_m, range[0].center_m),
            (8.0, [0.5, 0.0, 5.0]),
            "around the vehicle"
        );
        // Live, each tracked obstacle's tube: a line through its centres and
        // a faint sphere of its predicted size at each later time.
        let mut t = trace();
        t.tubes = vec![crate::sim::replan::remainder::PredictedTube {
            obstacle: 0,
            spheres_m: vec![(DVec3::ZERO, 0.5), (DVec3::X, 0.6), (DVec3::new(2.0, 0.0, 0.0), 0.8)],
        }];
        let mut b = SceneBuilder::new(1.0);
        add_replan(&mut b, &t, &flight, 5.0);
        let d = b.finish();
        let tube: Vec<_> = d
            .translucent_spheres
            .iter()
            .filter(|s| s.color == palette::predicted_tube())
            .map(|s| (s.center_m[0], s.radius_m))
            .collect();
        assert_eq!(tube, vec![(1.0, 0.6), (2.0, 0.8)]);
        let line = palette::predicted_tube_line();
        assert_eq!(d.translucent_lines.iter().filter(|l| l.color_a == line).count(), 2);
    }

    #[test]
    fn moving_obstacles_are_drawn_where_their_script_puts_them_and_only_while_there() {
        use crate::planning::moving::{Motion, MovingObstacle};
        let o = MovingObstacle {
            center_m: DVec3::new(0.0, 0.0, 2.0),
            radius_m: 0.5,
            motion: Some(Motion::Velocity {
                velocity_m_s: DVec3::new(1.0, 0.0, 0.0),
            }),
            appear_s: Some(1.0),
            vanish_s: Some(4.0),
        };
        let at = |t: f64| {
            let mut b = SceneBuilder::new(1.0);
            b.moving_obstacles(std::slice::from_ref(&o), t, 0.377);
            b.finish().translucent_spheres
        };
        assert!(at(0.5).is_empty(), "not there before it appears");
        assert!(at(4.0).is_empty(), "gone once it vanished");
        let s = at(2.0);
        assert_eq!(s.len(), 2, "the sphere and its safety shell");
        assert_eq!(s[0].center_m, [2.0, 0.0, 2.0]);
        assert_eq!(s[0].color, palette::moving_obstacle());
        assert!((s[1].radius_m - 0.877).abs() < 1e-6);
    }
}
