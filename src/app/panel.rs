//! The side panel: map (built-ins, open, save, obstacle editing, undo),
//! algorithm and planning controls, flight settings and playback, camera.

use eframe::egui;

use super::edit::{Selection, add_box, add_cylinder, add_no_fly, add_obstacle};
use super::session::AlgoChoice;
use super::{QuadplanApp, default_camera};
use crate::optim::Algorithm;
use crate::planning::Map;
use crate::planning::map::BUILTIN_MAPS;

/// Adds a shape to a map and selects it.
type AddShape = fn(&mut Map) -> Selection;

impl QuadplanApp {
    pub(super) fn side_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("quadplan");
        ui.label(egui::RichText::new(&self.session.map.name).weak());
        egui::CollapsingHeader::new("Map")
            .default_open(true)
            .show(ui, |ui| self.map_section(ui));
        egui::CollapsingHeader::new("Obstacles")
            .default_open(true)
            .show(ui, |ui| self.obstacle_section(ui));
        egui::CollapsingHeader::new("Algorithm")
            .default_open(true)
            .show(ui, |ui| self.algorithm_section(ui));
        egui::CollapsingHeader::new("Flight")
            .default_open(true)
            .show(ui, |ui| self.flight_section(ui));
        egui::CollapsingHeader::new("View")
            .default_open(true)
            .show(ui, |ui| self.view_section(ui));
    }

    fn map_section(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            for (i, (name, text)) in BUILTIN_MAPS.iter().enumerate() {
                if ui.button(format!("Map {}", i + 1)).on_hover_text(*name).clicked() {
                    match Map::from_toml(text, self.session.vehicle.uav_radius_m()) {
                        Ok(m) => self.set_map(m, format!("{name} (built-in)")),
                        Err(e) => self.file_message = Some(e.to_string()),
                    }
                }
            }
        });
        self.sites_row(ui);
        ui.label(format!("Showing: {}", self.session.map_label));
        #[cfg(not(target_arch = "wasm32"))]
        self.file_row(ui);
        #[cfg(target_arch = "wasm32")]
        ui.horizontal(|ui| {
            if ui.button("Open file...").clicked() {
                super::web::pick_file(self.picked.clone());
            }
            if ui.button("Download map").clicked() {
                self.download_map();
            }
        });
        if let Some(m) = &self.file_message {
            ui.label(egui::RichText::new(m).small());
        }
    }

    fn obstacle_section(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            if ui
                .add_enabled(self.history().can_undo(), egui::Button::new("Undo"))
                .clicked()
            {
                self.session.undo();
            }
            if ui
                .add_enabled(self.history().can_redo(), egui::Button::new("Redo"))
                .clicked()
            {
                self.session.redo();
            }
        });
        ui.horizontal(|ui| {
            let adds: [(&str, AddShape); 4] = [
                ("Add obstacle", |m| Selection::Obstacle(add_obstacle(m))),
                ("Add mast", |m| Selection::Cylinder(add_cylinder(m))),
                ("Add building", |m| Selection::Box(add_box(m))),
                ("Add no-fly zone", |m| Selection::NoFly(add_no_fly(m))),
            ];
            for (label, add) in adds {
                if ui.button(label).clicked() {
                    let before = self.session.map.clone();
                    self.selection = Some(add(&mut self.session.map));
                    self.session.commit_edit(before);
                }
            }
        });
        ui.label(
            egui::RichText::new(
                "Click an obstacle, mast, building, no-fly zone, hold or release marker in the view; drag it to move.",
            )
            .small(),
        );
        let before = self.session.map.clone();
        let mut changed = false;
        let mut released = false;
        if self.selection_editor(ui, &mut changed, &mut released) {
            return;
        }
        if changed {
            self.pending_panel_edit.get_or_insert(before);
        }
        if released && let Some(b) = self.pending_panel_edit.take() {
            self.session.commit_edit(b);
        }
    }

    fn algorithm_section(&mut self, ui: &mut egui::Ui) {
        let s = &mut self.session.settings;
        egui::ComboBox::from_label("optimiser")
            .selected_text(match s.algo {
                AlgoChoice::One(a) => algo_label(a),
                AlgoChoice::All => "All five",
            })
            .show_ui(ui, |ui| {
                let recommended_first = std::iter::once(Algorithm::RECOMMENDED).chain(Algorithm::PAPER);
                for a in recommended_first {
                    ui.selectable_value(&mut s.algo, AlgoChoice::One(a), algo_label(a));
                }
                ui.selectable_value(&mut s.algo, AlgoChoice::All, "All five");
            });
        ui.add(egui::Slider::new(&mut s.agents, 2..=200).text("agents"));
        ui.add(
            egui::Slider::new(&mut s.iterations, 1..=2000)
                .logarithmic(true)
                .text("iterations"),
        );
        ui.horizontal(|ui| {
            let label = ui.label("seed");
            ui.add(egui::DragValue::new(&mut s.seed)).labelled_by(label.id);
        });
        ui.add(egui::Slider::new(&mut s.pace_ms, 0..=50).text("pace (ms/iteration)"))
            .on_hover_text("Pause after each iteration so the swarm can be watched; 0 = full speed.");
        ui.horizontal(|ui| {
            let can_plan = self.session.map_problem.is_none();
            if ui.add_enabled(can_plan, egui::Button::new("Plan")).clicked() {
                self.plan();
            }
            let planning = self.session.is_planning();
            let paused = self.session.is_paused();
            if ui
                .add_enabled(planning, egui::Button::new(if paused { "Resume" } else { "Pause" }))
                .clicked()
            {
                self.session.set_paused(!paused);
            }
            if ui.add_enabled(planning, egui::Button::new("Step")).clicked() {
                self.session.step();
            }
            if ui.button("Reset").clicked() {
                self.session.reset();
                self.playback.t_s = 0.0;
                self.playback.playing = false;
            }
        });
        if self.session.results.len() > 1 {
            ui.horizontal(|ui| {
                ui.label("show");
                let algos: Vec<Algorithm> = self.session.results.keys().copied().collect();
                for a in algos {
                    ui.selectable_value(&mut self.session.shown, a, a.name());
                }
            });
        }
        for r in self.session.results.values() {
            if let Some(e) = &r.error {
                ui.colored_label(egui::Color32::from_rgb(200, 30, 30), e);
            }
        }
    }

    fn flight_section(&mut self, ui: &mut egui::Ui) {
        let s = &mut self.session.settings;
        let mut refly = false;
        let r = ui.add(egui::Slider::new(&mut s.payload_kg, 0.0..=2.0).text("payload (kg)"));
        refly |= edit_finished(&r);
        let r = ui.add(egui::Slider::new(&mut s.cruise_speed_m_s, 0.3..=3.0).text("cruise speed (m/s)"));
        refly |= edit_finished(&r);
        ui.horizontal(|ui| {
            let label = ui.label("wind");
            egui::ComboBox::from_id_salt("wind")
                .selected_text(s.wind.as_str())
                .show_ui(ui, |ui| {
                    for p in crate::model::wind::PRESETS {
                        refly |= ui.selectable_value(&mut s.wind, p.to_string(), p).changed();
                    }
                })
                .response
                .labelled_by(label.id)
                .on_hover_text(
                    "MIL-HDBK-1797 low-altitude turbulence (Dryden) with its mean wind along +x: \
                     light 7.7 m/s, moderate 15.4 m/s, severe 23.1 m/s at 6 m",
                );
            let seed = ui.label("seed");
            let r = ui.add(egui::DragValue::new(&mut s.wind_seed)).labelled_by(seed.id);
            refly |= edit_finished(&r);
        });
        if refly {
            self.session.refly_all();
        }
        let end = self.flight_duration_s();
        ui.horizontal(|ui| {
            if ui
                .add_enabled(!self.session.results.is_empty(), egui::Button::new("Fly"))
                .clicked()
            {
                self.session.fly(self.session.shown);
            }
            let live = self.session.live.is_some();
            if ui
                .add_enabled(!self.session.results.is_empty() && !live, egui::Button::new("Fly live"))
                .on_hover_text(
                    "Simulate the flight as it plays: drag an obstacle into its path \
                     and the vehicle senses it and replans",
                )
                .clicked()
            {
                self.fly_live();
            }
            let label = if self.playback.playing { "Pause" } else { "Play" };
            if ui.add_enabled(end > 0.0, egui::Button::new(label)).clicked() {
                if !self.playback.playing && self.playback.t_s >= end {
                    self.playback.t_s = 0.0;
                }
                self.playback.playing = !self.playback.playing;
            }
        });
        ui.add(
            egui::Slider::new(&mut self.playback.speed, 0.25..=16.0)
                .logarithmic(true)
                .text("speed (x)"),
        );
        let time = ui.add_enabled(
            end > 0.0,
            egui::Slider::new(&mut self.playback.t_s, 0.0..=end.max(1e-3))
                .fixed_decimals(1)
                .text("time (s)"),
        );
        // It moves every frame while the flight plays: the panel cache leaves it to egui.
        self.panel_live.push(time.rect.expand(2.0));
        if self.session.is_flying() {
            ui.label("Simulating the flight...");
        }
        self.live_rows(ui);
        let has_plan = self
            .session
            .results
            .get(&self.session.shown)
            .is_some_and(|r| r.summary.is_some());
        ui.horizontal(|ui| {
            let busy = self.session.robustness_progress().is_some();
            let button = egui::Button::new(format!("Robustness ({} flights)", super::robust_job::FLIGHTS));
            if ui
                .add_enabled(has_plan && !busy, button)
                .on_hover_text(
                    "Fly the shown plan under independent noise and wind seeds; figures in the Robustness tab",
                )
                .clicked()
            {
                self.session.start_robustness();
                self.bottom_tab = super::BottomTab::Robustness;
            }
            if let Some(done) = self.session.robustness_progress() {
                ui.label(format!("{done}/{} flown", super::robust_job::FLIGHTS));
            }
        });
        self.export_row(ui);
    }

    fn view_section(&mut self, ui: &mut egui::Ui) {
        ui.checkbox(&mut self.view_options.safety_shell, "UAV-radius safety shells");
        ui.checkbox(&mut self.view_options.show_swarm, "Keep the swarm after planning");
        ui.checkbox(&mut self.view_options.show_flight, "Quadcopter and trail");
        if self.session.map.ground.is_some() {
            ui.checkbox(&mut self.view_options.contours, "Contour lines on the terrain");
        }
        ui.checkbox(&mut self.follow, "Follow the quadcopter");
        if ui.button("Reset view").clicked() {
            self.camera = default_camera(&self.session.map);
            self.follow = false;
        }
        ui.label(egui::RichText::new("Drag: orbit. Right/Shift drag: pan. Wheel: zoom. Double-click: reset.").small());
    }
}

