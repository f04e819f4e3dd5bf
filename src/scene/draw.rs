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

/// A vertex of a lit triangle mesh (the terrain, the walls of shapes).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct MeshVertex {
    /// Position (m, world).
    pub position_m: [f32; 3],
    /// Unit normal (world); the shader lights both sides.
    pub normal: [f32; 3],
    /// Linear RGBA.
    pub color: [f32; 4],
}

/// A lit triangle mesh: vertices and their triangles as index triples.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// The vertices.
    pub vertices: Vec<MeshVertex>,
    /// Three indices into `vertices` a triangle.
    pub indices: Vec<u32>,
}

impl Mesh {
    /// The mean of its vertices (m, world): where it is sorted for blending.
    pub fn centroid_m(&self) -> glam::Vec3 {
        let sum: glam::Vec3 = self.vertices.iter().map(|v| glam::Vec3::from(v.position_m)).sum();
        sum / self.vertices.len().max(1) as f32
    }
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
    /// The terrain, drawn opaque and lit after the opaque spheres; the
    /// renderer draws its tiles in view ([`super::tile_mesh`]), each meshed once per step.
    pub terrain: Option<std::sync::Arc<crate::world::Terrain>>,
    /// Contour interval on the terrain (m); 0 draws none.
    pub contour_m: f32,
    /// Translucent meshes (walls of cylinders, boxes and no-fly zones),
    /// blended back to front after the translucent lines, before the
    /// translucent spheres.
    pub translucent_meshes: Vec<Mesh>,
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

    /// The translucent meshes merged into one, far to near for the eye at
    /// `eye_m` (by their centroids).
    pub fn translucent_meshes_back_to_front(&self, eye_m: glam::Vec3) -> Mesh {
        let mut order: Vec<&Mesh> = self.translucent_meshes.iter().collect();
        let d = |m: &Mesh| m.centroid_m().distance_squared(eye_m);
        order.sort_by(|a, b| d(b).total_cmp(&d(a)));
        let mut out = Mesh::default();
        for m in order {
            let first = out.vertices.len() as u32;
            out.vertices.extend_from_slice(&m.vertices);
            out.indices.extend(m.indices.iter().map(|k| k + first));
        }
        out
    }
}
