//! The report's charts, drawn with plotters into an RGB buffer and saved as
//! PNG: convergence (median and inter-quartile band, log axis), box plots per
//! algorithm and map, tracking error over time, mass and cumulative energy.

use std::path::Path;
use std::sync::Once;

use anyhow::{Result, anyhow};
use plotters::prelude::*;

use quadplan::optim::Algorithm;
use quadplan::scene::palette::algorithm_rgb;
use quadplan::stats::{BoxStats, quantile};
use quadplan::ticks::{log_ticks, plain_number};

use super::{Record, ReportData, group};

pub(super) const W: u32 = 1200;
pub(super) const H: u32 = 700;
pub(super) const FONT: &str = "sans-serif";

pub(super) fn color(a: Algorithm) -> RGBColor {
    let [r, g, b] = algorithm_rgb(a);
    RGBColor(r, g, b)
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // egui's embedded Ubuntu Light: no system fonts needed.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT);
    });
}

/// Draws with `draw` on a white W x H canvas and saves the PNG.
pub(super) fn save(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<()>,
) -> Result<()> {
    register_font();
    let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        draw(&root)?;
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    let img = image::RgbImage::from_raw(size.0, size.1, buf).ok_or_else(|| anyhow!("bad plot buffer"))?;
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)?;
    quadplan::fsio::write_atomic(path, &png).map_err(|e| anyhow!("cannot write {}: {e}", path.display()))?;
    Ok(())
}

/// The charts' one legend style: a white, black-framed box at `position`.
pub(super) fn legend<'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, BitMapBackend<'a>, CT>,
    position: SeriesLabelPosition,
    font_px: u32,
) -> Result<()> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font((FONT, font_px))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()
        .map_err(err)?;
    Ok(())
}

pub(super) fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("plot: {e}")
}

/// Best cost at `evals` in a history of (evaluations, best): the last record at or before it.
pub(super) fn best_at(history: &[(usize, f64)], evals: usize) -> f64 {
    history
        .iter()
        .take_while(|(e, _)| *e <= evals)
        .last()
        .or(history.first())
        .map_or(f64::NAN, |h| h.1)
}

/// A tick label of the report's charts: up to three decimals, no trailing zeros.
fn tick_label(v: f64) -> String {
    plain_number(v, 3)
}

/// Median and inter-quartile band of best cost per evaluation, per algorithm, on one map.
pub fn convergence(path: &Path, data: &ReportData, map: &str) -> Result<()> {
    let budget = data.agents * (data.iterations + 1);
    let grid: Vec<usize> = (0..=200)
        .map(|k| data.agents + (budget - data.agents) * k / 200)
        .collect();
    let mut curves = Vec::new();
    let (mut lo, mut hi) = (f64::INFINITY, 0f64);
    for a in Algorithm::ALL {
        let g = group(&data.results, map, a.name());
        if g.is_empty() {
            continue;
        }
        let rows: Vec<(f64, f64, f64, f64)> = grid
            .iter()
            .map(|&e| {
                let v: Vec<f64> = g.iter().map(|r| best_at(&r.convergence, e)).collect();
                (e as f64, quantile(&v, 0.25), quantile(&v, 0.5), quantile(&v, 0.75))
            })
            .collect();
        for r in &rows {
            lo = lo.min(r.1);
            hi = hi.max(r.3);
        }
        curves.push((a, rows));
    }
    let lo = (lo * 0.95).max(1e-9);
    let hi = (hi * 1.05).max(lo * 1.01);
    let ticks = log_ticks(lo, hi);
    let bold: Vec<f64> = ticks.iter().filter(|t| t.labelled()).map(|t| t.value).collect();
    let light: Vec<f64> = ticks.iter().filter(|t| !t.labelled()).map(|t| t.value).collect();
    save(path, (W, H), |root| {
        let y_axis = (lo..hi).log_scale().with_key_points(bold).with_light_points(light);
        let mut chart = ChartBuilder::on(root)
            .caption(format!("Convergence on {map} ({} seeds)", data.runs), (FONT, 28))
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(0f64..budget as f64, y_axis)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("objective evaluations")
            .y_desc("best cost J (log)")
            .x_label_formatter(&|x| tick_label(*x))
            .y_label_formatter(&|y| tick_label(*y))
            .label_style((FONT, 18))
            .axis_desc_style((FONT, 20))
            .draw()
            .map_err(err)?;
        for (a, rows) in &curves {
            let c = color(*a);
            let mut band: Vec<(f64, f64)> = rows.iter().map(|r| (r.0, r.3)).collect();
            band.extend(rows.iter().rev().map(|r| (r.0, r.1)));
            chart
                .draw_series(std::iter::once(Polygon::new(band, c.mix(0.18))))
                .map_err(err)?;
            chart
                .draw_series(LineSeries::new(rows.iter().map(|r| (r.0, r.2)), c.stroke_width(3)))
                .map_err(err)?
                .label(a.name())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3)));
        }
        legend(&mut chart, SeriesLabelPosition::MiddleRight, 20)?;
        Ok(())
    })
}

