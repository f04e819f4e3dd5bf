//! No-fly zones: the geometry module's signed distances to a prism agree
//! with a closed form written here (a winding number and the nearest edge,
//! extruded); a zone in latitude and longitude is the same zone as in local
//! metres; the planner goes around one and the flight clears it; bad zones
//! are refused by field.

mod common;

use common::dense_min;
use glam::{DVec2, DVec3};
use quadplan::geo::GeoOrigin;
use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::{Map, ObjectiveWeights, PlanningProblem, plan};
use quadplan::sim::{FlightConfig, fly_mission};
use quadplan::world::{NoFlyZone, Solid};
use rand::{Rng, SeedableRng};

/// An L over the straight line from the start to the hold: 4 x 6 m with
/// the 2 x 2 m upper-right corner cut out.
fn ell() -> Vec<DVec2> {
    [(6.0, 2.0), (10.0, 2.0), (10.0, 6.0), (8.0, 6.0), (8.0, 8.0), (6.0, 8.0)]
        .map(|(x, y)| DVec2::new(x, y))
        .to_vec()
}

fn zone(ring: Vec<DVec2>, ceiling_m: Option<f64>) -> NoFlyZone {
    NoFlyZone {
        name: Some("yard".into()),
        polygon_xy_m: Some(ring),
        polygon_lat_lon_deg: None,
        floor_m: 0.0,
        ceiling_m,
    }
}

/// Signed distance to the prism over `ring` from `floor` to `ceiling`,
/// from its definition: inside by the winding number, the nearest edge's
/// distance in the plane, combined with the height's excess.
fn prism_sd(ring: &[DVec2], floor: f64, ceiling: f64, p: DVec3) -> f64 {
    let q = p.truncate();
    let n = ring.len();
    let mut winding = 0.0;
    let mut nearest = f64::INFINITY;
    for k in 0..n {
        let (a, b) = (ring[k] - q, ring[(k + 1) % n] - q);
        winding += a.perp_dot(b).atan2(a.dot(b));
        let e = ring[(k + 1) % n] - ring[k];
        let t = ((q - ring[k]).dot(e) / e.dot(e)).clamp(0.0, 1.0);
        nearest = nearest.min((ring[k] + t * e - q).length());
    }
    let plane = if winding.abs() > std::f64::consts::PI {
        -nearest
    } else {
        nearest
    };
    let height = (floor - p.z).max(p.z - ceiling);
    if plane <= 0.0 && height <= 0.0 {
        plane.max(height)
    } else {
        DVec2::new(plane.max(0.0), height.max(0.0)).length()
    }
}

/// A map whose straight line from start to hold runs through the L.
fn map_with(zones: Vec<NoFlyZone>) -> Map {
    let mut map = common::one_shape_map("one zone");
    map.no_fly = zones;
    map
}

#[test]
fn signed_distances_agree_with_the_closed_form_for_an_l_and_a_pentagon() {
    let pentagon: Vec<DVec2> = (0..5)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 5.0;
            DVec2::new(8.0 + 3.0 * a.cos(), 5.0 + 3.0 * a.sin())
        })
        .collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    for (ring, top) in [(ell(), 9.0), (pentagon, 7.0)] {
        let s = Solid::no_fly(0, &zone(ring.clone(), Some(top)), &ring, 12.0);
        for _ in 0..300 {
            let p = DVec3::new(
                rng.random_range(4.0..12.0),
                rng.random_range(1.0..9.0),
                rng.random_range(-1.0..11.0),
            );
            let q = p + DVec3::new(
                rng.random_range(-4.0..4.0),
                rng.random_range(-4.0..4.0),
                rng.random_range(-3.0..3.0),
            );
            let sd = |x: DVec3| prism_sd(&ring, 0.0, top, x);
            let point = s.signed_distance_to_point_m(p);
            assert!((point - sd(p)).abs() < 1e-9, "at {p}: {point} vs {}", sd(p));
            let seg = s.signed_distance_to_segment_m(p, q);
            let sampled = dense_min(&[p, q], &sd);
            if sampled > 0.0 {
                assert!(
                    seg <= sampled + 1e-6 && seg >= sampled - 1e-3,
                    "{p} {q}: {seg} vs {sampled}"
                );
            } else {
                assert!(
                    seg <= sampled + 1e-6 && seg >= sampled - 1e-3,
                    "{p} {q}: {seg} vs {sampled} inside"
                );
            }
            let depth = s.penetration_depth_m(p, q, 0.3);
            let want = (0.3 - sampled).max(0.0);
            assert!(
                depth >= want - 1e-6 && depth <= want + 1e-3,
                "{p} {q}: depth {depth} vs {want}"
            );
        }
    }
}

