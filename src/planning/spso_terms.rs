//! The cost terms SPSO's MATLAB code (`MyCost.m`, `DistP2S.m`) and
//! metaevobox's numpy port of it (`uav_numpy.py`) share, and the terrain
//! term only the port has: the pieces [`super::spso::SpsoModel`] adds up.

/// J4: at each inner node, the turning angle between the ground
/// projections of the segments either side (reaching back, and forward,
/// past segments that project to a point) and the change of climb angle,
/// each counted in full where beyond 45 degrees. The numpy port writes the
/// segments it reaches for back into its array of segments; what it then
/// reads is the same.
pub(super) fn smoothness(path: &[[f64; 3]], z_abs: &[f64]) -> f64 {
    const TURNING_MAX_DEG: f64 = 45.0;
    const CLIMB_MAX_DEG: f64 = 45.0;
    let n = path.len();
    let proj = |j: usize| [path[j + 1][0] - path[j][0], path[j + 1][1] - path[j][1], 0.0];
    let nonzero = |s: &[f64; 3]| s.iter().any(|&c| c != 0.0);
    let mut j4 = 0.0;
    for i in 0..n - 2 {
        // MATLAB's `for j = i:-1:1 ... break`: the last one tried when none is non-zero.
        let mut s1 = proj(i);
        for j in (0..=i).rev() {
            s1 = proj(j);
            if nonzero(&s1) {
                break;
            }
        }
        let mut s2 = proj(i + 1);
        for j in i..=n - 3 {
            s2 = proj(j + 1);
            if nonzero(&s2) {
                break;
            }
        }
        let climb1 = atan2d(z_abs[i + 1] - z_abs[i], norm3(s1));
        let climb2 = atan2d(z_abs[i + 2] - z_abs[i + 1], norm3(s2));
        let cross_z = s1[0] * s2[1] - s1[1] * s2[0];
        // The references' dot of [x, y, 0] vectors: + 0 * 0 makes a -0 sum +0.
        let turning = atan2d(norm3([0.0, 0.0, cross_z]), s1[0] * s2[0] + s1[1] * s2[1] + 0.0);
        if turning.abs() > TURNING_MAX_DEG {
            j4 += turning.abs();
        }
        if (climb2 - climb1).abs() > CLIMB_MAX_DEG {
            j4 += (climb2 - climb1).abs();
        }
    }
    j4
}

/// MATLAB's `atan2d` (and numpy's `degrees(arctan2)`): `180 / pi * atan2(y, x)`.
fn atan2d(y: f64, x: f64) -> f64 {
    180.0 / std::f64::consts::PI * y.atan2(x)
}

