//! `quadplan plan`, `fly --algo` and `reproduce` end to end.

use std::process::Command;

fn quadplan(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("binary runs")
}

fn json_of(args: &[&str]) -> serde_json::Value {
    let out = quadplan(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn plan_prints_the_documented_json() {
    let v = json_of(&[
        "plan",
        "--map",
        "maps/map2.toml",
        "--algo",
        "hho-gwo",
        "--seed",
        "3",
        "--iters",
        "200",
        "--json",
        "-",
    ]);
    for key in [
        "map",
        "algo",
        "seed",
        "agents",
        "iterations",
        "evaluations",
        "uav_radius_m",
        "safety_margin_m",
        "best_known_m",
        "waypoints",
        "reference",
        "path_length_m",
        "energy_j",
        "violation",
        "cost",
        "min_clearance_m",
        "collision_free",
        "convergence",
        "elapsed_ms",
    ] {
        assert!(!v[key].is_null(), "missing {key}");
    }
    assert_eq!(v["algo"], "hho-gwo");
    assert_eq!(v["evaluations"], 30 * 201);
    assert_eq!(v["safety_margin_m"], 0.2);
    let known = v["best_known_m"].as_f64().unwrap();
    assert!(
        known > 36.0 && known <= v["path_length_m"].as_f64().unwrap() * 1.0005,
        "{known}"
    );
    assert_eq!(v["waypoints"].as_array().unwrap().len(), 9);
    assert_eq!(v["collision_free"], true);
    assert!(v["min_clearance_m"].as_f64().unwrap() >= 0.0);
    let reference: Vec<[f64; 3]> = serde_json::from_value(v["reference"].clone()).unwrap();
    let length: f64 = reference
        .windows(2)
        .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2) + (w[1][2] - w[0][2]).powi(2)).sqrt())
        .sum();
    assert!((length - v["path_length_m"].as_f64().unwrap()).abs() < 1e-6);
    let conv: Vec<f64> = serde_json::from_value(v["convergence"].clone()).unwrap();
    assert!(conv.windows(2).all(|w| w[1] <= w[0]), "best cost never rises");
}

#[test]
fn fly_with_algo_plans_then_flies() {
    let v = json_of(&[
        "fly",
        "--map",
        "maps/map3.toml",
        "--algo",
        "pso",
        "--seed",
        "2",
        "--iters",
        "150",
        "--json",
        "-",
    ]);
    assert_eq!(v["plan"]["algo"], "pso");
    assert_eq!(v["waypoints"], v["plan"]["waypoints"]);
    assert!(v["flight"]["mean_error_m"].as_f64().unwrap() < 0.15);
}

#[test]
fn reproduce_has_a_row_per_map_and_algorithm() {
    let v = json_of(&["reproduce", "--runs", "2", "--iters", "60", "--json", "-"]);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 15, "three maps x five algorithms");
    for r in rows {
        for key in [
            "map",
            "algo",
            "runs",
            "evaluations",
            "success_rate",
            "path_length_mean_m",
            "path_length_std_m",
            "path_length_best_m",
            "path_length_worst_m",
            "cost_mean",
            "cost_std",
            "mean_error_mean_m",
            "rmse_mean_m",
            "mission_time_mean_s",
            "energy_efficiency_mean_pct",
            "plan_ms_median",
        ] {
            assert!(!r[key].is_null(), "missing {key} in {r}");
        }
        assert_eq!(r["runs"], 2);
        assert_eq!(r["evaluations"], 30 * 61);
    }
}

fn fails_with(args: &[&str], needle: &str) {
    let out = quadplan(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} should fail");
    assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle:?}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn plan_defaults_to_the_recommended_planner() {
    let v = json_of(&["plan", "--json", "-"]);
    assert_eq!(v["algo"], "cma-es");
    assert_eq!(v["evaluations"], 30 * 501, "the same budget as the paper's algorithms");
    assert_eq!(v["collision_free"], true);
    let v = json_of(&["fly", "--algo", "--json", "-"]);
    assert_eq!(
        v["plan"]["algo"], "cma-es",
        "`fly --algo` alone plans with the recommended planner"
    );
}

#[test]
fn options_of_other_algorithms_are_refused_by_name() {
    fails_with(&["plan", "--algo", "pso", "--hho-share", "0.3"], "--hho-share");
    fails_with(&["plan", "--hho-share", "0.3"], "--hho-share");
    fails_with(
        &["plan", "--algo", "hho", "--gwo-leaders", "best-distinct"],
        "--gwo-leaders",
    );
    fails_with(
        &["plan", "--algo", "hho-gwo", "--hho-paper-iterations"],
        "--hho-paper-iterations",
    );
    fails_with(&["plan", "--agents", "2", "--iters", "5"], "cma-es needs a budget");
    // The paper's HHO schedule: exactly --iters iterations, dives not counted.
    let v = json_of(&[
        "plan",
        "--algo",
        "hho",
        "--hho-paper-iterations",
        "--iters",
        "50",
        "--json",
        "-",
    ]);
    assert_eq!(v["iterations"], 50);
    assert!(v["evaluations"].as_u64().unwrap() > 30 * 51, "{}", v["evaluations"]);
}

#[test]
fn bad_planner_input_is_a_named_error() {
    fails_with(&["plan", "--algo", "abc"], "unknown algorithm");
    fails_with(&["plan", "--agents", "0"], "agents");
    fails_with(&["plan", "--iters", "0"], "iterations");
    fails_with(&["plan", "--agents", "1000000"], "agents");
    let dir = std::env::temp_dir().join(format!("quadplan-plan-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let map1 = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/maps/map1.toml")).unwrap();
    let inside = dir.join("inside.toml");
    std::fs::write(
        &inside,
        map1.replace("center_m = [10.0, 5.0, 5.0]", "center_m = [10.0, 7.0, 1.0]"),
    )
    .unwrap();
    fails_with(&["plan", "--map", inside.to_str().unwrap()], "mission.hold_m");
    let outside = dir.join("outside.toml");
    std::fs::write(
        &outside,
        map1.replace("max_m = [16.0, 16.0, 20.0]", "max_m = [16.0, 16.0, 10.0]"),
    )
    .unwrap();
    fails_with(&["plan", "--map", outside.to_str().unwrap()], "outside the bounds");
    let broken = dir.join("broken.toml");
    std::fs::write(&broken, map1.replace("radius_m = 2.0", "radius_m = \"big\"")).unwrap();
    fails_with(&["plan", "--map", broken.to_str().unwrap()], "line");
}
