//! The planner on the paper's maps: plans must clear every obstacle inflated
//! by the UAV radius, checked here independently of the library's own check.

use glam::DVec3;
use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::path::planned_polyline;
use quadplan::planning::{Map, ObjectiveWeights, PlanningProblem, plan};

fn problem(n: usize) -> PlanningProblem {
    let v = VehicleParams::default();
    PlanningProblem::new(
        Map::builtin(n, v.uav_radius_m()).unwrap(),
        &v,
        1.0,
        ObjectiveWeights::default(),
    )
    .unwrap()
}

/// Point-to-segment distance, written out (not parry) so the check is independent.
fn dist_point_segment(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 {
        ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + ab * t)
}

#[test]
fn hybrid_plans_clear_every_obstacle_on_every_map() {
    for n in 1..=3 {
        let prob = problem(n);
        let map = prob.map().clone();
        for seed in 1..=5 {
            let out = plan(&prob, OptimizerConfig::new(Algorithm::HhoGwo).seed(seed), None).unwrap();
            let s = &out.summary;
            assert_eq!(s.waypoints_m[0], map.mission.start_m);
            assert_eq!(s.waypoints_m[4], map.mission.hold_m);
            assert_eq!(s.waypoints_m[8], map.mission.release_m);
            assert!(s.collision_free, "map {n} seed {seed}: clearance {}", s.min_clearance_m);
            let mut worst = f64::INFINITY;
            for w in s.reference_m.windows(2) {
                for o in &map.obstacles {
                    worst = worst.min(dist_point_segment(o.center_m, w[0], w[1]) - o.radius_m - prob.uav_radius_m());
                }
            }
            assert!(worst >= 0.0, "map {n} seed {seed}: independent clearance {worst}");
            assert!((worst - s.min_clearance_m).abs() < 1e-9);
            let length: f64 = s.reference_m.windows(2).map(|w| w[0].distance(w[1])).sum();
            assert!((length - s.length_m).abs() < 1e-9);
            assert_eq!(s.reference_m, planned_polyline(&s.waypoints_m));
            // Beats the straight-line lower bound only by going around: never shorter than it.
            let lower =
                map.mission.start_m.distance(map.mission.hold_m) + map.mission.hold_m.distance(map.mission.release_m);
            assert!(s.length_m > lower);
        }
    }
}

#[test]
fn a_straight_path_through_obstacles_is_not_collision_free() {
    let prob = problem(1);
    let m = prob.map().mission;
    let wps: [DVec3; 9] = std::array::from_fn(|i| {
        if i <= 4 {
            m.start_m.lerp(m.hold_m, i as f64 / 4.0)
        } else {
            m.hold_m.lerp(m.release_m, (i - 4) as f64 / 4.0)
        }
    });
    let x = PlanningProblem::decision_vector(&wps);
    let s = prob.summarize(&x);
    assert!(!s.collision_free && s.min_clearance_m < 0.0);
    assert!(s.terms.violation > 0.0);
    let good = plan(&prob, OptimizerConfig::new(Algorithm::Pso).seed(1), None).unwrap();
    assert!(good.summary.terms.cost < s.terms.cost);
}

#[test]
fn plans_are_identical_on_one_and_two_threads() {
    let prob = problem(3);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            plan(
                &prob,
                OptimizerConfig::new(Algorithm::HhoGwo).seed(9).iterations(100),
                None,
            )
            .unwrap()
        })
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.summary.waypoints_m, b.summary.waypoints_m);
    assert_eq!(a.state.history, b.state.history);
}

#[test]
fn a_map_with_the_hold_inside_an_inflated_obstacle_is_rejected() {
    let v = VehicleParams::default();
    let mut map = Map::builtin(1, v.uav_radius_m()).unwrap();
    map.obstacles[3].center_m = map.mission.hold_m + DVec3::new(0.0, 0.0, 2.2);
    let err = PlanningProblem::new(map, &v, 1.0, ObjectiveWeights::default()).unwrap_err();
    assert!(err.to_string().contains("mission.hold_m"), "{err}");
}

