//! `report --suite DIR`: every algorithm planned on every map of a folder
//! (seeds 1..=runs), ranked per map by its median planned length (a plan
//! that is not collision-free counts as infinitely long), then compared
//! across maps the standard way for optimisers over many problems: mean
//! ranks, Friedman's test and Nemenyi's critical difference, with the
//! critical-difference diagram as a PNG.

use std::path::Path;

use anyhow::{Context, Result};
use plotters::prelude::*;
use serde::Serialize;

use quadplan::experiment::{Problems, Shard, Spec};
use quadplan::model::VehicleParams;
use quadplan::optim::Algorithm;
use quadplan::ranking::{Friedman, friedman, nemenyi_cd, ranks};
use quadplan::stats::median;

use super::ReportArgs;
use super::doc::Doc;
use super::output::{move_into_place, staging_for, write_atomic};
use super::plots::{FONT, color, err, save};
use crate::cli::sweep::{Options, run_jobs, spec_maps};

/// Stands in for the length of a map whose median plan collides (ranks last, ties shared).
const FAILED_M: f64 = 1e12;

/// One map's figures.
#[derive(Clone, Debug, Serialize)]
pub struct SuiteMap {
    /// File name.
    pub map: String,
    /// Difficulty, blocked share and detour, for generated maps.
    pub difficulty: Option<String>,
    /// Share of the straight line blocked.
    pub blocked_fraction: Option<f64>,
    /// Detour of the map's best-known path.
    pub detour_ratio: Option<f64>,
    /// Per algorithm (Algorithm::ALL order): median planned length (m), infinite when most plans collide.
    pub median_length_m: Vec<f64>,
    /// Per algorithm: collision-free plans.
    pub collision_free: Vec<usize>,
    /// Per algorithm: rank on this map (1 = shortest).
    pub rank: Vec<f64>,
}

/// What the suite's results.json holds.
#[derive(Clone, Debug, Serialize)]
pub struct SuiteData {
    /// Algorithms, in column order.
    pub algorithms: Vec<String>,
    /// Seeds per map and algorithm.
    pub runs: u64,
    /// Population size and iterations.
    pub agents: usize,
    /// Iterations.
    pub iterations: usize,
    /// Every map.
    pub maps: Vec<SuiteMap>,
    /// Friedman's test over the maps.
    pub friedman: Friedman,
    /// Nemenyi's critical difference at alpha = 0.05.
    pub critical_difference: f64,
}

