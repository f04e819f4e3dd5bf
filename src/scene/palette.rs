//! Scene colours (linear RGB), chosen to read well on white paper.

/// The sRGB transfer curve (IEC 61966-2-1), decode: an sRGB value in [0, 1] to linear.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The sRGB transfer curve, encode: a linear value in [0, 1] to sRGB (the
/// same curve as `to_target` in shaders/prelude.wgsl).
pub fn linear_to_srgb(c: f32) -> f32 {
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Linear RGBA from sRGB bytes and an alpha.
pub fn srgb(r: u8, g: u8, b: u8, a: f32) -> [f32; 4] {
    let lin = |c: u8| srgb_to_linear(f32::from(c) / 255.0);
    [lin(r), lin(g), lin(b), a]
}

/// Background: a very light grey.
pub fn background() -> [f32; 4] {
    srgb(248, 248, 250, 1.0)
}
/// Obstacles: terracotta, translucent.
pub fn obstacle() -> [f32; 4] {
    srgb(214, 96, 77, 0.62)
}
/// Edges of cylinders and boxes: the obstacles' terracotta, opaque and darker.
pub fn solid_edge() -> [f32; 4] {
    srgb(170, 70, 55, 1.0)
}
/// Edges of no-fly zones: an airspace amber, opaque (a boundary, not a solid).
pub fn no_fly_edge() -> [f32; 4] {
    srgb(225, 140, 0, 1.0)
}
/// Moving obstacles: violet, translucent (static ones are terracotta).
pub fn moving_obstacle() -> [f32; 4] {
    srgb(128, 70, 170, 0.6)
}
/// The sensing range around the vehicle: a faint violet shell.
pub fn sensing_range() -> [f32; 4] {
    srgb(128, 70, 170, 0.07)
}
/// A tracked obstacle's predicted tube (live): faint violet spheres.
pub fn predicted_tube() -> [f32; 4] {
    srgb(128, 70, 170, 0.12)
}
/// The line through a predicted tube's centres.
pub fn predicted_tube_line() -> [f32; 4] {
    srgb(128, 70, 170, 0.8)
}
/// The reference after replanning, and the adopted replans' join points.
pub fn replanned() -> [f32; 4] {
    srgb(0, 150, 150, 1.0)
}
/// A stop (a brake to a hover) on the reference.
pub fn stop() -> [f32; 4] {
    srgb(200, 30, 30, 1.0)
}
/// The UAV-radius safety shell around obstacles.
pub fn safety_shell() -> [f32; 4] {
    srgb(214, 96, 77, 0.14)
}
/// The planned path.
pub fn path() -> [f32; 4] {
    srgb(33, 102, 172, 1.0)
}
/// Waypoints of the plan.
pub fn waypoint() -> [f32; 4] {
    srgb(20, 60, 120, 1.0)
}
/// One agent's candidate path.
pub fn agent() -> [f32; 4] {
    srgb(90, 110, 140, 0.28)
}
/// Leaders: alpha / rabbit, beta, delta.
pub fn leaders() -> [[f32; 4]; 3] {
    [srgb(230, 159, 0, 1.0), srgb(213, 94, 0, 0.95), srgb(150, 80, 160, 0.9)]
}
/// Mission markers: start, hold, release.
pub fn markers() -> [[f32; 4]; 3] {
    [srgb(0, 150, 80, 1.0), srgb(0, 90, 200, 1.0), srgb(200, 0, 120, 1.0)]
}
/// Ground grid.
pub fn grid() -> [f32; 4] {
    srgb(200, 202, 208, 1.0)
}
/// The terrain at `share` of its height range (0 lowest, 1 highest): a
/// soft meadow green through sand to a pale stone, light enough for the
/// path and the shapes to stand out on it.
pub fn terrain(share: f32) -> [f32; 4] {
    let stops = [
        srgb(150, 178, 128, 1.0),
        srgb(208, 196, 156, 1.0),
        srgb(236, 232, 224, 1.0),
    ];
    let s = share.clamp(0.0, 1.0) * 2.0;
    let (k, f) = if s >= 1.0 { (1, s - 1.0) } else { (0, s) };
    let (a, b) = (stops[k], stops[k + 1]);
    [0, 1, 2, 3].map(|c| a[c] + (b[c] - a[c]) * f)
}
/// Walls of cylinders and boxes: the obstacles' terracotta, fainter than a sphere.
pub fn solid_wall() -> [f32; 4] {
    srgb(214, 96, 77, 0.30)
}
/// Walls of no-fly zones: the zones' amber, faint.
pub fn no_fly_wall() -> [f32; 4] {
    srgb(225, 140, 0, 0.16)
}
/// Quadcopter body and arms.
pub fn airframe() -> [f32; 4] {
    srgb(40, 40, 46, 1.0)
}
/// Payload.
pub fn payload() -> [f32; 4] {
    srgb(230, 159, 0, 1.0)
}

/// Tracking-error colour map: 0 -> blue, `max` and above -> red, through green and yellow.
pub fn error_color(error_m: f64, max_m: f64) -> [f32; 4] {
    let t = (error_m / max_m.max(1e-9)).clamp(0.0, 1.0) as f32;
    let stops = [
        srgb(49, 54, 149, 1.0),
        srgb(69, 170, 120, 1.0),
        srgb(250, 200, 40, 1.0),
        srgb(215, 48, 39, 1.0),
    ];
    let x = t * 3.0;
    let i = (x.floor() as usize).min(2);
    let f = x - i as f32;
    std::array::from_fn(|k| stops[i][k] * (1.0 - f) + stops[i + 1][k] * f)
}

/// sRGB colour of each optimiser, shared by the scene, the app's plots and the report.
pub fn algorithm_rgb(a: crate::optim::Algorithm) -> [u8; 3] {
    use crate::optim::Algorithm;
    match a {
        Algorithm::Pso => [31, 119, 180],
        Algorithm::Gwo => [255, 127, 14],
        Algorithm::Hho => [44, 160, 44],
        Algorithm::HhoGwo => [214, 39, 40],
        Algorithm::Cmaes => [148, 103, 189],
    }
}

/// Linear RGBA of each optimiser's path in the scene.
pub fn algorithm(a: crate::optim::Algorithm) -> [f32; 4] {
    let [r, g, b] = algorithm_rgb(a);
    srgb(r, g, b, 1.0)
}

/// The wind arrow: a dark grey, apart from the paths' and the trail's colours.
pub fn wind() -> [f32; 4] {
    srgb(70, 70, 78, 1.0)
}

/// An exported mission's straight lines and waypoints: orange, beside the plan's blue.
pub fn mission() -> [f32; 4] {
    srgb(230, 97, 1, 1.0)
}
