//! The bottom panel: convergence of every algorithm run on this map (log
//! axis), tracking over time with hold and release marked, and the metrics
//! table with the paper's figures beside ours.

use eframe::egui;
use egui_plot::{
    GridInput, GridMark, HoverPosition, Legend, Line, Plot, PlotPoints, PlotResponse, PlotUi, VLine, log_grid_spacer,
};

use super::panel::algo_label;
use super::{BottomTab, QuadplanApp};
use crate::optim::Algorithm;
use crate::planning::ObjectiveWeights;
use crate::sim::{FlightReport, TelemetryRow};
use crate::ticks::{log_label_in_view, log_ticks, significant};

/// Shows `plot`; with `cheap_background` its background is drawn by
/// [`super::compose::background_fill`] instead of egui's shader (egui
/// still draws the frame line), which on a software rasteriser saves about
/// as much as drawing the plot's area again.
pub(super) fn show_plot<'a, R>(
    ui: &mut egui::Ui,
    cheap_background: bool,
    plot: Plot<'a>,
    build: impl FnOnce(&mut PlotUi<'a>) -> R + 'a,
) -> PlotResponse<R> {
    if !cheap_background {
        return plot.show(ui, build);
    }
    let (fill_slot, frame_slot) = (ui.painter().add(egui::Shape::Noop), ui.painter().add(egui::Shape::Noop));
    let visuals = ui.visuals().clone();
    let response = plot.show_background(false).show(ui, build);
    let rect = response.response.rect;
    ui.painter().set(
        fill_slot,
        super::compose::background_fill(rect, visuals.extreme_bg_color),
    );
    let frame = egui::epaint::RectShape::stroke(
        rect,
        2,
        visuals.widgets.noninteractive.bg_stroke,
        egui::StrokeKind::Inside,
    );
    ui.painter().set(frame_slot, frame);
    response
}

fn color(a: Algorithm) -> egui::Color32 {
    let [r, g, b] = crate::scene::palette::algorithm_rgb(a);
    egui::Color32::from_rgb(r, g, b)
}

