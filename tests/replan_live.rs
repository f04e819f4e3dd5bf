//! A live flight: an obstacle dragged onto the path ahead while the vehicle
//! flies. Flown with replanning, the vehicle senses it at its new place and
//! flies around it; flown blind, it hits it. Saved as a scenario file and
//! replayed, the flight is the same to the bit.

use glam::DVec3;
use quadplan::model::VehicleParams;
use quadplan::planning::{Map, PlanningProblem};
use quadplan::sim::FlightConfig;
use quadplan::sim::replan::live::{LiveScenario, SCENARIO_FORMAT, ScenarioFlight};
use quadplan::sim::replan::world::{FlightFeed, FlightProgress, ObstacleMove};
use quadplan::sim::replan::{ReplanConfig, ReplanFlight, fly_replanning_fed};

/// When the drag is made (s), and how far ahead on the reference it puts
/// the obstacle (s).
const DRAG_AT_S: f64 = 22.0;
const AHEAD_S: f64 = 5.0;

/// A user who, at [`DRAG_AT_S`], drags obstacle 0 onto the reference
/// where the vehicle will be [`AHEAD_S`] later.
struct DragAhead {
    ahead_m: Option<DVec3>,
    done: bool,
    last_t_s: f64,
}

impl FlightFeed for DragAhead {
    fn moves_at(&mut self, t_s: f64, out: &mut Vec<ObstacleMove>) {
        if !self.done
            && t_s >= DRAG_AT_S
            && let Some(c) = self.ahead_m
        {
            self.done = true;
            // A live feed stamps nothing: the flight does (a time far off here shows it).
            out.push(ObstacleMove {
                t_s: -1.0,
                obstacle: 0,
                center_m: c,
            });
        }
    }
    fn progress(&mut self, p: &FlightProgress<'_>) {
        assert!(p.t_s >= self.last_t_s, "progress runs forward");
        self.last_t_s = p.t_s;
        let mut cursor = 0;
        self.ahead_m = Some(p.committed.position_with_cursor(p.t_s + AHEAD_S, &mut cursor));
    }
}

fn setup() -> (VehicleParams, PlanningProblem, Vec<DVec3>) {
    let vehicle = VehicleParams::default().with_payload_kg(1.0).unwrap();
    let map = Map::load(std::path::Path::new("maps/map1.toml"), vehicle.uav_radius_m()).unwrap();
    let wps = map.paper_result("hho-gwo").unwrap().waypoints_m.clone();
    let problem = quadplan::experiment::default_problem(map, &vehicle).unwrap();
    (vehicle, problem, wps)
}

fn live(cfg: &ReplanConfig) -> ReplanFlight {
    let (vehicle, problem, wps) = setup();
    let mut feed = DragAhead {
        ahead_m: None,
        done: false,
        last_t_s: 0.0,
    };
    fly_replanning_fed(
        &vehicle,
        &problem,
        &wps,
        &FlightConfig::default(),
        cfg,
        &|| 0.0,
        &mut feed,
    )
    .unwrap()
}

/// The live flight with the drag, saved as a scenario.
fn saved(r: &ReplanFlight, cfg: &ReplanConfig) -> LiveScenario {
    let (vehicle, problem, wps) = setup();
    let flight = FlightConfig::default();
    LiveScenario {
        format: SCENARIO_FORMAT.into(),
        waypoints_m: wps,
        moves: r.moves.clone(),
        flight: ScenarioFlight {
            seed: flight.seed,
            cruise_speed_m_s: flight.reference.cruise_speed_m_s,
            wind_seed: flight.wind_seed,
            wind: flight.wind.clone(),
        },
        replan: cfg.clone(),
        vehicle,
        map: problem.map().clone(),
    }
}

/// The example shipped in maps/live/ (the app replays it with `app --live-scenario`).
const EXAMPLE: &str = "maps/live/map1-drag.toml";

