//! `quadplan export` and `fly --mission / --ulog / --csv` end to end.

use std::path::PathBuf;
use std::process::Command;

fn quadplan(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("binary runs")
}

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("quadplan-export-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ok(out: std::process::Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{err}");
    err
}

fn fails_with(args: &[&str], needle: &str) {
    let out = quadplan(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} should fail");
    assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle:?}");
    assert!(!err.contains("panicked"), "{err}");
}

const ORIGIN: &str = "--origin=47.397742,8.545594,488";

#[test]
fn every_format_is_written_for_the_papers_maps() {
    let d = dir();
    for n in 1..=3 {
        let map = format!("maps/map{n}.toml");
        for (format, ext) in [("qgc-plan", "plan"), ("wpl", "waypoints"), ("csv", "csv")] {
            let out = d.join(format!("m{n}.{ext}"));
            let report = d.join(format!("m{n}-{ext}.json"));
            let o = out.to_str().unwrap();
            let r = report.to_str().unwrap();
            ok(quadplan(&[
                "export", "--map", &map, "--format", format, ORIGIN, "--out", o, "--json", r,
            ]));
            let text = std::fs::read_to_string(&out).unwrap();
            match format {
                "qgc-plan" => {
                    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
                    assert_eq!(v["fileType"], "Plan");
                    let home = &v["mission"]["plannedHomePosition"];
                    assert!((home[0].as_f64().unwrap() - 47.397742).abs() < 1e-3, "{home}");
                    let figures: serde_json::Value =
                        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
                    assert!(figures["path_clearance_m"].as_f64().unwrap() >= 0.2, "{figures}");
                }
                "wpl" => {
                    assert!(text.starts_with("QGC WPL 110\n0\t1\t0\t16\t"), "{}", &text[..40]);
                    assert!(text.lines().skip(1).all(|l| l.split('\t').count() == 12));
                }
                _ => {
                    let header = text.lines().next().unwrap();
                    assert_eq!(
                        header,
                        "t_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,yaw_rad,lat_deg,lon_deg,alt_m"
                    );
                    assert!(text.lines().count() > 2000, "50 Hz over a minute");
                }
            }
        }
    }
}

#[test]
fn an_exported_mission_flies_back_beside_its_spline() {
    let d = dir();
    let plan = d.join("fly-back.plan");
    let p = plan.to_str().unwrap();
    ok(quadplan(&[
        "export",
        "--map",
        "maps/map3.toml",
        "--format",
        "qgc-plan",
        ORIGIN,
        "--out",
        p,
    ]));
    let ulg = d.join("fly-back.ulg");
    let csv = d.join("fly-back.csv");
    let out = quadplan(&[
        "fly",
        "--map",
        "maps/map3.toml",
        "--mission",
        p,
        "--algo",
        "--ulog",
        ulg.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--json",
        "-",
    ]);
    ok(out.clone());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let f = &v["flight"];
    assert_eq!(f["collided"], false, "{f}");
    assert!(f["min_clearance_m"].as_f64().unwrap() > 0.0);
    assert!(v["spline_flight"]["energy_j"].as_f64().unwrap() > 0.0);
    assert!(
        v["mission"]["path_clearance_m"].as_f64().unwrap() >= 0.2 - 1e-6,
        "{}",
        v["mission"]
    );
    assert!(std::fs::read(&ulg).unwrap().starts_with(b"ULog"));
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert!(rows > 5000, "{rows}");
    // Read without --origin, the mission's home places it on the map.
    ok(quadplan(&["fly", "--map", "maps/map3.toml", "--mission", p]));
}

