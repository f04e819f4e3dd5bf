//! Cylinders and boxes: the geometry module's signed distances agree with
//! closed forms written here from first principles; a path through each
//! shape is penalised; the planner goes around it; the flight clears it.
//! Every clearance below is checked against the closed forms (sampled
//! densely along the segments), not through `quadplan::world`.

mod common;

use common::dense_min;
use glam::{DVec2, DVec3};
use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::{Map, ObjectiveWeights, PlanningProblem, plan};
use quadplan::sim::{FlightConfig, fly_mission};
use quadplan::world::{Building, Cylinder, Obstacle, Solid};
use rand::{Rng, SeedableRng};

/// Signed distance to an upright cylinder, from its definition: the disc's
/// radial excess and the height's excess, combined outside, the nearer
/// face inside.
fn cylinder_sd(c: &Cylinder, top_m: f64, p: DVec3) -> f64 {
    let dr = (p.truncate() - c.center_xy_m).length() - c.radius_m;
    let dz = (c.bottom_m.unwrap_or(0.0) - p.z).max(p.z - top_m);
    if dr <= 0.0 && dz <= 0.0 {
        dr.max(dz)
    } else {
        DVec2::new(dr.max(0.0), dz.max(0.0)).length()
    }
}

/// Signed distance to a turned box, from its definition: in the box's own
/// axes, the excess over each half extent.
fn box_sd(b: &Building, p: DVec3) -> f64 {
    let (s, c) = b.yaw_deg.to_radians().sin_cos();
    let d = p - b.center_m;
    let local = DVec3::new(c * d.x + s * d.y, -s * d.x + c * d.y, d.z);
    let q = local.abs() - b.half_extents_m;
    q.max(DVec3::ZERO).length() + q.max_element().min(0.0)
}

fn mast() -> Cylinder {
    Cylinder {
        center_xy_m: DVec2::new(8.0, 5.0),
        radius_m: 1.5,
        bottom_m: None,
        top_m: Some(10.0),
    }
}

fn building() -> Building {
    Building {
        center_m: DVec3::new(8.0, 5.0, 4.0),
        half_extents_m: DVec3::new(1.5, 2.0, 4.0),
        yaw_deg: 30.0,
    }
}

/// A map whose straight line from start to hold runs through (8, 5).
fn map_with(cylinders: Vec<Cylinder>, boxes: Vec<Building>) -> Map {
    let mut map = common::one_shape_map("one shape");
    map.cylinders = cylinders;
    map.boxes = boxes;
    map
}

/// A closed-form signed distance (m) to one shape.
type SignedDistance = Box<dyn Fn(DVec3) -> f64>;

#[test]
fn signed_distances_agree_with_the_closed_forms() {
    let c = mast();
    let b = building();
    let solids = [Solid::cylinder(0, &c, 0.0, 12.0), Solid::building(0, &b)];
    let closed: [&dyn Fn(DVec3) -> f64; 2] = [&|p| cylinder_sd(&c, 10.0, p), &|p| box_sd(&b, p)];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    for _ in 0..400 {
        let p = DVec3::new(
            rng.random_range(4.0..12.0),
            rng.random_range(1.0..9.0),
            rng.random_range(-1.0..12.0),
        );
        let q = p + DVec3::new(
            rng.random_range(-3.0..3.0),
            rng.random_range(-3.0..3.0),
            rng.random_range(-3.0..3.0),
        );
        for (s, sd) in solids.iter().zip(closed) {
            let point = s.signed_distance_to_point_m(p);
            assert!((point - sd(p)).abs() < 1e-9, "{:?} at {p}: {point} vs {}", s.id, sd(p));
            // Outside, the segment's distance is the sampled minimum, less
            // at most half a sample step (and more by at most parry's GJK
            // tolerance, up to a few micrometres on a cylinder's rim); inside, the
            // deepest sample bounds it.
            let seg = s.signed_distance_to_segment_m(p, q);
            let sampled = dense_min(&[p, q], sd);
            if sampled > 0.0 {
                assert!(
                    seg <= sampled + 1e-5 && seg >= sampled - 1e-3,
                    "{:?} {p} {q}: {seg} vs {sampled}",
                    s.id
                );
            } else {
                assert!(seg <= sampled + 1e-6, "{:?} {p} {q}: {seg} vs {sampled}", s.id);
            }
            // The planner's depth into the shape grown by a UAV's radius:
            // at least the sampled one, more by at most half a sample step.
            let depth = s.penetration_depth_m(p, q, 0.3);
            let want = (0.3 - sampled).max(0.0);
            assert!(
                depth >= want - 1e-9 && depth <= want + 1e-3,
                "{:?} {p} {q}: depth {depth} vs {want}",
                s.id
            );
        }
    }
}

