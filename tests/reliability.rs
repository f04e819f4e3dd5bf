//! Inputs that validation accepts must not crash, hang or fly underground,
//! and inputs it should refuse are refused by name. Each test is one of the
//! reproducers of the reliability review, written down.

use glam::DVec3;
use quadplan::control::{SensorNoise, Setpoint};
use quadplan::model::VehicleParams;
use quadplan::model::params::{DEFAULT_VEHICLE_TOML, MAX_PAYLOAD_FRACTION};
use quadplan::planning::Map;
use quadplan::sim::{FlightConfig, PayloadEvent, Reference, fly_mission, fly_reference};

const R: f64 = 0.377;

fn hybrid_waypoints(map: &Map) -> Vec<DVec3> {
    map.paper_result("hho-gwo").unwrap().waypoints_m.clone()
}

#[test]
fn every_accepted_payload_flies_the_map1_mission_within_half_a_metre() {
    let map = Map::builtin(1, R).unwrap();
    let base = VehicleParams::default();
    let empty_kg = base.mass_properties(false).mass_kg;
    let limit_kg = MAX_PAYLOAD_FRACTION * empty_kg;
    assert!((limit_kg - 2.0).abs() < 1e-9, "2 kg on the 3 kg airframe");
    for payload_kg in [0.0, 1.0, 2.0, limit_kg] {
        let v = base.with_payload_kg(payload_kg).unwrap();
        let r = fly_mission(&v, &map, &hybrid_waypoints(&map), &FlightConfig::default()).unwrap();
        println!(
            "payload {payload_kg} kg: max error {:.3} m, lowest {:.3} m",
            r.max_error_m, r.min_altitude_m
        );
        assert!(r.max_error_m < 0.5, "{payload_kg} kg: max error {}", r.max_error_m);
        assert!(r.diverged.is_none());
        assert_ne!(r.collision_cause.as_deref(), Some("ground"), "{payload_kg} kg");
    }
    let err = base.with_payload_kg(limit_kg + 0.01).unwrap_err().to_string();
    assert!(err.contains("mass.payload_kg") && err.contains("controller"), "{err}");
}

#[test]
fn waypoints_far_outside_the_map_are_refused_at_once() {
    let map = Map::builtin(1, R).unwrap();
    let v = VehicleParams::default();
    for x in [1e300, 1e15, 1e6, 1e5, f64::NAN, f64::INFINITY] {
        let mut wps = hybrid_waypoints(&map);
        wps[1].x = x;
        let t0 = std::time::Instant::now();
        let err = fly_mission(&v, &map, &wps, &FlightConfig::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("waypoints[1]"), "{x}: {err}");
        assert!(t0.elapsed().as_secs_f64() < 1.0, "refused before flying");
    }
}

#[test]
fn a_mission_longer_than_the_limit_is_refused_before_it_is_flown() {
    let mut map = Map::builtin(1, R).unwrap();
    map.bounds.min_m = DVec3::new(-400.0, -400.0, 0.0);
    map.bounds.max_m = DVec3::new(400.0, 400.0, 400.0);
    map.validate(R).unwrap();
    let mut wps = hybrid_waypoints(&map);
    for (k, i) in [1, 2, 3, 5, 6, 7].into_iter().enumerate() {
        let s = if k % 2 == 0 { 400.0 } else { -400.0 };
        wps[i] = DVec3::new(s, -s, 300.0);
    }
    let err = fly_mission(&VehicleParams::default(), &map, &wps, &FlightConfig::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("3600 s"), "{err}");
    // Too large a box is refused by the map itself.
    map.bounds.max_m.x = 6000.0;
    assert!(map.validate(R).unwrap_err().to_string().contains("bounds"));
}

#[test]
fn flying_underground_ends_the_flight_as_a_ground_collision() {
    let map = Map::builtin(1, R).unwrap();
    let mut wps = hybrid_waypoints(&map);
    wps[2].z = -9.0;
    wps[3].z = -9.0;
    let r = fly_mission(&VehicleParams::default(), &map, &wps, &FlightConfig::default()).unwrap();
    assert!(r.collided);
    assert_eq!(r.collision_cause.as_deref(), Some("ground"));
    assert!(
        r.min_altitude_m < -0.05 && r.min_altitude_m > -0.5,
        "stopped at once: {}",
        r.min_altitude_m
    );
    assert!(
        r.mission_time_s < 40.0,
        "the flight ended early: {} s",
        r.mission_time_s
    );
}

/// A hover that jumps 100 m sideways: no controller tracks that.
struct Jump;

impl Reference for Jump {
    fn sample(&self, t_s: f64, _: &mut usize) -> Setpoint {
        let x = if t_s < 1.0 { 0.0 } else { 100.0 };
        Setpoint {
            pos_world_m: DVec3::new(x, 0.0, 10.0),
            ..Setpoint::default()
        }
    }
    fn duration_s(&self) -> f64 {
        20.0
    }
}

