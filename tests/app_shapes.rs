//! The window with shaped solids: on the embedded hillside a building is
//! picked and dragged across the ground (its footing kept) and the drag is
//! undone; a mast is added from the panel and deleted with the Delete key;
//! on the embedded school run a no-fly zone in latitude and longitude is
//! dragged whole, undone, and one is added from the panel and deleted.

use eframe::egui;
use egui::{Event, Modifiers, PointerButton, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use quadplan::app::QuadplanApp;
use quadplan::app::edit::Selection;
use quadplan::world::SolidId;

fn site(name: &str) -> Harness<'static, QuadplanApp> {
    let mut h = Harness::builder()
        .with_size(Vec2::new(1280.0, 800.0))
        .wgpu()
        .build_eframe(|cc| QuadplanApp::new(cc));
    h.state_mut().open_site(name).expect("the embedded site opens");
    h.run_steps(3);
    h
}

fn hillside() -> Harness<'static, QuadplanApp> {
    site("hillside")
}

/// Presses the primary button at `from`, moves to `to` in ten steps and lets go.
fn drag(h: &mut Harness<'static, QuadplanApp>, from: egui::Pos2, to: egui::Pos2) {
    h.event(Event::PointerMoved(from));
    h.step();
    h.event(Event::PointerButton {
        pos: from,
        button: PointerButton::Primary,
        pressed: true,
        modifiers: Modifiers::NONE,
    });
    h.step();
    for i in 1..=10 {
        h.event(Event::PointerMoved(from + (to - from) * (i as f32 / 10.0)));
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

#[test]
fn a_building_is_picked_dragged_across_the_ground_and_the_drag_undone() {
    let mut h = hillside();
    let map = h.state().session.map.clone();
    let rect = h.state().view_rect.unwrap();
    let (w, hgt) = (rect.width() as u32, rect.height() as u32);
    let camera = h.state().camera;
    // A box whose own centre the pick ray meets first.
    let (k, (x, y)) = (0..map.boxes.len())
        .find_map(|k| {
            let (x, y) = camera.project_px(map.boxes[k].center_m.as_vec3(), w, hgt)?;
            (camera.pick_shape(&map, x, y, w, hgt) == Some(SolidId::Box(k))).then_some((k, (x, y)))
        })
        .expect("a box visible at its centre");
    let from = rect.min + egui::vec2(x, y);
    drag(&mut h, from, from + egui::vec2(40.0, 0.0));
    assert_eq!(h.state().selection, Some(Selection::Box(k)));
    let before = map.boxes[k];
    let after = h.state().session.map.boxes[k];
    let moved_m = after.center_m.truncate().distance(before.center_m.truncate());
    assert!(moved_m > 0.5, "dragged {moved_m} m");
    assert_eq!(after.center_m.z, before.center_m.z, "a building keeps its footing");
    assert_eq!(after.half_extents_m, before.half_extents_m);
    // The panel shows the box's editor; Undo puts it back.
    h.get_by_label("Delete box");
    h.get_by_label("Undo").click();
    h.run_steps(2);
    assert_eq!(h.state().session.map.boxes[k], before);
}

#[test]
fn a_mast_is_added_from_the_panel_and_deleted_with_the_delete_key() {
    let mut h = hillside();
    let n = h.state().session.map.cylinders.len();
    h.get_by_label("Add mast").click();
    h.run_steps(2);
    let map = &h.state().session.map;
    assert_eq!(map.cylinders.len(), n + 1);
    assert_eq!(h.state().selection, Some(Selection::Cylinder(n)));
    let mast = map.cylinders[n];
    assert!(mast.bottom_m.is_none(), "it stands on the ground");
    assert!(map.cylinder_bottom_m(&mast) <= map.ground_height_m(mast.center_xy_m));
    assert!(map.validate(h.state().session.vehicle.uav_radius_m()).is_ok());
    h.event(Event::Key {
        key: egui::Key::Delete,
        physical_key: None,
        pressed: true,
        repeat: false,
        modifiers: Modifiers::NONE,
    });
    h.run_steps(2);
    assert_eq!(h.state().session.map.cylinders.len(), n);
    assert_eq!(h.state().selection, None);
}

#[test]
fn a_no_fly_zone_is_dragged_whole_keeping_its_latitudes_and_longitudes_and_added_from_the_panel() {
    let mut h = site("school-run");
    let map = h.state().session.map.clone();
    let rect = h.state().view_rect.unwrap();
    let (w, hgt) = (rect.width() as u32, rect.height() as u32);
    let camera = h.state().camera;
    let ring = |m: &quadplan::planning::Map, k: usize| m.no_fly[k].polygon_m("no_fly", m.geo.as_ref()).unwrap();
    // A zone in latitude and longitude that the pick ray meets first, over its corners' mean.
    let (k, (x, y)) = (0..map.no_fly.len())
        .filter(|&k| map.no_fly[k].polygon_lat_lon_deg.is_some())
        .find_map(|k| {
            let corners = ring(&map, k);
            let mean = corners.iter().sum::<glam::DVec2>() / corners.len() as f64;
            let at = mean.extend(map.no_fly[k].floor_m + 1.0).as_vec3();
            let (x, y) = camera.project_px(at, w, hgt)?;
            (camera.pick_shape(&map, x, y, w, hgt) == Some(SolidId::NoFly(k))).then_some((k, (x, y)))
        })
        .expect("a zone in latitude and longitude visible at its middle");
    let from = rect.min + egui::vec2(x, y);
    drag(&mut h, from, from + egui::vec2(40.0, 0.0));
    assert_eq!(h.state().selection, Some(Selection::NoFly(k)));
    let moved = h.state().session.map.clone();
    let zone = &moved.no_fly[k];
    assert!(
        zone.polygon_lat_lon_deg.is_some() && zone.polygon_xy_m.is_none(),
        "still in degrees"
    );
    assert_eq!(
        (zone.floor_m, zone.ceiling_m),
        (map.no_fly[k].floor_m, map.no_fly[k].ceiling_m)
    );
    // Moved whole: every corner by the same offset (to a millimetre).
    let (a, b) = (ring(&map, k), ring(&moved, k));
    let offset = b[0] - a[0];
    assert!(offset.length() > 0.5, "dragged {offset}");
    for (p, q) in a.iter().zip(&b) {
        assert!((q - p - offset).length() < 1e-3, "{p} -> {q}, not by {offset}");
    }
    assert!(moved.validate(h.state().session.vehicle.uav_radius_m()).is_ok());
    h.get_by_label("Delete no-fly zone");
    h.get_by_label("Undo").click();
    h.run_steps(2);
    assert_eq!(h.state().session.map.no_fly[k], map.no_fly[k]);
    // A new zone from the panel: a square in the middle, valid.
    let n = h.state().session.map.no_fly.len();
    h.get_by_label("Add no-fly zone").click();
    h.run_steps(2);
    let added = &h.state().session.map;
    assert_eq!(added.no_fly.len(), n + 1);
    assert_eq!(h.state().selection, Some(Selection::NoFly(n)));
    assert_eq!(ring(added, n).len(), 4);
    h.get_by_label("Delete no-fly zone").click();
    h.run_steps(2);
    assert_eq!(h.state().session.map.no_fly.len(), n);
}
