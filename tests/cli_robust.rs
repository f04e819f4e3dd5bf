//! `quadplan robust` and `fly --wind` end to end.

use std::process::Command;

fn quadplan(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("binary runs")
}

fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("quadplan-robust-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn robust_prints_the_figures_as_json_and_one_csv_row_per_flight() {
    let d = dir("ok");
    let csv = d.join("flights.csv");
    let wps = d.join("wps.json");
    // The map's stored best-known waypoints, so no planning is needed.
    let map: toml::Table = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/maps/map2.toml"))
        .unwrap()
        .parse()
        .unwrap();
    let points = map["best_known"]["waypoints_m"].clone();
    std::fs::write(&wps, serde_json::to_string(&points).unwrap()).unwrap();
    let o = quadplan(&[
        "robust",
        "--map",
        "maps/map2.toml",
        "--waypoints",
        wps.to_str().unwrap(),
        "--wind",
        "light",
        "--flights",
        "8",
        "--json",
        "-",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let r = &v["robustness"];
    assert_eq!(r["flights"], 8);
    let c = &r["min_clearance_m"];
    let (min, p1, p5, median) = (
        c["min"].as_f64().unwrap(),
        c["p1"].as_f64().unwrap(),
        c["p5"].as_f64().unwrap(),
        c["median"].as_f64().unwrap(),
    );
    assert!(min <= p1 && p1 <= p5 && p5 <= median, "{c}");
    let p = &r["collision"];
    assert!(p["ci95_lo"].as_f64().unwrap() <= p["estimate"].as_f64().unwrap());
    assert!(p["estimate"].as_f64().unwrap() <= p["ci95_hi"].as_f64().unwrap());
    assert!(r["margin_needed_m"].as_f64().unwrap() >= 0.0);
    assert!(v["wind"]["config"]["turbulence"]["wind_at_6m_m_s"].as_f64().unwrap() > 7.0);
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 9, "a header and 8 flights");
    assert!(lines[0].starts_with("flight,noise_seed,wind_seed,min_clearance_m"));
    assert!(
        !text.contains("min_above_terrain_m") && r.get("min_above_terrain_m").is_none(),
        "a flat map"
    );
}

#[test]
fn on_a_terrain_map_each_flight_reports_its_lowest_height_above_the_terrain() {
    let d = dir("terrain");
    let csv = d.join("flights.csv");
    let o = quadplan(&[
        "robust",
        "--map",
        "maps/sites/hillside.toml",
        "--flights",
        "6",
        "--json",
        "-",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let s = &v["robustness"]["min_above_terrain_m"];
    let (min, median, max) = (
        s["min"].as_f64().unwrap(),
        s["median"].as_f64().unwrap(),
        s["max"].as_f64().unwrap(),
    );
    // Each flight's lowest point is the sag at the pick-up on the slope: a
    // little under the ground, nowhere near a crash.
    assert!(min <= median && median <= max && min > -0.4 && max < 0.0, "{s}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let k = header
        .iter()
        .position(|h| *h == "min_above_terrain_m")
        .expect("a column");
    let column: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect();
    assert_eq!(column.len(), 6);
    assert!(column.iter().all(|&h| h >= min && h <= max));
    assert!(column.contains(&min) && column.contains(&max));
}

#[test]
fn fly_in_wind_reports_the_wind_it_met() {
    let o = quadplan(&["fly", "--map", "maps/map3.toml", "--wind", "moderate", "--json", "-"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let f = &v["flight"];
    assert!(f["wind_mean_m_s"].as_f64().unwrap() > 10.0);
    assert!(f["wind_max_m_s"].as_f64().unwrap() >= f["wind_mean_m_s"].as_f64().unwrap());
    let calm = quadplan(&["fly", "--map", "maps/map3.toml", "--json", "-"]);
    let c: serde_json::Value = serde_json::from_slice(&calm.stdout).unwrap();
    assert_eq!(c["flight"]["wind_max_m_s"], 0.0);
    assert_ne!(c["flight"]["mean_error_m"], f["mean_error_m"]);
}

#[test]
fn bad_wind_input_is_a_named_error() {
    let d = dir("bad");
    let nan = d.join("nan.toml");
    std::fs::write(&nan, "[wind]\nsteady_m_s = [nan, 0.0, 0.0]\n").unwrap();
    let negative = d.join("neg.toml");
    std::fs::write(&negative, "[wind.turbulence]\nwind_at_6m_m_s = -3.0\n").unwrap();
    let cases: [(&[&str], &str); 5] = [
        (&["robust", "--flights", "0"], "--flights 0"),
        (&["robust", "--wind", "gale", "--flights", "2"], "unknown wind preset"),
        (&["fly", "--wind", nan.to_str().unwrap()], "wind.steady_m_s"),
        (
            &["fly", "--wind", negative.to_str().unwrap()],
            "wind.turbulence.wind_at_6m_m_s",
        ),
        (&["robust", "--flights", "2000000"], "--flights"),
    ];
    for (args, needle) in cases {
        let o = quadplan(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} should fail");
        assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle:?}");
        assert!(!err.contains("panicked"), "{err}");
    }
}
