//! The 3D view's part of the app: drawing the view model into the viewport's
//! texture, the status overlay, camera input, picking and dragging
//! obstacles, cylinders, boxes and mission points (undoable), and the
//! keyboard shortcuts.

use eframe::egui;

use super::QuadplanApp;
use super::default_camera;
use super::edit::{Selection, move_selection, remove_selection, selection_position};
use super::frame::ViewModel;
use super::view3d::camera_input;
use crate::planning::Map;

/// A drag in progress: what is dragged and the map before it (for undo).
pub(super) struct DragEdit {
    pub(super) sel: Selection,
    pub(super) before: Map,
}

impl QuadplanApp {
    pub(super) fn shortcuts(&mut self, ctx: &egui::Context) {
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let (undo, redo, delete) = ctx.input_mut(|i| {
            let redo = i.consume_key(egui::Modifiers::COMMAND | egui::Modifiers::SHIFT, egui::Key::Z)
                || i.consume_key(egui::Modifiers::COMMAND, egui::Key::Y);
            let undo = i.consume_key(egui::Modifiers::COMMAND, egui::Key::Z);
            let delete = i.consume_key(egui::Modifiers::NONE, egui::Key::Delete);
            (undo, redo, delete)
        });
        if undo {
            self.session.undo();
        }
        if redo {
            self.session.redo();
        }
        if delete {
            self.delete_selected();
        }
    }

    /// Deletes the selected obstacle, cylinder or box (undoable).
    pub(super) fn delete_selected(&mut self) {
        let Some(sel) = self.selection else { return };
        let before = self.session.map.clone();
        if remove_selection(&mut self.session.map, sel) {
            self.selection = None;
            self.session.commit_edit(before);
        }
    }

    pub(super) fn view_ui(&mut self, ui: &mut egui::Ui) {
        let rect = ui.available_rect_before_wrap();
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        self.view_rect = Some(rect);
        let ppp = ui.ctx().pixels_per_point();
        let size = [
            (rect.width() * ppp).round() as u32,
            (rect.height() * ppp).round() as u32,
        ];
        self.view_input(ui, &response, rect, ppp, size);
        let draw = ViewModel::new(&self.session, self.playback.t_s, self.selection, self.view_options, ppp).draw_data();
        if self.view.as_mut().is_some_and(|v| v.render(&draw, &self.camera, size)) {
            ui.painter().add(super::compose::view_copy(rect));
        } else {
            let msg = self.render_error.as_deref().unwrap_or("");
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                msg,
                egui::FontId::proportional(14.0),
                ui.visuals().text_color(),
            );
        }
        self.view_overlay(ui, rect);
    }

    fn view_overlay(&self, ui: &egui::Ui, rect: egui::Rect) {
        let mut lines = vec![self.session.status.clone()];
        if let Some(p) = &self.session.map_problem {
            lines.push(format!("Invalid map: {p}"));
        }
        if let Some(r) = self.session.results.get(&self.session.shown)
            && let Some(s) = &r.state
        {
            lines.push(format!(
                "{} [{}] iteration {}  evaluations {}/{}  best J {:.3}",
                self.session.shown, s.phase, s.iteration, s.evaluations, s.budget, s.best_fitness
            ));
        }
        let color = if self.session.map_problem.is_some() {
            egui::Color32::from_rgb(200, 30, 30)
        } else {
            egui::Color32::from_gray(40)
        };
        ui.painter().text(
            rect.left_top() + egui::vec2(8.0, 6.0),
            egui::Align2::LEFT_TOP,
            lines.join("\n"),
            egui::FontId::proportional(13.0),
            color,
        );
    }

    fn view_input(&mut self, ui: &egui::Ui, response: &egui::Response, rect: egui::Rect, ppp: f32, size: [u32; 2]) {
        let to_px = |p: egui::Pos2| ((p.x - rect.min.x) * ppp, (p.y - rect.min.y) * ppp);
        let shift = ui.input(|i| i.modifiers.shift);
        if response.drag_started_by(egui::PointerButton::Primary)
            && !shift
            && let Some(origin) = ui.input(|i| i.pointer.press_origin())
        {
            let (x, y) = to_px(origin);
            // In a live flight only obstacles move: the mission's points are being flown to.
            let live = self.session.live.is_some();
            if let Some(sel) = self
                .pick(x, y, size)
                .filter(|s| !live || matches!(s, Selection::Obstacle(_)))
            {
                self.selection = Some(sel);
                self.drag = Some(DragEdit {
                    sel,
                    before: self.session.map.clone(),
                });
            }
        }
        match &self.drag {
            Some(d) if response.dragged_by(egui::PointerButton::Primary) => {
                let sel = d.sel;
                if let Some(p) = selection_position(&self.session.map, sel) {
                    let delta = response.drag_delta() * ppp;
                    let moved = self.camera.drag_in_view_plane(p, delta.x, delta.y, size[1]);
                    move_selection(&mut self.session.map, sel, moved);
                }
            }
            Some(_) => {}
            None => {
                if camera_input(ui, response, &mut self.camera, true) {
                    self.follow &= !response.dragged_by(egui::PointerButton::Secondary);
                }
            }
        }
        if response.drag_stopped()
            && let Some(d) = self.drag.take()
        {
            match (d.sel, self.session.live.is_some()) {
                (Selection::Obstacle(i), true) => self.session.live_drag(i, d.before),
                _ => self.session.commit_edit(d.before),
            }
        }
        if response.clicked()
            && let Some(p) = response.interact_pointer_pos()
        {
            let (x, y) = to_px(p);
            self.selection = self.pick(x, y, size);
        }
        if response.double_clicked() {
            self.camera = default_camera(&self.session.map);
        }
    }

    /// What is under pixel (x, y): the hold or release marker (within 14 px),
    /// or the nearest obstacle, cylinder or box on the ray.
    fn pick(&self, x: f32, y: f32, size: [u32; 2]) -> Option<Selection> {
        let m = &self.session.map.mission;
        let near = |p: glam::DVec3| {
            self.camera
                .project_px(p.as_vec3(), size[0], size[1])
                .map(|(px, py)| ((px - x).powi(2) + (py - y).powi(2)).sqrt())
                .unwrap_or(f32::INFINITY)
        };
        let marks = [
            (Selection::Hold, near(m.hold_m)),
            (Selection::Release, near(m.release_m)),
        ];
        if let Some((sel, _)) = marks
            .into_iter()
            .filter(|(_, d)| *d < 14.0)
            .min_by(|a, b| a.1.total_cmp(&b.1))
        {
            return Some(sel);
        }
        self.camera
            .pick_shape(&self.session.map, x, y, size[0], size[1])
            .and_then(Selection::of_shape)
    }
}
