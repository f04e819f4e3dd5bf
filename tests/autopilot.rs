//! Missions and logs for real autopilots: the exported straight lines keep
//! the margin on every map, the files read back to the same items, the
//! missions fly collision-free, and the ULog is well formed.

use glam::DVec3;

use quadplan::autopilot::mission::{GROUND_HOLD_M, cmd};
use quadplan::autopilot::{self, End, Firmware, GeoMission, Mission, Options, qgc, ulog, wpl};
use quadplan::experiment::default_problem;
use quadplan::geo::GeoOrigin;
use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::{Map, plan};
use quadplan::sim::{FlightConfig, ReferenceParams};
use quadplan::world::min_clearance_m;

const MARGIN_M: f64 = 0.2;

fn default_plan(map: &Map) -> [DVec3; 9] {
    let vehicle = VehicleParams::default();
    let problem = default_problem(map.clone(), &vehicle).unwrap();
    plan(&problem, OptimizerConfig::new(Algorithm::Cmaes).seed(1), None)
        .unwrap()
        .summary
        .waypoints_m
}

fn options(end: End) -> Options {
    Options {
        margin_m: MARGIN_M,
        uav_radius_m: VehicleParams::default().uav_radius_m(),
        reference: ReferenceParams::default(),
        end,
    }
}

fn check(map: &Map, mission: &Mission, label: &str) {
    let r = VehicleParams::default().uav_radius_m();
    // Measured again here, independently of what the export reported.
    let c = min_clearance_m(&mission.path_m, &map.obstacles, r);
    assert!(c >= MARGIN_M, "{label}: exported path clearance {c}");
    assert_eq!(c, mission.clearance_m, "{label}");
    assert_eq!(mission.path_m[0], map.takeoff_m(), "{label}: from the home");
    assert!(mission.path_m.iter().all(|p| p.z >= -1e-9), "{label}: above the ground");
    for stop in [map.mission.start_m, map.mission.hold_m, map.mission.release_m] {
        assert!(
            mission.path_m.iter().any(|p| p.distance(stop) < 1e-9),
            "{label}: visits {stop}"
        );
    }
    let (lo, hi) = mission.acceptance_m;
    assert!(lo >= 0.01 && hi <= 1.0, "{label}: acceptance {lo}..{hi}");
    for it in mission.items.iter().filter(|i| i.command == cmd::NAV_WAYPOINT) {
        let p = it.pos_m.unwrap();
        let ball = min_clearance_m(&[p], &map.obstacles, r) - MARGIN_M;
        assert!(
            it.params[1] <= ball.max(0.1) + 1e-12,
            "{label}: acceptance {} at {p} beyond the margin's ball {ball}",
            it.params[1]
        );
    }
}

#[test]
fn exported_lines_keep_the_margin_on_the_papers_maps_and_the_suite() {
    let mut maps: Vec<(String, Map)> = (1..=3)
        .map(|n| (format!("map{n}"), Map::builtin(n, 0.377).unwrap()))
        .collect();
    let mut suite: Vec<_> = std::fs::read_dir("maps/suite")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    suite.sort();
    assert_eq!(suite.len(), 30);
    for p in suite {
        maps.push((p.display().to_string(), Map::load(&p, 0.377).unwrap()));
    }
    for (label, map) in &maps {
        let wps = default_plan(map);
        let mission = autopilot::build(map, &wps, &options(End::Hover)).unwrap();
        check(map, &mission, label);
        let grab = mission.items.iter().position(|i| i.command == cmd::DO_GRIPPER).unwrap();
        if map.mission.hold_m.z < GROUND_HOLD_M {
            assert_eq!(
                mission.items[grab - 1].command,
                cmd::NAV_LAND,
                "{label}: land, then grab"
            );
        }
    }
}

/// On the site maps the exported lines keep the margin from every shape:
/// cylinders, boxes and no-fly zones, sampled every centimetre on their
/// closed-form distance to a point (not the segment queries the export
/// used), and from the terrain but on the climb and the way down to the hold.
#[test]
fn exported_lines_keep_the_margin_from_every_shape_on_the_site_maps() {
    let r = VehicleParams::default().uav_radius_m();
    for name in ["depot-yard", "mast-field", "school-run", "hillside"] {
        let map = Map::load(std::path::Path::new(&format!("maps/sites/{name}.toml")), r).unwrap();
        let mission = autopilot::build(&map, &default_plan(&map), &options(End::Hover)).unwrap();
        let solids = map.solids();
        let mut sampled = f64::INFINITY;
        for w in mission.path_m.windows(2) {
            let n = (w[0].distance(w[1]) / 0.01).ceil().max(1.0) as usize;
            for k in 0..=n {
                let p = w[0].lerp(w[1], k as f64 / n as f64);
                for s in &solids {
                    sampled = sampled.min(s.signed_distance_to_point_m(p) - r);
                }
                // Over a terrain, the UAV radius and the margin above it, or
                // as much as the lower end of the line has (a line down to
                // the hold or up from the take-off).
                if let Some(t) = &map.ground {
                    let floor = t.height_above_m(w[0]).min(t.height_above_m(w[1])).min(r + MARGIN_M);
                    assert!(
                        t.height_above_m(p) >= floor - 1e-9,
                        "{name}: {p} is {} m above the terrain, below {floor}",
                        t.height_above_m(p)
                    );
                }
            }
        }
        assert!(sampled >= MARGIN_M - 1e-9, "{name}: sampled clearance {sampled}");
        assert!(
            mission.clearance_m <= sampled + 1e-9 && mission.clearance_m >= MARGIN_M,
            "{name}: export says {} against {sampled}",
            mission.clearance_m
        );
    }
}

