//! The unit icosphere used for every sphere instance, its levels of detail
//! and the choice of level by a sphere's size on screen.

use std::collections::HashMap;

/// Vertices (unit positions, also the normals) and triangle indices of an
/// icosahedron subdivided `levels` times.
pub fn icosphere(levels: u32) -> (Vec<[f32; 3]>, Vec<u32>) {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut v: Vec<[f32; 3]> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|p| normalize(*p))
    .collect();
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut midpoint = |a: u32, b: u32, v: &mut Vec<[f32; 3]>| {
            let key = (a.min(b), a.max(b));
            *mid.entry(key).or_insert_with(|| {
                let (pa, pb) = (v[a as usize], v[b as usize]);
                v.push(normalize([pa[0] + pb[0], pa[1] + pb[1], pa[2] + pb[2]]));
                (v.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(f.len() * 4);
        for [a, b, c] in f {
            let (ab, bc, ca) = (midpoint(a, b, &mut v), midpoint(b, c, &mut v), midpoint(c, a, &mut v));
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = next;
    }
    (v, f.into_iter().flatten().collect())
}

fn normalize(p: [f32; 3]) -> [f32; 3] {
    let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    [p[0] / l, p[1] / l, p[2] / l]
}

/// Icosphere subdivision levels of the sphere meshes, coarse to fine
/// (80, 320 and 1280 triangles).
pub(super) const SPHERE_LEVELS: [u32; 3] = [1, 2, 3];
/// Largest on-screen radius (px) drawn with each level but the finest. A
/// level's silhouette is a polygon whose edges subtend about 1.1 / 2^level
/// rad, so it departs from the circle by r θ² / 8: half a pixel at 12 px for
/// level 1, 50 px for level 2 and 200 px for level 3. On a software
/// rasteriser every triangle costs its setup, so small markers and far
/// obstacles no longer pay for 1280 triangles each.
const LEVEL_MAX_RADIUS_PX: [f32; SPHERE_LEVELS.len() - 1] = [12.0, 50.0];

/// The mesh level for a sphere `radius_px` across on screen.
pub(super) fn sphere_level(radius_px: f32) -> usize {
    LEVEL_MAX_RADIUS_PX
        .iter()
        .position(|&max| radius_px <= max)
        .unwrap_or(SPHERE_LEVELS.len() - 1)
}

/// Consecutive runs of equal `level` over `items`, as instance ranges.
pub(super) fn level_runs<T>(items: &[T], level: impl Fn(&T) -> usize) -> Vec<(usize, std::ops::Range<u32>)> {
    let mut runs: Vec<(usize, std::ops::Range<u32>)> = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let (l, i) = (level(item), i as u32);
        match runs.last_mut() {
            Some((last, range)) if *last == l => range.end = i + 1,
            _ => runs.push((l, i..i + 1)),
        }
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn icosphere_counts_and_unit_length() {
        let (v, i) = icosphere(3);
        assert_eq!(i.len() / 3, 20 * 4usize.pow(3));
        assert_eq!(v.len(), 642);
        assert!(
            v.iter()
                .all(|p| ((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 1.0).abs() < 1e-6)
        );
    }

    #[test]
    fn sphere_level_keeps_the_silhouette_within_half_a_pixel() {
        assert_eq!(sphere_level(3.0), 0);
        assert_eq!(sphere_level(12.0), 0);
        assert_eq!(sphere_level(12.5), 1);
        assert_eq!(sphere_level(50.0), 1);
        assert_eq!(sphere_level(51.0), 2);
        assert_eq!(sphere_level(f32::INFINITY), 2);
        // The thresholds: r θ^2 / 8 at most half a pixel, θ = 1.107 / 2^level.
        for (i, max) in LEVEL_MAX_RADIUS_PX.iter().enumerate() {
            let theta = 1.107f32 / (1u32 << SPHERE_LEVELS[i]) as f32;
            let sagitta = max * theta * theta / 8.0;
            assert!(sagitta <= 0.5, "level {}: {sagitta} px", SPHERE_LEVELS[i]);
        }
    }

    #[test]
    fn level_runs_group_consecutive_equal_levels() {
        let runs = level_runs(&[0, 0, 2, 2, 2, 1, 0], |&l| l);
        assert_eq!(runs, vec![(0, 0..2), (2, 2..5), (1, 5..6), (0, 6..7)]);
        assert!(level_runs(&[] as &[usize], |&l| l).is_empty());
    }
}
