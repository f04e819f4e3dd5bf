//! The orbit camera: yaw, pitch and distance around a target, Z up; its
//! screen basis, pixel projection and rays, dragging a point in the view
//! plane, and picking an obstacle under a pixel (parry3d ray casts).

use glam::{DVec3, Mat4, Vec3, Vec4Swizzles};
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::Ball;

use crate::planning::Map;

/// An orbit camera. Angles in radians; yaw 0 looks from +x, pitch > 0 from above.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// Point looked at (m, world).
    pub target_m: Vec3,
    /// Azimuth of the eye around the target, from +x toward +y (rad).
    pub yaw_rad: f32,
    /// Elevation of the eye above the target's horizontal plane (rad).
    pub pitch_rad: f32,
    /// Eye-to-target distance (m).
    pub distance_m: f32,
    /// Vertical field of view (rad).
    pub fov_y_rad: f32,
}

impl OrbitCamera {
    /// Pitch is kept inside this bound so the view never flips over the pole.
    pub const MAX_PITCH_RAD: f32 = 1.55;

    /// Frames the axis-aligned box `lo`..`hi` from the paper's usual 3D view
    /// angle (from the -x, -y side, 25 degrees up): as near as keeps each of
    /// its corners within a square view of the vertical field of view, and a margin,
    /// so a flat 1 km site fills the view as a small cube does.
    pub fn framing(lo: Vec3, hi: Vec3) -> Self {
        let mut cam = Self {
            target_m: 0.5 * (lo + hi),
            yaw_rad: (-125f32).to_radians(),
            pitch_rad: 25f32.to_radians(),
            distance_m: 1.0,
            fov_y_rad: 40f32.to_radians(),
        };
        let to_eye = (cam.eye_m() - cam.target_m).normalize();
        let (right, up) = cam.basis();
        let tan_half = (0.5 * cam.fov_y_rad).tan();
        // A corner at v from the target is at depth d - v.u, and off the
        // axis by v.right and v.up: inside a square view (the narrowest
        // window the app gives) for d >= v.u + max(|v.right|, |v.up|) / tan(fov / 2).
        let needed = (0..8)
            .map(|k| {
                let corner = Vec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                );
                let v = corner - cam.target_m;
                let along = v.dot(to_eye);
                along + v.dot(right).abs().max(v.dot(up).abs()) / tan_half
            })
            .fold(0.0f32, f32::max);
        cam.distance_m = (needed * 1.08).max(1.0);
        cam
    }

    /// Eye position (m, world).
    pub fn eye_m(&self) -> Vec3 {
        let p = self.pitch_rad.clamp(-Self::MAX_PITCH_RAD, Self::MAX_PITCH_RAD);
        self.target_m + self.distance_m * Vec3::new(p.cos() * self.yaw_rad.cos(), p.cos() * self.yaw_rad.sin(), p.sin())
    }

    /// World-to-clip transform for a viewport of `aspect` = width / height
    /// (wgpu clip space, depth 0..1).
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let view = glam::camera::rh::view::look_at_mat4(self.eye_m(), self.target_m, Vec3::Z);
        let near = (self.distance_m * 0.01).max(0.01);
        let proj = glam::camera::rh::proj::directx::perspective(
            self.fov_y_rad,
            aspect.max(1e-3),
            near,
            self.distance_m * 10.0 + 100.0,
        );
        proj * view
    }

    /// Pixel position (x right, y down) of a world point in a `width` x
    /// `height` image, or `None` behind the camera.
    pub fn project_px(&self, world_m: Vec3, width: u32, height: u32) -> Option<(f32, f32)> {
        let clip = self.view_proj(width as f32 / height as f32) * world_m.extend(1.0);
        if clip.w <= 0.0 {
            return None;
        }
        let ndc = clip.xyz() / clip.w;
        Some(((ndc.x + 1.0) * 0.5 * width as f32, (1.0 - ndc.y) * 0.5 * height as f32))
    }

    /// The ray through pixel (`x_px`, `y_px`): origin and unit direction (for picking).
    pub fn ray_through_px(&self, x_px: f32, y_px: f32, width: u32, height: u32) -> (Vec3, Vec3) {
        let inv = self.view_proj(width as f32 / height as f32).inverse();
        let ndc_x = 2.0 * x_px / width as f32 - 1.0;
        let ndc_y = 1.0 - 2.0 * y_px / height as f32;
        let near = inv.project_point3(Vec3::new(ndc_x, ndc_y, 0.0));
        let far = inv.project_point3(Vec3::new(ndc_x, ndc_y, 1.0));
        (near, (far - near).normalize())
    }

    /// The camera's right and up unit vectors in the world (the screen's x
    /// and y directions; up has no roll, right is horizontal).
    pub fn basis(&self) -> (Vec3, Vec3) {
        let forward = (self.target_m - self.eye_m()).normalize_or(Vec3::X);
        let right = forward.cross(Vec3::Z).normalize_or(Vec3::X);
        (right, right.cross(forward))
    }

    /// Radius (px) of the disc a ball of `radius_m` at `center_m` covers in a
    /// view `height_px` tall, measured on the view axis: the focal length in
    /// pixels times the tangent of the ball's angular radius. Off the axis a
    /// perspective view draws it larger, by up to about 1.5 in the corners of
    /// a 16:9 view at 40 degrees. Infinite when the eye is inside the ball.
    pub fn projected_radius_px(&self, center_m: Vec3, radius_m: f32, height_px: u32) -> f32 {
        let d = self.eye_m().distance(center_m);
        if d <= radius_m {
            return f32::INFINITY;
        }
        let focal_px = 0.5 * height_px.max(1) as f32 / (0.5 * self.fov_y_rad).tan();
        let s = radius_m / d;
        focal_px * s / (1.0 - s * s).sqrt()
    }

    /// Moves `point_m` in the plane facing the camera by a drag of
    /// (`dx_px`, `dy_px`) pixels (y down) in a view `height_px` tall, so that
    /// it stays under the pointer.
    pub fn drag_in_view_plane(&self, point_m: DVec3, dx_px: f32, dy_px: f32, height_px: u32) -> DVec3 {
        let (right, up) = self.basis();
        let depth_m = (point_m.as_vec3() - self.eye_m()).length();
        let metres_per_px = 2.0 * depth_m * (0.5 * self.fov_y_rad).tan() / height_px.max(1) as f32;
        point_m + ((right * dx_px - up * dy_px) * metres_per_px).as_dvec3()
    }

    /// The static shape of `map` under pixel (`x_px`, `y_px`) of a `width`
    /// x `height` view: the nearest hit of the view ray with the spheres,
    /// cylinders and boxes, through the shapes' own ray casts, else with
    /// the no-fly zones (one looks through them to what they hold).
    pub fn pick_shape(
        &self,
        map: &Map,
        x_px: f32,
        y_px: f32,
        width: u32,
        height: u32,
    ) -> Option<crate::world::SolidId> {
        let (origin, dir) = self.ray_through_px(x_px, y_px, width, height);
        let (origin, dir) = (origin.as_dvec3(), dir.as_dvec3().normalize_or(DVec3::X));
        // A no-fly zone only where the ray meets nothing else: the shapes
        // inside and behind its translucent walls stay within reach.
        let nearest = |zones: bool| {
            map.solids()
                .iter()
                .filter(|s| matches!(s.id, crate::world::SolidId::NoFly(_)) == zones)
                .filter_map(|s| s.ray_hit_m(origin, dir, 1e5).map(|t| (s.id, t)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(id, _)| id)
        };
        nearest(false).or_else(|| nearest(true))
    }

    /// The obstacle of `map` under pixel (`x_px`, `y_px`) of a `width` x
    /// `height` view: the nearest hit of the view ray with the obstacle balls.
    pub fn pick_obstacle(&self, map: &Map, x_px: f32, y_px: f32, width: u32, height: u32) -> Option<usize> {
        let (origin, dir) = self.ray_through_px(x_px, y_px, width, height);
        let ray = Ray::new(origin.as_dvec3(), dir.as_dvec3());
        map.obstacles
            .iter()
            .enumerate()
            .filter_map(|(i, o)| {
                let local = Ray::new(ray.origin - o.center_m, ray.dir);
                Ball::new(o.radius_m)
                    .cast_local_ray(&local, 1e4, true)
                    .map(|toi| (i, toi))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }
}

/// The box that holds everything worth framing on a map: obstacles, mission
/// points, the take-off point, the shapes and the terrain within the bounds
/// (what [`OrbitCamera::framing`] is given).
pub fn map_extent(map: &Map) -> (Vec3, Vec3) {
    let mut lo = map.takeoff_m();
    let mut hi = lo;
    for p in [map.mission.start_m, map.mission.hold_m, map.mission.release_m] {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    for o in &map.obstacles {
        lo = lo.min(o.center_m - DVec3::splat(o.radius_m));
        hi = hi.max(o.center_m + DVec3::splat(o.radius_m));
    }
    if let Some(t) = &map.ground {
        let (a, b) = t.footprint_m();
        let (low_m, high_m) = t.height_range_m();
        // The terrain within the bounds, at its heights.
        let (a, b) = (a.max(map.bounds.min_m.truncate()), b.min(map.bounds.max_m.truncate()));
        lo = lo.min(a.extend(low_m));
        hi = hi.max(b.extend(high_m));
    }
    // Open-topped cylinders and zones frame up to the top of the rest, not
    // to their stand-in tops far above.
    let top_m = hi.z;
    for s in map.shaped_solids() {
        let (a, b) = s.aabb_m();
        lo = lo.min(a);
        hi = hi.max(b.min(DVec3::new(b.x, b.y, map.bounds.max_m.z.min(top_m.max(a.z)))));
    }
    (lo.as_vec3(), hi.as_vec3())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projected_radius_matches_a_projected_tangent_point() {
        let cam = OrbitCamera::framing(Vec3::ZERO, Vec3::new(10.0, 10.0, 10.0));
        let (right, _) = cam.basis();
        for r in [0.05f32, 0.5, 2.0] {
            let (cx, cy) = cam.project_px(cam.target_m, 1280, 720).unwrap();
            // The silhouette's edge seen from the eye: the tangent point, whose
            // projection is at tan(angular radius) from the centre.
            let d = cam.distance_m;
            let edge = cam.target_m + right * (r * d / (d * d - r * r).sqrt());
            let (ex, ey) = cam.project_px(edge, 1280, 720).unwrap();
            let projected = (ex - cx).hypot(ey - cy);
            let ours = cam.projected_radius_px(cam.target_m, r, 720);
            assert!(
                (ours - projected).abs() < 1e-3 * projected.max(1.0),
                "r {r}: {ours} vs {projected}"
            );
        }
        // Twice as tall a view, twice the pixels; inside the ball, unbounded.
        let a = cam.projected_radius_px(cam.target_m, 1.0, 720);
        assert!((cam.projected_radius_px(cam.target_m, 1.0, 1440) - 2.0 * a).abs() < 1e-3 * a);
        assert_eq!(cam.projected_radius_px(cam.eye_m(), 0.1, 720), f32::INFINITY);
    }

    #[test]
    fn framing_keeps_every_corner_in_view_and_fills_it() {
        for (lo, hi) in [
            (Vec3::ZERO, Vec3::splat(10.0)),
            (Vec3::new(1.0, 1.0, 49.0), Vec3::new(1045.0, 879.0, 367.0)),
            (Vec3::new(-5.0, -5.0, 0.0), Vec3::new(95.0, 75.0, 50.0)),
        ] {
            let cam = OrbitCamera::framing(lo, hi);
            for (w, h) in [(1280u32, 720u32), (720, 720)] {
                let (mut x0, mut x1, mut y0, mut y1) = (f32::MAX, f32::MIN, f32::MAX, f32::MIN);
                for k in 0..8 {
                    let c = Vec3::new(
                        if k & 1 == 0 { lo.x } else { hi.x },
                        if k & 2 == 0 { lo.y } else { hi.y },
                        if k & 4 == 0 { lo.z } else { hi.z },
                    );
                    let (x, y) = cam.project_px(c, w, h).unwrap();
                    (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
                }
                let (w, h) = (w as f32, h as f32);
                let span = format!("{lo} {hi} in {w} x {h}: {x0} {x1} {y0} {y1}");
                assert!(x0 >= 0.0 && x1 <= w && y0 >= 0.0 && y1 <= h, "{span}");
                // Near enough that the box spans most of a square view's height or width.
                let fill = ((y1 - y0) / h).max((x1 - x0) / w);
                assert!(fill > if w == h { 0.75 } else { 0.45 }, "{span}");
            }
        }
    }

    #[test]
    fn target_projects_to_the_centre_and_rays_come_back() {
        let cam = OrbitCamera::framing(Vec3::ZERO, Vec3::new(10.0, 10.0, 10.0));
        let (x, y) = cam.project_px(cam.target_m, 800, 600).unwrap();
        assert!((x - 400.0).abs() < 1e-3 && (y - 300.0).abs() < 1e-3);
        let (o, d) = cam.ray_through_px(400.0, 300.0, 800, 600);
        let to_target = (cam.target_m - o).normalize();
        assert!(d.dot(to_target) > 0.9999);
        // Up in the world is up on the screen.
        let (_, y_up) = cam.project_px(cam.target_m + Vec3::Z, 800, 600).unwrap();
        assert!(y_up < 300.0);
    }

    #[test]
    fn basis_is_orthonormal_and_matches_the_projection() {
        let cam = OrbitCamera::framing(Vec3::ZERO, Vec3::new(10.0, 20.0, 5.0));
        let (right, up) = cam.basis();
        let forward = (cam.target_m - cam.eye_m()).normalize();
        assert!((right.length() - 1.0).abs() < 1e-6 && (up.length() - 1.0).abs() < 1e-6);
        assert!(right.dot(up).abs() < 1e-6 && right.dot(forward).abs() < 1e-6 && up.dot(forward).abs() < 1e-6);
        assert!(right.z.abs() < 1e-6, "no roll");
        let (cx, cy) = cam.project_px(cam.target_m, 800, 600).unwrap();
        let (rx, ry) = cam.project_px(cam.target_m + right, 800, 600).unwrap();
        let (ux, uy) = cam.project_px(cam.target_m + up, 800, 600).unwrap();
        assert!(rx > cx && (ry - cy).abs() < 1e-3, "right is +x on screen");
        assert!(uy < cy && (ux - cx).abs() < 1e-3, "up is -y on screen");
    }

    #[test]
    fn a_dragged_point_follows_the_pointer() {
        let cam = OrbitCamera::framing(Vec3::ZERO, Vec3::new(10.0, 10.0, 10.0));
        let p = DVec3::new(4.0, 6.0, 5.0);
        let (x0, y0) = cam.project_px(p.as_vec3(), 800, 600).unwrap();
        let moved = cam.drag_in_view_plane(p, 40.0, -25.0, 600);
        let (x1, y1) = cam.project_px(moved.as_vec3(), 800, 600).unwrap();
        // Exact at the view centre; within a pixel here, 1 m off it.
        assert!(
            (x1 - x0 - 40.0).abs() < 1.0 && (y1 - y0 + 25.0).abs() < 1.0,
            "{x0},{y0} -> {x1},{y1}"
        );
    }

    #[test]
    fn picking_takes_the_nearest_ball_on_the_ray() {
        let mut map = Map::builtin(1, 0.0).unwrap();
        let cam = OrbitCamera::framing(Vec3::ZERO, Vec3::new(10.0, 10.0, 10.0));
        let (eye, target) = (cam.eye_m().as_dvec3(), cam.target_m.as_dvec3());
        map.obstacles.truncate(2);
        // Two balls on the line of sight through the centre: the near one wins.
        map.obstacles[0].center_m = eye + 0.7 * (target - eye);
        map.obstacles[1].center_m = eye + 0.4 * (target - eye);
        for o in &mut map.obstacles {
            o.radius_m = 0.5;
        }
        assert_eq!(cam.pick_obstacle(&map, 400.0, 300.0, 800, 600), Some(1));
        assert_eq!(cam.pick_obstacle(&map, 5.0, 5.0, 800, 600), None);
        // A box nearer still on the same line of sight is picked as a shape;
        // a no-fly zone there is looked through.
        let at = eye + 0.2 * (target - eye);
        map.boxes.push(crate::world::Building {
            center_m: at,
            half_extents_m: DVec3::splat(0.3),
            yaw_deg: 30.0,
        });
        let id = cam.pick_shape(&map, 400.0, 300.0, 800, 600);
        assert_eq!(id, Some(crate::world::SolidId::Box(0)));
        map.boxes.clear();
        map.cylinders.push(crate::world::Cylinder {
            center_xy_m: at.truncate(),
            radius_m: 0.2,
            bottom_m: Some(at.z - 1.0),
            top_m: Some(at.z + 1.0),
        });
        assert_eq!(
            cam.pick_shape(&map, 400.0, 300.0, 800, 600),
            Some(crate::world::SolidId::Cylinder(0))
        );
        map.cylinders.clear();
        map.no_fly.push(crate::world::NoFlyZone {
            name: None,
            polygon_xy_m: Some(vec![
                at.truncate() - 1.0,
                at.truncate() + glam::DVec2::new(1.0, -1.0),
                at.truncate() + 1.0,
            ]),
            polygon_lat_lon_deg: None,
            floor_m: 0.0,
            ceiling_m: None,
        });
        assert_eq!(
            cam.pick_shape(&map, 400.0, 300.0, 800, 600),
            Some(crate::world::SolidId::Obstacle(1))
        );
        assert_eq!(cam.pick_shape(&map, 5.0, 5.0, 800, 600), None);
    }
}