#[test]
fn a_path_through_a_cylinder_or_a_box_is_penalised() {
    let params = VehicleParams::default();
    let free = map_with(vec![], vec![]);
    let straight = |m: &Map| {
        let mp = m.mission;
        let wps: Vec<DVec3> = (0..9)
            .map(|k| match k {
                0..=4 => mp.start_m.lerp(mp.hold_m, k as f64 / 4.0),
                _ => mp.hold_m.lerp(mp.release_m, (k - 4) as f64 / 4.0),
            })
            .collect();
        PlanningProblem::decision_vector(&wps.try_into().unwrap())
    };
    let j = |m: Map| {
        let x = straight(&m);
        PlanningProblem::new(m, &params, 1.0, ObjectiveWeights::default())
            .unwrap()
            .terms(&x)
    };
    let clear = j(free);
    assert_eq!(clear.violation, 0.0);
    for blocked in [map_with(vec![mast()], vec![]), map_with(vec![], vec![building()])] {
        let t = j(blocked);
        assert!(t.violation > 0.01 && t.cost > 5.0 * clear.cost, "{t:?} vs {clear:?}");
        assert_eq!(t.length_m, clear.length_m);
    }
}

#[test]
fn the_planner_goes_around_and_the_flight_clears_each_shape() {
    let params = VehicleParams::default();
    let r = params.uav_radius_m();
    let cases: [(Map, SignedDistance); 3] = [
        (
            map_with(vec![mast()], vec![]),
            Box::new(|p| cylinder_sd(&mast(), 10.0, p)),
        ),
        (map_with(vec![], vec![building()]), Box::new(|p| box_sd(&building(), p))),
        // No top: an SPSO threat, reaching above the box.
        (
            map_with(vec![Cylinder { top_m: None, ..mast() }], vec![]),
            Box::new(|p| cylinder_sd(&mast(), f64::INFINITY, p)),
        ),
    ];
    for ((mut map, sd), nearest) in cases.into_iter().zip(["cylinder 0", "box 0", "cylinder 0"]) {
        // A sphere in a corner, far from every path: the flight names the shape.
        map.obstacles.push(Obstacle {
            center_m: DVec3::new(0.0, 12.0, 11.0),
            radius_m: 0.5,
        });
        let problem = PlanningProblem::new(map.clone(), &params, 1.0, ObjectiveWeights::default()).unwrap();
        let config = OptimizerConfig::new(Algorithm::Cmaes)
            .agents(30)
            .iterations(200)
            .seed(1);
        let outcome = plan(&problem, config, None).unwrap();
        let s = &outcome.summary;
        assert!(s.collision_free, "{}: {:?}", map.boxes.len(), s.min_clearance_m);
        let planned = dense_min(&s.reference_m, &*sd) - r;
        assert!(planned > 0.0, "the plan's own clearance, sampled: {planned}");
        assert!(
            (planned - s.min_clearance_m).abs() < 2e-3,
            "{planned} vs {}",
            s.min_clearance_m
        );
        let flight = fly_mission(&params, &map, &s.waypoints_m, &FlightConfig::default()).unwrap();
        assert!(!flight.collided && flight.release_time_s.is_finite(), "{flight:?}");
        let path: Vec<DVec3> = flight.telemetry.iter().map(|row| row.pos_m).collect();
        let flown = dense_min(&path, &*sd) - r;
        assert!(flown > 0.0, "flown clearance {flown}");
        assert!(
            (flown - flight.min_clearance_m).abs() < 2e-3,
            "{flown} vs {}",
            flight.min_clearance_m
        );
        assert_eq!(flight.closest_shape.map(|id| id.to_string()).as_deref(), Some(nearest));
    }
}

