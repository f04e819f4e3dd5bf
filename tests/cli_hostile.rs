//! Hostile input on the newer surfaces, end to end through the binary:
//! every case below once panicked, hung or was accepted against the docs.
//! Each must now be refused by field (exit 1, the field named, no panic),
//! or be handled with a non-zero exit where it cannot write.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn run(args: &[&str], stdout: Stdio) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(stdout)
        .stderr(Stdio::piped())
        .output()
        .expect("binary runs")
}

fn quadplan(args: &[&str]) -> Output {
    run(args, Stdio::piped())
}

fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quadplan-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// Refused with exit 1, an error naming `field`, and no panic.
fn assert_refused(out: &Output, field: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains(field), "expected {field:?} named in: {err}");
}

fn scenario(edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/maps/live/map1-drag.toml")).unwrap();
    let edited = edit(text.clone());
    assert_ne!(edited, text, "the edit must change the scenario");
    temp_file(&format!("scenario-{:x}.toml", fxhash(&edited)), &edited)
}

fn fxhash(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    })
}

fn fly_scenario(path: &Path) -> Output {
    quadplan(&["fly", "--replan", "--scenario", path.to_str().unwrap()])
}

#[test]
fn a_scenario_with_nan_in_its_wind_is_refused_by_field() {
    for (from, to, field) in [
        (
            "steady_m_s = [0.0, 0.0, 0.0]",
            "steady_m_s = [nan, 0.0, 0.0]",
            "flight.wind.steady_m_s",
        ),
        (
            "gusts = []",
            "gusts = []\nturbulence = { wind_at_6m_m_s = nan }",
            "flight.wind.turbulence.wind_at_6m_m_s",
        ),
        (
            "gusts = []",
            "gusts = [{ peak_m_s = [nan, 0.0, 0.0], start_s = 1.0, duration_s = 2.0 }]",
            "flight.wind.gusts[0].peak_m_s",
        ),
        (
            "gusts = []",
            "gusts = [{ peak_m_s = [1.0, 0.0, 0.0], start_s = -5.0, duration_s = 2.0 }]",
            "flight.wind.gusts[0].start_s",
        ),
    ] {
        assert_refused(&fly_scenario(&scenario(|t| t.replacen(from, to, 1))), field);
    }
}

#[test]
fn a_scenario_with_an_oracle_or_a_crawling_cruise_is_refused_by_field() {
    let oracle = scenario(|t| t.replace("prediction = \"turn_rate\"", "prediction = \"oracle\""));
    assert_refused(&fly_scenario(&oracle), "replan.prediction");
    let crawl = scenario(|t| t.replace("cruise_speed_m_s = 1.0", "cruise_speed_m_s = 1e-300"));
    assert_refused(&fly_scenario(&crawl), "flight.cruise_speed_m_s");
}