/// Three drag values (x, y, z in metres) editing `p`; sets `changed` when a
/// value moved and `released` when an edit is complete.
pub(super) fn xyz_row(ui: &mut egui::Ui, p: &mut glam::DVec3, changed: &mut bool, released: &mut bool) {
    let mut c = p.to_array();
    ui.horizontal(|ui| {
        for (v, axis) in c.iter_mut().zip(["x", "y", "z"]) {
            let resp = ui.add(
                egui::DragValue::new(v)
                    .speed(0.05)
                    .prefix(format!("{axis} "))
                    .suffix(" m"),
            );
            *changed |= resp.changed();
            *released |= edit_finished(&resp);
        }
    });
    *p = glam::DVec3::from_array(c);
}

/// True when a widget's edit is complete: a drag ended, typing ended, or a
/// click or key changed it outright.
pub(super) fn edit_finished(resp: &egui::Response) -> bool {
    resp.drag_stopped() || resp.lost_focus() || (resp.changed() && !resp.dragged() && !resp.has_focus())
}

/// Display name of an algorithm.
pub fn algo_label(a: Algorithm) -> &'static str {
    match a {
        Algorithm::Pso => "PSO",
        Algorithm::Gwo => "GWO",
        Algorithm::Hho => "HHO",
        Algorithm::HhoGwo => "HHO-GWO (hybrid)",
        Algorithm::Cmaes => "CMA-ES (recommended)",
    }
}

