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

/// Runs a command that must fail with `needle` in its message; returns the message.
fn fails_with(args: &[&str], needle: &str) -> String {
    let out = quadplan(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "{args:?} should fail");
    assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle:?}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

#[test]
fn hostile_flight_input_is_refused_or_reported_never_a_panic() {
    let far = temp_file(
        "far.json",
        "[[0,0,15],[1e300,0,10],[5,2,5],[8,4,2],[10,7,0],[9,8,5],[8,9,9],[8,10,11],[7.5,12.5,15]]",
    );
    fails_with(&["fly", "--waypoints", far.to_str().unwrap()], "waypoints[1]");
    let under = temp_file(
        "under.json",
        "[[0,0,15],[2,2,-9],[5,2,-9],[8,4,-5],[10,7,0],[9,8,5],[8,9,9],[8,10,11],[7.5,12.5,15]]",
    );
    fails_with(&["fly", "--waypoints", under.to_str().unwrap()], "hit the ground");
    fails_with(&["fly", "--payload-kg", "3.0"], "controller holds");
    fails_with(&["fly", "--agents", "0"], "--agents applies only when planning");
    fails_with(&["reproduce", "--runs", "18446744073709551615"], "--runs");
    // Each message once, not repeated by the error chain.
    let bad_map = temp_file(
        "bad_map.toml",
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/maps/map1.toml"))
            .unwrap()
            .replacen("radius_m = 2.0", "radius_m = -2.0", 1),
    );
    let err = fails_with(&["fly", "--map", bad_map.to_str().unwrap()], "obstacles[0].radius_m");
    assert_eq!(err.matches("obstacles[0].radius_m").count(), 1, "{err}");
}

#[cfg(unix)]
#[test]
fn json_output_never_replaces_a_device_or_a_link() {
    let dir = std::env::temp_dir().join(format!("quadplan-cli-links-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let link = dir.join("to_null");
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink("/dev/null", &link).unwrap();
    for target in [link.to_str().unwrap(), "/dev/null"] {
        let out = quadplan(&["plan", "--iters", "20", "--json", target]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    assert!(
        !std::fs::metadata("/dev/null").unwrap().is_file(),
        "/dev/null is still a device"
    );
    // A regular file is replaced whole, and a PATH.tmp beside it is left alone.
    let file = dir.join("plan.json");
    std::fs::write(dir.join("plan.json.tmp"), "keep me").unwrap();
    let out = quadplan(&["plan", "--iters", "20", "--json", file.to_str().unwrap()]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    assert_eq!(v["algo"], "cma-es");
    assert_eq!(std::fs::read_to_string(dir.join("plan.json.tmp")).unwrap(), "keep me");
    let _ = std::fs::remove_dir_all(&dir);
}
