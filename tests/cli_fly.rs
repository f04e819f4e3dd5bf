//! `quadplan fly` end to end: the JSON contract and bad input.

use std::process::Command;

fn quadplan(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("binary runs")
}

fn temp_file(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("quadplan-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

const TABLE2_HYBRID: &str = "[[0,0,15],[2.94,1.85,11.37],[5.60,3.82,7.69],[7.82,5.26,4.30],[10,7,0],\
[8.74,7.85,3.39],[8.25,9.41,7.05],[8,10.68,10.31],[7.5,12.5,15]]";

#[test]
fn fly_prints_the_documented_json() {
    let wps = temp_file("table2.json", TABLE2_HYBRID);
    let out = quadplan(&[
        "fly",
        "--map",
        "maps/map1.toml",
        "--waypoints",
        wps.to_str().unwrap(),
        "--json",
        "-",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["uav_radius_m"].as_f64().unwrap() >= 0.3);
    assert_eq!(v["payload_kg"].as_f64(), Some(1.0));
    assert_eq!(v["waypoints"].as_array().unwrap().len(), 9);
    let f = &v["flight"];
    for key in [
        "total_path_m",
        "mean_error_m",
        "rmse_m",
        "max_error_m",
        "mission_time_s",
        "energy_j",
        "energy_efficiency_pct",
        "saturated_steps",
        "min_clearance_m",
        "hold_time_s",
        "release_time_s",
    ] {
        assert!(f[key].is_number(), "flight.{key} missing: {f}");
    }
    assert!(f["collided"].is_boolean());
    assert!(f["mean_error_m"].as_f64().unwrap() < 0.15);
    assert!(f["max_error_m"].as_f64().unwrap() < 0.5);
    assert!(f["hold_time_s"].as_f64().unwrap() < f["release_time_s"].as_f64().unwrap());
    let traj = f["trajectory"].as_array().unwrap();
    assert!(traj.len() <= 2000 && traj.len() > 100);
    let masses: Vec<f64> = traj.iter().map(|r| r[4].as_f64().unwrap()).collect();
    assert!(masses.contains(&3.0) && masses.contains(&4.0));
}

fn fails_with(args: &[&str], needle: &str) {
    let out = quadplan(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} should fail");
    assert!(err.contains(needle), "{args:?}: stderr {err:?} lacks {needle:?}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_waypoint_files_are_named_errors() {
    let short = temp_file("short.json", "[[0,0,15],[1,1,1]]");
    fails_with(&["fly", "--waypoints", short.to_str().unwrap()], "expected 9 points");
    let nan = temp_file("nan.json", &TABLE2_HYBRID.replace("2.94", "NaN"));
    fails_with(&["fly", "--waypoints", nan.to_str().unwrap()], "not valid JSON");
    let text = temp_file("text.json", &TABLE2_HYBRID.replace("2.94", "\"x\""));
    fails_with(&["fly", "--waypoints", text.to_str().unwrap()], "waypoints[1]");
    let moved = temp_file("moved.json", &TABLE2_HYBRID.replace("[10,7,0]", "[10,7,1]"));
    fails_with(&["fly", "--waypoints", moved.to_str().unwrap()], "hold point");
}

#[test]
fn bad_parameters_and_paths_are_named_errors() {
    fails_with(&["fly", "--map", "maps/nope.toml"], "maps/nope.toml");
    let vehicle = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/quadcopter.toml")).unwrap();
    let neg = temp_file("neg.toml", &vehicle.replace("center_kg = 2.6", "center_kg = -1"));
    fails_with(&["fly", "--vehicle", neg.to_str().unwrap()], "mass.center_kg");
    fails_with(&["fly", "--payload-kg", "9"], "thrust-to-weight");
    fails_with(&["fly", "--payload-kg", "-1"], "mass.payload_kg");
    let bad_map = temp_file("bad.toml", "name = \"x\"\n[mission\n");
    fails_with(&["fly", "--map", bad_map.to_str().unwrap()], "line 2");
}
