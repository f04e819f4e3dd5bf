//! The orbit camera: yaw, pitch and distance around a target, Z up.

use glam::{Mat4, Vec3, Vec4Swizzles};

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
    /// angle (from the -x, -y side, 25 degrees up).
    pub fn framing(lo: Vec3, hi: Vec3) -> Self {
        let fov_y_rad = 40f32.to_radians();
        let radius = 0.5 * (hi - lo).length();
        Self {
            target_m: 0.5 * (lo + hi),
            yaw_rad: (-125f32).to_radians(),
            pitch_rad: 25f32.to_radians(),
            distance_m: radius / (0.5 * fov_y_rad).sin() * 1.12,
            fov_y_rad,
        }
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
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
