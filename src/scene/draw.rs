//! Plain draw data: what one frame shows, as instances for the renderer.
//!
//! Built each frame from the app state (see [`super::build`]); the renderer
//! owns pipelines and buffers and only uploads and draws these lists. Colours
//! are linear RGB with straight alpha.

use bytemuck::{Pod, Zeroable};

/// A lit sphere (obstacles, markers, the quadcopter's body, the payload).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct SphereInstance {
    /// Centre (m, world).
    pub center_m: [f32; 3],
    /// Radius (m).
    pub radius_m: f32,
    /// Linear RGBA.
    pub color: [f32; 4],
}

/// A screen-space thick, anti-aliased line segment.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct LineSegment {
    /// Start (m, world).
    pub a_m: [f32; 3],
    /// Width in physical pixels.
    pub width_px: f32,
    /// End (m, world).
    pub b_m: [f32; 3],
    /// Padding for 16-byte alignment.
    pub _pad: f32,
    /// Linear RGBA at the start.
    pub color_a: [f32; 4],
    /// Linear RGBA at the end.
    pub color_b: [f32; 4],
}

/// A text label (digits) at a world point, turned to face the camera when drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// Centre of the text (m, world).
    pub anchor_m: [f32; 3],
    /// The text; digits are drawn, other characters leave a gap.
    pub text: String,
    /// Glyph height (m).
    pub height_m: f32,
    /// Stroke width (physical pixels).
    pub width_px: f32,
    /// Linear RGBA.
    pub color: [f32; 4],
}

/// Everything one frame draws.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DrawData {
    /// Background colour (linear RGBA).
    pub background: [f32; 4],
    /// Opaque spheres, drawn first with depth writes.
    pub opaque_spheres: Vec<SphereInstance>,
    /// Opaque lines, drawn after the opaque spheres, with depth writes.
    pub lines: Vec<LineSegment>,
    /// Translucent lines (the swarm, faint guides), drawn after the opaque
    /// lines without depth writes, so a bundle of them never hides what is inside it.
    pub translucent_lines: Vec<LineSegment>,
    /// Translucent spheres (obstacles, safety shells), drawn last, back to front.
    pub translucent_spheres: Vec<SphereInstance>,
    /// Labels (obstacle numbers), drawn as opaque strokes facing the camera.
    pub labels: Vec<Label>,
}

impl DrawData {
    /// The translucent spheres far to near for the eye at `eye_m`, the order
    /// they must be blended in. The renderer calls it once per prepared frame;
    /// nothing else sorts them.
    pub fn translucent_back_to_front(&self, eye_m: glam::Vec3) -> Vec<SphereInstance> {
        let mut sorted = self.translucent_spheres.clone();
        let d = |s: &SphereInstance| glam::Vec3::from_array(s.center_m).distance_squared(eye_m);
        sorted.sort_by(|a, b| d(b).total_cmp(&d(a)));
        sorted
    }
}