/// The stored best-known paths are a reference no benchmarked plan may beat:
/// if one does by more than 0.05 %, the reference is stale and must be
/// recomputed (`quadplan bench best-known`).
#[test]
fn no_plan_beats_the_stored_best_known_path() {
    for n in 1..=3 {
        let prob = problem(n);
        let stored = prob
            .map()
            .best_known
            .clone()
            .expect("built-in maps carry a best-known path");
        let known = prob.best_known_m().unwrap();
        // The stored waypoints reproduce the stored figures and are collision-free.
        let wps: [DVec3; 9] = std::array::from_fn(|i| stored.waypoints_m[i]);
        let s = prob.summarize(&PlanningProblem::decision_vector(&wps));
        assert!(
            (s.length_m - stored.length_m).abs() < 1e-9,
            "map {n}: {} vs {}",
            s.length_m,
            stored.length_m
        );
        assert!((s.terms.cost - stored.cost).abs() < 1e-9 * stored.cost);
        assert!(s.collision_free && s.min_clearance_m >= 0.0);
        // The benchmark's plans (bench quality and reproduce use these settings) never beat it.
        for algo in Algorithm::ALL {
            for seed in 1..=2 {
                let out = plan(&prob, OptimizerConfig::new(algo).seed(seed), None).unwrap();
                assert!(
                    out.summary.length_m >= known * (1.0 - 0.0005),
                    "map {n} {algo} seed {seed}: {:.4} m beats the best-known {known:.4} m; recompute it",
                    out.summary.length_m
                );
            }
        }
    }
}

#[test]
fn best_known_length_needs_the_same_radius_and_margin() {
    let map = Map::builtin(1, 0.377).unwrap();
    assert!(map.best_known_m(0.377, 0.2).is_some());
    assert!(
        map.best_known_m(0.377, 0.3).is_none(),
        "another margin, another optimum"
    );
    assert!(map.best_known_m(0.5, 0.2).is_none());
}

/// Every algorithm's run on map 1 (seed 7, 30 agents x 40 iterations),
/// folded into one hash of the bits of its convergence history and final
/// population. Recorded at commit 1c70926; a change to the order or kind of
/// any floating-point operation or random draw of an optimiser (or of J)
/// changes it. Speed work on the optimisers must keep it; update it only
/// when a run is meant to change, and say so in the commit.
#[test]
fn optimiser_runs_are_those_recorded_to_the_bit() {
    let expected = [
        (Algorithm::Pso, 0xdbc7_ad06_22b0_f6bf_u64),
        (Algorithm::Gwo, 0x0ce4_7348_6eb3_7efd),
        (Algorithm::Hho, 0x8536_a66a_0c23_d481),
        (Algorithm::HhoGwo, 0x6722_0ea0_e446_3525),
        (Algorithm::Cmaes, 0xae06_9d8c_7e51_aa32),
    ];
    let prob = problem(1);
    let mut got = Vec::new();
    for (algo, _) in expected {
        let config = OptimizerConfig::new(algo)
            .seed(7)
            .agents(30)
            .iterations(40)
            .parallel(false);
        let state = plan(&prob, config, None).unwrap().state;
        let fold = |h: u64, f: f64| h.rotate_left(7) ^ f.to_bits();
        let mut hash = state.history.iter().fold(0, |h, r| fold(h, r.best_fitness));
        for (x, f) in state.population.positions.iter().zip(&state.population.fitness) {
            hash = x.iter().fold(fold(hash, *f), |h, v| fold(h, *v));
        }
        hash = fold(hash, state.evaluations as f64);
        got.push((algo, hash));
    }
    for ((algo, want), (_, hash)) in expected.iter().zip(&got) {
        assert_eq!(*hash, *want, "{algo}: hash {hash:#018x} (all: {got:x?})");
    }
}
