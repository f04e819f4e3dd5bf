//! The Shehadeh–Kůdela suite from the command line and the library: an
//! instance map plans with its own cost (J5 and finite penalties), whose
//! JSON is the library's cost of its vector; `bench spso --suite` ranks the
//! planners over the instances, each instance's best found by some planner;
//! a map that is no instance, or a bad `[benchmark]`, is refused by field.

use std::process::Command;

use quadplan::optim::Objective;
use quadplan::planning::Map;
use quadplan::planning::spso::{Rules, SpsoModel};

const RADIUS_M: f64 = 0.3;

fn quadplan(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(args)
        .arg("--quiet")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    (out.status.success(), text)
}

/// An instance map, its terrain path made absolute, written into `dir`.
fn copy_instance(name: &str, dir: &std::path::Path) -> std::path::PathBuf {
    let here = std::env::current_dir().unwrap().join("maps/suite-sk");
    let text = std::fs::read_to_string(here.join(format!("{name}.toml")))
        .unwrap()
        .replace(
            "geotiff = \"terrain/",
            &format!("geotiff = \"{}/terrain/", here.display()),
        );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn an_instance_plans_with_its_own_cost() {
    let path = "maps/suite-sk/sk-01-30.toml";
    let map = Map::load(std::path::Path::new(path), RADIUS_M).unwrap();
    let model = SpsoModel::from_map(&map).unwrap();
    assert_eq!(model.rules, Rules::MetaEvoBox { penalty: 1e4 });
    assert_eq!(model.threats.len(), 30);
    let (ok, text) = quadplan(&[
        "plan",
        "--objective",
        "spso",
        "--map",
        path,
        "--algo",
        "pso",
        "--agents",
        "50",
        "--iters",
        "20",
        "--json",
        "-",
    ]);
    assert!(ok, "{text}");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["objective"], "shehadeh-kudela");
    let x: Vec<f64> = v["vector"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_f64().unwrap())
        .collect();
    let cost = v["cost"].as_f64().unwrap();
    assert_eq!(cost, model.evaluate(&x));
    let terms: Vec<f64> = v["terms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_f64().unwrap())
        .collect();
    assert_eq!(terms.len(), 5);
    assert!(terms[4] == 0.0 || terms[4] == 1e4);
    let sum = 5.0 * terms[0] + terms[1] + 10.0 * terms[2] + terms[3] + terms[4];
    assert!((sum - cost).abs() <= 1e-9 * cost, "{sum} vs {cost}");
}

#[test]
fn the_suite_bench_ranks_the_planners_over_the_instances() {
    let dir = std::env::temp_dir().join(format!("quadplan-sk-suite-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    copy_instance("sk-01-15", &dir);
    copy_instance("sk-02-15", &dir);
    let (ok, text) = quadplan(&[
        "bench",
        "spso",
        "--suite",
        dir.to_str().unwrap(),
        "--seeds",
        "1",
        "--algos",
        "pso",
    ]);
    std::fs::remove_dir_all(&dir).ok();
    assert!(ok, "{text}");
    assert!(text.contains("2 instances of"), "{text}");
    // Each instance's best was found by one of the two planners: the counts add up to 2 or more.
    let found: usize = text
        .lines()
        .filter(|l| l.trim_start().starts_with("pso ") || l.trim_start().starts_with("SPSO's PSO "))
        .filter_map(|l| l.split_whitespace().find(|w| w.ends_with("/2")))
        .map(|w| w.trim_end_matches("/2").parse::<usize>().unwrap())
        .sum();
    assert!(found >= 2, "{text}");
    assert!(text.contains("Friedman chi2") && text.contains("Wilcoxon"), "{text}");
}

#[test]
fn bad_instances_are_refused_by_field() {
    let dir = std::env::temp_dir().join(format!("quadplan-sk-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = copy_instance("sk-01-15", &dir);
    let good = std::fs::read_to_string(&path).unwrap();
    for (from, to, field) in [
        (
            "z_band_m = [100.0, 200.0]",
            "z_band_m = [200.0, 100.0]",
            "benchmark.z_band_m",
        ),
        ("penalty = 10000.0", "penalty = 0.0", "benchmark.penalty"),
        ("suite = \"shehadeh-kudela\"", "suite = \"cec\"", "suite"),
        (
            "start = [23.0, 119.0, 150.0]",
            "start = [0.0, 119.0, 150.0]",
            "benchmark.start",
        ),
    ] {
        assert!(good.contains(from), "{from}");
        std::fs::write(&path, good.replace(from, to)).unwrap();
        let e = Map::load(&path, RADIUS_M).and_then(|m| SpsoModel::from_map(&m).map(|_| ()));
        let message = e.unwrap_err().to_string();
        assert!(message.contains(field), "{field}: {message}");
    }
    std::fs::remove_dir_all(&dir).ok();
    let (ok, text) = quadplan(&["bench", "spso", "--suite", "maps/sites", "--seeds", "1"]);
    assert!(!ok && text.contains("no [benchmark] table"), "{text}");
}