/// map 1's mission as a WPL file, edited line by line.
fn wpl(edit: impl Fn(Vec<String>) -> Vec<String>) -> PathBuf {
    let out = quadplan(&[
        "export",
        "--map",
        "maps/map1.toml",
        "--origin=47,8,400",
        "--format",
        "wpl",
        "--out",
        "-",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<String> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    let text = edit(lines).join("\n");
    temp_file(&format!("mission-{:x}.waypoints", fxhash(&text)), &text)
}

fn fly_mission(path: &Path) -> Output {
    quadplan(&["fly", "--map", "maps/map1.toml", "--mission", path.to_str().unwrap()])
}

/// The WPL line with `command`, its fields edited by `f`.
fn edit_command(lines: Vec<String>, command: &str, f: impl Fn(&mut Vec<String>)) -> Vec<String> {
    let mut done = false;
    lines
        .into_iter()
        .map(|l| {
            let mut fields: Vec<String> = l.split('\t').map(String::from).collect();
            if !done && fields.len() == 12 && fields[3] == command && fields[0] != "0" {
                f(&mut fields);
                done = true;
            }
            fields.join("\t")
        })
        .collect()
}

#[test]
fn a_mission_with_an_absurd_altitude_or_wait_is_refused_by_field() {
    for alt in ["1e12", "1e300"] {
        let m = wpl(|l| edit_command(l, "16", |f| f[10] = alt.into()));
        assert_refused(&fly_mission(&m), ".altitude");
    }
    let m = wpl(|l| edit_command(l, "19", |f| f[4] = "3000".into()));
    assert_refused(&fly_mission(&m), ".param1");
    // The documented limits themselves: a 600 s wait, 9000 m above sea level (the origin is at 400 m).
    let m = wpl(|l| edit_command(l, "19", |f| f[4] = "600".into()));
    assert!(fly_mission(&m).status.success(), "a 600 s loiter is within the limit");
    let m = wpl(|l| edit_command(l, "19", |f| f[4] = "600.5".into()));
    assert_refused(&fly_mission(&m), ".param1");
    let m = wpl(|l| edit_command(l, "16", |f| f[10] = "8600.5".into()));
    assert_refused(&fly_mission(&m), ".altitude");
    // The same mission unedited flies.
    let ok = wpl(|l| l);
    assert!(fly_mission(&ok).status.success());
}

#[test]
fn a_full_stdout_is_a_cannot_write_error() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        panic!("/dev/full is needed for this test");
    };
    for args in [
        &["plan", "--map", "maps/map1.toml", "--json", "-"][..],
        &["fly"][..],
        &[
            "export",
            "--map",
            "maps/map1.toml",
            "--origin=47,8,400",
            "--format",
            "wpl",
            "--out",
            "-",
        ][..],
        &["robust", "--map", "maps/map1.toml", "--flights", "2"][..],
        &["--help"][..],
    ] {
        let out = run(args, Stdio::from(full.try_clone().unwrap()));
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(err.contains("cannot write to stdout"), "{args:?}: {err}");
    }
}

#[test]
fn a_map_with_keyframes_at_the_end_of_time_is_refused_by_field() {
    let map = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/maps/map1.toml")).unwrap()
        + "\n[[moving_obstacles]]\ncenter_m = [0.0, 0.0, 0.0]\nradius_m = 0.5\n\
           [moving_obstacles.motion]\nkind = \"keyframes\"\n\
           keyframes = [{ t_s = -1e308, center_m = [-1e5, 4.0, 8.0] }, { t_s = 1e308, center_m = [1e5, 4.0, 8.0] }]\n";
    let path = temp_file("keyframes.toml", &map);
    assert_refused(
        &quadplan(&["fly", "--map", path.to_str().unwrap()]),
        "moving_obstacles[0].motion.keyframes[0].t_s",
    );
}

#[test]
fn a_waypoint_file_with_a_byte_order_mark_reads() {
    let wps = "\u{feff}[[0,0,15],[2.94,1.85,11.37],[5.60,3.82,7.69],[7.82,5.26,4.30],[10,7,0],\
               [8.74,7.85,3.39],[8.25,9.41,7.05],[8,10.68,10.31],[7.5,12.5,15]]";
    let path = temp_file("bom.json", wps);
    let out = quadplan(&["fly", "--map", "maps/map1.toml", "--waypoints", path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn a_fast_tight_circle_near_the_path_is_measured_and_the_flight_ends() {
    // 31 m/s on a 1 cm circle: some 70 turns between two telemetry samples.
    let map = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/maps/map1.toml")).unwrap()
        + "\n[[moving_obstacles]]\ncenter_m = [7.0, 5.0, 4.5]\nradius_m = 0.05\n\
           [moving_obstacles.motion]\nkind = \"circle\"\ncenter_m = [7.0, 5.0, 4.5]\nradius_m = 0.01\n\
           period_s = 0.002\nphase_rad = 0.0\n";
    let path = temp_file("fast-circle.toml", &map);
    for replan in [false, true] {
        let mut args = vec!["fly", "--map", path.to_str().unwrap(), "--json", "-"];
        if replan {
            args.push("--replan");
        }
        let out = quadplan(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{err}");
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON, even for a stopped flight");
        let c = v["replan"]["moving_clearance_m"]
            .as_f64()
            .expect("a finite moving clearance");
        assert!(c.is_finite() && c > -1.0, "{c}");
    }
}