#[test]
fn the_shipped_example_is_this_live_flight() {
    let cfg = ReplanConfig::default();
    let scenario = saved(&live(&cfg), &cfg);
    let header = "# A live flight on map 1: obstacle 1 dragged onto the path 5 s ahead of the\n\
                  # vehicle at 22 s. Replay it: quadplan fly --replan --scenario maps/live/map1-drag.toml\n\
                  # or live in the window: quadplan app --live-scenario maps/live/map1-drag.toml\n\
                  # Written by tests/replan_live.rs (UPDATE_SCENARIOS=1 rewrites it).\n\n";
    if std::env::var_os("UPDATE_SCENARIOS").is_some() {
        std::fs::create_dir_all("maps/live").unwrap();
        std::fs::write(EXAMPLE, format!("{header}{}", scenario.to_toml().unwrap())).unwrap();
    }
    let shipped = LiveScenario::parse(&std::fs::read_to_string(EXAMPLE).unwrap()).unwrap();
    assert_eq!(shipped, scenario, "{EXAMPLE} is stale: rerun with UPDATE_SCENARIOS=1");
}

#[test]
fn an_obstacle_dragged_onto_the_path_is_sensed_and_avoided_and_hit_when_flown_blind() {
    let blind = live(&ReplanConfig::off());
    assert_eq!(blind.moves.len(), 1);
    assert!(
        blind.report.collided && blind.moving_clearance_m < 0.0,
        "flown blind it hits the dragged obstacle: clearance {}",
        blind.moving_clearance_m
    );
    let r = live(&ReplanConfig::default());
    assert_eq!(r.moves.len(), 1, "one drag");
    let m = r.moves[0];
    assert!(
        m.t_s >= DRAG_AT_S && m.t_s < DRAG_AT_S + 0.002,
        "stamped with its step: {}",
        m.t_s
    );
    assert!(
        r.replans
            .iter()
            .any(|e| e.trigger == "new_obstacle" && e.t_s > m.t_s && e.outcome != "kept"),
        "a replan on seeing it: {:?}",
        r.replans
    );
    assert!(
        r.completed && !r.report.collided && r.moving_clearance_m > 0.0 && r.static_clearance_m > 0.0,
        "replanned around it: moving clearance {}, static {}",
        r.moving_clearance_m,
        r.static_clearance_m
    );
    assert!(r.max_join_jump() <= 1e-9, "seamless joins: {}", r.max_join_jump());
}

#[test]
fn a_saved_live_flight_replays_bit_for_bit() {
    let cfg = ReplanConfig::default();
    let r = live(&cfg);
    let scenario = saved(&r, &cfg);
    let text = scenario.to_toml().unwrap();
    let back = LiveScenario::parse(&text).unwrap();
    assert_eq!(back, scenario, "the file holds the scenario exactly");
    let replayed = back.replay(&|| 0.0).unwrap();
    assert_eq!(replayed.moves, r.moves);
    // Compared as JSON: a flight that never held has NaN times, never equal to themselves.
    assert_eq!(
        serde_json::to_string(&replayed.report).unwrap(),
        serde_json::to_string(&r.report).unwrap(),
        "the same flight, telemetry included"
    );
    assert_eq!(replayed.replans, r.replans);
    assert_eq!(replayed.stops, r.stops);
    assert_eq!(replayed.moving_clearance_m.to_bits(), r.moving_clearance_m.to_bits());
}

/// A change to a scenario.
type Edit = Box<dyn Fn(&mut LiveScenario)>;

