//! A shorter replan period never makes a static map less safe: maps 1-3 and
//! five suite maps, planned as `fly --algo` plans them and flown with
//! periodic replanning from 0.05 s to 2 s and no moving obstacle, all
//! complete with no collision, no dive below the ground's tolerance, and
//! the pick-up made (at 0.5 s map 1 once dived into the ground: a replan
//! joined in the last centimetres before the hold point).

use glam::DVec3;
use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::{Map, plan};
use quadplan::sim::FlightConfig;
use quadplan::sim::mission::GROUND_TOLERANCE_M;
use quadplan::sim::replan::{ReplanConfig, fly_replanning};
use rayon::prelude::*;

const MAPS: [&str; 8] = [
    "maps/map1.toml",
    "maps/map2.toml",
    "maps/map3.toml",
    "maps/suite/easy-01.toml",
    "maps/suite/easy-02.toml",
    "maps/suite/medium-01.toml",
    "maps/suite/hard-01.toml",
    "maps/suite/hard-02.toml",
];
const PERIODS_S: [f64; 6] = [0.05, 0.1, 0.2, 0.5, 1.0, 2.0];

fn planned(map: &Map, vehicle: &VehicleParams) -> [DVec3; 9] {
    let problem = quadplan::experiment::default_problem(map.clone(), vehicle).unwrap();
    let cfg = OptimizerConfig::new(Algorithm::Cmaes)
        .agents(30)
        .iterations(500)
        .seed(1);
    plan(&problem, cfg, None).unwrap().summary.waypoints_m
}

#[test]
fn periodic_replanning_on_static_maps_never_collides() {
    let vehicle = VehicleParams::default();
    let cases: Vec<(&str, Map, [DVec3; 9], f64)> = MAPS
        .iter()
        .flat_map(|path| {
            let map = Map::load(std::path::Path::new(path), vehicle.uav_radius_m()).unwrap();
            assert!(map.moving_obstacles.is_empty(), "{path}");
            let wps = planned(&map, &vehicle);
            PERIODS_S.map(|p| (*path, map.clone(), wps, p))
        })
        .collect();
    let failures: Vec<String> = cases
        .par_iter()
        .filter_map(|(path, map, wps, period_s)| {
            let cfg = ReplanConfig {
                period_s: Some(*period_s),
                ..ReplanConfig::default()
            };
            let problem = quadplan::experiment::default_problem(map.clone(), &vehicle).unwrap();
            let f = fly_replanning(&vehicle, &problem, wps, &FlightConfig::default(), &cfg, &|| 0.0).unwrap();
            let r = &f.report;
            let ok = f.completed
                && !r.collided
                && r.min_altitude_m > -GROUND_TOLERANCE_M
                && r.hold_time_s.is_finite()
                && f.stopped_by.is_none();
            (!ok).then(|| {
                format!(
                    "{path} every {period_s} s: completed {}, collided {} ({:?}), min altitude {:.3} m, hold at {} s, stopped by {:?}",
                    f.completed, r.collided, r.collision_cause, r.min_altitude_m, r.hold_time_s, f.stopped_by
                )
            })
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
