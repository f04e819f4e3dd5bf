//! The window with shaped solids: on the embedded hillside a building is
//! picked and dragged across the ground (its footing kept) and the drag is
//! undone; a mast is added from the panel and deleted with the Delete key.

use eframe::egui;
use egui::{Event, Modifiers, PointerButton, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use quadplan::app::QuadplanApp;
use quadplan::app::edit::Selection;
use quadplan::world::SolidId;

fn hillside() -> Harness<'static, QuadplanApp> {
    let mut h = Harness::builder()
        .with_size(Vec2::new(1280.0, 800.0))
        .wgpu()
        .build_eframe(|cc| QuadplanApp::new(cc));
    h.state_mut()
        .open_site("hillside")
        .expect("the embedded hillside opens");
    h.run_steps(3);
    h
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
    let to = from + egui::vec2(40.0, 0.0);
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