/// The depot yard's flight names the shape it came closest to: the one
/// whose closed-form clearance along the flown path is smallest.
#[test]
fn the_flight_names_the_nearest_of_several_shapes() {
    let params = VehicleParams::default();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("maps/sites/depot-yard.toml");
    let map = Map::load(&path, params.uav_radius_m()).unwrap();
    let problem = PlanningProblem::new(map.clone(), &params, 1.0, ObjectiveWeights::default()).unwrap();
    let config = OptimizerConfig::new(Algorithm::Cmaes)
        .agents(30)
        .iterations(200)
        .seed(1);
    let s = plan(&problem, config, None).unwrap().summary;
    let flight = fly_mission(&params, &map, &s.waypoints_m, &FlightConfig::default()).unwrap();
    let flown: Vec<DVec3> = flight.telemetry.iter().map(|row| row.pos_m).collect();
    let mut shapes: Vec<(String, f64)> = map
        .cylinders
        .iter()
        .enumerate()
        .map(|(i, c)| {
            (
                format!("cylinder {i}"),
                dense_min(&flown, &|p| cylinder_sd(c, c.top_m.unwrap(), p)),
            )
        })
        .collect();
    shapes.extend(
        map.boxes
            .iter()
            .enumerate()
            .map(|(i, b)| (format!("box {i}"), dense_min(&flown, &|p| box_sd(b, p)))),
    );
    let (name, sd) = shapes.iter().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    assert!(!flight.collided, "{flight:?}");
    assert_eq!(
        flight.closest_shape.map(|id| id.to_string()),
        Some(name.clone()),
        "{shapes:?}"
    );
    assert!((sd - params.uav_radius_m() - flight.min_clearance_m).abs() < 2e-3);
}

#[test]
fn a_mission_point_inside_a_shape_and_bad_shapes_are_refused_by_field() {
    let r = VehicleParams::default().uav_radius_m();
    let mut m = map_with(vec![mast()], vec![]);
    m.mission.release_m = DVec3::new(8.0, 5.0, 8.0);
    let e = m.validate(r).unwrap_err().to_string();
    assert!(e.contains("mission.release_m") && e.contains("cylinder 0"), "{e}");
    let mut m = map_with(vec![], vec![building()]);
    m.mission.release_m = DVec3::new(8.0, 5.0, 8.2);
    let e = m.validate(r).unwrap_err().to_string();
    assert!(e.contains("mission.release_m") && e.contains("box 0"), "{e}");
    let bad = [
        (
            map_with(
                vec![],
                vec![Building {
                    half_extents_m: DVec3::new(1.0, -1.0, 1.0),
                    ..building()
                }],
            ),
            "boxes[0].half_extents_m",
        ),
        (
            map_with(
                vec![Cylinder {
                    radius_m: f64::NAN,
                    ..mast()
                }],
                vec![],
            ),
            "cylinders[0].radius_m",
        ),
        (
            map_with(
                vec![Cylinder {
                    top_m: Some(-1.0),
                    ..mast()
                }],
                vec![],
            ),
            "cylinders[0].top_m",
        ),
        (
            map_with(
                vec![Cylinder {
                    bottom_m: Some(13.0),
                    top_m: None,
                    ..mast()
                }],
                vec![],
            ),
            "cylinders[0].bottom_m",
        ),
        (
            map_with(
                vec![],
                vec![Building {
                    yaw_deg: f64::INFINITY,
                    ..building()
                }],
            ),
            "boxes[0].yaw_deg",
        ),
    ];
    for (m, field) in bad {
        let e = m.validate(r).unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
    let unknown = "name = \"x\"\n[[cylinders]]\ncenter_xy_m = [0.0, 0.0]\nradius_m = 1.0\nheight = 3.0\n";
    assert!(Map::parse(unknown).unwrap_err().to_string().contains("height"));
}

#[test]
fn a_map_file_with_shapes_round_trips() {
    let m = map_with(vec![mast(), Cylinder { top_m: None, ..mast() }], vec![building()]);
    let again = Map::parse(&m.to_toml().unwrap()).unwrap();
    assert_eq!(m, again);
}