impl QuadplanApp {
    /// A live flight's progress, and saving the last one as a scenario.
    fn live_rows(&mut self, ui: &mut egui::Ui) {
        if let Some(l) = &self.session.live {
            let (t, replans, stops, moves) = {
                let s = l.shared();
                (s.sim_t_s, s.trace.replans.len(), s.trace.stops, s.applied.len())
            };
            let label = ui.label(format!(
                "Live: {t:.1} s flown; obstacles moved {moves}, replans {replans}, stops {stops}"
            ));
            self.panel_live.push(label.rect.expand(2.0));
            if ui.button("Stop live flight").clicked() {
                self.session.live = None;
                self.playback.playing = false;
            }
        }
        #[cfg(not(target_arch = "wasm32"))]
        if self.session.last_live.is_some() && self.session.live.is_none() {
            let path = live_scenario_path(&self.file_path);
            if ui
                .button("Save live flight")
                .on_hover_text(format!(
                    "Write it, the drags as timed moves, to {}; replay with quadplan fly --replan --scenario FILE",
                    path.display()
                ))
                .clicked()
            {
                self.file_message = Some(match self.session.save_live(&path) {
                    Ok(m) | Err(m) => m,
                });
            }
        }
    }
}

/// Where a live flight is saved: beside the file field's map, `NAME-live.toml`.
#[cfg(not(target_arch = "wasm32"))]
pub fn live_scenario_path(file_field: &str) -> std::path::PathBuf {
    let p = std::path::Path::new(file_field.trim());
    let stem = p
        .file_stem()
        .and_then(|s| s.to_str())
        .filter(|s| !s.is_empty())
        .unwrap_or("flight");
    p.with_file_name(format!("{stem}-live.toml"))
}
