//! What the 3D view shows this frame, as draw data: the map, every
//! algorithm's plan, the live swarm of the one shown, its flight at the
//! playback time, and the selection. Built fresh each frame from the session
//! (draw data flows one way: session -> [`DrawData`] -> renderer).

use glam::DVec3;

use super::edit::Selection;
use super::session::Session;
use crate::planning::PlanningProblem;
use crate::scene::compose::{add_flight, add_replan, add_swarm, add_wind_arrow};
use crate::scene::{DrawData, MapStyle, SceneBuilder, SphereInstance, palette, walls};

/// View toggles from the panel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewOptions {
    /// Draw the UAV-radius shell around each obstacle.
    pub safety_shell: bool,
    /// Keep drawing the swarm after the run finished.
    pub show_swarm: bool,
    /// Draw the quadcopter and its trail (when a flight exists).
    pub show_flight: bool,
    /// Draw contour lines on the terrain (where the map has one).
    pub contours: bool,
}

impl Default for ViewOptions {
    fn default() -> Self {
        Self {
            safety_shell: true,
            show_swarm: false,
            show_flight: true,
            contours: true,
        }
    }
}

/// Everything the 3D view shows this frame, gathered from the session once:
/// the map and results, the problem the live swarm is decoded on (the map as
/// it was at the last Plan), and the playback time, selection and toggles.
/// Each flight carries the airframe it flew with, so nothing is rebuilt per frame.
pub struct ViewModel<'a> {
    /// The model.
    pub session: &'a Session,
    /// The problem of the latest Plan.
    pub problem: Option<&'a PlanningProblem>,
    /// Playback time (s).
    pub t_s: f64,
    /// Selected obstacle or mission point.
    pub selection: Option<Selection>,
    /// View toggles.
    pub opts: ViewOptions,
    /// Physical pixels per point (line widths).
    pub px_scale: f32,
}

impl<'a> ViewModel<'a> {
    /// The view model of `session` at playback time `t_s`.
    pub fn new(session: &'a Session, t_s: f64, selection: Option<Selection>, opts: ViewOptions, px_scale: f32) -> Self {
        Self {
            session,
            problem: session.planned_problem(),
            t_s,
            selection,
            opts,
            px_scale,
        }
    }

    /// The draw data.
    pub fn draw_data(&self) -> DrawData {
        view_frame(self)
    }
}

/// The frame for the view.
fn view_frame(view: &ViewModel<'_>) -> DrawData {
    let ViewModel {
        session,
        problem,
        t_s,
        selection,
        opts,
        px_scale,
    } = *view;
    let mut b = SceneBuilder::new(px_scale);
    let style = MapStyle {
        safety_shell: opts.safety_shell,
        grid: true,
        contours: opts.contours,
    };
    b.map(&session.map, session.vehicle.uav_radius_m(), style);
    add_wind_arrow(&mut b, &session.map, glam::DVec3::from_array(session.wind().steady_m_s));
    let several = session.results.len() > 1;
    for (algo, r) in &session.results {
        if *algo == session.shown {
            continue;
        }
        if let Some(s) = &r.summary {
            b.polyline(&s.reference_m, 2.5, palette::algorithm(*algo));
        }
    }
    let uav = session.vehicle.uav_radius_m();
    b.moving_obstacles(
        &session.map.moving_obstacles,
        t_s,
        if opts.safety_shell { uav } else { 0.0 },
    );
    let live_flight = session.live.as_ref().filter(|l| l.algo == session.shown);
    if let Some(r) = session.results.get(&session.shown) {
        let live = r.summary.is_none() || opts.show_swarm;
        if let (true, Some(state), Some(problem)) = (live, &r.state, problem) {
            add_swarm(&mut b, problem, state);
        }
        if let Some(s) = &r.summary {
            match (&r.flight, opts.show_flight && t_s > 0.0) {
                // A live flight: what is flown so far, up to the playback time.
                _ if live_flight.is_some() && opts.show_flight => {
                    b.polyline(&s.reference_m, 2.0, palette::srgb(33, 102, 172, 0.35));
                    if let Some(l) = live_flight {
                        let shared = l.shared();
                        add_replan(&mut b, &shared.trace, &shared.report, t_s);
                        add_flight(&mut b, &l.vehicle, &shared.report, t_s);
                    }
                }
                (Some(f), true) => {
                    b.polyline(&s.reference_m, 2.0, palette::srgb(33, 102, 172, 0.35));
                    if let Some(trace) = &r.replan {
                        add_replan(&mut b, trace, f, t_s);
                    }
                    if let Some(v) = &r.flight_vehicle {
                        add_flight(&mut b, v, f, t_s);
                    }
                }
                _ => {
                    let color = if several {
                        palette::algorithm(session.shown)
                    } else {
                        palette::path()
                    };
                    b.polyline(&s.reference_m, 4.0, color);
                    for w in &s.waypoints_m {
                        b.ball(*w, 0.14, palette::waypoint());
                    }
                }
            }
        }
    }
    let mut data = b.finish();
    if let Some(sel) = selection {
        highlight(&mut data, session, sel);
    }
    data
}

fn highlight(data: &mut DrawData, session: &Session, sel: Selection) {
    let glow = palette::srgb(255, 200, 0, 0.35);
    let map = &session.map;
    // A shape's glow: its walls pushed out by the UAV radius and 0.1 m.
    let grow = session.vehicle.uav_radius_m() + 0.1;
    match sel {
        Selection::Cylinder(i) => {
            if let Some(c) = map.cylinders.get(i) {
                let top = c.top_m.unwrap_or(map.bounds.max_m.z);
                let (bottom, r) = (map.cylinder_bottom_m(c), c.radius_m + grow);
                data.translucent_meshes.push(walls::cylinder_walls(
                    c.center_xy_m,
                    r,
                    (bottom, top + grow),
                    c.top_m.is_some(),
                    glow,
                ));
            }
            return;
        }
        Selection::Box(i) => {
            if let Some(b) = map.boxes.get(i) {
                let grown = crate::world::Building {
                    half_extents_m: b.half_extents_m + DVec3::splat(grow),
                    ..*b
                };
                data.translucent_meshes.push(walls::box_walls(&grown.corners_m(), glow));
            }
            return;
        }
        Selection::NoFly(i) => {
            let zone = map.no_fly.get(i);
            if let Some((z, ring)) = zone.and_then(|z| Some((z, z.polygon_m("no_fly", map.geo.as_ref()).ok()?))) {
                let top = z.ceiling_m.unwrap_or(map.bounds.max_m.z);
                data.translucent_meshes
                    .push(walls::prism_walls(&ring, (z.floor_m, top), z.ceiling_m.is_some(), glow));
            }
            return;
        }
        _ => {}
    }
    let (c, r): (DVec3, f64) = match sel {
        Selection::Obstacle(i) => match session.map.obstacles.get(i) {
            Some(o) => (o.center_m, o.radius_m + session.vehicle.uav_radius_m() + 0.1),
            None => return,
        },
        Selection::Hold => (session.map.mission.hold_m, 0.6),
        Selection::Release => (session.map.mission.release_m, 0.6),
        Selection::Cylinder(_) | Selection::Box(_) | Selection::NoFly(_) => return,
    };
    data.translucent_spheres.push(SphereInstance {
        center_m: c.as_vec3().to_array(),
        radius_m: r as f32,
        color: glow,
    });
}