#[test]
fn a_scenario_with_bad_moves_is_refused_by_field() {
    let (vehicle, problem, wps) = setup();
    let flight = FlightConfig::default();
    let good = LiveScenario {
        format: SCENARIO_FORMAT.into(),
        waypoints_m: wps,
        moves: vec![ObstacleMove {
            t_s: 3.0,
            obstacle: 0,
            center_m: DVec3::new(1.0, 1.0, 1.0),
        }],
        flight: ScenarioFlight {
            seed: 1,
            cruise_speed_m_s: flight.reference.cruise_speed_m_s,
            wind_seed: 1,
            wind: flight.wind.clone(),
        },
        replan: ReplanConfig::default(),
        vehicle,
        map: problem.map().clone(),
    };
    good.validate().unwrap();
    let n = good.map.obstacles.len();
    let cases: Vec<(Edit, &str)> = vec![
        (Box::new(move |s| s.moves[0].obstacle = n), "moves[0].obstacle"),
        (Box::new(|s| s.moves[0].t_s = f64::NAN), "moves[0].t_s"),
        (Box::new(|s| s.moves[0].center_m.x = f64::INFINITY), "moves[0].center_m"),
        (Box::new(|s| s.format = "other".into()), "format"),
        (Box::new(|s| s.waypoints_m.truncate(3)), "waypoints_m"),
        (
            Box::new(|s| s.moves.push(ObstacleMove { t_s: 1.0, ..s.moves[0] })),
            "moves[1].t_s",
        ),
    ];
    for (edit, field) in cases {
        let mut s = good.clone();
        edit(&mut s);
        let e = s.to_toml().map(|t| LiveScenario::parse(&t)).unwrap_or_else(Err);
        match e {
            Err(quadplan::Error::Invalid { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
}

#[test]
fn fly_replan_scenario_replays_a_saved_live_flight_and_refuses_a_bad_one() {
    let cfg = ReplanConfig::default();
    let r = live(&cfg);
    let scenario = saved(&r, &cfg);
    let dir = std::env::temp_dir().join(format!("quadplan-live-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("live.toml");
    std::fs::write(&file, scenario.to_toml().unwrap()).unwrap();
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_quadplan"))
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap()
    };
    let f = file.to_str().unwrap();
    let out = run(&["fly", "--replan", "--scenario", f, "--json", "-"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rep = &v["replan"];
    assert_eq!(rep["moves"].as_array().unwrap().len(), 1);
    assert_eq!(rep["moves"][0]["t_s"].as_f64().unwrap(), r.moves[0].t_s);
    assert_eq!(rep["events"].as_array().unwrap().len(), r.replans.len());
    assert_eq!(rep["completed"], true);
    assert_eq!(
        v["flight"]["total_path_m"].as_f64().unwrap(),
        r.report.total_path_m,
        "the CLI replays the same flight"
    );
    // Without --replan it is flown blind (tests/cli_guide_fixes.rs); with a map beside it, refused.
    assert!(
        run(&["fly", "--scenario", f, "--json", "-"]).status.success(),
        "a scenario flies blind without --replan"
    );
    assert!(
        !run(&["fly", "--replan", "--scenario", f, "--map", "maps/map2.toml"])
            .status
            .success()
    );
    // A bad move is refused by name.
    let mut bad = scenario.clone();
    bad.moves[0].obstacle = 99;
    std::fs::write(&file, bad.to_toml().unwrap()).unwrap();
    let out = run(&["fly", "--replan", "--scenario", f]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("moves[0].obstacle"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_flight_stepped_a_little_at_a_time_is_the_flight_flown_at_once() {
    use quadplan::sim::replan::stepped::ReplanSim;
    use quadplan::sim::replan::world::Replay;
    let cfg = ReplanConfig::default();
    let at_once = live(&cfg);
    let (vehicle, problem, wps) = setup();
    let mut sim = ReplanSim::new(
        &vehicle,
        &problem,
        &wps,
        &FlightConfig::default(),
        &cfg,
        Box::new(|| 0.0),
    )
    .unwrap();
    let mut feed = Replay::new(&at_once.moves);
    // As a browser's frames would: up to a clock that advances 0.07 s a frame.
    let mut frames = 0;
    let mut clock_t_s = 0.0;
    while !sim.is_done() {
        clock_t_s += 0.07;
        while sim.t_s() <= clock_t_s && sim.step(&mut feed) {}
        frames += 1;
    }
    assert!(frames > 500, "stepped over many frames: {frames}");
    let stepped = sim.finish();
    assert_eq!(stepped.moves, at_once.moves);
    assert_eq!(stepped.replans, at_once.replans);
    assert_eq!(stepped.report.telemetry, at_once.report.telemetry);
    assert_eq!(
        stepped.moving_clearance_m.to_bits(),
        at_once.moving_clearance_m.to_bits()
    );
}