#[test]
fn the_watchdog_stops_a_flight_the_loop_has_lost() {
    let cfg = FlightConfig {
        noise: SensorNoise::NONE,
        ..FlightConfig::default()
    };
    let r = fly_reference(&VehicleParams::default(), &Jump, &cfg, |_| PayloadEvent::None);
    let d = r.diverged.expect("diverged");
    assert!(
        (1.0..1.1).contains(&d.t_s),
        "stopped when the error passed 10 m: {}",
        d.t_s
    );
    assert!(d.cause.contains("tracking error"), "{}", d.cause);
    assert!(r.mission_time_s < 1.1);
}

#[test]
fn vehicle_files_are_checked_against_physics_not_only_signs() {
    for (from, to, field) in [
        (
            "motor_time_constant_s = 0.02 ",
            "motor_time_constant_s = 1e-9 ",
            "rotor.motor_time_constant_s",
        ),
        (
            "motor_time_constant_s = 0.02 ",
            "motor_time_constant_s = 1e-4 ",
            "rotor.motor_time_constant_s",
        ),
        (
            "rotor_inertia_kg_m2 = 6.0e-5 ",
            "rotor_inertia_kg_m2 = 1 ",
            "rotor.rotor_inertia_kg_m2",
        ),
        (
            "center_radius_m = 0.1 ",
            "center_radius_m = 100 ",
            "mass.center_radius_m",
        ),
    ] {
        let text = DEFAULT_VEHICLE_TOML.replacen(from, to, 1);
        assert_ne!(text, DEFAULT_VEHICLE_TOML, "{from} is in the file");
        let err = VehicleParams::from_toml(&text).unwrap_err().to_string();
        assert!(err.contains(field), "{to}: {err}");
    }
}

#[test]
fn maps_refuse_underground_and_repeated_mission_points_and_bad_paper_tables() {
    let text = quadplan::planning::map::BUILTIN_MAPS[0].1;
    let cases = [
        (
            "hold_m = [10.0, 7.0, 0.0]",
            "hold_m = [10.0, 7.0, -5.0]",
            "mission.hold_m",
        ),
        (
            "release_m = [7.5, 12.5, 15.0]",
            "release_m = [0.0, 0.0, 15.0]",
            "distinct",
        ),
        ("path_length_m = 37.53", "path_length_m = nan", "paper[0].path_length_m"),
        ("[1.23, 2.44, 9.35]", "[1.23, nan, 9.35]", "paper[0].waypoints_m[1]"),
        ("[1.23, 2.44, 9.35]", "[1.23, inf, 9.35]", "paper[0].waypoints_m[1]"),
    ];
    for (from, to, field) in cases {
        let bad = text.replacen(from, to, 1);
        assert_ne!(bad, text, "{from} is in map 1");
        let err = Map::from_toml(&bad, R).unwrap_err().to_string();
        assert!(err.contains(field), "{to}: {err}");
    }
}

#[test]
fn an_error_in_a_file_is_reported_once() {
    let bad = quadplan::planning::map::BUILTIN_MAPS[0]
        .1
        .replacen("radius_m = 2.0", "radius_m = -2.0", 1);
    let dir = std::env::temp_dir().join(format!("quadplan-rel-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(&path, bad).unwrap();
    let err = anyhow::Error::from(Map::load(&path, R).unwrap_err());
    let shown = format!("{err:#}");
    assert_eq!(shown.matches("invalid obstacles[0].radius_m").count(), 1, "{shown}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_vehicle_the_loop_cannot_fly_is_refused_by_its_closed_loop_check() {
    // Every constant passes its own check, but a drag of 300 N s/m leaves the
    // position loop a metre short of a 1 m step after 6 s.
    let text = DEFAULT_VEHICLE_TOML.replacen(
        "linear_n_s_per_m = [0.25, 0.25, 0.35]",
        "linear_n_s_per_m = [300.0, 300.0, 300.0]",
        1,
    );
    assert_ne!(text, DEFAULT_VEHICLE_TOML);
    let v = VehicleParams::from_toml(&text).expect("each constant is in range");
    let err = quadplan::sim::check_closed_loop(&v).unwrap_err().to_string();
    assert!(err.contains("closed loop") && err.contains("step"), "{err}");
    quadplan::sim::check_closed_loop(&VehicleParams::default()).unwrap();
}

#[test]
fn saturated_steps_count_the_altitude_loop_at_its_limit() {
    // With 2 kg on a 3 kg airframe the altitude integrator needs more than
    // its 5 m/s^2 limit for the loaded leg; the motors never saturate.
    let map = Map::builtin(1, R).unwrap();
    let fly = |kg: f64| {
        let v = VehicleParams::default().with_payload_kg(kg).unwrap();
        fly_mission(&v, &map, &hybrid_waypoints(&map), &FlightConfig::default()).unwrap()
    };
    assert_eq!(fly(1.0).saturated_steps, 0);
    let heavy = fly(2.0);
    assert!(heavy.saturated_steps > 10_000, "{}", heavy.saturated_steps);
}
