//! The Robustness tab: P(collision) with its 95 % interval, the margin
//! needed, and a histogram of the minimum clearance over the study's flights.

use eframe::egui;
use egui_plot::{Bar, BarChart, Plot, VLine};

use super::QuadplanApp;
use super::robust_job::FLIGHTS;

/// Histogram bin width of the clearance (m).
const BIN_M: f64 = 0.01;

impl QuadplanApp {
    pub(super) fn robustness_panel(&mut self, ui: &mut egui::Ui) {
        if let Some(done) = self.session.robustness_progress() {
            ui.label(format!(
                "Flying the plan {FLIGHTS} times under {} wind: {done} done...",
                self.session.settings.wind
            ));
            return;
        }
        let Some((algo, result)) = &self.session.robustness else {
            ui.label(format!(
                "Press \"Robustness ({FLIGHTS} flights)\" in the Flight section: the shown plan is flown under \
                 {FLIGHTS} independent sensor-noise and turbulence seeds with the chosen wind."
            ));
            return;
        };
        if let Some(e) = &result.error {
            ui.colored_label(egui::Color32::from_rgb(200, 30, 30), format!("The study failed: {e}"));
            return;
        }
        let Some(r) = &result.summary else { return };
        ui.label(format!(
            "{algo}, {} flights, {} wind: P(collision) {:.3} (95 % Wilson {:.3} .. {:.3}); min clearance \
             min {:.3} / p1 {:.3} / p5 {:.3} / median {:.3} m (planned {:.3} m); margin needed {:.3} m \
             (plan with safety_margin_m >= {:.2} for P <= 1 %); mean tracking error median {:.3} m",
            r.flights,
            self.session.settings.wind,
            r.collision.estimate,
            r.collision.ci95_lo,
            r.collision.ci95_hi,
            r.min_clearance_m.min,
            r.min_clearance_m.p1,
            r.min_clearance_m.p5,
            r.min_clearance_m.median,
            r.planned_clearance_m,
            r.margin_needed_m,
            r.suggested_safety_margin_m,
            r.mean_error_m.median,
        ));
        let mut counts = std::collections::BTreeMap::<i64, usize>::new();
        for o in &result.outcomes {
            if o.min_clearance_m.is_finite() {
                *counts.entry((o.min_clearance_m / BIN_M).floor() as i64).or_default() += 1;
            }
        }
        let bars: Vec<Bar> = counts
            .into_iter()
            .map(|(bin, n)| {
                let centre = (bin as f64 + 0.5) * BIN_M;
                let bar = Bar::new(centre, n as f64).width(BIN_M * 0.95);
                if centre < 0.0 {
                    bar.fill(egui::Color32::from_rgb(200, 40, 40))
                } else {
                    bar.fill(egui::Color32::from_rgb(33, 102, 172))
                }
            })
            .collect();
        let plot = Plot::new("robustness")
            .x_axis_label("minimum clearance per flight (m)")
            .y_axis_label("flights")
            .include_x(0.0)
            .include_y(0.0);
        super::results::show_plot(ui, self.view.is_some(), plot, |p| {
            p.bar_chart(BarChart::new("flights", bars));
            p.vline(VLine::new("collision (0 m)", 0.0).color(egui::Color32::from_rgb(200, 40, 40)));
            p.vline(VLine::new("planned clearance", r.planned_clearance_m).color(egui::Color32::GRAY));
        });
    }
}
