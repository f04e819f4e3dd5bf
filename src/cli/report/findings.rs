//! The report's findings: what the paper claims, what we measure at equal
//! budgets, and why (each algorithm on every map moved as a whole).

use anyhow::Result;
use glam::DVec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::{PlanningProblem, plan};
use quadplan::stats::median;

use super::doc::Doc;
use super::{ReportData, group};
use crate::cli::common::problem_for;

/// The moves of the translation test: far from the origin in every axis, and
/// towards negative x and y with the ground kept.
pub const OFFSETS_M: [[f64; 3]; 2] = [[200.0, 200.0, 200.0], [-50.0, -50.0, 0.0]];

/// One algorithm's median planned length on a map and on the same map moved.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TranslationRow {
    /// Map label.
    pub map: String,
    /// Algorithm.
    pub algo: String,
    /// The move (m).
    pub offset_m: [f64; 3],
    /// Median planned length on the map as it is (m).
    pub median_m: f64,
    /// Median planned length on the moved map (m).
    pub median_moved_m: f64,
}

/// Plans every algorithm at seeds 1..=runs on every map moved by each of [`OFFSETS_M`].
pub fn translation_rows(
    data: &ReportData,
    maps: &[(String, PlanningProblem)],
    vehicle: &quadplan::model::VehicleParams,
) -> Result<Vec<TranslationRow>> {
    // Each moved map is built once; the jobs borrow it.
    let mut moved_maps = Vec::new();
    for offset in OFFSETS_M {
        for (label, problem) in maps {
            let moved = problem_for(problem.map().translated(DVec3::from_array(offset)), vehicle)?;
            moved_maps.push((label, offset, moved));
        }
    }
    let jobs: Vec<_> = moved_maps
        .iter()
        .flat_map(|(label, offset, moved)| Algorithm::ALL.map(|algo| (*label, algo, offset, moved)))
        .collect();
    jobs.par_iter()
        .map(|&(label, algo, offset, moved)| -> Result<TranslationRow> {
            let lengths = (1..=data.runs)
                .map(|seed| -> Result<f64> {
                    let config = OptimizerConfig::new(algo)
                        .agents(data.agents)
                        .iterations(data.iterations)
                        .seed(seed)
                        .parallel(false);
                    Ok(plan(moved, config, None)?.summary.length_m)
                })
                .collect::<Result<Vec<_>>>()?;
            let original: Vec<f64> = group(&data.results, label, algo.name())
                .iter()
                .map(|r| r.path_length_m)
                .collect();
            Ok(TranslationRow {
                map: label.clone(),
                algo: algo.name().to_string(),
                offset_m: *offset,
                median_m: median(&original),
                median_moved_m: median(&lengths),
            })
        })
        .collect()
}

/// Writes the findings section and the translation table.
pub fn write_findings(doc: &mut Doc, data: &ReportData, maps: &[(String, PlanningProblem)]) {
    doc.heading(2, "Findings");
    let mut lines = Vec::new();
    for (label, problem) in maps {
        let Some(known) = problem.best_known_m() else { continue };
        let gaps: Vec<String> = Algorithm::ALL
            .iter()
            .filter_map(|a| {
                let v: Vec<f64> = group(&data.results, label, a.name())
                    .iter()
                    .map(|r| r.path_length_m)
                    .collect();
                (!v.is_empty()).then(|| format!("{} {:+.1} %", a.name(), (median(&v) / known - 1.0) * 100.0))
            })
            .collect();
        lines.push(format!("{label} ({known:.2} m): {}", gaps.join(", ")));
    }
    doc.para(
        "The paper claims that its hybrid HHO-GWO plans the shortest path on all three maps (its Tables 2-4, \
         single runs). Measured here at equal budgets, the median planned length of each algorithm against the \
         map's best-known path is:",
    );
    for l in &lines {
        doc.para(l);
    }
    doc.para(
        "Why: the original update rules of GWO and HHO are not translation-invariant. GWO's move \
         X = x_leader - A |C x_leader - x| and HHO's exploration and besiege steps scale with the coordinates \
         themselves, which pulls the agents towards the origin of the coordinate system; here the box's lower \
         corner holds the ground, so their free waypoints collect near z = 0. The table below plans every \
         algorithm on each map and on the same map moved as a whole (obstacles, mission points, bounds). \
         A translation-invariant method (PSO, CMA-ES) gives the same medians up to seed noise; GWO and HHO \
         change. The recommended planner, IPOP-CMA-ES, is not one of the paper's algorithms: it is a published \
         method without this bias, and the default of the program.",
    );
    let rows: Vec<Vec<String>> = data
        .translation
        .iter()
        .map(|t| {
            vec![
                t.map.clone(),
                t.algo.clone(),
                format!("({}, {}, {})", t.offset_m[0], t.offset_m[1], t.offset_m[2]),
                format!("{:.2}", t.median_m),
                format!("{:.2}", t.median_moved_m),
                format!("{:+.2} %", (t.median_moved_m / t.median_m - 1.0) * 100.0),
            ]
        })
        .collect();
    doc.heading(3, "Translation test (the same maps moved as a whole)");
    doc.table(
        &["map", "algo", "moved by (m)", "median m", "median moved m", "change"],
        &rows,
    );
}