/// Draws a legend (a colour swatch and a name per entry) into the top-left
/// corner of a rendered picture.
pub fn legend_onto(img: &mut image::RgbaImage, entries: &[(&str, [u8; 3])]) -> Result<()> {
    register_font();
    let (w, h) = img.dimensions();
    let mut buf: Vec<u8> = img.pixels().flat_map(|p| [p[0], p[1], p[2]]).collect();
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let row = 30;
        let (x0, y0) = (16, 16);
        let box_h = row * entries.len() as i32 + 8;
        root.draw(&Rectangle::new(
            [(x0, y0), (x0 + 190, y0 + box_h)],
            WHITE.mix(0.85).filled(),
        ))
        .map_err(err)?;
        root.draw(&Rectangle::new(
            [(x0, y0), (x0 + 190, y0 + box_h)],
            BLACK.stroke_width(1),
        ))
        .map_err(err)?;
        for (k, (name, [r, g, b])) in entries.iter().enumerate() {
            let y = y0 + 8 + row * k as i32;
            let c = RGBColor(*r, *g, *b);
            root.draw(&Rectangle::new([(x0 + 10, y + 10), (x0 + 44, y + 16)], c.filled()))
                .map_err(err)?;
            root.draw(&Text::new(
                name.to_string(),
                (x0 + 54, y),
                (FONT, 22).into_font().color(&BLACK),
            ))
            .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    for (p, rgb) in img.pixels_mut().zip(buf.chunks_exact(3)) {
        p.0 = [rgb[0], rgb[1], rgb[2], p[3]];
    }
    Ok(())
}

/// Tukey box plots of `value` per algorithm, one panel per map: box from the
/// lower to the upper quartile, median line, whiskers to the most extreme runs
/// within 1.5 IQR of the box, and every run beyond them as a circle.
/// (plotters' `Boxplot` draws its whiskers at the fences themselves, past the
/// data, and drops the outliers, so the boxes are drawn here.) `reference`
/// holds, per map, a value drawn as a dashed line across the panel (the
/// best-known length), or `None`.
pub fn boxes(
    path: &Path,
    data: &ReportData,
    maps: &[String],
    what: &str,
    value: fn(&Record) -> f64,
    reference: &[Option<f64>],
) -> Result<()> {
    const HALF_W: f64 = 0.22;
    save(path, (W, H), |root| {
        let panels = root.split_evenly((1, maps.len().max(1)));
        for (k, (panel, map)) in panels.iter().zip(maps).enumerate() {
            let reference = reference.get(k).copied().flatten();
            let mut all: Vec<f64> = reference.into_iter().collect();
            let mut stats = Vec::new();
            for a in Algorithm::ALL {
                let v: Vec<f64> = group(&data.results, map, a.name()).iter().map(|r| value(r)).collect();
                if let Some(b) = BoxStats::tukey(&v) {
                    all.extend(v.iter().copied().filter(|x| x.is_finite()));
                    stats.push((a, b));
                }
            }
            if stats.is_empty() {
                continue;
            }
            let lo = all.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = all.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let pad = ((hi - lo) * 0.08).max(1e-3);
            let names: Vec<&str> = stats.iter().map(|(a, _)| a.name()).collect();
            let x_axis = -0.5..names.len() as f64 - 0.5;
            let mut chart = ChartBuilder::on(panel)
                .caption(map, (FONT, 24))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(x_axis, (lo - pad)..(hi + pad))
                .map_err(err)?;
            chart
                .configure_mesh()
                .disable_x_mesh()
                .x_labels(names.len())
                .x_label_formatter(&|x| {
                    // One label per box, at its integer position.
                    let i = x.round();
                    let on_box = (x - i).abs() < 1e-6 && i >= 0.0;
                    names
                        .get(i as usize)
                        .filter(|_| on_box)
                        .map_or(String::new(), |n| n.to_string())
                })
                .y_label_formatter(&|y| tick_label(*y))
                .y_desc(what)
                .label_style((FONT, 16))
                .axis_desc_style((FONT, 18))
                .draw()
                .map_err(err)?;
            for (i, (a, b)) in stats.iter().enumerate() {
                let (x, c) = (i as f64, color(*a));
                let line = |p: Vec<(f64, f64)>, w: u32| PathElement::new(p, c.stroke_width(w));
                let cap = HALF_W * 0.5;
                chart
                    .draw_series([
                        Rectangle::new([(x - HALF_W, b.q1), (x + HALF_W, b.q3)], c.mix(0.15).filled()),
                        Rectangle::new([(x - HALF_W, b.q1), (x + HALF_W, b.q3)], c.stroke_width(2)),
                    ])
                    .map_err(err)?;
                chart
                    .draw_series([
                        line(vec![(x - HALF_W, b.median), (x + HALF_W, b.median)], 3),
                        line(vec![(x, b.q3), (x, b.whisker_hi)], 2),
                        line(vec![(x, b.q1), (x, b.whisker_lo)], 2),
                        line(vec![(x - cap, b.whisker_hi), (x + cap, b.whisker_hi)], 2),
                        line(vec![(x - cap, b.whisker_lo), (x + cap, b.whisker_lo)], 2),
                    ])
                    .map_err(err)?;
                chart
                    .draw_series(b.outliers.iter().map(|v| Circle::new((x, *v), 4, c.stroke_width(2))))
                    .map_err(err)?;
            }
            if let Some(y) = reference {
                let x_end = names.len() as f64 - 0.5;
                let dashes = (0..40).map(|i| {
                    let x = -0.5 + (x_end + 0.5) * i as f64 / 40.0;
                    PathElement::new(vec![(x, y), (x + (x_end + 0.5) / 80.0, y)], BLACK.stroke_width(2))
                });
                chart
                    .draw_series(dashes)
                    .map_err(err)?
                    .label(format!("best known {y:.2}"))
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
                legend(&mut chart, SeriesLabelPosition::UpperRight, 16)?;
            }
        }
        Ok(())
    })
}