#[test]
fn an_end_that_crosses_an_obstacle_is_refused_with_the_reason() {
    // Map 3's release point stands above two obstacles.
    let map = Map::builtin(3, 0.377).unwrap();
    let err = autopilot::build(&map, &default_plan(&map), &options(End::Land)).unwrap_err();
    assert!(err.to_string().contains("--end hover"), "{err}");
    let map1 = Map::builtin(1, 0.377).unwrap();
    let rtl = autopilot::build(&map1, &default_plan(&map1), &options(End::ReturnToLaunch));
    if let Ok(m) = rtl {
        check(&map1, &m, "map1 rtl");
        assert_eq!(m.items.last().unwrap().command, cmd::NAV_RETURN_TO_LAUNCH);
    }
}

#[test]
fn a_plan_that_breaks_the_margin_cannot_be_exported() {
    // Planned with a 0.2 m margin, the curve keeps about 0.2 m: a 0.5 m margin cannot be kept.
    let map = Map::builtin(1, 0.377).unwrap();
    let wps = default_plan(&map);
    let planned = min_clearance_m(&quadplan::planning::path::planned_polyline(&wps), &map.obstacles, 0.377);
    assert!(planned < 0.5, "{planned}");
    let err = autopilot::build(
        &map,
        &wps,
        &Options {
            margin_m: 0.5,
            ..options(End::Hover)
        },
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("margin of 0.500 m"), "{err}");
    assert!(err.contains("invalid plan"), "{err}");
}

fn origin() -> GeoOrigin {
    GeoOrigin::new(-35.363262, 149.165237, 584.0).unwrap()
}

#[test]
fn both_files_read_back_to_the_same_items() {
    let map = Map::builtin(2, 0.377).unwrap();
    let mission = autopilot::build(&map, &default_plan(&map), &options(End::Hover)).unwrap();
    let geo = GeoMission::from_local(&mission, &origin());
    let plan_text = serde_json::to_string_pretty(&qgc::to_plan(&geo, Firmware::ArduPilot)).unwrap();
    let from_plan = qgc::from_plan(&plan_text).unwrap();
    let from_wpl = wpl::from_wpl(&wpl::to_wpl(&geo), 1.0).unwrap();
    for read in [&from_plan, &from_wpl] {
        let items = read.to_local(&origin()).unwrap();
        assert_eq!(items.len(), mission.items.len());
        for (a, b) in items.iter().zip(&mission.items) {
            assert_eq!(a.command, b.command);
            for (p, q) in a.params.iter().zip(&b.params) {
                assert!(p == q || (p.is_nan() && q.is_nan()), "{p} {q}");
            }
            match (a.pos_m, b.pos_m) {
                (Some(p), Some(q)) => assert!(p.distance(q) < 1e-5, "{p} {q}"),
                (None, None) => {}
                other => panic!("{other:?}"),
            }
        }
    }
    let v: serde_json::Value = serde_json::from_str(&plan_text).unwrap();
    assert_eq!(v["fileType"], "Plan");
    assert_eq!(v["mission"]["firmwareType"], 3);
    assert_eq!(v["mission"]["vehicleType"], 2);
    assert_eq!(v["mission"]["items"][0]["command"], cmd::NAV_TAKEOFF);
    assert!(
        v["mission"]["items"][0]["params"][3].is_null(),
        "NaN yaw written as null"
    );
    // Read without an origin, the home gives one within a micrometre.
    let derived = from_plan.origin_from_home(map.takeoff_m()).unwrap();
    let home = derived.to_local(&from_plan.home);
    assert!(home.distance(map.takeoff_m()) < 1e-6, "{home}");
}

