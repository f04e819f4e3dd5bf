//! `fly --replan`, `robust --replan`, `maps generate --moving` and `bench
//! replan` end to end.

use std::process::Command;

fn quadplan(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("binary runs")
}

fn json(o: &std::process::Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("JSON on stdout")
}

fn without_wall_times(mut v: serde_json::Value) -> serde_json::Value {
    if let Some(events) = v["replan"]["events"].as_array_mut() {
        for e in events {
            e["wall_ms"] = serde_json::Value::Null;
        }
    }
    v["replan"]["wall_ms_p50"] = serde_json::Value::Null;
    v["plan"]["elapsed_ms"] = serde_json::Value::Null;
    v
}

#[test]
fn fly_replan_reports_every_replan_and_the_moving_clearance() {
    let map = "maps/moving/hold-approach.toml";
    let v = json(&quadplan(&["fly", "--map", map, "--algo", "--replan", "--json", "-"]));
    let r = &v["replan"];
    assert_eq!(r["enabled"], true);
    assert_eq!(r["completed"], true);
    assert!(r["moving_clearance_m"].as_f64().unwrap() > 0.0);
    let events = r["events"].as_array().unwrap();
    assert!(!events.is_empty());
    for e in events {
        for key in [
            "t_s",
            "trigger",
            "evaluations",
            "wall_ms",
            "join_t_s",
            "join_m",
            "late",
            "outcome",
        ] {
            assert!(e.get(key).is_some(), "{key} in {e}");
        }
        assert!(e["join_t_s"].as_f64() >= e["t_s"].as_f64());
    }
    assert_eq!(v["flight"]["collided"], false);
    // Flown blind, the same plan hits the moving sphere and says so.
    let blind = json(&quadplan(&["fly", "--map", map, "--algo", "--json", "-"]));
    assert_eq!(blind["replan"]["enabled"], false);
    assert_eq!(blind["replan"]["completed"], false);
    assert!(blind["replan"]["moving_clearance_m"].as_f64().unwrap() < 0.0);
    assert_eq!(blind["flight"]["collided"], true);
}

#[test]
fn fly_replan_is_the_same_json_on_any_thread_count() {
    let run = |threads: &str| {
        let o = Command::new(env!("CARGO_BIN_EXE_quadplan"))
            .args([
                "fly",
                "--map",
                "maps/moving/crowd.toml",
                "--algo",
                "--replan",
                "--json",
                "-",
            ])
            .env("RAYON_NUM_THREADS", threads)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap();
        without_wall_times(json(&o))
    };
    assert_eq!(run("1"), run("2"));
}