impl QuadplanApp {
    pub(super) fn results_panel(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.bottom_tab, BottomTab::Convergence, "Convergence");
            ui.selectable_value(&mut self.bottom_tab, BottomTab::Tracking, "Tracking");
            ui.selectable_value(&mut self.bottom_tab, BottomTab::Metrics, "Metrics");
            ui.selectable_value(&mut self.bottom_tab, BottomTab::Robustness, "Robustness");
        });
        ui.separator();
        match self.bottom_tab {
            BottomTab::Convergence => self.convergence_plot(ui),
            BottomTab::Tracking => self.tracking_plots(ui),
            BottomTab::Metrics => {
                egui::ScrollArea::both().show(ui, |ui| self.metrics_table(ui));
            }
            BottomTab::Robustness => self.robustness_panel(ui),
        }
    }

    fn convergence_plot(&self, ui: &mut egui::Ui) {
        let empty = self.session.results.values().all(|r| r.state.is_none());
        let settings = &self.session.settings;
        let budget = (settings.agents * (settings.iterations + 1)) as f64;
        let mut plot = Plot::new("convergence");
        if empty {
            // Before any run: the budget on x and 10..1000 J on y, not egui's unit square.
            plot = plot.include_x(0.0).include_x(budget).include_y(1.0).include_y(3.0);
        }
        let cheap = self.view.is_some();
        let plot = plot
            .legend(Legend::default())
            .x_axis_label("evaluations")
            .y_axis_label("best cost J (log)")
            .y_grid_spacer(cost_grid_marks)
            .y_axis_formatter(|mark, range| {
                // Labels on 1, 2 and 5 times powers of ten, or finer where
                // fewer than two of those are in view; the other marks are grid lines only.
                let j = 10f64.powf(mark.value);
                if log_label_in_view(j, 10f64.powf(*range.start()), 10f64.powf(*range.end())) {
                    significant(j, 4)
                } else {
                    String::new()
                }
            })
            .label_formatter(|hover| match hover {
                HoverPosition::NearDataPoint {
                    plot_name, position, ..
                } => Some(format!(
                    "{plot_name}\n{:.0} evaluations\nJ = {:.4}",
                    position.x,
                    10f64.powf(position.y)
                )),
                HoverPosition::Elsewhere { .. } => None,
            });
        let response = show_plot(ui, cheap, plot, |plot| {
            for (algo, r) in &self.session.results {
                let Some(s) = &r.state else { continue };
                let pts: PlotPoints = s
                    .history
                    .iter()
                    .filter(|h| h.best_fitness.is_finite() && h.best_fitness > 0.0)
                    .map(|h| [h.evaluations as f64, h.best_fitness.log10()])
                    .collect();
                plot.line(Line::new(algo_label(*algo), pts).color(color(*algo)).width(2.0));
            }
        });
        if empty {
            ui.painter().text(
                response.response.rect.center(),
                egui::Align2::CENTER_CENTER,
                "No runs yet: press Plan (each algorithm's best cost is drawn as it runs).",
                egui::FontId::proportional(14.0),
                ui.visuals().weak_text_color(),
            );
        }
    }

    fn tracking_plots(&self, ui: &mut egui::Ui) {
        // A live flight's so far (a copy: the flight goes on meanwhile).
        let live = self
            .session
            .live
            .as_ref()
            .filter(|l| l.algo == self.session.shown)
            .map(|l| {
                let s = l.shared();
                (s.report.clone(), s.trace.clone())
            });
        let shown = self.session.results.get(&self.session.shown);
        let (trace, f) = match &live {
            Some((f, trace)) => (Some(trace), Some(f)),
            None => (
                shown.and_then(|r| r.replan.as_ref()),
                shown.and_then(|r| r.flight.as_ref()),
            ),
        };
        let Some(f) = f else {
            ui.label("No flight yet: plan first (the flight is simulated when planning ends).");
            return;
        };
        let t_now = self.playback.t_s;
        let cheap = self.view.is_some();
        let plots: [(&str, &str, &[&str], Series); 5] = [
            ("position error", "m", &["error"], &|r| vec![r.pos_m.distance(r.ref_m)]),
            ("altitude", "m", &["flown", "reference"], &|r| {
                vec![r.pos_m.z, r.ref_m.z]
            }),
            ("mass", "kg", &["mass"], &|r| vec![r.mass_kg]),
            (
                "motor speeds",
                "rad/s",
                &["motor 1", "motor 2", "motor 3", "motor 4"],
                &|r| r.motor_rad_s.to_vec(),
            ),
            ("cumulative energy", "kJ", &["energy"], &|r| vec![r.energy_j / 1e3]),
        ];
        let width = (ui.available_width() / plots.len() as f32 - 8.0).max(120.0);
        let height = (ui.available_height() - 4.0).max(80.0);
        let link = egui::Id::unique("tracking-time");
        ui.horizontal(|ui| {
            for (name, unit, labels, series) in plots {
                ui.vertical(|ui| {
                    ui.label(format!("{name} ({unit})"));
                    let plot = Plot::new(name)
                        .width(width)
                        .height(height - 20.0)
                        .link_axis(link, [true, false])
                        .link_cursor(link, [true, false])
                        .show_axes([true, true]);
                    show_plot(ui, cheap, plot, |plot| {
                        for (pts, label) in split_series(f, series).into_iter().zip(labels) {
                            plot.line(Line::new(*label, PlotPoints::from(pts)).width(1.5));
                        }
                        // Not yet (a live flight) or never: no line, and no NaN in the plot's bounds.
                        if f.hold_time_s.is_finite() {
                            plot.vline(VLine::new("hold", f.hold_time_s).color(egui::Color32::from_rgb(0, 140, 70)));
                        }
                        if f.release_time_s.is_finite() {
                            plot.vline(
                                VLine::new("release", f.release_time_s).color(egui::Color32::from_rgb(200, 60, 0)),
                            );
                        }
                        plot.vline(VLine::new("now", t_now).color(egui::Color32::GRAY));
                        // Replans at their joins: adopted teal, stops red.
                        for e in trace.map_or(&[][..], |t| &t.replans[..]) {
                            let (name, color) = match e.outcome.as_str() {
                                "adopted" | "escape" => ("replan", egui::Color32::from_rgb(0, 150, 150)),
                                "stop" => ("stop", egui::Color32::from_rgb(200, 30, 30)),
                                _ => continue,
                            };
                            plot.vline(
                                VLine::new(name, e.join_t_s)
                                    .color(color)
                                    .style(egui_plot::LineStyle::dashed_dense()),
                            );
                        }
                    });
                });
            }
        });
    }

    fn metrics_table(&self, ui: &mut egui::Ui) {
        if self.session.results.is_empty() {
            ui.label("No results yet: press Plan.");
            return;
        }
        let paper_note = "ours (paper)";
        let known = self.session.map.best_known_m(
            self.session.vehicle.uav_radius_m(),
            ObjectiveWeights::default().safety_margin_m,
        );
        egui::Grid::new("metrics")
            .striped(true)
            .spacing([14.0, 4.0])
            .show(ui, |ui| {
                for h in [
                    "algorithm",
                    "length (m)",
                    "vs best known",
                    "min clearance (m)",
                    "collision-free",
                    "evaluations",
                    "plan time (ms)",
                    "mean error (m)",
                    "RMSE (m)",
                    "mission time (s)",
                    "energy (kJ)",
                    "efficiency (%)",
                ] {
                    ui.strong(h);
                }
                ui.end_row();
                for (algo, r) in &self.session.results {
                    let paper = self.session.map.paper_result(algo.name());
                    ui.colored_label(color(*algo), algo_label(*algo));
                    let pair = |ours: Option<f64>, theirs: Option<f64>, digits: usize| match (ours, theirs) {
                        (Some(o), Some(t)) => format!("{o:.digits$} ({t:.digits$})"),
                        (Some(o), None) => format!("{o:.digits$}"),
                        (None, Some(t)) => format!("- ({t:.digits$})"),
                        (None, None) => "-".into(),
                    };
                    let s = r.summary.as_ref();
                    let fl: Option<&FlightReport> = r.flight.as_ref();
                    ui.label(pair(s.map(|s| s.length_m), paper.map(|p| p.path_length_m), 2));
                    ui.label(match (s, known) {
                        (Some(s), Some(k)) => format!("{:+.2} %", (s.length_m / k - 1.0) * 100.0),
                        _ => "-".into(),
                    });
                    ui.label(pair(s.map(|s| s.min_clearance_m), None, 3));
                    ui.label(match s {
                        Some(s) if s.collision_free => "yes",
                        Some(_) => "NO",
                        None => "-",
                    });
                    ui.label(
                        r.state
                            .as_ref()
                            .map_or("-".into(), |st| format!("{}/{}", st.evaluations, st.budget)),
                    );
                    ui.label(r.plan_ms.map_or("-".into(), |ms| format!("{ms:.0}")));
                    ui.label(pair(fl.map(|f| f.mean_error_m), paper.map(|p| p.rmse_m), 3));
                    ui.label(pair(fl.map(|f| f.rmse_m), None, 3));
                    ui.label(pair(fl.map(|f| f.mission_time_s), paper.map(|p| p.mission_time_s), 1));
                    ui.label(pair(fl.map(|f| f.energy_j / 1e3), None, 2));
                    ui.label(pair(
                        fl.map(|f| f.energy_efficiency_pct),
                        paper.map(|p| p.energy_efficiency_pct),
                        2,
                    ));
                    ui.end_row();
                }
            });
        let known_note = match known {
            Some(k) => format!("best-known path {k:.2} m (stored in the map; an edit drops it)"),
            None => "no best-known path for this map".into(),
        };
        ui.label(
            egui::RichText::new(format!(
                "Cells read {paper_note}; {known_note}. The paper's \"RMSE\" is Eq. 52 as printed, a mean error; \
                 its published waypoints cut into its own obstacles (see docs/explanation/paper-notes.md)."
            ))
            .small(),
        );
    }
}

