//! The report's robustness section: every plan of the report's seeds flown
//! again under the `moderate` wind preset, a few flights each with their own
//! noise and turbulence seeds; per map and algorithm, P(collision) with its
//! 95 % interval, the minimum-clearance spread and the margin needed, and one
//! CDF plot of the minimum clearance per map.

use std::path::Path;

use anyhow::Result;
use plotters::prelude::*;

use quadplan::experiment::RobustRow;
use quadplan::optim::Algorithm;

use super::doc::Doc;
use super::plots::{FONT, H, W, color, err, legend, save};

/// The wind of the section.
pub const PRESET: &str = "moderate";

/// The row of `map` and `algo`, if flown.
pub fn row<'a>(rows: &'a [RobustRow], map: &str, algo: &str) -> Option<&'a RobustRow> {
    rows.iter().find(|r| r.map == map && r.algo == algo)
}

/// P(collision) as the summary table shows it: "0.020 [0.006, 0.070]".
pub fn p_collision_cell(rows: &[RobustRow], map: &str, algo: &str) -> String {
    row(rows, map, algo).map_or("-".into(), |r| {
        let p = &r.robustness.collision;
        format!("{:.3} [{:.3}, {:.3}]", p.estimate, p.ci95_lo, p.ci95_hi)
    })
}

/// The section's text and table.
pub fn write_section(doc: &mut Doc, rows: &[RobustRow], flights_per_plan: usize) {
    doc.heading(2, &format!("Robustness under the {PRESET} wind preset"));
    doc.para(&format!(
        "Every plan above (one per seed) flown {flights_per_plan} more times under the {PRESET} preset: \
         MIL-HDBK-1797 low-altitude Dryden turbulence with W20 = 30 knots (15.4 m/s) and that mean wind along +x, \
         each flight with its own sensor-noise and turbulence seed. P(collision) counts flights that touched an \
         obstacle or the ground, with a 95 % Wilson interval. The margin needed is the 99th percentile of the \
         clearance each flight lost against its own plan: a plan with at least that much clearance keeps \
         P(collision) <= 1 % in this wind, so it is the safety_margin_m to plan with."
    ));
    let table: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let s = &r.robustness;
            vec![
                r.map.clone(),
                r.algo.clone(),
                format!("{} x {flights_per_plan}", r.plans),
                format!(
                    "{:.3} [{:.3}, {:.3}]",
                    s.collision.estimate, s.collision.ci95_lo, s.collision.ci95_hi
                ),
                format!(
                    "{:.3} / {:.3} / {:.3} / {:.3}",
                    s.min_clearance_m.min, s.min_clearance_m.p1, s.min_clearance_m.p5, s.min_clearance_m.median
                ),
                format!("{:.3}", s.planned_clearance_m),
                format!("{:.3}", s.mean_error_m.median),
                format!("{:.3}", s.margin_needed_m),
                format!("{:.2}", s.suggested_safety_margin_m),
            ]
        })
        .collect();
    doc.table(
        &[
            "map",
            "algo",
            "flights (plans x each)",
            "P(collision) [95 % CI]",
            "min clearance m: min / p1 / p5 / median",
            "planned clearance m (median)",
            "mean error m (median)",
            "margin needed m",
            "suggested safety_margin_m",
        ],
        &table,
    );
}

/// The CDF of the minimum clearance per algorithm on `map`, with the collision line at 0.
pub fn cdf_plot(path: &Path, rows: &[RobustRow], map: &str) -> Result<()> {
    let curves: Vec<(Algorithm, &RobustRow)> = Algorithm::ALL
        .into_iter()
        .filter_map(|a| row(rows, map, a.name()).map(|r| (a, r)))
        .filter(|(_, r)| !r.min_clearances_m.is_empty())
        .collect();
    let finite = curves
        .iter()
        .flat_map(|(_, r)| r.min_clearances_m.iter().copied())
        .filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((0f64, 0.1f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let pad = 0.05 * (hi - lo);
    save(path, (W, H), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!("Minimum clearance under {PRESET} wind on {map} (CDF over flights)"),
                (FONT, 28),
            )
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d((lo - pad)..(hi + pad), 0f64..1.0)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("minimum clearance of a flight (m)")
            .y_desc("fraction of flights")
            .label_style((FONT, 18))
            .axis_desc_style((FONT, 20))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new([(0.0, 0.0), (0.0, 1.0)], BLACK.stroke_width(2)))
            .map_err(err)?
            .label("collision (0 m)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BLACK.stroke_width(2)));
        for (a, r) in &curves {
            let c = color(*a);
            let n = r.min_clearances_m.len() as f64;
            let steps = r
                .min_clearances_m
                .iter()
                .enumerate()
                .flat_map(|(i, v)| [(*v, i as f64 / n), (*v, (i + 1) as f64 / n)]);
            chart
                .draw_series(LineSeries::new(steps, c.stroke_width(3)))
                .map_err(err)?
                .label(a.name())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3)));
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft, 20)?;
        Ok(())
    })
}
