//! SPSO's Christmas Island site: the DEM read as MATLAB's `H(y, x)` reads
//! it (heights compared with values read from the file by an independent
//! reader), the threats standing on the ground with no top, and the
//! planner's curve kept clear of every threat (horizontal distance to each
//! axis, from first principles) and above the ground.

use std::path::Path;

use glam::{DVec2, DVec3};
use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::{Map, ObjectiveWeights, PlanningProblem, plan};

const R: f64 = 0.377;
const SITE: &str = "maps/sites/spso-christmas-island.toml";

/// (x, y, H(y, x)) read from `ChrismasTerrain.tif` with Python's `struct`
/// (strip offsets, then little-endian float32 rows from the top).
const MATLAB_H: [(f64, f64, f32); 4] = [
    (200.0, 100.0, 216.926_12),
    (800.0, 800.0, 166.527_45),
    (560.0, 480.0, 174.889_92),
    (520.0, 520.0, 205.543_85),
];

#[test]
fn the_dem_reads_as_matlab_indexes_it() {
    let map = Map::load(Path::new(SITE), R).unwrap();
    let t = map.ground.as_ref().unwrap();
    assert_eq!(t.size(), (1045, 879));
    for (x, y, h) in MATLAB_H {
        // Grid points stand at integer x, y: the height there is the sample, in single precision.
        let got = map.ground_height_m(DVec2::new(x, y));
        assert_eq!(got as f32, h, "H({y}, {x})");
        assert_eq!(got, f64::from(got as f32), "a float32 sample, widened exactly");
    }
    // The start and the goal are 150 m above the ground, as in CreateModel.m.
    let above = |p: DVec3| p.z - map.ground_height_m(p.truncate());
    assert!((above(map.mission.start_m) - 150.0).abs() < 1e-3);
    assert!((above(map.mission.release_m) - 150.0).abs() < 2e-3);
    assert!(above(map.mission.hold_m).abs() < 1e-3, "the pick-up is on the ground");
}

#[test]
fn threats_stand_on_the_ground_under_them_with_no_top() {
    let map = Map::load(Path::new(SITE), R).unwrap();
    assert_eq!(map.cylinders.len(), 6);
    let lowest = map.ground.as_ref().unwrap().height_range_m().0;
    let solids = map.shaped_solids();
    for (i, c) in map.cylinders.iter().enumerate() {
        assert!(c.bottom_m.is_none() && c.top_m.is_none());
        let bottom = map.cylinder_bottom_m(c);
        assert!(bottom >= lowest);
        // Nowhere under it does the ground dip below its bottom.
        for k in 0..500 {
            let (a, r) = (k as f64 * 2.399_963, c.radius_m * ((k as f64 + 0.5) / 500.0).sqrt());
            let p = c.center_xy_m + r * DVec2::new(a.cos(), a.sin());
            let ground = map.ground_height_m(p);
            assert!(
                ground >= bottom,
                "cylinder {i}: ground {ground} below its bottom {bottom}"
            );
            // A point a metre above the ground there is inside it.
            let inside = quadplan::world::static_clearance_m(&[p.extend(ground + 1.0)], &[], &solids, 0.0);
            assert!(inside < 0.0, "cylinder {i} at {p}: {inside}");
        }
    }
}

#[test]
fn the_plan_keeps_clear_of_every_threat_and_above_the_ground() {
    let params = VehicleParams::default();
    let map = Map::load(Path::new(SITE), R).unwrap();
    let problem = PlanningProblem::new(map.clone(), &params, 1.0, ObjectiveWeights::default()).unwrap();
    let config = OptimizerConfig::new(Algorithm::Cmaes)
        .agents(30)
        .iterations(300)
        .seed(1);
    let s = plan(&problem, config, None).unwrap().summary;
    assert!(s.collision_free, "{s:?}");
    // Densely along the curve: each threat's axis is farther than its radius and the UAV's.
    let curve = &s.reference_m;
    for w in curve.windows(2) {
        for k in 0..=20 {
            let p = w[0].lerp(w[1], k as f64 / 20.0);
            for c in &map.cylinders {
                let d = p.truncate().distance(c.center_xy_m);
                assert!(d >= c.radius_m + R - 1e-6, "{p} is {d} m from a threat's axis");
            }
            assert!(
                p.z >= map.ground_height_m(p.truncate()) - 1e-6,
                "{p} is below the ground"
            );
        }
    }
    // The straight line from the start to the pick-up crosses a threat: the plan went around.
    let (a, b) = (map.mission.start_m.truncate(), map.mission.hold_m.truncate());
    let blocked = (0..=200)
        .map(|k| a.lerp(b, k as f64 / 200.0))
        .any(|p| map.cylinders.iter().any(|c| p.distance(c.center_xy_m) < c.radius_m + R));
    assert!(blocked, "the test needs a threat on the straight line");
}

#[test]
fn image_top_applies_to_images_only() {
    let text = std::fs::read_to_string(SITE).unwrap();
    let head = text.split("[terrain]").next().unwrap();
    let inline = format!(
        "{head}[terrain]\ncell_m = 1000.0\norigin_xy_m = [0.0, 0.0]\nheights_m = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]\nimage_top = \"south\"\n"
    );
    let err = Map::from_toml(&inline, R).unwrap_err().to_string();
    assert!(err.contains("terrain.image_top"), "{err}");
    let bad = text.replace("image_top = \"south\"", "image_top = \"west\"");
    let err = Map::parse_in(&bad, Path::new("maps/sites")).unwrap_err().to_string();
    assert!(err.contains("image_top") || err.contains("west"), "{err}");
}
