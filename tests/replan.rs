//! Replanning while flying: each `maps/moving/` scenario collides when its
//! plan is flown blind and is collision-free (and completed) with
//! replanning; the joins are seamless; the flights are deterministic.

use glam::DVec3;
use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::{Map, PlanningProblem, plan};
use quadplan::sim::replan::{ReplanConfig, ReplanFlight, fly_replanning, join_jump};
use quadplan::sim::{FlightConfig, MissionReference};

fn problem(path: &str) -> (VehicleParams, PlanningProblem) {
    let vehicle = VehicleParams::default();
    let map = Map::load(std::path::Path::new(path), vehicle.uav_radius_m()).unwrap();
    (
        vehicle.clone(),
        quadplan::experiment::default_problem(map, &vehicle).unwrap(),
    )
}

/// The recommended planner's plan, as `fly --algo` makes it.
fn planned(problem: &PlanningProblem) -> Vec<DVec3> {
    let cfg = OptimizerConfig::new(Algorithm::Cmaes)
        .agents(30)
        .iterations(500)
        .seed(1);
    plan(problem, cfg, None).unwrap().summary.waypoints_m.to_vec()
}

fn fly(path: &str, cfg: &ReplanConfig) -> ReplanFlight {
    let (vehicle, problem) = problem(path);
    let wps = planned(&problem);
    fly_replanning(&vehicle, &problem, &wps, &FlightConfig::default(), cfg, &|| 0.0).unwrap()
}

fn scenarios() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir("maps/moving")
        .unwrap()
        .map(|e| e.unwrap().path().display().to_string())
        .filter(|p| p.ends_with(".toml"))
        .collect();
    v.sort();
    assert!(v.len() >= 4, "maps/moving holds {v:?}");
    v
}

#[test]
fn every_moving_scenario_collides_flown_blind_and_is_collision_free_with_replanning() {
    for path in scenarios() {
        let blind = fly(&path, &ReplanConfig::off());
        assert!(blind.replans.is_empty(), "{path}: no replans when off");
        assert!(
            blind.report.collided && blind.moving_clearance_m < 0.0,
            "{path}: flown blind it should hit a moving obstacle, clearance {}",
            blind.moving_clearance_m
        );
        assert!(!blind.completed, "{path}");
        let r = fly(&path, &ReplanConfig::default());
        assert!(
            r.completed && !r.report.collided,
            "{path}: with replanning clearance {} (moving {}, static {}), replans {:?}",
            r.report.min_clearance_m,
            r.moving_clearance_m,
            r.static_clearance_m,
            r.replans
        );
        assert!(r.moving_clearance_m > 0.0 && r.static_clearance_m > 0.0, "{path}");
        assert!(r.adopted() >= 1, "{path}: it must have replanned");
        assert!(
            r.replans.iter().all(|e| !e.late),
            "{path}: no late plans at the default latency"
        );
        assert!(r.max_join_jump() <= 1e-9, "{path}: join jump {}", r.max_join_jump());
    }
}

#[test]
fn the_final_reference_continues_the_committed_one_at_every_join() {
    let r = fly("maps/moving/crowd.toml", &ReplanConfig::default());
    assert!(r.adopted() >= 2);
    for e in r.replans.iter().filter(|e| e.outcome == "adopted") {
        assert!(e.join_jump <= 1e-9, "join at {} s jumps {}", e.join_t_s, e.join_jump);
    }
    // The flown reference is continuous everywhere: no step between samples
    // 1 ms apart bigger than the speed and acceleration limits allow.
    let f: &MissionReference = &r.final_reference;
    let mut t = 0.0;
    let mut prev = f.sample(0.0);
    while t < f.duration_s() {
        t += 1e-3;
        let s = f.sample(t);
        assert!(s.pos_world_m.distance(prev.pos_world_m) < 2e-3, "position step at {t}");
        assert!(
            s.vel_world_m_s.distance(prev.vel_world_m_s) < 0.05,
            "velocity step at {t}"
        );
        prev = s;
    }
}

