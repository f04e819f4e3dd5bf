use super::*;
use crate::world::TerrainSpec;

fn grid(n: usize, height: impl Fn(usize, usize) -> f64) -> Terrain {
    let rows = (0..n).map(|j| (0..n).map(|i| height(i, j)).collect()).collect();
    TerrainSpec::inline(2.0, DVec2::new(-3.0, 5.0), rows)
        .load(std::path::Path::new("."))
        .unwrap()
}

fn key(ti: usize, tj: usize, step: usize) -> TileKey {
    TileKey {
        ti,
        tj,
        step,
        edges: [step; 4],
    }
}

#[test]
fn a_small_grid_is_one_tile_at_its_heights() {
    let t = grid(5, |i, j| (i + 10 * j) as f64);
    let tiles = TerrainTiles::new(&t);
    assert_eq!(tiles.count, (1, 1));
    let m = tile_mesh(&t, key(0, 0, 1));
    assert_eq!(m.vertices.len(), 25);
    assert_eq!(m.indices.len(), 6 * 16);
    let v = m.vertices[2 * 5 + 3];
    assert_eq!(v.position_m, [-3.0 + 6.0, 5.0 + 4.0, 23.0]);
    // A plane z = x / 2 + 5 y: its normal is (-1/2, -5, 1) normalised everywhere.
    let n = Vec3::new(-0.5, -5.0, 1.0).normalize();
    assert!(m.vertices[..25].iter().all(|v| Vec3::from(v.normal).distance(n) < 1e-5));
    assert_eq!(m.vertices[0].color, palette::terrain(0.0));
    assert_eq!(m.vertices[24].color, palette::terrain(1.0));
    assert!(m.indices.iter().all(|&k| (k as usize) < m.vertices.len()));
}

#[test]
fn a_large_grid_is_cut_into_tiles_with_their_own_height_ranges() {
    let t = grid(1000, |i, j| ((i * 7 + j * 3) % 11) as f64 + (i / 100) as f64);
    let tiles = TerrainTiles::new(&t);
    assert_eq!(tiles.count, (16, 16));
    for (ti, tj) in [(0, 0), (5, 9), (15, 15)] {
        let (xs, ys) = (span(ti, 1000), span(tj, 1000));
        let hs: Vec<f64> = ys
            .flat_map(|j| xs.clone().map(move |i| (i, j)))
            .map(|(i, j)| t.grid_height_m(i, j))
            .collect();
        let range = (
            hs.iter().copied().fold(f64::INFINITY, f64::min),
            hs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        );
        assert_eq!(tiles.ranges_m[tj * 16 + ti], range, "tile {ti}, {tj}");
    }
    // The last tile is narrower (999 = 15 x 64 + 39 cells) and ends at the grid's last point.
    let m = tile_mesh(&t, key(15, 15, 8));
    let top = m.vertices.iter().map(|v| v.position_m[0]).fold(f32::MIN, f32::max);
    assert_eq!(top, -3.0 + 2.0 * 999.0);
    // Every 8th of 40 points, and the last: 6 a side.
    assert_eq!(m.vertices.len(), 36);
    assert!(m.indices.iter().all(|&k| (k as usize) < m.vertices.len()));
}

/// The height of `m`'s surface above the world point `xy`, where one of
/// its triangles covers it (barycentric on the triangle's corners).
fn surface_at(m: &Mesh, xy: glam::Vec2) -> Option<f32> {
    m.indices.chunks_exact(3).find_map(|tri| {
        let p: [Vec3; 3] = std::array::from_fn(|n| Vec3::from(m.vertices[tri[n] as usize].position_m));
        let (a, b, c) = (p[0].truncate(), p[1].truncate(), p[2].truncate());
        let d = (b - a).perp_dot(c - a);
        let u = (b - xy).perp_dot(c - xy) / d;
        let v = (c - xy).perp_dot(a - xy) / d;
        let w = 1.0 - u - v;
        (u >= -1e-4 && v >= -1e-4 && w >= -1e-4).then(|| u * p[0].z + v * p[1].z + w * p[2].z)
    })
}

