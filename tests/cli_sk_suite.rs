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
        (
            "goal = [841.0, 807.0, 150.0]",
            "goal = [23.0, 119.0, 150.0]",
            "benchmark.goal",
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
    let (ok, text) = quadplan(&[
        "report",
        "--suite",
        "maps/sites",
        "--objective",
        "spso",
        "--runs",
        "1",
        "--out",
        "-",
    ]);
    assert!(!ok && text.contains("no [benchmark] table"), "{text}");
    let (ok, text) = quadplan(&["bench", "quality", "--suite", "maps/suite-sk"]);
    assert!(!ok && text.contains("--suite applies to bench spso only"), "{text}");
}

/// A spec of two instances under the spso objective, in `dir`.
fn spso_spec(dir: &std::path::Path, extra: &str) -> std::path::PathBuf {
    let maps: Vec<String> = ["sk-01-15", "sk-02-15"]
        .iter()
        .map(|n| format!("{:?}", copy_instance(n, dir).display().to_string()))
        .collect();
    let path = dir.join("spec.toml");
    std::fs::write(
        &path,
        format!(
            "maps = [{}]\nalgorithms = [\"pso\", \"cma-es\"]\nseeds = 2\nagents = 40\niterations = 15\nfly = false\nconvergence = true\nobjective = \"spso\"\n{extra}",
            maps.join(", ")
        ),
    )
    .unwrap();
    path
}

