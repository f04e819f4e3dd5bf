//! The report's flight charts: tracking error over time and mass with
//! cumulative energy, hold and release marked.

use std::path::Path;

use anyhow::Result;
use plotters::prelude::*;

use quadplan::sim::FlightReport;

use super::plots::{FONT, H, W, err, legend, save};

fn hold_release(
    chart: &mut ChartContext<
        '_,
        BitMapBackend<'_>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    f: &FlightReport,
    y: (f64, f64),
) -> Result<()> {
    for (t, name, c) in [
        (f.hold_time_s, "hold (pick-up)", RGBColor(0, 140, 70)),
        (f.release_time_s, "release", RGBColor(200, 60, 0)),
    ] {
        chart
            .draw_series(LineSeries::new([(t, y.0), (t, y.1)], c.stroke_width(2)))
            .map_err(err)?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(2)));
    }
    Ok(())
}

/// Tracking error over time of one flight, hold and release marked.
pub fn tracking(path: &Path, f: &FlightReport) -> Result<()> {
    let pts: Vec<(f64, f64)> = f.telemetry.iter().map(|r| (r.t_s, r.pos_m.distance(r.ref_m))).collect();
    let t_end = pts.last().map_or(1.0, |p| p.0);
    let e_max = pts.iter().map(|p| p.1).fold(0.0, f64::max).max(1e-3) * 1.1;
    save(path, (W, H), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption("Tracking error over time", (FONT, 28))
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(0f64..t_end, 0f64..e_max)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc("position error (m)")
            .label_style((FONT, 18))
            .axis_desc_style((FONT, 20))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new(
                pts.iter().copied(),
                RGBColor(33, 102, 172).stroke_width(2),
            ))
            .map_err(err)?
            .label("|p - p_ref|")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], RGBColor(33, 102, 172).stroke_width(2)));
        hold_release(&mut chart, f, (0.0, e_max))?;
        legend(&mut chart, SeriesLabelPosition::UpperLeft, 20)?;
        Ok(())
    })
}

/// One panel of a stacked chart: area, title, axis label, value, legend corner.
type Panel<'a, 'b> = (
    &'a DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>,
    &'static str,
    &'static str,
    fn(&quadplan::sim::TelemetryRow) -> f64,
    SeriesLabelPosition,
);

/// Mass (top) and cumulative energy (bottom) over time of one flight.
pub fn mass_energy(path: &Path, f: &FlightReport) -> Result<()> {
    let t_end = f.telemetry.last().map_or(1.0, |r| r.t_s);
    save(path, (W, H), |root| {
        let (top, bottom) = root.split_vertically(H / 2);
        let series: [Panel<'_, '_>; 2] = [
            (
                &top,
                "Mass",
                "mass (kg)",
                |r| r.mass_kg,
                SeriesLabelPosition::MiddleLeft,
            ),
            (
                &bottom,
                "Cumulative energy",
                "energy (kJ)",
                |r| r.energy_j / 1e3,
                SeriesLabelPosition::LowerRight,
            ),
        ];
        for (area, title, desc, v, legend_at) in series {
            let pts: Vec<(f64, f64)> = f.telemetry.iter().map(|r| (r.t_s, v(r))).collect();
            let lo = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
            let hi = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
            let pad = ((hi - lo) * 0.1).max(0.1);
            let mut chart = ChartBuilder::on(area)
                .caption(title, (FONT, 24))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(80)
                .build_cartesian_2d(0f64..t_end, (lo - pad)..(hi + pad))
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc("time (s)")
                .y_desc(desc)
                .label_style((FONT, 16))
                .axis_desc_style((FONT, 18))
                .draw()
                .map_err(err)?;
            chart
                .draw_series(LineSeries::new(
                    pts.iter().copied(),
                    RGBColor(33, 102, 172).stroke_width(2),
                ))
                .map_err(err)?;
            hold_release(&mut chart, f, (lo - pad, hi + pad))?;
            legend(&mut chart, legend_at, 16)?;
        }
        Ok(())
    })
}
