//! Commands the guides use, as a new user types them: `--waypoints` reads
//! `plan --json`'s file, `--algo` alone means the recommended planner on
//! every command that plans, `fly --scenario` flies blind without
//! `--replan`, plain `fly` says whose waypoints it flies, and
//! `schema --check` tells a missing schema from a stale one.

use std::process::Command;

fn quadplan(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("binary runs")
}

fn ok(args: &[&str]) -> std::process::Output {
    let out = quadplan(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn temp_dir() -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("quadplan-guides-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn json(out: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn waypoints_read_the_plan_json_and_bare_algo_plans_with_cma_es() {
    let plan = temp_dir().join("plan.json");
    ok(&[
        "plan",
        "--map",
        "maps/map1.toml",
        "--algo",
        "--json",
        plan.to_str().unwrap(),
    ]);
    let written: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    assert_eq!(written["algo"], "cma-es");
    let array = temp_dir().join("waypoints.json");
    std::fs::write(&array, written["waypoints"].to_string()).unwrap();
    let from_plan = json(&ok(&["fly", "--waypoints", plan.to_str().unwrap(), "--json", "-"]));
    let from_array = json(&ok(&["fly", "--waypoints", array.to_str().unwrap(), "--json", "-"]));
    assert_eq!(from_plan["waypoints"], written["waypoints"]);
    assert_eq!(from_plan["flight"], from_array["flight"]);
    ok(&["robust", "--algo", "--flights", "2", "--json", "-"]);
    ok(&["export", "--algo", "--origin=47,8,400", "--format", "wpl", "--out", "-"]);
}

#[test]
fn a_scenario_without_replan_is_flown_blind() {
    let blind = json(&ok(&["fly", "--scenario", "maps/live/map1-drag.toml", "--json", "-"]));
    let replanned = json(&ok(&[
        "fly",
        "--replan",
        "--scenario",
        "maps/live/map1-drag.toml",
        "--json",
        "-",
    ]));
    assert_eq!(blind["replan"]["enabled"], false);
    assert_eq!(
        blind["flight"]["collided"], true,
        "flown blind the vehicle hits the dragged obstacle"
    );
    assert_eq!(replanned["flight"]["collided"], false);
    assert_eq!(blind["waypoints"], replanned["waypoints"]);
}

#[test]
fn plain_fly_says_it_flies_the_papers_waypoints() {
    let out = ok(&["fly"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("the paper's published hho-gwo waypoints"));
}

#[test]
fn schema_check_names_missing_schemas_as_missing() {
    let empty = temp_dir().join("no-schemas");
    std::fs::create_dir_all(&empty).unwrap();
    let out = quadplan(&["schema", "--check", "--out", empty.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("missing") && !err.contains("differ"), "{err}");
    ok(&["schema", "--check"]);
}
