//! Property tests: for random maps within the validated ranges, random
//! waypoints in the bounds, random payloads up to the limit and random
//! vehicle files within the ranges, `plan` and `fly` return finite figures or
//! a named error. They never panic and never hang: every case has a small
//! budget (a short plan, a mission of a few minutes at most).

use glam::DVec3;
use proptest::prelude::*;
use quadplan::model::VehicleParams;
use quadplan::model::params::{DEFAULT_VEHICLE_TOML, MAX_PAYLOAD_FRACTION};
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::{Map, ObjectiveWeights, PlanningProblem, plan};
use quadplan::sim::{FlightConfig, fly_mission};

fn point(lo: f64, hi: f64) -> impl Strategy<Value = DVec3> {
    (lo..hi, lo..hi, 0.0..hi).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

/// A map in a 20 m box with up to 6 obstacles and random mission points.
fn any_map() -> impl Strategy<Value = Map> {
    let obstacles = prop::collection::vec((point(0.0, 20.0), 0.2..3.0f64), 0..6);
    (obstacles, point(0.0, 20.0), point(0.0, 20.0), point(0.0, 20.0)).prop_map(|(obs, s, h, r)| {
        let mut m = Map::builtin(1, 0.377).unwrap();
        m.paper.clear();
        m.best_known = None;
        m.bounds.min_m = DVec3::ZERO;
        m.bounds.max_m = DVec3::splat(20.0);
        m.obstacles = obs
            .into_iter()
            .map(|(c, radius_m)| quadplan::planning::Obstacle { center_m: c, radius_m })
            .collect();
        m.mission.start_m = s;
        m.mission.hold_m = h;
        m.mission.release_m = r;
        m
    })
}

fn finite_plan(problem: &PlanningProblem, algo: Algorithm, seed: u64) -> Vec<DVec3> {
    let config = OptimizerConfig::new(algo).agents(8).iterations(10).seed(seed);
    let out = plan(problem, config, None).expect("a valid problem plans");
    let s = &out.summary;
    assert!(s.length_m.is_finite() && s.terms.cost.is_finite());
    // +inf (null in JSON) exactly when there is nothing to clear.
    assert_eq!(
        s.min_clearance_m.is_finite(),
        !problem.map().obstacles.is_empty(),
        "{}",
        s.min_clearance_m
    );
    assert!(s.waypoints_m.iter().all(|w| w.is_finite()));
    s.waypoints_m.to_vec()
}

fn short_flight() -> FlightConfig {
    FlightConfig {
        record_every: 50,
        ..FlightConfig::default()
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn plan_and_fly_on_random_maps_give_finite_figures_or_a_named_error(
        map in any_map(),
        seed in 0u64..1000,
        algo in prop::sample::select(Algorithm::ALL.to_vec()),
        payload in 0.0..1.0f64,
    ) {
        let vehicle = VehicleParams::default()
            .with_payload_kg(payload * MAX_PAYLOAD_FRACTION * 3.0)
            .unwrap();
        match PlanningProblem::new(map.clone(), &vehicle, 1.0, ObjectiveWeights::default()) {
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.contains("mission"), "a random map is refused for a mission point: {msg}");
            }
            Ok(problem) => {
                let wps = finite_plan(&problem, algo, seed);
                let r = fly_mission(&vehicle, &map, &wps, &short_flight()).expect("a planned path flies");
                prop_assert!(r.mean_error_m.is_finite() && r.max_error_m.is_finite() && r.energy_j.is_finite());
                prop_assert!(r.min_altitude_m.is_finite());
            }
        }
    }

    #[test]
    fn random_waypoints_in_the_bounds_fly_or_are_refused_by_name(
        free in prop::collection::vec(point(-5.0, 21.0), 6),
        noise_seed in 0u64..1000,
    ) {
        let map = Map::builtin(1, 0.377).unwrap();
        let m = map.mission;
        let wps = vec![m.start_m, free[0], free[1], free[2], m.hold_m, free[3], free[4], free[5], m.release_m];
        let cfg = FlightConfig { seed: noise_seed, ..short_flight() };
        match fly_mission(&VehicleParams::default(), &map, &wps, &cfg) {
            Ok(r) => {
                prop_assert!(r.mean_error_m.is_finite() && r.mission_time_s.is_finite());
                // Either it flew, or it stopped with a cause: never a silent failure.
                prop_assert!(r.diverged.is_none() || r.collided || r.max_error_m > 1.0);
            }
            Err(e) => prop_assert!(e.to_string().contains("waypoints"), "{e}"),
        }
    }

    #[test]
    fn random_vehicle_files_within_the_ranges_hover_or_are_refused_by_name(
        tau in 0.001..0.2f64,
        rotor_inertia in 0.0..5e-4f64,
        center_radius in 0.02..0.4f64,
        payload in 0.0..3.0f64,
    ) {
        let text = DEFAULT_VEHICLE_TOML
            .replacen("motor_time_constant_s = 0.02 ", &format!("motor_time_constant_s = {tau} "), 1)
            .replacen("rotor_inertia_kg_m2 = 6.0e-5 ", &format!("rotor_inertia_kg_m2 = {rotor_inertia} "), 1)
            .replacen("center_radius_m = 0.1 ", &format!("center_radius_m = {center_radius} "), 1);
        let parsed = VehicleParams::from_toml(&text).and_then(|v| v.with_payload_kg(payload));
        match parsed {
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(
                    ["motor_time_constant_s", "rotor_inertia_kg_m2", "center_radius_m", "payload_kg"]
                        .iter()
                        .any(|f| msg.contains(f)),
                    "{msg}"
                );
            }
            Ok(v) => {
                let map = Map::builtin(1, v.uav_radius_m()).unwrap();
                let wps = map.paper_result("hho-gwo").unwrap().waypoints_m.clone();
                let r = fly_mission(&v, &map, &wps, &short_flight()).expect("the paper mission flies");
                prop_assert!(r.diverged.is_none(), "an accepted vehicle holds the mission: {:?}", r.diverged);
                prop_assert!(r.max_error_m < 1.0, "max error {}", r.max_error_m);
            }
        }
    }
}
