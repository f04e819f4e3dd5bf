//! Sphere-only maps give what they gave before the world grew terrain,
//! cylinders, boxes and no-fly zones: J at fixed candidates, plans, flights
//! and a report on maps 1-3 and the generated suite, against outputs
//! committed in `tests/golden/` before that change.
//!
//! Numbers are compared to the bit: J as its IEEE bits, the CLI's JSON as
//! written (serde_json prints the shortest text that reads back to the same
//! double), with only the wall-clock fields dropped. A difference names the
//! case and the first path that differs. `QUADPLAN_UPDATE_GOLDEN=1`
//! rewrites the files; do that only for a change that is meant to move the
//! numbers, and say so in its commit.

use std::path::{Path, PathBuf};
use std::process::Command;

use quadplan::model::VehicleParams;
use quadplan::planning::{Map, ObjectiveWeights, PlanningProblem};
use rand::{Rng, SeedableRng};
use serde_json::Value;

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// The sphere maps: the paper's three and the committed suite.
fn sphere_maps() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut maps: Vec<PathBuf> = (1..=3).map(|n| root.join(format!("maps/map{n}.toml"))).collect();
    let mut suite: Vec<PathBuf> = std::fs::read_dir(root.join("maps/suite"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    suite.sort();
    maps.extend(suite);
    maps
}

fn name_of(path: &Path) -> String {
    let parent = path.parent().and_then(Path::file_name).unwrap().to_string_lossy();
    format!("{parent}/{}", path.file_stem().unwrap().to_string_lossy())
}

/// Compares `got` with the committed file, or writes it when asked to.
fn check(file: &str, got: &Value) {
    let path = golden_dir().join(file);
    if std::env::var_os("QUADPLAN_UPDATE_GOLDEN").is_some() {
        std::fs::create_dir_all(golden_dir()).unwrap();
        std::fs::write(&path, serde_json::to_string_pretty(got).unwrap() + "\n").unwrap();
        return;
    }
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let want: Value = serde_json::from_str(&text).unwrap();
    if let Some(at) = first_difference(&want, got, String::new()) {
        panic!("{file}: differs from the committed output at {at}");
    }
}

/// The first path where two JSON values differ.
fn first_difference(a: &Value, b: &Value, at: String) -> Option<String> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| match (x.get(k), y.get(k)) {
                (Some(u), Some(v)) => first_difference(u, v, format!("{at}.{k}")),
                _ => Some(format!("{at}.{k} (present on one side only)")),
            })
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (u, v))| first_difference(u, v, format!("{at}[{i}]"))),
        _ if a == b => None,
        _ => Some(format!("{at}: {a} then, {b} now")),
    }
}

/// Drops the wall-clock readings, the only fields that change run to run.
fn without_clocks(v: &mut Value) {
    match v {
        Value::Object(m) => {
            m.retain(|k, _| !(k.starts_with("elapsed") || k.starts_with("wall")));
            m.values_mut().for_each(without_clocks);
        }
        Value::Array(a) => a.iter_mut().for_each(without_clocks),
        _ => {}
    }
}

fn quadplan_json(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .arg("--quiet")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run quadplan");
    assert!(
        out.status.success(),
        "quadplan {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut v: Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    without_clocks(&mut v);
    v
}

#[test]
fn objective_values_at_fixed_candidates() {
    let params = VehicleParams::default();
    let mut got = serde_json::Map::new();
    for path in sphere_maps() {
        let map = Map::load(&path, params.uav_radius_m()).unwrap();
        let problem = PlanningProblem::new(map, &params, 1.0, ObjectiveWeights::default()).unwrap();
        let space = problem.space();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
        let mut rows: Vec<Value> = (0..8)
            .map(|_| {
                let x: Vec<f64> = space
                    .lower()
                    .iter()
                    .zip(space.upper())
                    .map(|(lo, hi)| rng.random_range(*lo..=*hi))
                    .collect();
                Value::String(format!("{:016x}", problem.terms(&x).cost.to_bits()))
            })
            .collect();
        if let Some(p) = problem.map().paper.first() {
            let x = PlanningProblem::decision_vector(&p.waypoints_m.clone().try_into().unwrap());
            rows.push(Value::String(format!("{:016x}", problem.terms(&x).cost.to_bits())));
        }
        got.insert(name_of(&path), Value::Array(rows));
    }
    check("objective.json", &Value::Object(got));
}

#[test]
fn plans_and_flights_on_the_paper_maps() {
    let mut got = serde_json::Map::new();
    for n in 1..=3 {
        let map = format!("maps/map{n}.toml");
        for algo in ["cma-es", "hho-gwo", "pso"] {
            let plan = quadplan_json(&[
                "plan", "--map", &map, "--algo", algo, "--agents", "10", "--iters", "20", "--json", "-",
            ]);
            got.insert(format!("plan map{n} {algo}"), plan);
        }
        let flight = quadplan_json(&[
            "fly", "--map", &map, "--algo", "cma-es", "--agents", "10", "--iters", "20", "--json", "-",
        ]);
        got.insert(format!("fly map{n} cma-es"), flight);
        got.insert(
            format!("fly map{n} paper"),
            quadplan_json(&["fly", "--map", &map, "--json", "-"]),
        );
    }
    check("paper_maps.json", &Value::Object(got));
}

#[test]
fn plans_on_the_suite() {
    let mut got = serde_json::Map::new();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for path in sphere_maps().iter().skip(3).step_by(4) {
        // Relative to the checkout, so the output names the same file anywhere.
        let map = path.strip_prefix(root).unwrap().to_string_lossy();
        let plan = quadplan_json(&["plan", "--map", &map, "--agents", "10", "--iters", "20", "--json", "-"]);
        got.insert(name_of(path), plan);
    }
    check("suite_plans.json", &Value::Object(got));
}

#[cfg(feature = "report")]
#[test]
fn a_small_report() {
    let out = std::env::temp_dir().join(format!("quadplan-golden-report-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let status = Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args([
            "--quiet",
            "report",
            "--runs",
            "1",
            "--agents",
            "10",
            "--iters",
            "10",
            "--robust-flights",
            "2",
        ])
        .arg("--out")
        .arg(&out)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .status()
        .expect("run quadplan");
    assert!(status.success());
    let text = std::fs::read_to_string(out.join("results.json")).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    let mut results: Value = serde_json::from_str(&text).unwrap();
    without_clocks(&mut results);
    check("report_results.json", &results);
}
