//! What the shape tests share: the one-shape map whose straight line from
//! the start to the hold runs through (8, 5), and the dense sampling that
//! checks a clearance from first principles.

use glam::DVec3;
use quadplan::planning::Map;

/// An empty map whose straight line from start to hold runs through (8, 5),
/// named `name`.
pub fn one_shape_map(name: &str) -> Map {
    let text = format!(
        r#"
name = "{name}"
[mission]
start_m = [0.0, 5.0, 6.0]
hold_m = [16.0, 5.0, 0.0]
release_m = [8.0, 11.0, 8.0]
[bounds]
min_m = [-2.0, -2.0, 0.0]
max_m = [18.0, 13.0, 12.0]
"#
    );
    Map::parse(&text).unwrap()
}

/// The smallest of `sd` along a polyline, sampled every millimetre (an
/// upper bound of the exact minimum, within half a millimetre of it).
pub fn dense_min(points: &[DVec3], sd: &dyn Fn(DVec3) -> f64) -> f64 {
    let mut best = f64::INFINITY;
    for w in points.windows(2) {
        let n = (w[0].distance(w[1]) / 1e-3).ceil().max(1.0) as usize;
        for k in 0..=n {
            best = best.min(sd(w[0].lerp(w[1], k as f64 / n as f64)));
        }
    }
    best
}