#[test]
fn a_join_state_is_matched_to_1e_9() {
    let (_, problem) = problem("maps/map1.toml");
    let wps = planned(&problem);
    let p = quadplan::sim::ReferenceParams::default();
    let wps: [DVec3; 9] = wps.try_into().unwrap();
    let r = MissionReference::new(problem.map().takeoff_m(), &wps, &p).unwrap();
    for t in [17.5, 22.25, 30.0, 45.0, 55.1] {
        let join = r.state_at(t);
        let rest = quadplan::sim::Stage::Leg {
            leg: quadplan::planning::path::SampledLeg::through(&[
                join.pos_m,
                join.pos_m + join.tangent * 0.5,
                DVec3::new(7.0, 11.0, 12.0),
                DVec3::new(7.5, 12.0, 14.0),
                problem.map().mission.release_m,
            ]),
            cruise_speed_m_s: p.cruise_speed_m_s,
        };
        let joined = r.joined(&join, vec![rest], &p).unwrap();
        assert!(
            join_jump(&r, &joined, t) <= 1e-9,
            "t {t}: jump {}",
            join_jump(&r, &joined, t)
        );
        // Before the join the two are the same reference.
        let before = r.sample(t - 1.0);
        assert!(before.pos_world_m.distance(joined.sample(t - 1.0).pos_world_m) < 1e-12);
    }
}

#[test]
fn the_same_scenario_and_seed_fly_the_same_to_the_bit() {
    let a = fly("maps/moving/hold-approach.toml", &ReplanConfig::default());
    let b = fly("maps/moving/hold-approach.toml", &ReplanConfig::default());
    assert_eq!(a.replans, b.replans);
    assert_eq!(a.report.telemetry.len(), b.report.telemetry.len());
    for (x, y) in a.report.telemetry.iter().zip(&b.report.telemetry) {
        assert_eq!(
            x.pos_m.to_array().map(f64::to_bits),
            y.pos_m.to_array().map(f64::to_bits)
        );
    }
    assert_eq!(a.moving_clearance_m.to_bits(), b.moving_clearance_m.to_bits());
}

#[test]
fn a_latency_past_the_lead_makes_every_plan_late_and_none_adopted() {
    let cfg = ReplanConfig {
        latency_s: 0.6,
        ..ReplanConfig::default()
    };
    let r = fly("maps/moving/crossing.toml", &cfg);
    let moving_joins: Vec<_> = r.replans.iter().filter(|e| e.join_t_s - e.t_s <= 0.6).collect();
    assert!(!moving_joins.is_empty());
    assert!(
        moving_joins.iter().all(|e| e.late && e.outcome == "late"),
        "{:?}",
        r.replans
    );
}

#[test]
fn bad_replan_settings_are_refused_by_name() {
    let (vehicle, problem) = problem("maps/moving/crossing.toml");
    let wps = planned(&problem);
    for (cfg, field) in [
        (
            ReplanConfig {
                sensing_range_m: f64::NAN,
                ..ReplanConfig::default()
            },
            "replan.sensing_range_m",
        ),
        (
            ReplanConfig {
                budget: 0,
                ..ReplanConfig::default()
            },
            "replan.budget",
        ),
        (
            ReplanConfig {
                latency_s: -1.0,
                ..ReplanConfig::default()
            },
            "replan.latency_s",
        ),
        (
            ReplanConfig {
                period_s: Some(0.0),
                ..ReplanConfig::default()
            },
            "replan.period_s",
        ),
    ] {
        let e = fly_replanning(&vehicle, &problem, &wps, &FlightConfig::default(), &cfg, &|| 0.0).unwrap_err();
        assert!(e.to_string().contains(field), "{e}");
    }
}

#[test]
fn a_finished_flight_keeps_the_tubes_predicted_at_each_moment() {
    let (vehicle, problem) = problem("maps/moving/orbit-hold.toml");
    let wps = planned(&problem);
    let cfg = ReplanConfig::default();
    let mut tubes = quadplan::sim::replan::world::TubeRecorder::new(0.1);
    let clock = || 0.0;
    let recorded = quadplan::sim::replan::fly_replanning_fed(
        &vehicle,
        &problem,
        &wps,
        &FlightConfig::default(),
        &cfg,
        &clock,
        &mut tubes,
    )
    .unwrap();
    // Recording changes nothing of the flight.
    let plain = fly_replanning(&vehicle, &problem, &wps, &FlightConfig::default(), &cfg, &clock).unwrap();
    assert_eq!(recorded.report.telemetry, plain.report.telemetry);
    let first = recorded
        .replans
        .first()
        .expect("the orbit is sensed and replanned around")
        .t_s;
    assert!(tubes.at(0.5).is_empty(), "nothing is tracked at take-off");
    let later = tubes.at(first + 1.0);
    assert_eq!(later.len(), 1, "{later:?}");
    assert!(later[0].spheres_m.len() > 3, "{later:?}");
}
