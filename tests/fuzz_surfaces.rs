//! The project's own fuzzing of its input surfaces (proptest): moving-
//! obstacle maps, live-flight scenarios, WPL and `.plan` missions, each a
//! shipped file with one to three of its numbers replaced by hostile ones
//! (NaN, infinities, +-1e308, 1e-300, zero, negatives, large waits and
//! anything else an f64 holds). The invariant on every case: refused with
//! a named field or cause, or accepted and flown to the end within its
//! bound with finite figures, and never a panic.
//!
//! `cargo test --test fuzz_surfaces` runs a bounded number of cases (CI);
//! `QUADPLAN_FUZZ_CASES=2000 cargo test --release --test fuzz_surfaces` a
//! longer run (see CONTRIBUTING.md).

use std::process::Command;
use std::sync::OnceLock;

use glam::DVec3;
use proptest::prelude::*;
use quadplan::autopilot::{fly_items, qgc, wpl};
use quadplan::model::VehicleParams;
use quadplan::planning::Map;
use quadplan::sim::replan::live::LiveScenario;
use quadplan::sim::replan::{ReplanConfig, fly_replanning};
use quadplan::sim::{FlightConfig, FlightReport};

fn cases(default: u32) -> u32 {
    std::env::var("QUADPLAN_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// A hostile number, as the text of a TOML, JSON or WPL value.
fn nasty() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(1e308),
        Just(-1e308),
        Just(1e-300),
        Just(0.0),
        Just(-1.0),
        Just(3000.0),
        Just(1e12),
        any::<f64>(),
        -100.0..100.0f64,
    ]
}

fn toml_number(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{v:?}")
    }
}

/// Byte ranges of the numbers in `text`, outside comments and strings.
fn numbers_in(text: &str) -> Vec<std::ops::Range<usize>> {
    let b = text.as_bytes();
    let (mut out, mut i, mut in_str, mut in_comment) = (Vec::new(), 0, false, false);
    while i < b.len() {
        let c = b[i];
        if in_comment {
            in_comment = c != b'\n';
        } else if c == b'"' {
            in_str = !in_str;
        } else if !in_str && c == b'#' {
            in_comment = true;
        } else if !in_str
            && (c.is_ascii_digit() || (c == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit)))
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_' || b[i - 1] == b'.'))
        {
            let start = i;
            while i < b.len() && (b[i].is_ascii_digit() || b"-+.eE".contains(&b[i])) {
                i += 1;
            }
            out.push(start..i);
            continue;
        }
        i += 1;
    }
    out
}

/// `text` with the numbers at `picks` (indices into its numbers, wrapped)
/// replaced by `values`, written by `fmt`.
fn mutate(text: &str, picks: &[(prop::sample::Index, f64)], fmt: fn(f64) -> String) -> String {
    let spans = numbers_in(text);
    let mut chosen: Vec<(std::ops::Range<usize>, String)> = picks
        .iter()
        .map(|(i, v)| (spans[i.index(spans.len())].clone(), fmt(*v)))
        .collect();
    chosen.sort_by_key(|(r, _)| std::cmp::Reverse(r.start));
    chosen.dedup_by_key(|(r, _)| r.start);
    let mut out = text.to_string();
    for (r, v) in chosen {
        out.replace_range(r, &v);
    }
    out
}

fn picks() -> impl Strategy<Value = Vec<(prop::sample::Index, f64)>> {
    prop::collection::vec((any::<prop::sample::Index>(), nasty()), 1..=3)
}