#[test]
fn exported_missions_fly_collision_free_with_the_payload() {
    let vehicle = VehicleParams::default();
    for n in 1..=3 {
        let map = Map::builtin(n, 0.377).unwrap();
        let mission = autopilot::build(&map, &default_plan(&map), &options(End::Hover)).unwrap();
        // Through the file and back, as `fly --mission` reads it.
        let text = serde_json::to_string(&qgc::to_plan(
            &GeoMission::from_local(&mission, &origin()),
            Firmware::Px4,
        ))
        .unwrap();
        let read = qgc::from_plan(&text).unwrap();
        let items = read.to_local(&origin()).unwrap();
        let (r, reference) =
            autopilot::fly_items(&vehicle, &map, &items, read.cruise_speed_m_s, &FlightConfig::default()).unwrap();
        assert!(
            !r.collided && r.diverged.is_none(),
            "map {n}: {:?} {:?}",
            r.collision_cause,
            r.diverged
        );
        assert!(r.min_clearance_m > 0.0, "map {n}: {}", r.min_clearance_m);
        assert!(r.hold_time_s.is_finite() && r.release_time_s > r.hold_time_s, "map {n}");
        assert!(r.max_error_m < 0.5, "map {n}: {}", r.max_error_m);
        // The reference flies the exported lines themselves.
        let c = min_clearance_m(&reference.polyline_m(), &map.obstacles, vehicle.uav_radius_m());
        assert!(c >= MARGIN_M - 1e-6, "map {n}: reference clearance {c}");
    }
}

#[test]
fn a_mission_with_an_unknown_command_is_refused_by_item() {
    let map = Map::builtin(1, 0.377).unwrap();
    let mut geo = GeoMission::from_local(
        &autopilot::build(&map, &default_plan(&map), &options(End::Hover)).unwrap(),
        &origin(),
    );
    geo.items[3].command = 2500; // MAV_CMD_VIDEO_START_CAPTURE
    let items = geo.to_local(&origin()).unwrap();
    let err = autopilot::fly_items(&VehicleParams::default(), &map, &items, 1.0, &FlightConfig::default()).unwrap_err();
    assert!(err.to_string().contains("items[3].command"), "{err}");
    geo.items[2].frame = 6;
    let err = geo.to_local(&origin()).unwrap_err();
    assert!(err.to_string().contains("items[2].frame"), "{err}");
}

/// The messages of a ULog: (type, body), after the 16-byte header.
fn messages(bytes: &[u8]) -> Vec<(u8, &[u8])> {
    let mut out = Vec::new();
    let mut at = 16;
    while at < bytes.len() {
        let size = u16::from_le_bytes([bytes[at], bytes[at + 1]]) as usize;
        let kind = bytes[at + 2];
        out.push((kind, &bytes[at + 3..at + 3 + size]));
        at += 3 + size;
    }
    assert_eq!(at, bytes.len(), "the messages fill the file exactly");
    out
}

#[test]
fn the_flight_log_is_well_formed_ulog() {
    let vehicle = VehicleParams::default();
    let map = Map::builtin(1, 0.377).unwrap();
    let report = quadplan::sim::fly_mission(&vehicle, &map, &default_plan(&map), &FlightConfig::default()).unwrap();
    let ctx = ulog::LogContext {
        battery_energy_j: vehicle.energy.battery_energy_j,
        max_motor_rad_s: vehicle.rotor.max_speed_rad_s,
        payload_kg: vehicle.mass.payload_kg,
        origin: Some(origin()),
    };
    let bytes = ulog::flight_log(&report, &ctx);
    assert_eq!(&bytes[..8], b"ULog\x01\x12\x35\x01");
    let msgs = messages(&bytes);
    assert_eq!(msgs[0].0, b'B', "flag bits first");
    let formats: Vec<String> = msgs
        .iter()
        .filter(|(k, _)| *k == b'F')
        .map(|(_, b)| String::from_utf8(b.to_vec()).unwrap())
        .collect();
    assert_eq!(formats.len(), 5);
    assert!(formats[0].starts_with("vehicle_local_position:uint64_t timestamp;"));
    let first_data = msgs.iter().position(|(k, _)| *k == b'D').unwrap();
    assert!(msgs[..first_data].iter().filter(|(k, _)| *k == b'A').count() == 5);
    // vehicle_local_position: msg id 0, one per telemetry row; x (north) is the local y.
    let local: Vec<&[u8]> = msgs
        .iter()
        .filter(|(k, b)| *k == b'D' && b[..2] == [0, 0])
        .map(|(_, b)| *b)
        .collect();
    assert_eq!(local.len(), report.telemetry.len());
    let row = report.telemetry[2000];
    let b = local[2000];
    let t = u64::from_le_bytes(b[2..10].try_into().unwrap());
    assert_eq!(t, (row.t_s * 1e6).round() as u64);
    let f = |at: usize| f32::from_le_bytes(b[at..at + 4].try_into().unwrap());
    // timestamp, timestamp_sample (16 bytes), four bools, then x, y, z.
    assert_eq!(f(2 + 16 + 4), row.pos_m.y as f32);
    assert_eq!(f(2 + 16 + 8), row.pos_m.x as f32);
    assert_eq!(f(2 + 16 + 12), -row.pos_m.z as f32);
    let texts: Vec<String> = msgs
        .iter()
        .filter(|(k, _)| *k == b'L')
        .map(|(_, b)| String::from_utf8_lossy(&b[9..]).into_owned())
        .collect();
    assert_eq!(texts, ["payload picked up (1.000 kg)", "payload released"]);
}