#[test]
fn replan_options_need_replan_and_bad_values_are_named() {
    let cases: [(&[&str], &str); 3] = [
        (&["--sensing-range", "5"], "--sensing-range applies only with --replan"),
        (&["--replan", "--replan-budget", "3"], "replan.budget"),
        (&["--replan", "--latency-ms", "NaN"], "replan.latency_s"),
    ];
    for (extra, message) in cases {
        let mut args = vec!["fly", "--map", "maps/moving/crossing.toml", "--algo"];
        args.extend_from_slice(extra);
        let o = quadplan(&args);
        assert!(!o.status.success(), "{extra:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(message), "{extra:?}");
    }
}

#[test]
fn a_bad_motion_in_a_map_file_is_refused_by_field() {
    let d = std::env::temp_dir().join(format!("quadplan-replan-bad-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/maps/moving/crossing.toml")).unwrap();
    for (from, to, field) in [
        (
            "velocity_m_s = [0.0, 1.0, 0.0]",
            "velocity_m_s = [0.0, 100.0, 0.0]",
            "moving_obstacles[0].motion.velocity_m_s",
        ),
        (
            "radius_m = 1.0\nmotion",
            "radius_m = -1.0\nmotion",
            "moving_obstacles[0].radius_m",
        ),
        ("kind = \"velocity\"", "kind = \"spiral\"", "unknown variant `spiral`"),
    ] {
        assert!(text.contains(from), "{from}");
        let path = d.join("bad.toml");
        std::fs::write(&path, text.replace(from, to)).unwrap();
        let o = quadplan(&["fly", "--map", path.to_str().unwrap(), "--algo", "--replan"]);
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(field), "{field}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn robust_replan_flies_the_study_with_replanning() {
    let args = [
        "robust",
        "--map",
        "maps/moving/crossing.toml",
        "--flights",
        "4",
        "--json",
        "-",
    ];
    let with = json(&quadplan(&[&args[..], &["--replan"]].concat()));
    assert_eq!(with["replan"]["enabled"], true);
    assert_eq!(with["replan"]["completed"], 4);
    assert_eq!(with["robustness"]["collision"]["count"], 0);
    let blind = json(&quadplan(&args));
    assert_eq!(blind["replan"]["enabled"], false);
    assert_eq!(blind["robustness"]["collision"]["count"], 4);
}

#[test]
fn generated_moving_scenarios_are_seeded_and_collide_flown_blind() {
    let d = std::env::temp_dir().join(format!("quadplan-moving-{}", std::process::id()));
    let out = d.to_str().unwrap();
    let generate = |dir: &str| {
        quadplan(&[
            "maps", "generate", "--moving", "--seed", "5", "--count", "2", "--out", dir,
        ])
    };
    assert!(generate(out).status.success());
    let again = format!("{out}-again");
    assert!(generate(&again).status.success());
    for i in ["01", "02"] {
        let a = std::fs::read_to_string(d.join(format!("moving-{i}.toml"))).unwrap();
        let b = std::fs::read_to_string(format!("{again}/moving-{i}.toml")).unwrap();
        assert_eq!(a, b, "seeded");
        let path = d.join(format!("moving-{i}.toml"));
        let blind = json(&quadplan(&[
            "fly",
            "--map",
            path.to_str().unwrap(),
            "--algo",
            "--json",
            "-",
        ]));
        assert_eq!(
            blind["flight"]["collided"], true,
            "scenario {i} is on a collision course"
        );
        let with = json(&quadplan(&[
            "fly",
            "--map",
            path.to_str().unwrap(),
            "--algo",
            "--replan",
            "--json",
            "-",
        ]));
        assert_eq!(with["replan"]["enabled"], true);
    }
    let o = quadplan(&[
        "maps",
        "generate",
        "--moving",
        "--count",
        "1",
        "--obstacles",
        "3",
        "--out",
        out,
    ]);
    assert!(!o.status.success());
}

#[test]
fn bench_replan_reports_the_five_ways_per_family_as_json() {
    let v = json(&quadplan(&["bench", "replan", "--scenarios", "10", "--json", "-"]));
    let names: Vec<&str> = v["variants"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["replan", "cv", "periodic", "blind", "oracle"]);
    // One scenario of each family, in turn.
    let families: Vec<&str> = v["families"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["family"].as_str().unwrap())
        .collect();
    assert_eq!(
        families,
        [
            "crossing",
            "orbit_hold",
            "orbit_release",
            "orbit_leg",
            "zigzag",
            "reversal",
            "stop_and_leave",
            "pop_up",
            "multi",
            "sweep"
        ]
    );
    for f in v["families"].as_array().unwrap() {
        assert_eq!(f["runs"], 1, "{f}");
        assert_eq!(f["variants"].as_array().unwrap().len(), 5);
    }
    for x in v["variants"].as_array().unwrap() {
        assert_eq!(x["past_bound"], 0, "{}", x["name"]);
    }
    let replan = &v["variants"][0];
    assert!(replan["replans"].as_u64().unwrap() >= 5);
    assert!(replan["latency_ms"]["p50"].as_f64().unwrap() > 0.0);
    assert!(replan["max_join_jump"].as_f64().unwrap() <= 1e-9);
    assert_eq!(v["variants"][3]["replans"], 0, "blind");
    // The crossing family alone: every scenario on a collision course.
    let v = json(&quadplan(&[
        "bench",
        "replan",
        "--family",
        "crossing",
        "--scenarios",
        "3",
        "--json",
        "-",
    ]));
    assert_eq!(v["family"], "crossing");
    assert_eq!(v["variants"][3]["success_rate"], 0.0, "blind");
    let o = quadplan(&["bench", "replan", "--family", "loop", "--scenarios", "3"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("unknown family") && err.contains("orbit_hold"), "{err}");
}
