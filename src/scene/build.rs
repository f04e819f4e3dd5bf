//! Turns maps, plans, swarms and flights into [`DrawData`].
//!
//! Pure: takes core types, returns plain lists. The same builder serves the
//! window, the browser and the off-screen screenshots.

use glam::{DQuat, DVec3};

use super::camera::map_extent;
use super::draw::{DrawData, LineSegment, SphereInstance};
use super::palette;
use crate::model::VehicleParams;
use crate::model::rotors::rotor_positions_body_m;
use crate::planning::Map;

/// Line widths in physical pixels at scale 1 (multiplied by [`SceneBuilder::px_scale`]).
const PATH_PX: f32 = 4.0;
const GRID_PX: f32 = 1.0;
const AXIS_PX: f32 = 2.5;
const MARKER_PX: f32 = 3.0;
/// The diagonal of a map's extent (m) up to which mission markers keep
/// their size (about the paper's maps'); beyond it they grow with it.
const MARKER_SCALE_M: f32 = 40.0;
/// Shortest segment of a drawn trail (m): about two pixels in a map-sized
/// view (a 25 m map across 1000 px is 2.5 cm per pixel); a chord that long
/// leaves a 1 m turn by 0.3 mm, far below a pixel.
pub const TRAIL_STEP_M: f64 = 0.05;

fn f3(v: DVec3) -> [f32; 3] {
    v.as_vec3().to_array()
}

/// What to show of the map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapStyle {
    /// Draw the obstacles' UAV-radius safety shell.
    pub safety_shell: bool,
    /// Draw the ground grid and axes.
    pub grid: bool,
    /// Draw contour lines on the terrain.
    pub contours: bool,
}

impl Default for MapStyle {
    fn default() -> Self {
        Self {
            safety_shell: true,
            grid: true,
            contours: true,
        }
    }
}

/// Accumulates draw data for one frame.
#[derive(Clone, Debug)]
pub struct SceneBuilder {
    pub(super) data: DrawData,
    /// Multiplies every line width (1 at 96 dpi; 2 on a HiDPI screen or a large image).
    pub px_scale: f32,
}

impl SceneBuilder {
    /// An empty frame on the default background.
    pub fn new(px_scale: f32) -> Self {
        Self {
            data: DrawData {
                background: palette::background(),
                ..DrawData::default()
            },
            px_scale,
        }
    }

    /// Adds one line segment.
    /// Lines with any transparency go to the translucent list.
    pub fn line(&mut self, a: DVec3, b: DVec3, width_px: f32, color_a: [f32; 4], color_b: [f32; 4]) {
        let list = if color_a[3] < 0.999 || color_b[3] < 0.999 {
            &mut self.data.translucent_lines
        } else {
            &mut self.data.lines
        };
        list.push(LineSegment {
            a_m: f3(a),
            width_px: width_px * self.px_scale,
            b_m: f3(b),
            _pad: 0.0,
            color_a,
            color_b,
        });
    }

    /// Adds a polyline in one colour.
    pub fn polyline(&mut self, points: &[DVec3], width_px: f32, color: [f32; 4]) {
        for w in points.windows(2) {
            self.line(w[0], w[1], width_px, color, color);
        }
    }

