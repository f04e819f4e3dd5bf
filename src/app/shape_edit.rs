//! The panel's editor of the selection: an obstacle's centre and radius, a
//! cylinder's axis, radius and top, a box's centre, half extents and yaw,
//! a no-fly zone's floor and ceiling, the hold and release points. Edits go through the panel's pending edit,
//! so each one is undone as a whole.

use eframe::egui;

use super::QuadplanApp;
use super::edit::Selection;
use super::panel::{edit_finished, xyz_row};

/// A slider over `range` that keeps a value from a map file outside it.
fn slider(ui: &mut egui::Ui, v: &mut f64, range: std::ops::RangeInclusive<f64>, text: &str) -> egui::Response {
    ui.add(
        egui::Slider::new(v, range)
            .clamping(egui::SliderClamping::Edits)
            .text(text),
    )
}

/// `n` and the noun, singular or plural.
fn count(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// Folds a widget's response into the panel's `changed` and `released`.
fn note(resp: egui::Response, changed: &mut bool, released: &mut bool) {
    *changed |= resp.changed();
    *released |= edit_finished(&resp);
}

impl QuadplanApp {
    /// Rows editing the selection; true when it was deleted (the panel stops drawing).
    pub(super) fn selection_editor(&mut self, ui: &mut egui::Ui, changed: &mut bool, released: &mut bool) -> bool {
        let map = &mut self.session.map;
        let height_m = (map.bounds.max_m.z - map.bounds.min_m.z).max(1.0);
        let delete = match self.selection {
            Some(Selection::Obstacle(i)) if i < map.obstacles.len() => {
                ui.label(format!("Obstacle {i}"));
                let o = &mut map.obstacles[i];
                xyz_row(ui, &mut o.center_m, changed, released);
                note(slider(ui, &mut o.radius_m, 0.1..=6.0, "radius (m)"), changed, released);
                ui.button("Delete obstacle").clicked()
            }
            Some(Selection::Cylinder(i)) if i < map.cylinders.len() => {
                let bottom_m = map.cylinder_bottom_m(&map.cylinders[i]);
                ui.label(format!("Cylinder {i} (from {bottom_m:.2} m)"));
                let c = &mut map.cylinders[i];
                ui.horizontal(|ui| {
                    for (v, axis) in [(&mut c.center_xy_m.x, "x"), (&mut c.center_xy_m.y, "y")] {
                        let resp = ui.add(
                            egui::DragValue::new(v)
                                .speed(0.05)
                                .prefix(format!("{axis} "))
                                .suffix(" m"),
                        );
                        note(resp, changed, released);
                    }
                });
                note(
                    slider(ui, &mut c.radius_m, 0.05..=(0.25 * height_m).max(1.0), "radius (m)"),
                    changed,
                    released,
                );
                match &mut c.top_m {
                    Some(top) => note(
                        slider(ui, top, bottom_m + 0.1..=bottom_m + 2.0 * height_m, "top (m)"),
                        changed,
                        released,
                    ),
                    None => {
                        ui.label("no top (it reaches every height)");
                    }
                }
                ui.button("Delete cylinder").clicked()
            }
            Some(Selection::Box(i)) if i < map.boxes.len() => {
                ui.label(format!("Box {i}"));
                let b = &mut map.boxes[i];
                xyz_row(ui, &mut b.center_m, changed, released);
                ui.label("half extents");
                xyz_row(ui, &mut b.half_extents_m, changed, released);
                note(
                    slider(ui, &mut b.yaw_deg, -180.0..=180.0, "yaw (deg)"),
                    changed,
                    released,
                );
                ui.button("Delete box").clicked()
            }
            Some(Selection::NoFly(i)) if i < map.no_fly.len() => {
                let z = &mut map.no_fly[i];
                let corners = match (&z.polygon_xy_m, &z.polygon_lat_lon_deg) {
                    (Some(xy), _) => format!("{} corners", xy.len()),
                    (None, Some(deg)) => format!("{} corners in latitude and longitude", deg.len()),
                    (None, None) => "no corners".into(),
                };
                let name = z.name.as_ref().map_or(String::new(), |n| format!(" ({n})"));
                ui.label(format!("No-fly zone {i}{name}: {corners}"));
                let floor = z.floor_m;
                let lo = map.bounds.min_m.z.min(floor);
                note(
                    slider(ui, &mut z.floor_m, lo..=lo + 2.0 * height_m, "floor (m)"),
                    changed,
                    released,
                );
                let mut capped = z.ceiling_m.is_some();
                let resp = ui.checkbox(&mut capped, "ceiling");
                if resp.changed() {
                    z.ceiling_m = capped.then_some(z.floor_m + 0.5 * height_m);
                }
                note(resp, changed, released);
                if let Some(top) = &mut z.ceiling_m {
                    note(
                        slider(ui, top, z.floor_m + 0.1..=z.floor_m + 2.0 * height_m, "ceiling (m)"),
                        changed,
                        released,
                    );
                } else {
                    ui.label("no ceiling (it reaches every height)");
                }
                ui.button("Delete no-fly zone").clicked()
            }
            Some(sel @ (Selection::Hold | Selection::Release)) => {
                let m = &mut map.mission;
                let (name, p) = match sel {
                    Selection::Hold => ("Hold (waypoint 5)", &mut m.hold_m),
                    _ => ("Release (waypoint 9)", &mut m.release_m),
                };
                ui.label(name);
                xyz_row(ui, p, changed, released);
                false
            }
            _ => {
                let shapes = if map.cylinders.is_empty() && map.boxes.is_empty() && map.no_fly.is_empty() {
                    String::new()
                } else {
                    let (c, b, z) = (map.cylinders.len(), map.boxes.len(), map.no_fly.len());
                    format!(
                        ", {}, {}, {}",
                        count(c, "cylinder", "cylinders"),
                        count(b, "box", "boxes"),
                        count(z, "no-fly zone", "no-fly zones")
                    )
                };
                ui.label(format!(
                    "{}{shapes}; none selected.",
                    count(map.obstacles.len(), "obstacle", "obstacles")
                ));
                false
            }
        };
        if delete {
            self.delete_selected();
        }
        delete
    }
}