fn read(path: &str) -> String {
    std::fs::read_to_string(format!("{}/{path}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// A refusal: it names a field or says what is wrong, and is not empty.
fn assert_named(e: &quadplan::Error) {
    let msg = e.to_string();
    assert!(msg.len() > 10, "an unhelpful error: {msg:?}");
}

/// Figures of an accepted flight: finite where the JSON would print them.
fn assert_finite(r: &FlightReport) {
    for (name, v) in [
        ("mission_time_s", r.mission_time_s),
        ("energy_j", r.energy_j),
        ("total_path_m", r.total_path_m),
        ("max_error_m", r.max_error_m),
        ("min_altitude_m", r.min_altitude_m),
    ] {
        assert!(v.is_finite(), "{name} = {v}");
    }
    assert!(!r.min_clearance_m.is_nan(), "min_clearance_m is NaN");
}

/// A circling and a keyframed obstacle beside the shipped crossing one.
const MORE_MOVING: &str = "
[[moving_obstacles]]
center_m = [7.0, 5.0, 4.5]
radius_m = 0.3
appear_s = 5.0
vanish_s = 50.0
motion = { kind = \"circle\", center_m = [7.0, 5.0, 4.5], radius_m = 0.8, period_s = 4.0, phase_rad = 0.5 }

[[moving_obstacles]]
center_m = [0.0, 0.0, 0.0]
radius_m = 0.4
motion = { kind = \"keyframes\", keyframes = [{ t_s = 10.0, center_m = [2.0, 9.0, 8.0] }, { t_s = 30.0, center_m = [9.0, 2.0, 6.0] }] }
";

const HYBRID: [[f64; 3]; 9] = [
    [0.0, 0.0, 15.0],
    [2.94, 1.85, 11.37],
    [5.6, 3.82, 7.69],
    [7.82, 5.26, 4.3],
    [10.0, 7.0, 0.0],
    [8.74, 7.85, 3.39],
    [8.25, 9.41, 7.05],
    [8.0, 10.68, 10.31],
    [7.5, 12.5, 15.0],
];

/// What `quadplan export` writes for map 1 in `format`.
fn exported(format: &str) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args([
            "export",
            "--map",
            "maps/map1.toml",
            "--origin=47,8,400",
            "--format",
            format,
            "--out",
            "-",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("binary runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn fly_mission_text(mission: quadplan::Result<quadplan::autopilot::GeoMission>) {
    let vehicle = VehicleParams::default();
    let map = Map::builtin(1, vehicle.uav_radius_m()).unwrap();
    let flown = mission.and_then(|m| {
        let origin = m.origin_from_home(map.takeoff_m())?;
        let items = m.to_local(&origin)?;
        fly_items(&vehicle, &map, &items, m.cruise_speed_m_s, &FlightConfig::default())
    });
    match flown {
        Err(e) => assert_named(&e),
        Ok((report, _)) => assert_finite(&report),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(24), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn moving_obstacle_maps(p in picks()) {
        // The moving obstacle's table and what follows it; the static map is the usual one.
        let base = read("maps/moving/crossing.toml");
        let at = base.find("[[moving_obstacles]]").unwrap();
        let moving = format!("{}{MORE_MOVING}", &base[at..]);
        let text = format!("{}{}", &base[..at], mutate(&moving, &p, toml_number));
        let vehicle = VehicleParams::default();
        match Map::from_toml(&text, vehicle.uav_radius_m()) {
            Err(e) => assert_named(&e),
            Ok(map) => {
                let wps: Vec<DVec3> = HYBRID.iter().map(|w| DVec3::from_array(*w)).collect();
                let cfg = ReplanConfig { budget: 200, ..ReplanConfig::default() };
                match quadplan::experiment::default_problem(map, &vehicle)
                    .and_then(|problem| fly_replanning(&vehicle, &problem, &wps, &FlightConfig::default(), &cfg, &|| 0.0))
                {
                    Err(e) => assert_named(&e),
                    Ok(f) => {
                        assert_finite(&f.report);
                        prop_assert!(!f.moving_clearance_m.is_nan());
                    }
                }
            }
        }
    }

    #[test]
    fn live_flight_scenarios(p in picks()) {
        let text = mutate(&read("maps/live/map1-drag.toml"), &p, toml_number);
        match LiveScenario::parse(&text) {
            Err(e) => assert_named(&e),
            Ok(mut s) => {
                s.replan.budget = 200;
                match s.replay(&|| 0.0) {
                    Err(e) => assert_named(&e),
                    Ok(f) => assert_finite(&f.report),
                }
            }
        }
    }

    #[test]
    fn wpl_missions(p in picks()) {
        static BASE: OnceLock<String> = OnceLock::new();
        let base = BASE.get_or_init(|| exported("wpl"));
        let text = mutate(base, &p, |v| format!("{v}"));
        fly_mission_text(wpl::from_wpl(&text, 1.0));
    }

    #[test]
    fn qgc_plan_missions(p in picks()) {
        static BASE: OnceLock<String> = OnceLock::new();
        let base = BASE.get_or_init(|| exported("qgc-plan"));
        // JSON has no NaN or infinity: those become null, which a field may refuse.
        let text = mutate(base, &p, |v| if v.is_finite() { format!("{v:?}") } else { "null".into() });
        fly_mission_text(qgc::from_plan(&text));
    }
}
