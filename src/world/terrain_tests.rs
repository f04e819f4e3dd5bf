//! Unit tests of the terrain: heights on parry's triangles, the pyramid's
//! highest heights, the exact lowest height along a segment.

use super::*;
use parry3d_f64::query::{Ray, RayCast};

fn bumpy() -> Terrain {
    let rows: Vec<Vec<f64>> = (0..5)
        .map(|j| {
            (0..7)
                .map(|i| ((i * 3 + j * 5) % 7) as f64 - 2.0 + 0.1 * j as f64)
                .collect()
        })
        .collect();
    TerrainSpec::inline(2.5, DVec2::new(-3.0, 4.0), rows)
        .load(Path::new("."))
        .unwrap()
}

#[test]
fn the_highest_within_a_box_is_never_below_the_ground_in_it() {
    let rows: Vec<Vec<f64>> = (0..37)
        .map(|j| {
            (0..53)
                .map(|i| (((i * 7919 + j * 104_729) % 1000) as f64) * 0.01)
                .collect()
        })
        .collect();
    let t = TerrainSpec::inline(1.5, DVec2::new(2.0, -1.0), rows)
        .load(Path::new("."))
        .unwrap();
    let (lo, hi) = t.footprint_m();
    let mut tighter = 0;
    for k in 0..2000 {
        let f = |s: f64| DVec2::new((k as f64 * s).fract(), (k as f64 * s * 1.37).fract());
        let p = lo - 3.0 + f(0.618_034) * (hi - lo + 6.0);
        let q = p + (f(0.414_214) - 0.5) * 12.0;
        let (a, b) = (p.min(q), p.max(q));
        let got = t.highest_within_m(a, b);
        // Brute force: the ground's height at a fine sampling of the box.
        let mut truth = f64::NEG_INFINITY;
        for u in 0..=20 {
            for v in 0..=20 {
                let xy = a + (b - a) * DVec2::new(u as f64, v as f64) / 20.0;
                truth = truth.max(t.height_m(xy));
            }
        }
        assert!(
            got >= truth - 1e-12 && got <= t.height_range_m().1,
            "{a} {b}: {got} < {truth}"
        );
        tighter += usize::from(got < t.height_range_m().1);
    }
    assert!(
        tighter > 500,
        "the pyramid should often beat the global peak: {tighter}"
    );
}

#[test]
fn the_lowest_height_along_a_segment_is_the_densely_sampled_one() {
    let t = bumpy();
    for k in 0..200 {
        let f = |s: f64| DVec2::new((k as f64 * s).fract(), (k as f64 * s * 1.618).fract());
        let (lo, hi) = t.footprint_m();
        let a = (lo + f(0.618_034) * (hi - lo)).extend(3.0 + (k % 5) as f64);
        let b = (lo + f(0.414_214) * (hi - lo)).extend(1.0 + (k % 7) as f64);
        let exact = t.lowest_above_along_m(a, b);
        let dense = (0..=20_000)
            .map(|i| t.height_above_m(a.lerp(b, i as f64 / 20_000.0)))
            .fold(f64::INFINITY, f64::min);
        assert!(
            exact <= dense + 1e-12 && exact >= dense - 1e-3,
            "{a} {b}: {exact} vs {dense}"
        );
        for floor in [0.0, 0.5, 2.0] {
            let depth = t.depth_below_along_m(a, b, floor);
            assert!(
                (depth - (floor - exact).max(0.0)).abs() < 1e-12,
                "{a} {b} {floor}: {depth} vs {exact}"
            );
        }
    }
}

#[test]
fn heights_lie_on_parrys_triangles() {
    let t = bumpy();
    let (field, pose) = t.height_field();
    let (lo, hi) = t.footprint_m();
    for k in 0..400 {
        let f = DVec2::new((k as f64 * 0.618_034).fract(), (k as f64 * 0.414_214).fract());
        let xy = lo + f * (hi - lo);
        let down = Ray::new(xy.extend(100.0), DVec3::NEG_Z);
        let hit = field
            .cast_ray(&pose, &down, 1000.0, false)
            .expect("the ray meets the ground");
        let parry_z = 100.0 - hit;
        assert!(
            (parry_z - t.height_m(xy)).abs() < 1e-9,
            "{xy}: {parry_z} vs {}",
            t.height_m(xy)
        );
    }
    // On the grid points, the grid's heights.
    assert!((t.height_m(DVec2::new(-3.0 + 2.5 * 3.0, 4.0 + 2.5 * 2.0)) - t.grid_height_m(3, 2)).abs() < 1e-12);
}

#[test]
fn the_dip_of_a_long_segment_cut_into_stretches_is_the_whole_measure_to_the_bit() {
    let rows: Vec<Vec<f64>> = (0..151)
        .map(|j| {
            (0..201)
                .map(|i| {
                    5.0 * ((i as f64 * 0.07).sin() + (j as f64 * 0.05).cos()) + ((i * 31 + j * 17) % 13) as f64 * 0.1
                })
                .collect()
        })
        .collect();
    let t = TerrainSpec::inline(1.0, DVec2::new(-20.0, 7.0), rows)
        .load(Path::new("."))
        .unwrap();
    let (lo, hi) = t.footprint_m();
    let (mut dipped, mut long) = (0, 0);
    for k in 0..3000 {
        let f = |s: f64| DVec2::new((k as f64 * s).fract(), (k as f64 * s * 1.618).fract());
        let p = lo + f(0.618_034) * (hi - lo);
        let q = (p + (f(0.414_214) - 0.5) * 120.0).clamp(lo, hi);
        // Ends from 2 m under to 8 m over the ground, some on it (a landing).
        let za = t.height_m(p) + [-2.0, 0.0, 1.0, 3.0, 8.0][k % 5];
        let zb = t.height_m(q) + [0.5, 6.0, 0.0, 2.0][k % 4];
        let (a, b) = (p.extend(za), q.extend(zb));
        long += usize::from(a.truncate().distance(b.truncate()) > 16.0);
        for floor in [0.0, 0.477, 2.0] {
            let whole = (floor - t.lowest_above_along_m(a, b)).max(0.0);
            let cut = t.depth_below_along_m(a, b, floor);
            assert_eq!(cut.to_bits(), whole.to_bits(), "{a} {b} {floor}: {cut} vs {whole}");
            dipped += usize::from(cut > 0.0);
        }
    }
    assert!(
        long > 1000 && dipped > 1000 && dipped < 8000,
        "{long} long, {dipped} dipped"
    );
}
