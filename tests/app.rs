//! The interactive app under egui_kittest on the software adapter (lavapipe):
//! it starts on map 1, Plan with the hybrid ends in a collision-free path
//! shown in the table, dragging an obstacle onto the path replans around it,
//! and the whole window matches a snapshot.
#![cfg(feature = "app")]

use std::time::{Duration, Instant};

use eframe::egui;
use egui::{Event, Modifiers, PointerButton, Pos2, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use glam::DVec3;

use quadplan::app::edit::Selection;
use quadplan::app::{PanelCacheCounts, QuadplanApp};
use quadplan::optim::Algorithm;
use quadplan::world::min_clearance_m;

fn harness() -> Harness<'static, QuadplanApp> {
    Harness::builder()
        .with_size(Vec2::new(1280.0, 800.0))
        .wgpu()
        .build_eframe(|cc| {
            let mut app = QuadplanApp::new(cc);
            // A shorter run than the default, at full speed: the test is about the app, not the optimiser.
            app.session.settings.iterations = 150;
            app.session.settings.pace_ms = 0;
            app
        })
}

/// Steps frames until nothing runs (planning and flight done), or fails after `limit`.
fn run_until_idle(h: &mut Harness<'_, QuadplanApp>, limit: Duration) {
    let t0 = Instant::now();
    loop {
        h.step();
        if h.state().is_idle() {
            h.step();
            return;
        }
        assert!(
            t0.elapsed() < limit,
            "app still busy after {limit:?}: {}",
            h.state().session.status
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// The app after Plan on map 1 with the test's settings, once the plan and its flight are done.
fn planned_and_flown() -> Harness<'static, QuadplanApp> {
    let mut h = harness();
    h.run_steps(2);
    press_plan(&mut h);
    run_until_idle(&mut h, Duration::from_secs(240));
    h
}

fn press_plan(h: &mut Harness<'_, QuadplanApp>) {
    h.get_by_label("Plan").click();
    h.step();
    assert!(h.state().session.is_planning() || !h.state().session.results.is_empty());
}

/// Pixels of `img` within `tol` of `rgb` inside `rect` (points, scaled by ppp).
fn count_near(img: &image::RgbaImage, rect: egui::Rect, ppp: f32, rgb: [u8; 3], tol: i32) -> usize {
    let (x0, y0) = ((rect.min.x * ppp) as u32, (rect.min.y * ppp) as u32);
    let (x1, y1) = (
        ((rect.max.x * ppp) as u32).min(img.width()),
        ((rect.max.y * ppp) as u32).min(img.height()),
    );
    let mut n = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            let p = img.get_pixel(x, y).0;
            if (0..3).all(|c| (p[c] as i32 - rgb[c] as i32).abs() <= tol) {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn starts_on_map1_with_the_scene_and_the_panel() {
    let mut h = harness();
    h.run_steps(3);
    let app = h.state();
    assert_eq!(app.session.map.name, "Map 1");
    assert_eq!(app.session.map.obstacles.len(), 7);
    for label in ["Plan", "Map 1", "Map 2", "Map 3", "Open", "Save", "Fly", "Reset view"] {
        assert!(
            h.query_all_by_label(label).next().is_some(),
            "no {label:?} in the panel"
        );
    }
    let rect = h.state().view_rect.expect("the 3D view was laid out");
    assert!(rect.width() > 600.0 && rect.height() > 300.0, "view {rect:?}");
    let img = h.render().expect("render");
    // The renderer's background and the obstacles' translucent red both show in the view.
    let background = count_near(&img, rect, 1.0, [242, 244, 247], 6);
    assert!(background > 10_000, "background pixels {background}");
    let reddish = img
        .enumerate_pixels()
        .filter(|(x, y, p)| {
            rect.contains(Pos2::new(*x as f32, *y as f32)) && p.0[0] > 150 && p.0[1] < 140 && p.0[2] < 140
        })
        .count();
    assert!(reddish > 2_000, "obstacle pixels {reddish}");
}

#[test]
fn plan_with_the_recommended_planner_ends_collision_free_in_the_table() {
    let mut h = planned_and_flown();
    let r = h.state().session.results[&Algorithm::RECOMMENDED].clone();
    let s = r.summary.as_ref().expect("a plan");
    assert!(s.collision_free, "clearance {}", s.min_clearance_m);
    assert!(r.flight.is_some(), "the flight was simulated");
    h.get_by_label("Metrics").click();
    h.run_steps(2);
    h.get_by_label("CMA-ES (recommended)");
    h.get_by_label("yes");
    assert!(h.query_by_label("NO").is_none());
    // No paper figure in brackets: the recommended planner is not in the paper.
    let length = format!("{:.2}", s.length_m);
    assert!(
        h.query_by_label(&length).is_some(),
        "the planned length {length} is in the table"
    );
    // The gap to the map's stored best-known path.
    let known = h
        .state()
        .session
        .map
        .best_known
        .as_ref()
        .expect("map 1 has one")
        .length_m;
    let gap = format!("{:+.2} %", (s.length_m / known - 1.0) * 100.0);
    assert!(h.query_by_label(&gap).is_some(), "the gap {gap} is in the table");
}

/// A camera looking at the midpoint of `a` and `b` from a direction
/// perpendicular to a -> b, so both are at the same depth.
fn camera_seeing_both(a: DVec3, b: DVec3) -> quadplan::scene::OrbitCamera {
    let u = b - a;
    let pitch = 0.35f64;
    let (r, phi) = (u.x.hypot(u.y), u.y.atan2(u.x));
    let c = (-pitch.tan() * u.z / r.max(1e-9)).clamp(-1.0, 1.0);
    let yaw = phi + c.acos();
    quadplan::scene::OrbitCamera {
        target_m: (0.5 * (a + b)).as_vec3(),
        yaw_rad: yaw as f32,
        pitch_rad: pitch as f32,
        distance_m: (3.0 * u.length() + 12.0) as f32,
        fov_y_rad: 40f32.to_radians(),
    }
}

/// A primary-button drag from `from` to `to` in 20 moves.
fn drag_pointer(h: &mut Harness<'_, QuadplanApp>, from: Pos2, to: Pos2) {
    h.event(Event::PointerMoved(from));
    h.step();
    h.event(Event::PointerButton {
        pos: from,
        button: PointerButton::Primary,
        pressed: true,
        modifiers: Modifiers::NONE,
    });
    h.step();
    for i in 1..=20 {
        let p = from + (to - from) * (i as f32 / 20.0);
        h.event(Event::PointerMoved(p));
        h.step();
    }
    h.event(Event::PointerButton {
        pos: to,
        button: PointerButton::Primary,
        pressed: false,
        modifiers: Modifiers::NONE,
    });
    h.step();
}

/// An obstacle of `map` that the pick ray at its own centre hits first,
/// seen with `target` by the camera returned.
fn obstacle_seen_with(
    map: &quadplan::planning::Map,
    target: DVec3,
    w: u32,
    hgt: u32,
) -> (usize, quadplan::scene::OrbitCamera) {
    (0..map.obstacles.len())
        .find_map(|k| {
            let cam = camera_seeing_both(map.obstacles[k].center_m, target);
            let (x, y) = cam.project_px(map.obstacles[k].center_m.as_vec3(), w, hgt)?;
            (cam.pick_obstacle(map, x, y, w, hgt) == Some(k)).then_some((k, cam))
        })
        .expect("an obstacle visible at its centre")
}

#[test]
fn dragging_an_obstacle_onto_the_path_replans_around_it() {
    let mut h = planned_and_flown();
    let old_plan = h.state().session.results[&Algorithm::RECOMMENDED]
        .summary
        .clone()
        .expect("first plan");
    let map = h.state().session.map.clone();
    let uav = h.state().session.vehicle.uav_radius_m();
    // A path point far from the mission points and from the other obstacles.
    let m = &map.mission;
    let target = old_plan
        .reference_m
        .iter()
        .copied()
        .max_by(|a, b| {
            let score = |p: &DVec3| {
                [m.start_m, m.hold_m, m.release_m]
                    .iter()
                    .map(|q| p.distance(*q))
                    .fold(f64::INFINITY, f64::min)
            };
            score(a).total_cmp(&score(b))
        })
        .unwrap();
    let rect = h.state().view_rect.unwrap();
    let ppp = 1.0;
    let (w, hgt) = ((rect.width() * ppp) as u32, (rect.height() * ppp) as u32);
    let (k, camera) = obstacle_seen_with(&map, target, w, hgt);
    h.state_mut().camera = camera;
    h.run_steps(2);
    let to_screen = |p: DVec3| {
        let (x, y) = camera.project_px(p.as_vec3(), w, hgt).unwrap();
        rect.min + egui::vec2(x / ppp, y / ppp)
    };
    drag_pointer(&mut h, to_screen(map.obstacles[k].center_m), to_screen(target));
    assert_eq!(h.state().selection, Some(Selection::Obstacle(k)));
    let moved = h.state().session.map.obstacles[k];
    assert!(
        moved.center_m.distance(target) < 0.5,
        "obstacle {} dragged to {:?}, aimed at {target:?}",
        k + 1,
        moved.center_m
    );
    // The old plan now runs through the moved obstacle...
    assert!(min_clearance_m(&old_plan.reference_m, &[moved], uav) < 0.0);
    assert!(h.state().session.is_planning(), "a replan started on release");
    run_until_idle(&mut h, Duration::from_secs(240));
    // ...and the new one goes around it, and around every other obstacle.
    let new_plan = h.state().session.results[&Algorithm::RECOMMENDED]
        .summary
        .clone()
        .expect("replanned");
    let edited = &h.state().session.map;
    assert!(new_plan.collision_free, "clearance {}", new_plan.min_clearance_m);
    assert!(min_clearance_m(&new_plan.reference_m, &edited.obstacles, uav) >= 0.0);
    assert!(h.state().session.history.can_undo());
    assert!(
        edited.best_known.is_none(),
        "an edited map has no stored best-known path"
    );
}

#[test]
fn an_edit_that_swallows_the_hold_point_stops_planning_and_keeps_the_map() {
    let mut h = harness();
    h.run_steps(2);
    let before = h.state().session.map.clone();
    {
        let app = h.state_mut();
        let hold = app.session.map.mission.hold_m;
        let edited_from = app.session.map.clone();
        app.session.map.obstacles[0].center_m = hold + DVec3::new(0.0, 0.0, 0.5);
        app.session.commit_edit(edited_from);
    }
    h.run_steps(2);
    let app = h.state();
    let problem = app.session.map_problem.as_deref().expect("the edit is flagged");
    assert!(problem.contains("hold"), "{problem}");
    assert!(!app.session.is_planning());
    assert_eq!(app.session.map.obstacles.len(), before.obstacles.len());
    // Plan is refused while the map is invalid; Undo brings the map back.
    h.state_mut().session.undo();
    h.run_steps(2);
    assert!(h.state().session.map_problem.is_none());
    assert_eq!(h.state().session.map, before);
}

#[test]
fn the_view_renders_at_physical_resolution_on_hidpi() {
    let mut h = Harness::builder()
        .with_size(Vec2::new(900.0, 600.0))
        .with_pixels_per_point(2.0)
        .wgpu()
        .build_eframe(|cc| QuadplanApp::new(cc));
    h.run_steps(3);
    let rect = h.state().view_rect.expect("laid out");
    let [w, hgt] = h.state().view_texture_size().expect("drawn");
    assert_eq!(
        (w, hgt),
        (
            (rect.width() * 2.0).round() as u32,
            (rect.height() * 2.0).round() as u32
        )
    );
    let img = h.render().expect("render");
    assert_eq!(img.width(), 1800);
    let background = count_near(&img, rect, 2.0, [242, 244, 247], 6);
    assert!(background > 40_000, "background pixels {background}");
}

#[test]
fn selecting_an_obstacle_keeps_a_radius_outside_the_slider_range() {
    let mut h = harness();
    h.run_steps(2);
    h.state_mut().session.map.obstacles[0].radius_m = 0.05;
    h.state_mut().selection = Some(Selection::Obstacle(0));
    h.run_steps(3);
    assert_eq!(h.state().session.map.obstacles[0].radius_m, 0.05);
    assert!(
        !h.state().session.history.can_undo(),
        "showing the panel is not an edit"
    );
}

#[test]
fn whole_window_snapshot() {
    // egui_kittest writes a missing snapshot and fails; UPDATE_SNAPSHOTS
    // rewrites them. Under CI=true the committed snapshot is the only truth.
    let ci = std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "false");
    assert!(
        !(ci && std::env::var_os("UPDATE_SNAPSHOTS").is_some()),
        "UPDATE_SNAPSHOTS is refused under CI=true: update snapshots locally and commit them"
    );
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots/app_map1_window.png");
    assert!(path.exists() || !ci, "{} is missing: commit it", path.display());
    let mut h = harness();
    h.run_steps(3);
    // Default per-pixel threshold; lavapipe's rasteriser can flip a few
    // anti-aliased edge pixels of the 3D view between runs (8 seen), so a
    // small budget of differing pixels out of 1 024 000 is allowed.
    h.snapshot_options(
        "app_map1_window",
        &egui_kittest::SnapshotOptions::new().max_failed_pixels(200),
    );
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("quadplan-app-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn save_writes_a_map_that_opens_again_and_refuses_an_invalid_one() {
    let dir = temp_dir("save");
    let mut h = harness();
    h.run_steps(2);
    let file = dir.join("saved.toml");
    h.state_mut().file_path = file.display().to_string();
    h.get_by_label("Save").click();
    h.run_steps(2);
    let uav = h.state().session.vehicle.uav_radius_m();
    let saved = quadplan::planning::Map::load(&file, uav).expect("the saved map opens");
    assert_eq!(saved, h.state().session.map);
    // Swallow the hold point: Save refuses, with the reason, and writes nothing.
    let hold = h.state().session.map.mission.hold_m;
    h.state_mut().session.map.obstacles[0].center_m = hold;
    let other = dir.join("invalid.toml");
    h.state_mut().file_path = other.display().to_string();
    h.get_by_label("Save").click();
    h.run_steps(2);
    assert!(!other.exists(), "an invalid map is not saved");
    let msg = h.state().file_message.clone().unwrap_or_default();
    assert!(msg.contains("not valid") && msg.contains("mission.hold_m"), "{msg}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn open_of_a_bad_file_keeps_the_map_and_says_why() {
    let dir = temp_dir("open");
    let mut h = harness();
    h.run_steps(2);
    let before = h.state().session.map.clone();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = \"x\"\n[mission\n").unwrap();
    h.state_mut().file_path = bad.display().to_string();
    h.get_by_label("Open").click();
    h.run_steps(2);
    assert_eq!(h.state().session.map, before, "the map on screen stays");
    let msg = h.state().file_message.clone().unwrap_or_default();
    assert!(msg.contains("Cannot open") && msg.contains("line 2"), "{msg}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn overwrite_acts_on_the_file_the_prompt_showed() {
    let dir = temp_dir("overwrite");
    let (shown, typed_later) = (dir.join("shown.toml"), dir.join("typed_later.toml"));
    std::fs::write(&shown, "old contents").unwrap();
    let mut h = harness();
    h.run_steps(2);
    h.state_mut().file_path = shown.display().to_string();
    h.get_by_label("Save").click();
    h.run_steps(2);
    assert_eq!(std::fs::read_to_string(&shown).unwrap(), "old contents", "asked first");
    h.get_by_label_contains("exists. Overwrite it?");
    // The field changes after the prompt; Overwrite still means the file it named.
    h.state_mut().file_path = typed_later.display().to_string();
    h.get_by_label("Overwrite").click();
    h.run_steps(2);
    assert!(!typed_later.exists(), "a file nobody confirmed is not written");
    let uav = h.state().session.vehicle.uav_radius_m();
    assert_eq!(
        quadplan::planning::Map::load(&shown, uav).unwrap(),
        h.state().session.map
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn switching_maps_with_unsaved_edits_can_be_undone() {
    let mut h = harness();
    h.run_steps(2);
    let before = h.state().session.map.clone();
    let mut edited = before.clone();
    edited.obstacles[2].center_m.x += 1.5;
    h.state_mut().session.map = edited.clone();
    h.state_mut().session.commit_edit(before);
    h.run_steps(2);
    h.get_by_label("Map 2").click();
    h.run_steps(2);
    assert_eq!(h.state().session.map.name, "Map 2");
    h.get_by_label("Undo").click();
    h.run_steps(2);
    let mut back = h.state().session.map.clone();
    // The edit dropped the stored best-known path; everything else is the edited map.
    back.best_known = None;
    let mut expect = edited;
    expect.best_known = None;
    assert_eq!(back, expect, "Undo brings the edited map back");
    h.get_by_label("Redo").click();
    h.run_steps(2);
    assert_eq!(h.state().session.map.name, "Map 2");
}

#[test]
fn wind_refly_and_robustness_study_run_in_the_background() {
    let mut h = planned_and_flown();
    let calm_error = h.state().session.results[&Algorithm::RECOMMENDED]
        .flight
        .as_ref()
        .unwrap()
        .mean_error_m;
    // Choosing a wind re-flies the plan in it.
    h.state_mut().session.settings.wind = "moderate".into();
    h.state_mut().session.refly_all();
    run_until_idle(&mut h, Duration::from_secs(120));
    let windy = h.state().session.results[&Algorithm::RECOMMENDED]
        .flight
        .clone()
        .unwrap();
    assert!(windy.wind_mean_m_s > 10.0, "flew in the wind: {}", windy.wind_mean_m_s);
    assert_ne!(windy.mean_error_m, calm_error);
    // The robustness button starts a background study; the UI keeps stepping meanwhile.
    h.get_by_label("Robustness (100 flights)").click();
    h.step();
    assert!(h.state().session.robustness_progress().is_some(), "a study is running");
    assert_eq!(h.state().bottom_tab, quadplan::app::BottomTab::Robustness);
    run_until_idle(&mut h, Duration::from_secs(240));
    let (algo, result) = h.state().session.robustness.clone().expect("a finished study");
    assert_eq!(algo, Algorithm::RECOMMENDED);
    assert_eq!(result.outcomes.len(), 100);
    let r = result.summary.expect("figures");
    assert!(r.collision.ci95_lo <= r.collision.estimate && r.collision.estimate <= r.collision.ci95_hi);
    assert!(
        h.query_by_label_contains("P(collision)").is_some(),
        "the tab shows the figures"
    );
}

#[test]
fn an_unknown_tab_is_refused_before_a_window_opens() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(["app", "--tab", "plots"])
        .output()
        .expect("binary runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "exit status {:?}", out.status);
    assert!(
        err.contains("--tab") && err.contains("\"plots\"") && err.contains("tracking"),
        "{err}"
    );
}

#[test]
fn a_bad_live_scenario_is_refused_before_a_window_opens() {
    let dir = std::env::temp_dir().join(format!("quadplan-app-live-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bad-live.toml");
    let text = std::fs::read_to_string("maps/live/map1-drag.toml")
        .unwrap()
        .replace("obstacle = 0", "obstacle = 70");
    std::fs::write(&file, text).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(["app", "--live-scenario", file.to_str().unwrap()])
        .output()
        .expect("binary runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "exit status {:?}", out.status);
    assert!(err.contains("moves[0].obstacle"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_saved_live_flight_replays_live_in_the_app_with_its_moves() {
    let scenario =
        quadplan::sim::replan::live::LiveScenario::parse(&std::fs::read_to_string("maps/live/map1-drag.toml").unwrap())
            .unwrap();
    let expected = scenario.replay(&|| 0.0).unwrap();
    let mut h = harness();
    h.run_steps(2);
    h.state_mut().replay_live(scenario.clone(), "map1-drag");
    h.state_mut().playback.speed = 64.0;
    let t0 = Instant::now();
    let mut moved_seen = false;
    while h.state().session.live.is_some() {
        h.step();
        let m = scenario.moves[0];
        moved_seen |= h.state().session.map.obstacles[m.obstacle].center_m == m.center_m;
        assert!(t0.elapsed() < Duration::from_secs(300), "replay not over");
        std::thread::sleep(Duration::from_millis(2));
    }
    h.step();
    assert!(moved_seen, "the view moved the obstacle when the flight did");
    let session = &h.state().session;
    let r = session.results.values().next().unwrap();
    assert_eq!(
        r.flight.as_ref().unwrap().telemetry,
        expected.report.telemetry,
        "the window's replay is the CLI's flight"
    );
    assert_eq!(session.last_live.as_ref().unwrap().moves, scenario.moves);
}

/// Renders `h` with the panels' caches and without them, and checks that
/// every pixel outside the 3D view is the same and that the panels are not
/// blank; returns the counts.
fn assert_panel_cache_matches(h: &mut Harness<'_, QuadplanApp>, ppp: f32) -> PanelCacheCounts {
    // Enough frames for egui's fades and first-frame sizing to settle.
    h.run_steps(10);
    // The tests run on lavapipe, a software adapter: the caches are on.
    let counts = h
        .state()
        .panel_cache_counts()
        .expect("a software adapter has the caches");
    for (name, (hits, draws)) in [("side", counts.side), ("bottom", counts.bottom)] {
        assert!(
            hits >= 1 && draws >= 1,
            "ppp {ppp}, {name} panel: {hits} frames copied, {draws} drawn"
        );
    }
    let cached = h.render().expect("render");
    h.state_mut().set_panel_cache(false);
    h.run_steps(2);
    assert_eq!(h.state().panel_cache_counts(), Some(counts), "off means off");
    let plain = h.render().expect("render");
    h.state_mut().set_panel_cache(true);
    let view = h.state().view_rect.expect("laid out");
    let (x0, y1) = ((view.min.x * ppp) as u32, (view.max.y * ppp) as u32);
    assert!(x0 > 100 && y1 + 100 < plain.height(), "ppp {ppp}: view {view:?}");
    // Outside the view: the side panel, and the bottom panel below the view.
    let outside = move |(x, y): &(u32, u32)| *x < x0 || *y > y1 + 1;
    let pixels = (0..plain.height())
        .flat_map(|y| (0..plain.width()).map(move |x| (x, y)))
        .filter(outside);
    let differ: Vec<_> = pixels
        .clone()
        .filter(|&(x, y)| cached.get_pixel(x, y) != plain.get_pixel(x, y))
        .map(|(x, y)| (x, y, cached.get_pixel(x, y).0, plain.get_pixel(x, y).0))
        .take(20)
        .collect();
    assert!(differ.is_empty(), "ppp {ppp}: panel pixels that differ: {differ:?}");
    // And the panels are not blank: text and lines darker or lighter than the fill.
    let fill = plain.get_pixel(2, plain.height() - 2).0;
    let ink = |x_range: std::ops::Range<u32>| {
        pixels
            .clone()
            .filter(|(x, _)| x_range.contains(x))
            .filter(|&(x, y)| {
                let p = cached.get_pixel(x, y).0;
                (0..3).any(|c| (i32::from(p[c]) - i32::from(fill[c])).abs() > 60)
            })
            .count()
    };
    let (side, bottom) = (ink(0..x0), ink(x0..plain.width()));
    assert!(
        side > 2000 && bottom > 500,
        "ppp {ppp}: ink {side} side, {bottom} bottom"
    );
    counts
}

#[test]
fn the_panel_caches_show_the_pixels_egui_draws() {
    // Whole and fractional scales: the copy must not shift or blur anything.
    for ppp in [1.0, 1.5] {
        let mut h = Harness::builder()
            .with_size(Vec2::new(1000.0, 700.0))
            .with_pixels_per_point(ppp)
            .wgpu()
            .build_eframe(|cc| QuadplanApp::new(cc));
        assert_panel_cache_matches(&mut h, ppp);
    }
}

#[test]
fn the_panel_caches_leave_the_playback_time_to_egui() {
    let mut h = planned_and_flown();
    assert!(h.state().session.results[&Algorithm::RECOMMENDED].flight.is_some());
    h.state_mut().playback.playing = false;
    h.state_mut().playback.t_s = 20.0;
    let before = h.state().panel_cache_counts().unwrap();
    let after = assert_panel_cache_matches(&mut h, 1.0);
    assert!(after.side.0 > before.side.0 && after.bottom.0 > before.bottom.0);
    // While the flight plays, the slider moves every frame and the rest of
    // the side panel, and the convergence plot, still come from the caches.
    h.state_mut().playback.playing = true;
    h.state_mut().playback.speed = 1.0;
    h.run_steps(3);
    let c = h.state().panel_cache_counts().unwrap();
    h.run_steps(5);
    let t = h.state().playback.t_s;
    assert!(t > 20.0 && h.state().playback.playing, "playing, at {t} s");
    let now = h.state().panel_cache_counts().unwrap();
    assert_eq!(
        (now.side, now.bottom),
        ((c.side.0 + 5, c.side.1), (c.bottom.0 + 5, c.bottom.1))
    );
}

#[test]
fn export_mission_and_flight_log_write_beside_the_map_file() {
    let dir = temp_dir("export");
    let mut h = planned_and_flown();
    h.state_mut().file_path = dir.join("mine.toml").display().to_string();
    // Map 1 has no place on Earth: the export says what it needs and writes nothing.
    h.get_by_label("Export mission...").click();
    h.run_steps(2);
    let msg = h.state().export_message.clone().unwrap_or_default();
    assert!(msg.contains("place on Earth"), "{msg}");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    h.state_mut().origin_text = "47.397742,8.545594,488".into();
    for _ in 0..2 {
        h.get_by_label("Export mission...").click();
        h.run_steps(2);
    }
    let msg = h.state().export_message.clone().unwrap_or_default();
    assert!(msg.contains("path clearance"), "{msg}");
    let first = dir.join(format!("map_1-{}.plan", h.state().session.shown.name()));
    let second = dir.join(format!("map_1-{}-2.plan", h.state().session.shown.name()));
    assert!(second.exists(), "a second export takes a new name: {msg}");
    let mission = quadplan::autopilot::qgc::from_plan(&std::fs::read_to_string(&first).unwrap()).unwrap();
    assert!(mission.items.len() > 10);
    h.get_by_label("Download flight log").click();
    h.run_steps(2);
    let log = dir.join(format!("map_1-{}.ulg", h.state().session.shown.name()));
    assert!(
        std::fs::read(&log).unwrap().starts_with(b"ULog"),
        "{:?}",
        h.state().export_message
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn dragging_an_obstacle_into_a_live_flight_makes_the_vehicle_replan_around_it() {
    let mut h = planned_and_flown();
    let map = h.state().session.map.clone();
    h.get_by_label("Fly live").click();
    h.step();
    assert!(h.state().session.live.is_some(), "{}", h.state().session.status);
    h.state_mut().playback.speed = 16.0;
    // Fly live until the climb is over and the vehicle is on its way.
    let t0 = Instant::now();
    let sim_t = |h: &Harness<'_, QuadplanApp>| {
        h.state()
            .session
            .live
            .as_ref()
            .map_or(f64::INFINITY, |l| l.shared().sim_t_s)
    };
    while sim_t(&h) < 22.0 {
        h.step();
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "live flight stuck at {}",
            sim_t(&h)
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    // Pause (the flight waits for the clock) and drag an obstacle onto the
    // committed reference 5 s ahead of the vehicle.
    h.state_mut().playback.playing = false;
    h.step();
    let (t_drag, target) = {
        let live = h.state().session.live.as_ref().unwrap();
        let s = live.shared();
        let k = ((s.sim_t_s + 5.0) / 0.1) as usize;
        (s.sim_t_s, s.trace.reference_m[k.min(s.trace.reference_m.len() - 1)])
    };
    let rect = h.state().view_rect.unwrap();
    let (w, hgt) = (rect.width() as u32, rect.height() as u32);
    let (k, camera) = obstacle_seen_with(&map, target, w, hgt);
    h.state_mut().camera = camera;
    h.state_mut().follow = false;
    h.run_steps(2);
    let to_screen = |p: DVec3| {
        let (x, y) = camera.project_px(p.as_vec3(), w, hgt).unwrap();
        rect.min + egui::vec2(x, y)
    };
    drag_pointer(&mut h, to_screen(map.obstacles[k].center_m), to_screen(target));
    let moved = h.state().session.map.obstacles[k];
    assert!(
        moved.center_m.distance(target) < 0.5,
        "dragged to {:?}, aimed at {target:?}",
        moved.center_m
    );
    assert!(
        !h.state().session.is_planning(),
        "a live drag does not replan the mission from the start"
    );
    assert!(h.state().session.live.is_some(), "the live flight flies on");
    // Play to the end.
    h.state_mut().playback.playing = true;
    while h.state().session.live.is_some() {
        h.step();
        assert!(
            t0.elapsed() < Duration::from_secs(400),
            "live flight not over: {}",
            sim_t(&h)
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    h.step();
    let session = &h.state().session;
    let scenario = session.last_live.as_ref().expect("kept as a scenario");
    assert_eq!(scenario.moves.len(), 1, "one drag: {:?}", scenario.moves);
    let m = scenario.moves[0];
    assert_eq!(m.obstacle, k);
    assert!(
        m.t_s >= t_drag && m.t_s < t_drag + 0.5,
        "made at {} (paused at {t_drag})",
        m.t_s
    );
    let r = &session.results[&Algorithm::RECOMMENDED];
    let trace = r.replan.as_ref().expect("the replans are kept with the flight");
    assert!(
        trace
            .replans
            .iter()
            .any(|e| e.trigger == "new_obstacle" && e.t_s > m.t_s),
        "the vehicle saw it and replanned: {:?}",
        trace.replans
    );
    let f = r.flight.as_ref().unwrap();
    assert!(
        !f.collided,
        "flown around it: clearance {} ({})",
        f.min_clearance_m, session.status
    );
    // The saved scenario replays the live flight exactly.
    let replayed = scenario.replay(&|| 0.0).unwrap();
    assert_eq!(
        replayed.report.telemetry, f.telemetry,
        "a replay flies the live flight again"
    );
}