/// The 2-norm of a 3-vector.
pub(super) fn norm3(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// `DistP2S.m` (and, with `numpy`, the port's `DistP2S`): the distance
/// from `x` to the segment `a`-`b`, the line's distance where the foot
/// falls on the segment. MATLAB tests the product of the two dot products,
/// the port each one; they differ only on segments shorter than rounding.
pub(super) fn dist_point_segment(x: [f64; 2], a: [f64; 2], b: [f64; 2], numpy: bool) -> f64 {
    let sub = |p: [f64; 2], q: [f64; 2]| [p[0] - q[0], p[1] - q[1]];
    let norm = |p: [f64; 2]| (p[0] * p[0] + p[1] * p[1]).sqrt();
    let dot = |p: [f64; 2], q: [f64; 2]| p[0] * q[0] + p[1] * q[1];
    let (d_ab, d_ax, d_bx) = (norm(sub(a, b)), norm(sub(a, x)), norm(sub(b, x)));
    if d_ab == 0.0 {
        return d_ax;
    }
    let (d1, d2) = (dot(sub(a, b), sub(x, b)), dot(sub(b, a), sub(x, a)));
    let on_segment = if numpy { d1 >= 0.0 && d2 >= 0.0 } else { d1 * d2 >= 0.0 };
    if on_segment {
        let (u, w) = (sub(b, a), sub(x, a));
        (u[0] * w[1] - u[1] * w[0]).abs() / d_ab
    } else {
        d_ax.min(d_bx)
    }
}

/// Samples per segment of the port's terrain check (`are_paths_clear`).
pub const TERRAIN_SAMPLES: usize = 12;

/// The port's `are_paths_clear` for one path: every one of
/// [`TERRAIN_SAMPLES`] points along each segment (ends included, numpy's
/// `linspace` in x, y and the height above sea level) strictly above the
/// terrain, that terrain the bilinear interpolant of `H` on 0-based grid
/// coordinates (scipy's `RegularGridInterpolator`; one cell off from the
/// 1-based height lookup), a point past the last column or row (or NaN)
/// counted as not clear. `heights` is `H` row by row, `columns` wide.
pub(super) fn path_clear(heights: &[f64], columns: usize, path: &[[f64; 3]], z_abs: &[f64]) -> bool {
    let rows = heights.len() / columns;
    let xs: Vec<f64> = path.iter().map(|p| p[0]).collect();
    let ys: Vec<f64> = path.iter().map(|p| p[1]).collect();
    let (lx, ly, lz) = (linspace(&xs), linspace(&ys), linspace(z_abs));
    lx.iter()
        .zip(&ly)
        .zip(&lz)
        .all(|((&x, &y), &z)| bilinear(heights, columns, rows, x, y).is_some_and(|ground| z > ground))
}

/// `np.linspace(v[:-1], v[1:], 12, axis=...)` of one row, flattened segment
/// by segment: `k * step + start` with the last point the stop, or, where
/// any segment's step is zero, `k / 11 * delta + start` throughout (numpy's
/// denormal guard, applied to the whole array).
fn linspace(v: &[f64]) -> Vec<f64> {
    let div = (TERRAIN_SAMPLES - 1) as f64;
    let any_zero = v.windows(2).any(|w| (w[1] - w[0]) / div == 0.0);
    let mut out = Vec::with_capacity((v.len() - 1) * TERRAIN_SAMPLES);
    for w in v.windows(2) {
        let delta = w[1] - w[0];
        for k in 0..TERRAIN_SAMPLES - 1 {
            let k = k as f64;
            let offset = if any_zero { k / div * delta } else { k * (delta / div) };
            out.push(offset + w[0]);
        }
        out.push(w[1]);
    }
    out
}

/// scipy's linear `RegularGridInterpolator` on grids `0..columns` (x) and
/// `0..rows` (y): `None` outside them or at NaN.
fn bilinear(heights: &[f64], columns: usize, rows: usize, x: f64, y: f64) -> Option<f64> {
    let (last_x, last_y) = ((columns - 1) as f64, (rows - 1) as f64);
    if !(x >= 0.0 && y >= 0.0 && x <= last_x && y <= last_y) {
        return None;
    }
    // The interval: floor, the last one for the grid's end.
    let (i, j) = (x.floor().min(last_x - 1.0), y.floor().min(last_y - 1.0));
    let (tx, ty) = (x - i, y - j);
    let (i, j) = (i as usize, j as usize);
    let h = |r: usize, c: usize| heights[r * columns + c];
    Some(
        h(j, i) * (1.0 - ty) * (1.0 - tx)
            + h(j, i + 1) * (1.0 - ty) * tx
            + h(j + 1, i) * ty * (1.0 - tx)
            + h(j + 1, i + 1) * ty * tx,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_to_segment_distance_is_the_lines_or_an_ends() {
        for numpy in [false, true] {
            assert_eq!(dist_point_segment([0.0, 1.0], [-1.0, 0.0], [1.0, 0.0], numpy), 1.0);
            assert_eq!(dist_point_segment([3.0, 4.0], [-1.0, 0.0], [0.0, 0.0], numpy), 5.0);
            assert_eq!(dist_point_segment([3.0, 4.0], [0.0, 0.0], [0.0, 0.0], numpy), 5.0);
        }
    }

    #[test]
    fn the_terrain_interpolant_is_bilinear_on_zero_based_coordinates() {
        // H = [[0, 1], [2, 3]]: x along columns, y along rows.
        let h = [0.0, 1.0, 2.0, 3.0];
        assert_eq!(bilinear(&h, 2, 2, 0.5, 0.5), Some(1.5));
        assert_eq!(bilinear(&h, 2, 2, 1.0, 1.0), Some(3.0));
        assert_eq!(bilinear(&h, 2, 2, 1.0 + 1e-12, 0.0), None);
        assert_eq!(bilinear(&h, 2, 2, f64::NAN, 0.0), None);
        // A path at 2.5 m clears [0, 1] x [0, 1] only where the ground is below it.
        assert!(path_clear(&h, 2, &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], &[2.5, 2.5]));
        assert!(!path_clear(&h, 2, &[[0.0, 0.0, 0.0], [1.0, 1.0, 0.0]], &[2.5, 2.5]));
    }

    #[test]
    fn linspace_ends_on_the_stop_and_has_twelve_points_a_segment() {
        let v = linspace(&[0.0, 1.1, 1.1]);
        assert_eq!(v.len(), 24);
        assert_eq!(v[11], 1.1);
        assert!((v[1] - 0.1).abs() < 1e-15);
        assert!(v[12..].iter().all(|&x| x == 1.1));
    }
}