/// Grid marks of the log cost axis (values are log10 J): the ticks of
/// [`log_ticks`] in view, decades drawn strongest, 2 and 5 next. When the view
/// spans too little for three of them (zoomed in), egui's own log spacer
/// subdivides further.
fn cost_grid_marks(input: GridInput) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    let mut marks = Vec::new();
    if lo.is_finite() && hi.is_finite() && hi > lo && hi - lo < 30.0 {
        marks = log_ticks(10f64.powf(lo), 10f64.powf(hi))
            .into_iter()
            .map(|t| GridMark {
                value: t.value.log10(),
                step_size: match t.mantissa {
                    1 => 1.0,
                    2 | 5 => 0.3,
                    _ => 0.1,
                },
            })
            .collect();
    }
    if marks.len() < 3 {
        return log_grid_spacer(10)(input);
    }
    marks
}

type Series<'a> = &'a dyn Fn(&TelemetryRow) -> Vec<f64>;

/// One point list per component of `series` over the flight.
fn split_series(f: &FlightReport, series: Series<'_>) -> Vec<Vec<[f64; 2]>> {
    let mut out: Vec<Vec<[f64; 2]>> = Vec::new();
    for r in &f.telemetry {
        for (k, v) in series(r).into_iter().enumerate() {
            if out.len() <= k {
                out.push(Vec::with_capacity(f.telemetry.len()));
            }
            out[k].push([r.t_s, v]);
        }
    }
    out
}