#[test]
fn a_zone_in_latitude_and_longitude_is_the_zone_in_local_metres() {
    let r = VehicleParams::default().uav_radius_m();
    let origin = GeoOrigin::new(-10.48, 105.63, 120.0).unwrap();
    let degrees: Vec<[f64; 2]> = ell()
        .iter()
        .map(|p| {
            let g = origin.to_geodetic(p.extend(0.0));
            [g.lat_deg, g.lon_deg]
        })
        .collect();
    let local = map_with(vec![zone(ell(), Some(9.0))]);
    let mut geo = map_with(vec![NoFlyZone {
        polygon_xy_m: None,
        polygon_lat_lon_deg: Some(degrees),
        ..zone(ell(), Some(9.0))
    }]);
    geo.geo = Some(origin);
    geo.validate(r).unwrap();
    let path = [
        DVec3::new(0.0, 0.0, 4.0),
        DVec3::new(12.0, 9.5, 4.0),
        DVec3::new(14.0, 1.0, 10.0),
    ];
    let (a, b) = (local.nearest_static(&path, r), geo.nearest_static(&path, r));
    assert_eq!(a.1.map(|id| id.to_string()).as_deref(), Some("no-fly 0"));
    assert_eq!(a.1, b.1);
    assert!((a.0 - b.0).abs() < 1e-6, "{} vs {}", a.0, b.0);
    // Moved as a whole, the zone moves with the map.
    let offset = DVec3::new(3.0, -2.0, 1.0);
    let moved: Vec<DVec3> = path.iter().map(|p| *p + offset).collect();
    let c = geo.translated(offset).nearest_static(&moved, r);
    assert!((c.0 - b.0).abs() < 1e-6, "{} vs {}", c.0, b.0);
}

#[test]
fn the_planner_goes_around_a_zone_and_the_flight_clears_it() {
    let params = VehicleParams::default();
    let r = params.uav_radius_m();
    for ceiling in [None, Some(9.0)] {
        let map = map_with(vec![zone(ell(), ceiling)]);
        let top = ceiling.unwrap_or(f64::INFINITY);
        let sd = |p: DVec3| prism_sd(&ell(), 0.0, top, p);
        let problem = PlanningProblem::new(map.clone(), &params, 1.0, ObjectiveWeights::default()).unwrap();
        let config = OptimizerConfig::new(Algorithm::Cmaes)
            .agents(30)
            .iterations(200)
            .seed(1);
        let s = plan(&problem, config, None).unwrap().summary;
        assert!(s.collision_free, "{:?}", s.min_clearance_m);
        let planned = dense_min(&s.reference_m, &sd) - r;
        assert!(
            planned > 0.0 && (planned - s.min_clearance_m).abs() < 2e-3,
            "{planned} vs {}",
            s.min_clearance_m
        );
        let flight = fly_mission(&params, &map, &s.waypoints_m, &FlightConfig::default()).unwrap();
        assert!(!flight.collided && flight.release_time_s.is_finite(), "{flight:?}");
        let path: Vec<DVec3> = flight.telemetry.iter().map(|row| row.pos_m).collect();
        let flown = dense_min(&path, &sd) - r;
        assert!(
            flown > 0.0 && (flown - flight.min_clearance_m).abs() < 2e-3,
            "{flown} vs {}",
            flight.min_clearance_m
        );
        assert_eq!(
            flight.closest_shape.map(|id| id.to_string()).as_deref(),
            Some("no-fly 0")
        );
    }
}

