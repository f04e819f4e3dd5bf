//! The report's figures: convergence, box plots, the robustness CDFs, the
//! tracking and energy of the best hybrid flight, and the 3D renders.

use anyhow::Result;

use quadplan::model::VehicleParams;
use quadplan::optim::Algorithm;
use quadplan::planning::PlanningProblem;

use super::{ReportData, best, group, plots, plots_flight, renders, robustness};
use crate::cli::common::fly_seeded;

pub fn make_images(
    out: &std::path::Path,
    data: &ReportData,
    maps: &[(String, PlanningProblem)],
    vehicle: &VehicleParams,
) -> Result<Vec<(String, String)>> {
    let mut images = Vec::new();
    for (label, _) in maps {
        let file = format!("convergence_{label}.png");
        plots::convergence(&out.join(&file), data, label)?;
        images.push((file, format!("Convergence on {label}: median best cost per evaluation across seeds, band = inter-quartile range (log axis)")));
    }
    let labels: Vec<String> = maps.iter().map(|(l, _)| l.clone()).collect();
    let known: Vec<Option<f64>> = maps.iter().map(|(_, p)| p.best_known_m()).collect();
    plots::boxes(
        &out.join("box_path_length.png"),
        data,
        &labels,
        "planned length (m)",
        |r| r.path_length_m,
        &known,
    )?;
    images.push((
        "box_path_length.png".into(),
        "Planned path length per algorithm and map, across seeds; dashed: the map's best-known path".into(),
    ));
    plots::boxes(
        &out.join("box_tracking_error.png"),
        data,
        &labels,
        "mean tracking error (m)",
        |r| r.flown().mean_error_m,
        &[],
    )?;
    images.push((
        "box_tracking_error.png".into(),
        "Mean tracking error per algorithm and map, across seeds".into(),
    ));
    if !data.robustness.is_empty() {
        for (label, _) in maps {
            let file = format!("robust_clearance_cdf_{label}.png");
            robustness::cdf_plot(&out.join(&file), &data.robustness, label)?;
            images.push((
                file,
                format!(
                    "Minimum clearance of every robustness flight on {label} under the {} wind (CDF per algorithm; \
                     left of the black line: a collision)",
                    robustness::PRESET
                ),
            ));
        }
    }
    // The best hybrid flight on the first map, flown again for its telemetry (deterministic).
    let (label, problem) = &maps[0];
    let hybrid = Algorithm::HhoGwo.name();
    if let Some(b) = best(&group(&data.results, label, hybrid)) {
        let flight = fly_seeded(problem, vehicle, &b.waypoints(), b.seed)?;
        plots_flight::tracking(&out.join("tracking_error.png"), &flight)?;
        images.push((
            "tracking_error.png".into(),
            format!(
                "Tracking error over time, best hybrid flight on {label} (seed {}); hold and release marked",
                b.seed
            ),
        ));
        plots_flight::mass_energy(&out.join("mass_energy.png"), &flight)?;
        images.push((
            "mass_energy.png".into(),
            format!("Mass and cumulative energy over time, the same flight on {label}"),
        ));
    }
    images.extend(renders::render_all(out, data, maps, vehicle)?);
    Ok(images)
}