    fn circle(&mut self, center: DVec3, radius: f64, axis_u: DVec3, axis_v: DVec3, width_px: f32, color: [f32; 4]) {
        let n = 32;
        let pts: Vec<DVec3> = (0..=n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                center + radius * (a.cos() * axis_u + a.sin() * axis_v)
            })
            .collect();
        self.polyline(&pts, width_px, color);
    }

    /// Obstacles (translucent, with the optional safety shell), mission markers,
    /// the climb from the take-off point, and the ground grid with axes.
    pub fn map(&mut self, map: &Map, uav_radius_m: f64, style: MapStyle) {
        for (i, o) in map.obstacles.iter().enumerate() {
            // Numbered from 0 as everywhere else (`obstacles[0]` in the map file,
            // "obstacle 0" in output and errors), just above each obstacle; the
            // paper's Figure 5 counts from 1.
            self.data.labels.push(super::draw::Label {
                anchor_m: f3(o.center_m + DVec3::new(0.0, 0.0, o.radius_m + uav_radius_m + 0.6)),
                text: i.to_string(),
                height_m: 0.7,
                width_px: 2.5 * self.px_scale,
                color: palette::srgb(120, 40, 30, 1.0),
            });
            self.data.translucent_spheres.push(SphereInstance {
                center_m: f3(o.center_m),
                radius_m: o.radius_m as f32,
                color: palette::obstacle(),
            });
            if style.safety_shell {
                self.data.translucent_spheres.push(SphereInstance {
                    center_m: f3(o.center_m),
                    radius_m: (o.radius_m + uav_radius_m) as f32,
                    color: palette::safety_shell(),
                });
            }
        }
        self.solids(map);
        if let Some(t) = &map.ground {
            // The terrain is the ground: drawn with or without the grid.
            self.data.terrain = Some(t.clone());
            let (low_m, high_m) = t.height_range_m();
            self.data.contour_m = if style.contours {
                super::contour_interval_m(high_m - low_m)
            } else {
                0.0
            };
        }
        if style.grid {
            self.grid(map);
        }
        let m = &map.mission;
        let [start_c, hold_c, release_c] = palette::markers();
        // Markers keep their size on the paper's maps and grow with a site.
        let (lo, hi) = map_extent(map);
        let k = f64::from((hi - lo).length() / MARKER_SCALE_M).max(1.0);
        // Start: a star (four crossed horizontal bars and a small ball; no
        // vertical bar, which would lie on the climb line).
        let r = 0.45 * k;
        for d in [
            DVec3::X,
            DVec3::Y,
            DVec3::new(1.0, 1.0, 0.0).normalize(),
            DVec3::new(1.0, -1.0, 0.0).normalize(),
        ] {
            self.line(m.start_m - r * d, m.start_m + r * d, MARKER_PX, start_c, start_c);
        }
        self.ball(m.start_m, 0.12 * k, start_c);
        // Hold: a square on the ground.
        let s = 0.45 * k;
        let corners = [(-s, -s), (s, -s), (s, s), (-s, s), (-s, -s)].map(|(x, y)| m.hold_m + DVec3::new(x, y, 0.0));
        self.polyline(&corners, MARKER_PX, hold_c);
        self.ball(m.hold_m, 0.12 * k, hold_c);
        // Release: a circle facing up.
        self.circle(m.release_m, 0.45 * k, DVec3::X, DVec3::Y, MARKER_PX, release_c);
        self.ball(m.release_m, 0.12 * k, release_c);
        // The climb from the ground.
        let climb = palette::agent();
        self.line(
            map.takeoff_m(),
            m.start_m,
            2.0,
            [climb[0], climb[1], climb[2], 0.8],
            [climb[0], climb[1], climb[2], 0.8],
        );
    }

    /// The moving obstacles there at `t_s`, where their script puts them
    /// then (violet, with the safety shell when `shell_m` > 0: the UAV radius).
    pub fn moving_obstacles(&mut self, obstacles: &[crate::planning::moving::MovingObstacle], t_s: f64, shell_m: f64) {
        for o in obstacles.iter().filter(|o| o.present(t_s)) {
            let c = o.center_at(t_s);
            self.data.translucent_spheres.push(SphereInstance {
                center_m: f3(c),
                radius_m: o.radius_m as f32,
                color: palette::moving_obstacle(),
            });
            if shell_m > 0.0 {
                self.data.translucent_spheres.push(SphereInstance {
                    center_m: f3(c),
                    radius_m: (o.radius_m + shell_m) as f32,
                    color: palette::safety_shell(),
                });
            }
        }
    }

    /// A translucent sphere (a range or a highlight).
    pub fn shell(&mut self, center: DVec3, radius_m: f64, color: [f32; 4]) {
        self.data.translucent_spheres.push(SphereInstance {
            center_m: f3(center),
            radius_m: radius_m as f32,
            color,
        });
    }

    /// A 1 m grid on the ground under the map's extent (plus 2 m), and the
    /// axes at the origin (on the terrain, the axes alone).
    fn grid(&mut self, map: &Map) {
        if map.ground.is_some() {
            self.axes(map.ground_height_m(glam::DVec2::ZERO));
            return;
        }
        let (lo, hi) = map_extent(map);
        let (x0, x1) = ((f64::from(lo.x) - 2.0).floor(), (f64::from(hi.x) + 2.0).ceil());
        let (y0, y1) = ((f64::from(lo.y) - 2.0).floor(), (f64::from(hi.y) + 2.0).ceil());
        let g = palette::grid();
        let mut x = x0;
        while x <= x1 {
            self.line(DVec3::new(x, y0, 0.0), DVec3::new(x, y1, 0.0), GRID_PX, g, g);
            x += 1.0;
        }
        let mut y = y0;
        while y <= y1 {
            self.line(DVec3::new(x0, y, 0.0), DVec3::new(x1, y, 0.0), GRID_PX, g, g);
            y += 1.0;
        }
        self.axes(0.0);
    }

    /// The axes at the origin, on the ground at `ground_m`.
    fn axes(&mut self, ground_m: f64) {
        let axes = [
            (DVec3::X, palette::srgb(200, 40, 40, 1.0)),
            (DVec3::Y, palette::srgb(40, 150, 40, 1.0)),
            (DVec3::Z, palette::srgb(40, 70, 200, 1.0)),
        ];
        // Lifted 2 cm so the axes do not z-fight with the grid lines under them.
        let lift = DVec3::new(0.0, 0.0, ground_m + 0.02);
        for (d, c) in axes {
            self.line(lift, lift + d * 2.0, AXIS_PX, c, c);
        }
    }

    /// An opaque ball.
    pub fn ball(&mut self, center: DVec3, radius_m: f64, color: [f32; 4]) {
        self.data.opaque_spheres.push(SphereInstance {
            center_m: f3(center),
            radius_m: radius_m as f32,
            color,
        });
    }

    /// The planned path, thick, with its waypoints as balls.
    pub fn planned_path(&mut self, reference_m: &[DVec3], waypoints_m: &[DVec3]) {
        self.polyline(reference_m, PATH_PX, palette::path());
        for w in waypoints_m {
            self.ball(*w, 0.14, palette::waypoint());
        }
    }

    /// Every agent's candidate path, faint, and the leaders' paths highlighted
    /// (alpha / rabbit gold, beta orange, delta purple).
    pub fn swarm(&mut self, agent_paths: &[Vec<DVec3>], leader_paths: &[Vec<DVec3>]) {
        for p in agent_paths {
            self.polyline(p, 1.5, palette::agent());
        }
        for (p, c) in leader_paths.iter().zip(palette::leaders()) {
            self.polyline(p, 3.0, c);
        }
    }

    /// The flown trail, coloured by tracking error (blue 0 -> red at `max_error_m`).
    /// Telemetry comes at 100 Hz, a few millimetres apart, far below a pixel;
    /// the trail keeps a point only once it is [`TRAIL_STEP_M`] from the last
    /// kept one (and always the last point), so a minute of flight is a few
    /// hundred segments instead of thousands of sub-pixel ones.
    pub fn trail(&mut self, points_m: &[DVec3], errors_m: &[f64], max_error_m: f64) {
        let n = points_m.len().min(errors_m.len());
        if n < 2 {
            return;
        }
        let mut last = 0;
        for k in 1..n {
            let far = points_m[k].distance_squared(points_m[last]) >= TRAIL_STEP_M * TRAIL_STEP_M;
            if far || k == n - 1 {
                self.line(
                    points_m[last],
                    points_m[k],
                    3.0,
                    palette::error_color(errors_m[last], max_error_m),
                    palette::error_color(errors_m[k], max_error_m),
                );
                last = k;
            }
        }
    }

    /// The quadcopter at `pos_m` with attitude `world_from_body`: body, four
    /// arms, rotor discs and, while held, the payload on its tether. Drawn
    /// `scale` times life size so it reads in a 20 m scene.
    pub fn quadcopter(
        &mut self,
        p: &VehicleParams,
        pos_m: DVec3,
        world_from_body: DQuat,
        payload_held: bool,
        scale: f64,
    ) {
        let frame = palette::airframe();
        self.ball(pos_m, p.mass.center_radius_m * 0.8 * scale, frame);
        let up = world_from_body * DVec3::Z;
        for r in rotor_positions_body_m(p) {
            let tip = pos_m + world_from_body * (r * scale);
            self.line(pos_m, tip, 4.0, frame, frame);
            let u = (world_from_body * r).normalize();
            let v = up.cross(u);
            self.circle(
                tip,
                p.rotor.propeller_radius_m * scale,
                u,
                v,
                2.0,
                palette::srgb(90, 90, 100, 1.0),
            );
        }
        if payload_held {
            let hang = pos_m - DVec3::Z * (0.3 * scale);
            self.line(pos_m, hang, 1.5, frame, frame);
            self.ball(hang, 0.07 * scale, palette::payload());
        }
    }

    /// The finished frame.
    pub fn finish(self) -> DrawData {
        self.data
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trail_keeps_its_ends_and_drops_sub_pixel_steps() {
        // 1001 points 1/64 m apart (exact in binary): every fourth is 6.25 cm on.
        let points: Vec<DVec3> = (0..=1000).map(|k| DVec3::new(k as f64 / 64.0, 0.0, 1.0)).collect();
        let errors: Vec<f64> = (0..=1000).map(|k| k as f64 * 1e-3).collect();
        let mut b = SceneBuilder::new(1.0);
        b.trail(&points, &errors, 1.0);
        let lines = b.finish().lines;
        // 15.6 m of trail in 6.25 cm steps: 250 segments, not 1000.
        assert_eq!(lines.len(), 250, "{}", lines.len());
        assert_eq!(lines[0].a_m, f3(points[0]));
        assert_eq!(lines.last().unwrap().b_m, f3(points[1000]));
        // A continuous chain, every step at least TRAIL_STEP_M but the last.
        for w in lines.windows(2) {
            assert_eq!(w[0].b_m, w[1].a_m);
            assert_eq!(w[0].color_b, w[1].color_a);
        }
        for l in &lines[..lines.len() - 1] {
            let d = glam::Vec3::from(l.a_m).distance(glam::Vec3::from(l.b_m));
            assert!(d >= TRAIL_STEP_M as f32 * 0.999 && d < 0.07, "{d}");
        }
        // The colour at the far end is the last point's error.
        assert_eq!(lines.last().unwrap().color_b, palette::error_color(1.0, 1.0));
    }
}