#[test]
fn bad_zones_are_refused_by_field() {
    let r = VehicleParams::default().uav_radius_m();
    let with = |f: &dyn Fn(&mut NoFlyZone)| {
        let mut z = zone(ell(), Some(9.0));
        f(&mut z);
        map_with(vec![z])
    };
    let bow = vec![
        DVec2::new(6.0, 2.0),
        DVec2::new(10.0, 8.0),
        DVec2::new(10.0, 2.0),
        DVec2::new(6.0, 8.0),
    ];
    let many: Vec<DVec2> = (0..65)
        .map(|k| DVec2::from_angle(std::f64::consts::TAU * k as f64 / 65.0) * 2.0 + DVec2::new(8.0, 5.0))
        .collect();
    let cases: Vec<(Map, &str, &str)> = vec![
        (
            with(&|z| z.polygon_xy_m = Some(bow.clone())),
            "no_fly[0].polygon_xy_m",
            "cross",
        ),
        (
            with(&|z| z.polygon_xy_m = Some(ell()[..2].to_vec())),
            "no_fly[0].polygon_xy_m",
            "3 to 64",
        ),
        (
            with(&|z| z.polygon_xy_m = Some(many.clone())),
            "no_fly[0].polygon_xy_m",
            "got 65",
        ),
        (
            with(&|z| z.polygon_xy_m.as_mut().unwrap().insert(1, DVec2::new(6.0, 2.0))),
            "no_fly[0].polygon_xy_m",
            "repeated",
        ),
        (
            with(&|z| z.polygon_xy_m.as_mut().unwrap()[2].x = f64::NAN),
            "no_fly[0].polygon_xy_m[2]",
            "",
        ),
        (
            with(&|z| z.ceiling_m = Some(-1.0)),
            "no_fly[0].ceiling_m",
            "above the floor",
        ),
        (
            with(&|z| {
                z.ceiling_m = None;
                z.floor_m = 12.5;
            }),
            "no_fly[0].floor_m",
            "no ceiling",
        ),
        (
            with(&|z| z.polygon_lat_lon_deg = Some(vec![[0.0, 0.0]; 3])),
            "no_fly[0]",
            "not both",
        ),
        (with(&|z| z.polygon_xy_m = None), "no_fly[0]", "needs its corners"),
        (
            with(&|z| {
                z.polygon_xy_m = None;
                z.polygon_lat_lon_deg = Some(vec![[1.0, 2.0], [1.0, 2.001], [1.001, 2.0]]);
            }),
            "no_fly[0].polygon_lat_lon_deg",
            "[geo]",
        ),
    ];
    for (m, field, says) in cases {
        let e = m.validate(r).unwrap_err().to_string();
        assert!(e.contains(field) && e.contains(says), "{field} / {says}: {e}");
    }
    let mut m = with(&|z| {
        z.polygon_xy_m = None;
        z.polygon_lat_lon_deg = Some(vec![[1.0, 2.0], [95.0, 2.001], [1.001, 2.0]]);
    });
    m.geo = Some(GeoOrigin::new(1.0, 2.0, 0.0).unwrap());
    let e = m.validate(r).unwrap_err().to_string();
    assert!(e.contains("no_fly[0].polygon_lat_lon_deg[1].lat_deg"), "{e}");
    // A mission point inside the zone names it.
    let mut m = map_with(vec![zone(ell(), Some(9.0))]);
    m.mission.release_m = DVec3::new(7.0, 3.0, 5.0);
    let e = m.validate(r).unwrap_err().to_string();
    assert!(e.contains("mission.release_m") && e.contains("no-fly 0"), "{e}");
    let unknown = "name = \"x\"\n[[no_fly]]\npolygon_xy_m = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]\nheight = 3.0\n";
    assert!(Map::parse(unknown).unwrap_err().to_string().contains("height"));
}

#[test]
fn a_map_file_with_zones_round_trips() {
    let mut m = map_with(vec![
        zone(ell(), Some(9.0)),
        NoFlyZone {
            polygon_xy_m: None,
            polygon_lat_lon_deg: Some(vec![[1.0, 2.0], [1.0, 2.0001], [1.0001, 2.0]]),
            floor_m: 2.0,
            ..zone(vec![], None)
        },
    ]);
    m.geo = Some(GeoOrigin::new(1.0, 2.0, 0.0).unwrap());
    let text = m.to_toml().unwrap();
    assert!(text.contains("[[no_fly]]"), "{text}");
    assert_eq!(Map::parse(&text).unwrap(), m);
}
