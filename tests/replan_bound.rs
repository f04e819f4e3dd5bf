//! Every flight with moving obstacles ends within its bound (the planned
//! end plus `overtime_s`, at most `max_replans_per_s` replans a second),
//! and one cut short says so by name: the shipped scenarios, one generated
//! scenario of every `bench replan` family, and the orbit below the release
//! that once never ended.

use glam::DVec3;
use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::{Map, plan};
use quadplan::sim::replan::families::{Family, family_scenario};
use quadplan::sim::replan::{FlightStop, ReplanConfig, ReplanFlight, fly_replanning};
use quadplan::sim::{FlightConfig, MissionReference};

const ORBIT_BELOW_RELEASE: &str = "tests/scenarios/orbit-release-low.toml";

/// The map's stored hybrid waypoints, or (a scenario file) the recommended
/// planner's plan, as `fly --algo` makes it.
fn waypoints(map: &Map) -> [DVec3; 9] {
    if let Some(p) = map.paper_result("hho-gwo") {
        return p.waypoints_m.clone().try_into().unwrap();
    }
    let vehicle = VehicleParams::default();
    let problem = quadplan::experiment::default_problem(map.clone(), &vehicle).unwrap();
    let cfg = OptimizerConfig::new(Algorithm::Cmaes)
        .agents(30)
        .iterations(500)
        .seed(1);
    plan(&problem, cfg, None).unwrap().summary.waypoints_m
}

fn fly(map: Map, cfg: &ReplanConfig) -> (ReplanFlight, f64) {
    let wps = waypoints(&map);
    fly_through(map, &wps, cfg)
}

fn fly_through(map: Map, wps: &[DVec3; 9], cfg: &ReplanConfig) -> (ReplanFlight, f64) {
    let vehicle = VehicleParams::default();
    let flight = FlightConfig::default();
    let planned_s = MissionReference::new(map.takeoff_m(), wps, &flight.reference)
        .unwrap()
        .duration_s();
    let problem = quadplan::experiment::default_problem(map, &vehicle).unwrap();
    let f = fly_replanning(&vehicle, &problem, wps, &flight, cfg, &|| 0.0).unwrap();
    (f, planned_s)
}

fn load(path: &str) -> Map {
    Map::load(std::path::Path::new(path), VehicleParams::default().uav_radius_m()).unwrap()
}

/// The flight ended within its bound, and either completed, was hit, or
/// was stopped by name.
fn assert_bounded(what: &str, f: &ReplanFlight, planned_s: f64, cfg: &ReplanConfig) {
    let end_s = planned_s + cfg.overtime_s;
    assert!(
        f.report.mission_time_s <= end_s + 0.002,
        "{what}: flew {:.3} s, past its bound of {end_s:.3} s",
        f.report.mission_time_s
    );
    let mut window = std::collections::VecDeque::new();
    for e in &f.replans {
        window.push_back(e.t_s);
        while window.front().is_some_and(|&t| t < e.t_s - 10.0) {
            window.pop_front();
        }
        assert!(
            window.len() as f64 <= cfg.max_replans_per_s * 10.0 + 1.0,
            "{what}: {} replans in the 10 s before {:.2} s",
            window.len(),
            e.t_s
        );
    }
    assert!(
        f.completed || f.report.collided || f.stopped_by.is_some(),
        "{what}: neither completed, nor hit, nor stopped by name"
    );
    assert_eq!(f.completed, f.stopped_by.is_none() && f.completed, "{what}");
}

#[test]
fn no_shipped_or_generated_scenario_flies_past_its_bound() {
    let cfg = ReplanConfig::default();
    let mut paths: Vec<String> = std::fs::read_dir("maps/moving")
        .unwrap()
        .map(|e| e.unwrap().path().display().to_string())
        .filter(|p| p.ends_with(".toml"))
        .collect();
    paths.sort();
    paths.push(ORBIT_BELOW_RELEASE.into());
    for path in &paths {
        let (f, planned_s) = fly(load(path), &cfg);
        assert_bounded(path, &f, planned_s, &cfg);
    }
    let base = Map::builtin(1, VehicleParams::default().uav_radius_m()).unwrap();
    let wps = waypoints(&base);
    let params = FlightConfig::default().reference;
    for family in Family::ALL {
        let (map, _) = family_scenario(&base, &wps, &params, family, 2026, 1).unwrap();
        let (f, planned_s) = fly_through(map, &wps, &cfg);
        assert_bounded(family.name(), &f, planned_s, &cfg);
    }
}

#[test]
fn the_orbit_below_the_release_ends_and_completes() {
    let cfg = ReplanConfig::default();
    let (f, planned_s) = fly(load(ORBIT_BELOW_RELEASE), &cfg);
    assert_bounded("orbit below the release", &f, planned_s, &cfg);
    assert!(f.completed && f.stopped_by.is_none(), "{:?}", f.stopped_by);
    assert!(f.moving_clearance_m > 0.0, "{}", f.moving_clearance_m);
}

#[test]
fn a_flight_that_cannot_finish_is_stopped_by_name() {
    // A sphere that pops up over map 1's hold point at 5 s and stays: no
    // way to the pick-up is ever clear, so the vehicle stops and retries.
    let mut blocked = load("maps/map1.toml");
    blocked
        .moving_obstacles
        .push(quadplan::planning::moving::MovingObstacle {
            center_m: DVec3::new(10.0, 7.0, 0.5),
            radius_m: 1.0,
            motion: None,
            appear_s: Some(5.0),
            vanish_s: None,
        });
    let cfg = ReplanConfig {
        overtime_s: 15.0,
        ..ReplanConfig::default()
    };
    let wps = waypoints(&blocked);
    let (f, planned_s) = fly_through(blocked.clone(), &wps, &cfg);
    assert_bounded("timeout", &f, planned_s, &cfg);
    assert_eq!(f.stopped_by, Some(FlightStop::Timeout));
    assert!(!f.completed);
    assert!(
        (f.report.mission_time_s - (planned_s + 15.0)).abs() < 0.01,
        "{}",
        f.report.mission_time_s
    );
    // The same with replans capped low: the cap ends it first.
    let capped = ReplanConfig {
        max_replans_per_s: 0.2,
        ..cfg
    };
    let (f, planned_s) = fly_through(blocked, &wps, &capped);
    assert_bounded("replan limit", &f, planned_s, &capped);
    assert_eq!(f.stopped_by, Some(FlightStop::ReplanLimit));
    assert!(!f.completed);
    assert!(f.report.mission_time_s < planned_s + 15.0);
}