#[test]
fn reproduce_and_merge_run_on_the_benchmark() {
    let dir = std::env::temp_dir().join(format!("quadplan-sk-spec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = spso_spec(&dir, "");
    let whole = dir.join("whole");
    let (ok, text) = quadplan(&[
        "reproduce",
        "--spec",
        spec.to_str().unwrap(),
        "--out",
        whole.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    let records: Vec<serde_json::Value> = std::fs::read_to_string(whole.join("records.jsonl"))
        .unwrap()
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter(|v| v.get("job").is_some())
        .collect();
    assert_eq!(records.len(), 8);
    for r in &records {
        // The length is J1: the path through the start, the nodes and the goal.
        let w: Vec<[f64; 3]> = serde_json::from_value(r["waypoints_m"].clone()).unwrap();
        assert_eq!(w.len(), 12);
        let j1: f64 = w
            .windows(2)
            .map(|p| ((p[1][0] - p[0][0]).powi(2) + (p[1][1] - p[0][1]).powi(2) + (p[1][2] - p[0][2]).powi(2)).sqrt())
            .sum();
        let length = r["path_length_m"].as_f64().unwrap();
        assert!((j1 - length).abs() <= 1e-9 * length, "{j1} vs {length}");
        let cost = r["cost"].as_f64().unwrap();
        assert_eq!(r["plan_collision_free"].as_bool().unwrap(), cost < 1e4, "{r}");
        assert!(cost >= 5.0 * length);
    }
    for k in 0..2 {
        let shard = format!("{k}/2");
        let file = dir.join(format!("shard{k}.jsonl"));
        let (ok, text) = quadplan(&[
            "reproduce",
            "--spec",
            spec.to_str().unwrap(),
            "--shard",
            &shard,
            "--json",
            file.to_str().unwrap(),
        ]);
        assert!(ok, "{text}");
    }
    let merged = dir.join("merged");
    let (ok, text) = quadplan(&[
        "merge",
        dir.join("shard0.jsonl").to_str().unwrap(),
        dir.join("shard1.jsonl").to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    // The same rows but for the planning times, which are the wall clock's.
    let rows = |d: &std::path::Path| {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("rows.json")).unwrap()).unwrap();
        for row in v["rows"].as_array_mut().unwrap() {
            row.as_object_mut().unwrap().remove("plan_ms_median");
        }
        v
    };
    assert_eq!(rows(&whole), rows(&merged));
    // Flights are refused, by field.
    let flying = spso_spec(&dir, "").to_str().unwrap().to_string();
    let text = std::fs::read_to_string(&flying)
        .unwrap()
        .replace("fly = false", "fly = true");
    std::fs::write(&flying, text).unwrap();
    let (ok, text) = quadplan(&["reproduce", "--spec", &flying]);
    assert!(!ok && text.contains("spec.fly"), "{text}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_suite_report_ranks_on_the_benchmark_cost() {
    let dir = std::env::temp_dir().join(format!("quadplan-sk-report-{}", std::process::id()));
    let maps = dir.join("maps");
    std::fs::create_dir_all(&maps).unwrap();
    copy_instance("sk-01-15", &maps);
    copy_instance("sk-02-30", &maps);
    let out = dir.join("report");
    let (ok, text) = quadplan(&[
        "report",
        "--suite",
        maps.to_str().unwrap(),
        "--objective",
        "spso",
        "--runs",
        "2",
        "--agents",
        "40",
        "--iters",
        "15",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    for f in ["index.md", "index.html", "cd_diagram.png", "convergence.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let data: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let instances = data["instances"].as_array().unwrap();
    assert_eq!(instances.len(), 2);
    for i in instances {
        let best = i["best_found"].as_f64().unwrap();
        for (mean, err) in i["mean_cost"]
            .as_array()
            .unwrap()
            .iter()
            .zip(i["mean_relative_error"].as_array().unwrap())
        {
            let (mean, err) = (mean.as_f64().unwrap(), err.as_f64().unwrap());
            assert!(mean >= best && err >= 0.0);
            assert!((err - (mean - best) / best).abs() <= 1e-9, "{err} vs {mean} {best}");
        }
    }
    // Every instance's best was found by some algorithm.
    let found: u64 = data["best_found"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .sum();
    assert!(found >= 2);
    assert_eq!(data["wilcoxon"].as_array().unwrap().len(), 5);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_benchmark_path_exports_as_a_mission_through_its_nodes() {
    let out = std::env::temp_dir().join(format!("quadplan-sk-export-{}.plan", std::process::id()));
    let (ok, text) = quadplan(&[
        "export",
        "--objective",
        "spso",
        "--map",
        "maps/suite-sk/sk-01-15.toml",
        "--algo",
        "pso",
        "--format",
        "qgc-plan",
        "--origin",
        "-10.49,105.62,0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    let plan: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    std::fs::remove_file(&out).ok();
    let commands: Vec<u64> = plan["mission"]["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["command"].as_u64().unwrap())
        .collect();
    // Take-off, the speed, then a waypoint per node and one at the goal.
    assert_eq!(commands[0], 22, "{commands:?}");
    assert_eq!(commands.iter().filter(|&&c| c == 16).count(), 11, "{commands:?}");
    let (ok, text) = quadplan(&[
        "export",
        "--objective",
        "spso",
        "--map",
        "maps/suite-sk/sk-01-15.toml",
        "--format",
        "csv",
        "--out",
        "-",
    ]);
    assert!(!ok && text.contains("--objective spso exports a mission"), "{text}");
}

#[test]
fn a_path_through_a_shape_is_refused_with_its_segment() {
    use glam::DVec3;
    use quadplan::autopilot::mission::{End, Options};
    let map = Map::builtin(1, RADIUS_M).unwrap();
    let o = &map.obstacles[0];
    let options = Options {
        margin_m: 0.2,
        uav_radius_m: RADIUS_M,
        reference: quadplan::sim::ReferenceParams::default(),
        end: End::Hover,
    };
    let start = map.mission.start_m;
    let through = [
        start,
        o.center_m - DVec3::X * (o.radius_m + 2.0),
        o.center_m + DVec3::X * (o.radius_m + 2.0),
    ];
    let e = quadplan::autopilot::path_mission::through_points(&map, &through, &options).unwrap_err();
    assert!(e.to_string().contains("from point 2"), "{e}");
    let clear = [start, start + DVec3::Z * 0.5];
    let m = quadplan::autopilot::path_mission::through_points(&map, &clear, &options).unwrap();
    assert_eq!(m.items.len(), 3);
    assert_eq!(m.waypoint_count(), 1);
    assert_eq!(m.path_m, vec![DVec3::new(start.x, start.y, 0.0), clear[0], clear[1]]);
}