/// The map files of the folder, sorted (at least two).
pub(super) fn suite_files(dir: &Path) -> Result<Vec<String>> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .with_context(|| format!("--suite {}: cannot read the folder", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    anyhow::ensure!(
        files.len() >= 2,
        "--suite {}: need at least 2 map files to rank across, found {}",
        dir.display(),
        files.len()
    );
    Ok(files.iter().map(|p| p.display().to_string()).collect())
}

/// Runs `report --suite DIR` (the seed count and budget already checked by
/// `report::run`): plans only, as an experiment over the folder's maps.
pub fn run_suite(args: &ReportArgs, dir: &Path) -> Result<()> {
    let vehicle = VehicleParams::default();
    let mut spec = Spec::new(suite_files(dir)?, &Algorithm::ALL, args.runs, args.agents, args.iters);
    spec.fly = false;
    spec.validate().context("report --suite")?;
    let maps = spec_maps(&spec, &vehicle)?;
    let problems = Problems::new(&spec, maps.clone())?;
    let staging = staging_for(&args.out, args.force)?;
    let out = staging.path().to_path_buf();
    let options = Options {
        timed: false,
        unit: "plans",
    };
    let records = run_jobs(&spec, &problems, Shard::ALL, &[], options, &|_| Ok(()))?;
    // Jobs run map, then algorithm, then seed: each cell is a run of `runs` records.
    let lengths: Vec<f64> = records
        .iter()
        .map(|r| {
            if r.plan_collision_free {
                r.path_length_m
            } else {
                f64::INFINITY
            }
        })
        .collect();
    let per_cell = args.runs as usize;
    let k = Algorithm::ALL.len();
    let mut suite_maps = Vec::new();
    for (m, (label, problem)) in maps.iter().enumerate() {
        let cell = |a: usize| &lengths[(m * k + a) * per_cell..(m * k + a + 1) * per_cell];
        let medians: Vec<f64> = (0..k).map(|a| median(cell(a))).collect();
        let finite: Vec<f64> = medians
            .iter()
            .map(|v| if v.is_finite() { *v } else { FAILED_M })
            .collect();
        let g = problem.map().generated.as_ref();
        suite_maps.push(SuiteMap {
            map: label.clone(),
            difficulty: g.map(|g| g.difficulty.name().to_string()),
            blocked_fraction: g.map(|g| g.blocked_fraction),
            detour_ratio: g.map(|g| g.detour_ratio),
            collision_free: (0..k)
                .map(|a| cell(a).iter().filter(|v| v.is_finite()).count())
                .collect(),
            rank: ranks(&finite),
            median_length_m: medians,
        });
    }
    let table: Vec<Vec<f64>> = suite_maps
        .iter()
        .map(|m| {
            m.median_length_m
                .iter()
                .map(|v| if v.is_finite() { *v } else { FAILED_M })
                .collect()
        })
        .collect();
    let test = friedman(&table).context("the Friedman test needs at least 2 maps")?;
    let cd = nemenyi_cd(k, maps.len()).context("Nemenyi's table covers 2-10 algorithms")?;
    let data = SuiteData {
        algorithms: Algorithm::ALL.iter().map(|a| a.name().to_string()).collect(),
        runs: args.runs,
        agents: args.agents,
        iterations: args.iters,
        maps: suite_maps,
        friedman: test,
        critical_difference: cd,
    };
    write_atomic(&out.join("results.json"), &serde_json::to_string_pretty(&data)?)?;
    cd_diagram(
        &out.join("cd_diagram.png"),
        &data.friedman,
        cd,
        &data.algorithms,
        "maps",
    )?;
    let doc = suite_doc(&data, dir);
    write_atomic(&out.join("index.md"), doc.markdown())?;
    write_atomic(&out.join("index.html"), &doc.html_page("quadplan suite ranking"))?;
    move_into_place(staging, &args.out)?;
    summary!(
        "wrote {} (index.md, index.html, results.json, cd_diagram.png)",
        args.out.display()
    );
    Ok(())
}

fn suite_doc(data: &SuiteData, dir: &Path) -> Doc {
    let mut doc = Doc::default();
    let f = &data.friedman;
    doc.heading(1, "quadplan suite ranking");
    doc.para(&format!(
        "{} maps from {}; {} seeds per map and algorithm, {} agents x {} iterations ({} evaluations each). \
         Per map, the algorithms are ranked by their median planned length over the seeds (1 = shortest; a \
         median plan that is not collision-free ranks last). Across maps: mean ranks, Friedman's test with the \
         tie correction, and Nemenyi's critical difference at alpha = 0.05 (Demšar 2006): two algorithms whose \
         mean ranks differ by less than the CD are not significantly different.",
        f.n,
        dir.display(),
        data.runs,
        data.agents,
        data.iterations,
        data.agents * (data.iterations + 1)
    ));
    let mut order: Vec<usize> = (0..f.k).collect();
    order.sort_by(|&a, &b| f.mean_ranks[a].total_cmp(&f.mean_ranks[b]));
    let rows: Vec<Vec<String>> = order
        .iter()
        .map(|&a| {
            let wins = data.maps.iter().filter(|m| m.rank[a] == 1.0).count();
            let free: usize = data.maps.iter().map(|m| m.collision_free[a]).sum();
            vec![
                data.algorithms[a].clone(),
                format!("{:.2}", f.mean_ranks[a]),
                wins.to_string(),
                format!("{free}/{}", data.maps.len() * data.runs as usize),
            ]
        })
        .collect();
    doc.table(
        &["algorithm", "mean rank", "maps ranked first", "collision-free plans"],
        &rows,
    );
    doc.para(&format!(
        "Friedman chi-square {:.3} with {} degrees of freedom, p = {:.3e}. Nemenyi critical difference {:.3} \
         (k = {}, N = {}).",
        f.chi2,
        f.k - 1,
        f.p_value,
        data.critical_difference,
        f.k,
        f.n
    ));
    doc.image("cd_diagram.png", "Critical-difference diagram: mean rank per algorithm (left is better); a bar joins algorithms whose mean ranks differ by less than the CD");
    let mut header = vec![
        "map".to_string(),
        "difficulty".into(),
        "blocked".into(),
        "detour".into(),
    ];
    header.extend(data.algorithms.iter().map(|a| format!("{a} median m (rank)")));
    let rows: Vec<Vec<String>> = data
        .maps
        .iter()
        .map(|m| {
            let mut row = vec![
                m.map.clone(),
                m.difficulty.clone().unwrap_or_else(|| "-".into()),
                m.blocked_fraction.map_or("-".into(), |b| format!("{:.0} %", 100.0 * b)),
                m.detour_ratio.map_or("-".into(), |d| format!("{d:.3}")),
            ];
            for a in 0..m.rank.len() {
                let len = m.median_length_m[a];
                let shown = if len.is_finite() {
                    format!("{len:.2}")
                } else {
                    "collides".into()
                };
                row.push(format!("{shown} ({})", m.rank[a]));
            }
            row
        })
        .collect();
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    doc.table(&header, &rows);
    doc
}

/// The critical-difference diagram: a rank axis from 1 to k, each algorithm
/// (`names`, in [`Algorithm::ALL`]'s order) at its mean rank, bars over the
/// groups within one CD, and the CD's length; `problems` names what was ranked over.
pub(super) fn cd_diagram(path: &Path, f: &Friedman, cd: f64, names: &[String], problems: &str) -> Result<()> {
    let k = f.k as f64;
    let mut order: Vec<usize> = (0..f.k).collect();
    order.sort_by(|&a, &b| f.mean_ranks[a].total_cmp(&f.mean_ranks[b]));
    // Maximal groups of consecutive algorithms (by mean rank) within one CD.
    let mut groups: Vec<(f64, f64)> = Vec::new();
    for i in 0..order.len() {
        let mut j = i;
        while j + 1 < order.len() && f.mean_ranks[order[j + 1]] - f.mean_ranks[order[i]] < cd {
            j += 1;
        }
        let g = (f.mean_ranks[order[i]], f.mean_ranks[order[j]]);
        if j > i && !groups.iter().any(|h| h.0 <= g.0 && g.1 <= h.1) {
            groups.push(g);
        }
    }
    save(path, (1000, 600), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!("Critical difference (Nemenyi, alpha 0.05): {} {problems}", f.n),
                (FONT, 26),
            )
            .margin(30)
            .x_label_area_size(40)
            .build_cartesian_2d(0.7f64..(k + 0.3), 0f64..10.0)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .disable_y_axis()
            .x_labels(f.k)
            .x_desc("mean rank (1 = best)")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .label_style((FONT, 18))
            .axis_desc_style((FONT, 20))
            .draw()
            .map_err(err)?;
        // The CD's length, drawn above the axis.
        chart
            .draw_series(LineSeries::new([(1.0, 9.3), (1.0 + cd, 9.3)], BLACK.stroke_width(3)))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("CD = {cd:.2}"),
                (1.0 + cd + 0.05, 9.55),
                (FONT, 18).into_font(),
            )))
            .map_err(err)?;
        for (slot, &a) in order.iter().enumerate() {
            let r = f.mean_ranks[a];
            let c = color(Algorithm::ALL[a]);
            let y = 7.8 - slot as f64 * 1.3;
            chart
                .draw_series(LineSeries::new([(r, 0.0), (r, y)], c.stroke_width(2)))
                .map_err(err)?;
            chart
                .draw_series(std::iter::once(Circle::new((r, y), 6, c.filled())))
                .map_err(err)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{} {:.2}", names[a], r),
                    (r + 0.06, y + 0.35),
                    (FONT, 20).into_font(),
                )))
                .map_err(err)?;
        }
        for (i, (lo, hi)) in groups.iter().enumerate() {
            let y = 1.0 + 0.6 * i as f64;
            chart
                .draw_series(LineSeries::new([(lo - 0.03, y), (hi + 0.03, y)], BLACK.stroke_width(5)))
                .map_err(err)?;
        }
        Ok(())
    })
}
