//! The report's findings: what the paper claims, what we measure at equal
//! budgets, and why (each algorithm on every map moved as a whole).

use quadplan::optim::Algorithm;
use quadplan::planning::PlanningProblem;
use quadplan::stats::median;

use super::doc::Doc;
use super::{ReportData, group};

/// The moves of the translation test: far from the origin in every axis, and
/// towards negative x and y with the ground kept.
pub const OFFSETS_M: [[f64; 3]; 2] = [[200.0, 200.0, 200.0], [-50.0, -50.0, 0.0]];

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
         change. The recommended planner, cooperative CMA-ES restarted first from the routes of \
         probabilistic roadmaps, is not one of the paper's algorithms: it is built from published methods \
         without this bias, and it is the default of the program.",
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
