//! Stroke digits for labels (obstacle numbers), drawn as line segments facing the camera.

use glam::Vec3;

use super::draw::{Label, LineSegment};

/// Seven-segment strokes of a digit in a 0..1 x 0..2 cell: (x0, y0, x1, y1).
fn digit_strokes(d: char) -> &'static [(f32, f32, f32, f32)] {
    const A: (f32, f32, f32, f32) = (0.0, 2.0, 1.0, 2.0);
    const B: (f32, f32, f32, f32) = (1.0, 2.0, 1.0, 1.0);
    const C: (f32, f32, f32, f32) = (1.0, 1.0, 1.0, 0.0);
    const D: (f32, f32, f32, f32) = (0.0, 0.0, 1.0, 0.0);
    const E: (f32, f32, f32, f32) = (0.0, 1.0, 0.0, 0.0);
    const F: (f32, f32, f32, f32) = (0.0, 2.0, 0.0, 1.0);
    const G: (f32, f32, f32, f32) = (0.0, 1.0, 1.0, 1.0);
    match d {
        '0' => &[A, B, C, D, E, F],
        // A one is a single centred stroke, so "1" labels sit on their anchor.
        '1' => &[(0.5, 2.0, 0.5, 0.0)],
        '2' => &[A, B, G, E, D],
        '3' => &[A, B, G, C, D],
        '4' => &[F, G, B, C],
        '5' => &[A, F, G, C, D],
        '6' => &[A, F, G, E, C, D],
        '7' => &[A, B, C],
        '8' => &[A, B, C, D, E, F, G],
        '9' => &[A, B, C, D, F, G],
        _ => &[],
    }
}

/// Line segments that spell `label.text` (digits) centred on its anchor, in
/// the plane of the camera's `right` and `up` unit vectors.
pub fn label_segments(label: &Label, right: Vec3, up: Vec3) -> Vec<LineSegment> {
    let h = label.height_m;
    let cell_w = 0.5 * h;
    let advance = 0.8 * h;
    let n = label.text.chars().count() as f32;
    let origin = Vec3::from_array(label.anchor_m) - right * (0.5 * (advance * n - (advance - cell_w))) - up * (0.5 * h);
    let mut out = Vec::new();
    for (i, ch) in label.text.chars().enumerate() {
        let base = origin + right * (advance * i as f32);
        for &(x0, y0, x1, y1) in digit_strokes(ch) {
            let a = base + right * (x0 * cell_w) + up * (y0 * 0.5 * h);
            let b = base + right * (x1 * cell_w) + up * (y1 * 0.5 * h);
            out.push(LineSegment {
                a_m: a.to_array(),
                width_px: label.width_px,
                b_m: b.to_array(),
                _pad: 0.0,
                color_a: label.color,
                color_b: label.color,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digits_have_their_seven_segment_strokes() {
        let l = Label {
            anchor_m: [0.0; 3],
            text: "80".into(),
            height_m: 1.0,
            width_px: 2.0,
            color: [1.0; 4],
        };
        assert_eq!(label_segments(&l, Vec3::X, Vec3::Z).len(), 7 + 6);
        let segs = label_segments(&l, Vec3::X, Vec3::Z);
        // Centred on the anchor.
        let xs: Vec<f32> = segs.iter().flat_map(|s| [s.a_m[0], s.b_m[0]]).collect();
        let (lo, hi) = xs
            .iter()
            .fold((f32::MAX, f32::MIN), |(lo, hi), x| (lo.min(*x), hi.max(*x)));
        assert!((lo + hi).abs() < 1e-5, "{lo} {hi}");
        let one = Label { text: "1".into(), ..l };
        let s = label_segments(&one, Vec3::X, Vec3::Z);
        assert_eq!(s.len(), 1);
        assert!(s[0].a_m[0].abs() < 1e-6 && s[0].b_m[0].abs() < 1e-6);
    }
}