#[test]
fn bad_export_input_is_refused_by_name() {
    let out = dir().join("x.plan");
    let o = out.to_str().unwrap();
    fails_with(&["export", "--format", "wpl", "--out", o], "[geo]");
    fails_with(
        &["export", "--format", "wpl", "--origin=91,0,0", "--out", o],
        "origin.lat_deg",
    );
    fails_with(
        &["export", "--format", "wpl", "--origin=0,nan,0", "--out", o],
        "origin.lon_deg",
    );
    fails_with(
        &["export", "--format", "wpl", "--origin=1,2", "--out", o],
        "LAT,LON,ALT",
    );
    fails_with(
        &["export", "--format", "wpl", ORIGIN, "--end", "jump", "--out", o],
        "hover, land or rtl",
    );
    fails_with(
        &[
            "export",
            "--map",
            "maps/map3.toml",
            "--format",
            "wpl",
            ORIGIN,
            "--end",
            "land",
            "--out",
            o,
        ],
        "--end hover",
    );
    fails_with(
        &[
            "export",
            "--format",
            "qgc-plan",
            ORIGIN,
            "--margin-m",
            "0.6",
            "--out",
            o,
        ],
        "margin of 0.600 m",
    );
    assert!(!out.exists(), "nothing written when refused");
    let bad = dir().join("bad.plan");
    std::fs::write(&bad, r#"{"fileType": "Plan", "mission": {"items": []}}"#).unwrap();
    fails_with(
        &["fly", "--mission", bad.to_str().unwrap()],
        "mission.plannedHomePosition",
    );
    let map = dir().join("geo.toml");
    let text =
        std::fs::read_to_string("maps/map1.toml").unwrap() + "\n[geo]\nlat_deg = 120.0\nlon_deg = 8.0\nalt_m = 400.0\n";
    std::fs::write(&map, text).unwrap();
    fails_with(
        &["export", "--map", map.to_str().unwrap(), "--format", "csv", "--out", o],
        "geo.lat_deg",
    );
}

#[test]
fn a_map_with_an_origin_needs_no_origin_argument() {
    let d = dir();
    let map = d.join("placed.toml");
    let text =
        std::fs::read_to_string("maps/map2.toml").unwrap() + "\n[geo]\nlat_deg = 52.5\nlon_deg = 13.4\nalt_m = 34.0\n";
    std::fs::write(&map, text).unwrap();
    let out = d.join("placed.waypoints");
    ok(quadplan(&[
        "export",
        "--map",
        map.to_str().unwrap(),
        "--format",
        "wpl",
        "--out",
        out.to_str().unwrap(),
    ]));
    let home: Vec<f64> = std::fs::read_to_string(&out)
        .unwrap()
        .lines()
        .nth(1)
        .unwrap()
        .split('\t')
        .map(|f| f.parse().unwrap())
        .collect();
    assert!(
        (home[8] - 52.5).abs() < 1e-9 && (home[9] - 13.4).abs() < 1e-9 && (home[10] - 34.0).abs() < 1e-6,
        "{home:?}"
    );
}

/// The rows of a waypoint file after the header, as numbers.
fn wpl_rows(path: &std::path::Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split('\t').map(|f| f.parse().unwrap()).collect())
        .collect()
}

#[test]
fn amsl_altitudes_are_the_relative_ones_plus_the_homes_and_fly_the_same_path() {
    let d = dir();
    let map = "maps/sites/hillside.toml";
    let mut files = Vec::new();
    for (alt, ext) in [("relative", "waypoints"), ("amsl", "waypoints"), ("amsl", "plan")] {
        let out = d.join(format!("hillside-{alt}.{ext}"));
        let format = if ext == "plan" { "qgc-plan" } else { "wpl" };
        ok(quadplan(&[
            "export",
            "--map",
            map,
            "--format",
            format,
            ORIGIN,
            "--altitude",
            alt,
            "--out",
            out.to_str().unwrap(),
        ]));
        files.push(out);
    }
    let (relative, amsl) = (wpl_rows(&files[0]), wpl_rows(&files[1]));
    let home_alt = relative[0][10];
    assert_eq!(home_alt, amsl[0][10]);
    // The home is the take-off, on the terrain 3.003 m above the origin's 488 m.
    assert!((home_alt - 491.003).abs() < 1e-6, "{home_alt}");
    assert_eq!(relative.len(), amsl.len());
    let mut positioned = 0;
    for (r, a) in relative.iter().zip(&amsl).skip(1) {
        // Columns: index, current, frame, command, p1-p4, lat, lon, alt, autocontinue.
        match r[2] as u8 {
            3 => {
                positioned += 1;
                assert_eq!(a[2], 0.0, "MAV_FRAME_GLOBAL in the AMSL file: {a:?}");
                assert!((a[10] - (r[10] + home_alt)).abs() < 1e-9, "{r:?} vs {a:?}");
                assert_eq!((a[8], a[9]), (r[8], r[9]));
            }
            _ => assert_eq!(r, a),
        }
    }
    assert!(positioned >= 9, "{positioned}");
    let plan: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&files[2]).unwrap()).unwrap();
    assert_eq!(plan["mission"]["globalPlanAltitudeMode"], 2);
    let items = plan["mission"]["items"].as_array().unwrap();
    assert!(
        items
            .iter()
            .filter(|it| it["frame"] == 0)
            .all(|it| it["AltitudeMode"] == 2)
    );
    // Both files fly back the same straight lines.
    let flown: Vec<f64> = files[..2]
        .iter()
        .map(|f| {
            let out = quadplan(&[
                "fly",
                "--map",
                map,
                "--mission",
                f.to_str().unwrap(),
                "--algo",
                "--json",
                "-",
            ]);
            let v: serde_json::Value = serde_json::from_slice(&ok_out(out)).unwrap();
            assert_eq!(v["flight"]["collided"], false);
            v["flight"]["total_path_m"].as_f64().unwrap()
        })
        .collect();
    assert!((flown[0] - flown[1]).abs() < 1e-6, "{flown:?}");
    fails_with(
        &[
            "export",
            "--map",
            map,
            "--format",
            "csv",
            "--altitude",
            "amsl",
            "--out",
            "-",
        ],
        "--altitude amsl applies to qgc-plan and wpl",
    );
}

fn ok_out(out: std::process::Output) -> Vec<u8> {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    out.stdout
}
