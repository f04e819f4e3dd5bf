//! Terrain: the same heights read inline, from a 16-bit PNG and from a
//! GeoTIFF (float32 and int16); the ground's height checked against
//! parry3d's `HeightField` ray cast; bad terrains refused by field; the
//! hillside planned and flown above the ground, taking off from it; a
//! flight into the hill crashes on it; its clearance to the terrain aloft
//! and to each shape is reported; a flat map is as before.

use std::path::{Path, PathBuf};

use glam::{DVec2, DVec3};
use parry3d_f64::query::{Ray, RayCast};
use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::{Map, ObjectiveWeights, PlanningProblem, plan};
use quadplan::sim::{FlightConfig, fly_mission};

const R: f64 = 0.377;

fn hillside() -> Map {
    Map::load(Path::new("maps/sites/hillside.toml"), R).unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quadplan-terrain-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The hillside's map text with its `[terrain]` table replaced by `terrain`.
fn with_terrain(terrain: &str) -> String {
    let text = std::fs::read_to_string("maps/sites/hillside.toml").unwrap();
    let head = text.split("[terrain]").next().unwrap();
    format!("{head}[terrain]\n{terrain}")
}

/// The hillside's grid heights, rows from the south (m).
fn grid(map: &Map) -> Vec<Vec<f64>> {
    let t = map.ground.as_ref().unwrap();
    let (nx, ny) = t.size();
    (0..ny)
        .map(|j| (0..nx).map(|i| t.grid_height_m(i, j)).collect())
        .collect()
}

/// The ground's height at grid coordinates `u` (cells from the first grid
/// point) from the grid alone: each cell is cut along its diagonal from the
/// lower left, and the ground is flat on each triangle.
fn triangle_height_m(heights: &[Vec<f64>], u: DVec2) -> f64 {
    let (nx, ny) = (heights[0].len(), heights.len());
    let u = u.clamp(DVec2::ZERO, DVec2::new((nx - 1) as f64, (ny - 1) as f64));
    let (i, j) = ((u.x as usize).min(nx - 2), (u.y as usize).min(ny - 2));
    let (fx, fy) = (u.x - i as f64, u.y - j as f64);
    let h = |di: usize, dj: usize| heights[j + dj][i + di];
    if fy > fx {
        h(0, 0) + fy * (h(0, 1) - h(0, 0)) + fx * (h(1, 1) - h(0, 1))
    } else {
        h(0, 0) + fx * (h(1, 0) - h(0, 0)) + fy * (h(1, 1) - h(1, 0))
    }
}

#[test]
fn inline_png_and_geotiff_heights_agree() {
    let png = hillside();
    let rows = grid(&png);
    let (nx, ny) = (rows[0].len(), rows.len());
    let dir = scratch("formats");
    // Inline, rows from the south.
    let inline = format!("cell_m = 2.0\norigin_xy_m = [-10.0, -10.0]\nheights_m = {:?}\n", rows);
    let inline = Map::from_toml(&with_terrain(&inline), R).unwrap();
    assert_eq!(inline.ground, png.ground);
    // GeoTIFF, float32 in metres and int16 in millimetres, top row north.
    let north_first = |f: &dyn Fn(f64) -> f64| -> Vec<f64> { rows.iter().rev().flatten().map(|&h| f(h)).collect() };
    let f32s: Vec<f32> = north_first(&|h| h).into_iter().map(|h| h as f32).collect();
    let i16s: Vec<i16> = north_first(&|h| (h * 1000.0).round())
        .into_iter()
        .map(|h| h as i16)
        .collect();
    let file = std::fs::File::create(dir.join("f32.tif")).unwrap();
    tiff::encoder::TiffEncoder::new(file)
        .unwrap()
        .write_image::<tiff::encoder::colortype::Gray32Float>(nx as u32, ny as u32, &f32s)
        .unwrap();
    let file = std::fs::File::create(dir.join("i16.tif")).unwrap();
    tiff::encoder::TiffEncoder::new(file)
        .unwrap()
        .write_image::<tiff::encoder::colortype::GrayI16>(nx as u32, ny as u32, &i16s)
        .unwrap();
    for (name, scale, tol) in [("f32.tif", "", 1e-5), ("i16.tif", "height_scale_m = 0.001\n", 1e-12)] {
        let text = with_terrain(&format!(
            "cell_m = 2.0\norigin_xy_m = [-10.0, -10.0]\ngeotiff = \"{name}\"\n{scale}"
        ));
        let map = Map::parse_in(&text, &dir).unwrap();
        map.validate(R).unwrap();
        let got = grid(&map);
        for (a, b) in got.iter().flatten().zip(rows.iter().flatten()) {
            assert!((a - b).abs() < tol, "{name}: {a} vs {b}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_ground_lies_on_parrys_height_field() {
    let map = hillside();
    let t = map.ground.as_ref().unwrap();
    let (field, pose) = t.height_field();
    let (lo, hi) = t.footprint_m();
    for k in 0..500 {
        let f = DVec2::new((k as f64 * 0.754_877_7).fract(), (k as f64 * 0.569_840_3).fract());
        let xy = lo + f * (hi - lo);
        let toi = field
            .cast_ray(&pose, &Ray::new(xy.extend(200.0), DVec3::NEG_Z), 1000.0, false)
            .expect("the ground below");
        assert!((200.0 - toi - map.ground_height_m(xy)).abs() < 1e-9, "{xy}");
    }
}

#[test]
fn bad_terrains_are_refused_by_field() {
    let dir = scratch("bad");
    let cases = [
        ("cell_m = 0.0\nheights_m = [[0.0, 0.0], [0.0, 0.0]]\n", "terrain.cell_m"),
        (
            "cell_m = 200.0\nheights_m = [[0.0, 0.0], [0.0, 0.0]]\npng = \"x.png\"\n",
            "exactly one",
        ),
        (
            "cell_m = 200.0\nheights_m = [[0.0, 0.0], [0.0]]\n",
            "terrain.heights_m[1]",
        ),
        ("cell_m = 200.0\nheights_m = [[0.0, 0.0]]\n", "2 x 2"),
        (
            "cell_m = 200.0\nheights_m = [[0.0, 0.0], [0.0, 2e4]]\n",
            "column 1, row 1",
        ),
        (
            "cell_m = 2.0\nheights_m = [[0.0, 0.0], [0.0, 0.0]]\n",
            "must cover the bounds",
        ),
        ("cell_m = 200.0\npng = \"missing.png\"\n", "missing.png"),
        ("cell_m = 200.0\ngeotiff = \"not-a.tif\"\n", "terrain.geotiff"),
    ];
    std::fs::write(dir.join("not-a.tif"), b"not a tiff").unwrap();
    // Three bands; NaN heights; a file cut short; a PNG cut short.
    let file = std::fs::File::create(dir.join("rgb.tif")).unwrap();
    tiff::encoder::TiffEncoder::new(file)
        .unwrap()
        .write_image::<tiff::encoder::colortype::RGB8>(4, 4, &[7u8; 48])
        .unwrap();
    let file = std::fs::File::create(dir.join("nan.tif")).unwrap();
    let mut nan = vec![1.0f32; 16];
    nan[5] = f32::NAN;
    tiff::encoder::TiffEncoder::new(file)
        .unwrap()
        .write_image::<tiff::encoder::colortype::Gray32Float>(4, 4, &nan)
        .unwrap();
    let file = std::fs::File::create(dir.join("whole.tif")).unwrap();
    tiff::encoder::TiffEncoder::new(file)
        .unwrap()
        .write_image::<tiff::encoder::colortype::Gray32Float>(64, 64, &[1.0f32; 4096])
        .unwrap();
    let whole = std::fs::read(dir.join("whole.tif")).unwrap();
    std::fs::write(dir.join("cut.tif"), &whole[..whole.len() / 2]).unwrap();
    let png = std::fs::read("maps/sites/terrain/hillside.png").unwrap();
    std::fs::write(dir.join("cut.png"), &png[..png.len() / 2]).unwrap();
    let files = [
        ("cell_m = 200.0\ngeotiff = \"rgb.tif\"\n", "one band"),
        ("cell_m = 200.0\ngeotiff = \"nan.tif\"\n", "column 1, row 2"),
        ("cell_m = 200.0\ngeotiff = \"cut.tif\"\n", "terrain.geotiff"),
        ("cell_m = 200.0\npng = \"cut.png\"\n", "terrain.png"),
    ];
    for (terrain, says) in cases.into_iter().chain(files) {
        let text = with_terrain(&format!("origin_xy_m = [-10.0, -10.0]\n{terrain}"));
        let e = Map::parse_in(&text, &dir)
            .and_then(|m| m.validate(R).map(|_| m))
            .unwrap_err()
            .to_string();
        assert!(e.contains(says), "{says}: {e}");
    }
    // A mission point below the ground names the field and the ground's height.
    let text = std::fs::read_to_string("maps/sites/hillside.toml")
        .unwrap()
        .replace("hold_m = [60.0, 30.0, 8.756]", "hold_m = [60.0, 30.0, 8.0]");
    let e = Map::parse_in(&text, Path::new("maps/sites"))
        .unwrap()
        .validate(R)
        .unwrap_err()
        .to_string();
    assert!(e.contains("mission.hold_m") && e.contains("8.756"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_hillside_is_planned_and_flown_above_the_ground() {
    let params = VehicleParams::default();
    let map = hillside();
    let t = map.ground.clone().unwrap();
    let problem = PlanningProblem::new(map.clone(), &params, 1.0, ObjectiveWeights::default()).unwrap();
    let config = OptimizerConfig::new(Algorithm::Cmaes)
        .agents(30)
        .iterations(200)
        .seed(1);
    let s = plan(&problem, config, None).unwrap().summary;
    assert!(s.collision_free, "{s:?}");
    let lowest = s
        .reference_m
        .iter()
        .map(|p| p.z - t.height_m(p.truncate()))
        .fold(f64::INFINITY, f64::min);
    assert_eq!(lowest, s.min_altitude_m);
    // The straight line from the start to the hold runs into the hill: the plan climbs over it.
    let (a, b) = (map.mission.start_m, map.mission.hold_m);
    let straight_below = (0..=100)
        .map(|k| a.lerp(b, k as f64 / 100.0))
        .any(|p| p.z < t.height_m(p.truncate()));
    assert!(straight_below, "the test needs a hill on the straight line");
    let flight = fly_mission(&params, &map, &s.waypoints_m, &FlightConfig::default()).unwrap();
    assert!(!flight.collided && flight.release_time_s.is_finite(), "{flight:?}");
    let first = flight.telemetry[0].pos_m;
    assert!(
        (first - map.takeoff_m()).length() < 1e-9,
        "takes off from the ground: {first}"
    );
    assert!((map.takeoff_m().z - 3.003).abs() < 1e-12);
    let lowest_flown = flight
        .telemetry
        .iter()
        .map(|r| r.pos_m.z - t.height_m(r.pos_m.truncate()))
        .fold(f64::INFINITY, f64::min);
    assert!(lowest_flown > -0.4 && (lowest_flown - flight.min_altitude_m).abs() < 0.05);
    // Aloft (farther than 1 m across from the take-off and the hold, the
    // stops on the ground), from the grid by hand: the lowest height less
    // the UAV radius. Just after lift-off up the slope, with the payload's
    // weight still sagging it, the vehicle comes within its radius of the
    // ground there.
    let heights = grid(&map);
    let (origin, _) = t.footprint_m();
    let ground = |xy: DVec2| triangle_height_m(&heights, (xy - origin) / t.cell_m());
    let stops = [map.takeoff_m().truncate(), map.mission.hold_m.truncate()];
    let aloft = flight
        .telemetry
        .iter()
        .filter(|r| stops.iter().all(|s| s.distance(r.pos_m.truncate()) > 1.0))
        .map(|r| r.pos_m.z - ground(r.pos_m.truncate()) - R)
        .fold(f64::INFINITY, f64::min);
    let reported = flight.terrain_clearance_m.unwrap();
    assert!((reported - aloft).abs() < 1e-9, "{reported} vs {aloft}");
    assert!(reported > -R && reported > flight.min_altitude_m - R, "{reported}");
    // Each shape's clearance, the terrain's last; the nearest of all named.
    let each = &flight.shape_clearances;
    assert_eq!(each.len(), 1 + map.cylinders.len() + map.boxes.len());
    assert_eq!(each.last().unwrap().shape.to_string(), "terrain");
    assert_eq!(each.last().unwrap().clearance_m, reported);
    let shapes = each[..each.len() - 1].iter().map(|s| s.clearance_m);
    assert_eq!(shapes.fold(f64::INFINITY, f64::min), flight.min_clearance_m);
    let nearest = each
        .iter()
        .min_by(|a, b| a.clearance_m.total_cmp(&b.clearance_m))
        .unwrap();
    assert_eq!(flight.closest_shape, Some(nearest.shape));
    // Through the hill at the start's height: a crash on the ground.
    let mut low = s.waypoints_m;
    for (k, w) in low.iter_mut().enumerate().take(4).skip(1) {
        *w = a.lerp(b, k as f64 / 4.0);
    }
    let crash = fly_mission(&params, &map, &low, &FlightConfig::default()).unwrap();
    assert!(
        crash.collided && crash.collision_cause.as_deref() == Some("ground"),
        "{crash:?}"
    );
}

#[test]
fn a_terrain_map_round_trips_and_moves_with_its_ground() {
    let map = hillside();
    let again = Map::parse_in(&map.to_toml().unwrap(), Path::new("maps/sites")).unwrap();
    assert_eq!(again, map);
    let offset = DVec3::new(5.0, -3.0, 2.0);
    let moved = map.translated(offset);
    moved.validate(R).unwrap();
    let xy = DVec2::new(31.3, 17.9);
    assert!((moved.ground_height_m(xy + offset.truncate()) - map.ground_height_m(xy) - 2.0).abs() < 1e-9);
    let reread = Map::parse_in(&moved.to_toml().unwrap(), Path::new("maps/sites")).unwrap();
    assert!(
        (reread.ground_height_m(xy + offset.truncate()) - moved.ground_height_m(xy + offset.truncate())).abs() < 1e-9
    );
}
