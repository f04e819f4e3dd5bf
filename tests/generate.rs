//! `quadplan maps generate`: the shipped suite regenerates byte for byte,
//! every generated map is valid with its measured difficulty, and a request
//! that cannot be met is a named error that leaves no folder.

use std::path::{Path, PathBuf};
use std::process::Command;

use quadplan::model::VehicleParams;
use quadplan::planning::Map;

fn quadplan(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("binary runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("quadplan-generate-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn suite_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("maps/suite")
}

#[test]
fn the_shipped_suite_regenerates_byte_for_byte() {
    let out = tmp("suite");
    let out_s = out.to_str().unwrap();
    for (difficulty, obstacles) in [("easy", "6"), ("medium", "8"), ("hard", "10")] {
        let o = quadplan(&[
            "maps",
            "generate",
            "--seed",
            "2026",
            "--count",
            "10",
            "--obstacles",
            obstacles,
            "--difficulty",
            difficulty,
            "--out",
            out_s,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let mut shipped: Vec<String> = std::fs::read_dir(suite_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    shipped.sort();
    assert_eq!(shipped.len(), 30);
    for name in &shipped {
        let a = std::fs::read(suite_dir().join(name)).unwrap();
        let b = std::fs::read(out.join(name)).unwrap_or_else(|_| panic!("{name} not regenerated"));
        assert!(a == b, "{name} differs from its regeneration");
    }
}

#[test]
fn suite_maps_are_valid_feasible_and_harder_by_measure() {
    let r_uav = VehicleParams::default().uav_radius_m();
    let mut medians = Vec::new();
    for difficulty in ["easy", "medium", "hard"] {
        let mut blocked = Vec::new();
        let mut detour = Vec::new();
        for i in 1..=10 {
            let path = suite_dir().join(format!("{difficulty}-{i:02}.toml"));
            let map = Map::load(&path, r_uav).unwrap();
            let g = map.generated.as_ref().expect("[generated]");
            let best = map.best_known.as_ref().expect("[best_known]");
            assert!(
                best.min_clearance_m >= 0.0,
                "{}: the best path is collision-free",
                path.display()
            );
            assert!(g.detour_ratio >= 1.0, "no path is shorter than the straight line");
            assert!((g.detour_ratio - best.length_m / g.straight_length_m).abs() < 1e-12);
            assert!((0.0..=1.0).contains(&g.blocked_fraction));
            blocked.push(g.blocked_fraction);
            detour.push(g.detour_ratio);
        }
        medians.push((quadplan::stats::median(&blocked), quadplan::stats::median(&detour)));
    }
    assert!(
        medians[0].0 < medians[1].0 && medians[1].0 < medians[2].0,
        "blocked share grows: {medians:?}"
    );
    assert!(
        medians[0].1 < medians[1].1 && medians[1].1 < medians[2].1,
        "detour grows: {medians:?}"
    );
}

#[test]
fn impossible_requests_are_named_errors_and_leave_no_folder() {
    for (args, needle) in [
        (
            vec!["--obstacles", "64", "--difficulty", "hard"],
            "cannot fit 64 hard obstacles",
        ),
        (vec!["--difficulty", "brutal"], "unknown difficulty"),
        (vec!["--count", "0"], "--count 0"),
        (vec!["--obstacles", "0"], "--obstacles 0"),
    ] {
        let out = tmp("bad");
        let mut all = vec!["maps", "generate", "--out", out.to_str().unwrap()];
        all.extend(args.iter().copied());
        let o = quadplan(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{all:?} should fail");
        assert!(err.contains(needle), "{all:?}: {err:?} lacks {needle:?}");
        assert!(!out.exists(), "{all:?} left {}", out.display());
    }
}

#[test]
fn terrain_sites_are_seeded_feasible_by_construction_and_measured() {
    let out = tmp("terrain");
    let args = [
        "maps",
        "generate",
        "--terrain",
        "--count",
        "3",
        "--obstacles",
        "6",
        "--difficulty",
        "hard",
        "--out",
    ];
    let run = quadplan(&[&args[..], &[out.to_str().unwrap()]].concat());
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let again = tmp("terrain-again");
    let run = quadplan(&[&args[..], &[again.to_str().unwrap()]].concat());
    assert!(run.status.success());
    let vehicle = VehicleParams::default();
    let r = vehicle.uav_radius_m();
    for i in 1..=3 {
        let name = format!("terrain-hard-{i:02}.toml");
        let text = std::fs::read_to_string(out.join(&name)).unwrap();
        assert_eq!(
            text,
            std::fs::read_to_string(again.join(&name)).unwrap(),
            "{name}: seeded"
        );
        let map = Map::load(&out.join(&name), r).unwrap();
        let t = map.ground.as_ref().expect("a terrain");
        assert_eq!(map.cylinders.len(), 6);
        assert!(map.obstacles.is_empty());
        let m = &map.mission;
        // The hold on the ground, the start and the release above it.
        assert!(
            (0.0..1e-3).contains(&t.height_above_m(m.hold_m)),
            "{name}: {}",
            t.height_above_m(m.hold_m)
        );
        assert!(t.height_above_m(m.start_m) > 7.9 && t.height_above_m(m.release_m) > 5.9);
        // Every mast stands on the ground and keeps the mission's points and the climb clear, horizontally.
        for c in &map.cylinders {
            assert!(c.bottom_m.is_none());
            for p in [m.start_m, m.hold_m, m.release_m, map.takeoff_m()] {
                assert!(
                    p.truncate().distance(c.center_xy_m) >= c.radius_m + r + 0.3 - 1e-9,
                    "{name}"
                );
            }
        }
        // Measured: the straight line is blocked somewhere, and the stored best path is collision-free.
        let g = map.generated.as_ref().unwrap();
        assert!(g.blocked_fraction > 0.0 && g.detour_ratio >= 1.0, "{g:?}");
        let best = map.best_known.as_ref().unwrap();
        let problem = quadplan::planning::PlanningProblem::new(map.clone(), &vehicle, 1.0, Default::default()).unwrap();
        let wps: [glam::DVec3; 9] = best.waypoints_m.clone().try_into().unwrap();
        let s = problem.summarize(&quadplan::planning::PlanningProblem::decision_vector(&wps));
        assert!(
            s.collision_free && (s.length_m - best.length_m).abs() < 1e-9,
            "{name}: {s:?}"
        );
    }
}