#[test]
fn neighbours_of_different_steps_meet_without_a_slit() {
    let t = grid(200, |i, j| ((i * 13 + j * 7) % 17) as f64);
    let tiles = TerrainTiles::new(&t);
    assert_eq!(tiles.count, (4, 4));
    // Tile (1, 1) at every point, its east neighbour (2, 1) at every 8th.
    let fine = tile_mesh(
        &t,
        TileKey {
            edges: [1, 1, 1, 8],
            ..key(1, 1, 1)
        },
    );
    let coarse = tile_mesh(&t, key(2, 1, 8));
    // Along their shared edge x = -3 + 2 * 128, both surfaces stand at the same height.
    let x = -3.0 + 2.0 * 128.0;
    for k in 0..=128 {
        let y = 5.0 + 2.0 * 64.0 + k as f32;
        let xy = glam::Vec2::new(x, y);
        let (a, b) = (surface_at(&fine, xy).unwrap(), surface_at(&coarse, xy).unwrap());
        assert!((a - b).abs() < 1e-3, "at y = {y}: {a} against {b}");
    }
    // Unstitched, the fine tile's edge bends where the coarse one does not.
    let loose = tile_mesh(&t, key(1, 1, 1));
    let gap = (0..=128)
        .map(|k| glam::Vec2::new(x, 5.0 + 2.0 * 64.0 + k as f32))
        .map(|xy| (surface_at(&loose, xy).unwrap() - surface_at(&coarse, xy).unwrap()).abs())
        .fold(0.0f32, f32::max);
    assert!(gap > 1.0, "the test needs a bend: {gap}");
}

#[test]
fn the_step_keeps_cells_min_cell_px_wide() {
    assert_eq!(step_for(MIN_CELL_PX), 1);
    assert_eq!(step_for(3.0 * MIN_CELL_PX), 1);
    assert_eq!(step_for(MIN_CELL_PX / 3.0), 4);
    assert_eq!(step_for(MIN_CELL_PX / 1.5), 2);
    assert_eq!(step_for(0.01), TILE_CELLS);
    assert_eq!(step_for(f32::INFINITY), 1);
    assert_eq!(step_for(0.0), TILE_CELLS, "edge-on");
    assert_eq!(step_for(f32::NAN), 1);
}

#[test]
fn a_low_close_view_culls_the_tiles_behind_and_draws_the_far_ones_coarser() {
    let t = grid(1000, |i, j| ((i + j) % 5) as f64);
    let tiles = TerrainTiles::new(&t);
    let (lo, hi) = t.footprint_m();
    let whole = OrbitCamera::framing(lo.extend(0.0).as_vec3(), hi.extend(5.0).as_vec3());
    let all = tiles.visible(&t, &whole, 1280, 720);
    assert_eq!(all.len(), 256, "the framed terrain shows every tile");
    assert!(
        all.iter().all(|k| k.step >= 2),
        "2000 m across 1280 px: no tile at every point"
    );
    // Low over the middle, looking along +x (the far plane 1100 m out).
    let close = OrbitCamera {
        target_m: Vec3::new(1000.0, 1000.0, 0.0),
        yaw_rad: std::f32::consts::PI,
        pitch_rad: 0.1,
        distance_m: 100.0,
        ..whole
    };
    let seen = tiles.visible(&t, &close, 1280, 720);
    assert!(
        seen.len() < 100,
        "the tiles behind and beside are culled: {} drawn",
        seen.len()
    );
    assert!(
        seen.iter().all(|k| k.ti >= 6),
        "none behind the eye (x = 900 m): {seen:?}"
    );
    let near = seen.iter().min_by_key(|k| k.step).unwrap();
    let far = seen.iter().max_by_key(|k| k.step).unwrap();
    assert!(near.step == 1 && far.step >= 2 && far.ti > near.ti, "{near:?} {far:?}");
    // Each edge is drawn at the coarser of the two tiles' steps.
    for k in &seen {
        let east = seen.iter().find(|n| (n.ti, n.tj) == (k.ti + 1, k.tj));
        assert_eq!(k.edges[3], east.map_or(k.step, |n| n.step.max(k.step)), "{k:?}");
    }
    let cells = |keys: &[TileKey]| keys.iter().map(|k| (TILE_CELLS / k.step).pow(2)).sum::<usize>();
    assert!(cells(&seen) < 1280 * 720 / 9 * 2, "{} cells", cells(&seen));
}
