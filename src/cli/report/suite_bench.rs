//! `report --suite DIR --objective spso`: every algorithm on every map of a
//! folder of SPSO-family benchmark instances (`maps/suite-sk`), on the
//! benchmark's cost, reported as Shehadeh and Kůdela report optimisers: per
//! instance the best value any run found and each algorithm's mean relative
//! error to it; over the instances the mean of that error, how many
//! instances each algorithm's best run found the best, Friedman's mean ranks
//! of the mean costs with Nemenyi's critical difference and its diagram,
//! Wilcoxon's signed-rank tests of the best-ranked algorithm against each
//! other one, and the convergence of the relative error.

use std::path::Path;

use anyhow::{Context, Result};
use plotters::prelude::*;
use serde::Serialize;

use quadplan::experiment::{Problems, Record, Shard, Spec, SpecObjective};
use quadplan::model::VehicleParams;
use quadplan::optim::Algorithm;
use quadplan::ranking::{Friedman, friedman, nemenyi_cd};
use quadplan::stats::{Wilcoxon, median, wilcoxon_signed_rank};

use super::ReportArgs;
use super::doc::Doc;
use super::output::{move_into_place, staging_for, write_atomic};
use super::plots::{FONT, W, best_at, color, err, legend, save};
use crate::cli::sweep::{Options, run_jobs, spec_maps};

/// Two costs count as the same best within this relative distance.
const SAME_BEST_REL: f64 = 1e-9;

/// One instance's figures.
#[derive(Clone, Debug, Serialize)]
pub struct BenchInstance {
    /// File name.
    pub map: String,
    /// The lowest cost any run of any algorithm found.
    pub best_found: f64,
    /// Per algorithm (Algorithm::ALL order): mean cost over the seeds.
    pub mean_cost: Vec<f64>,
    /// Per algorithm: mean over the seeds of (cost - best found) / |best found|.
    pub mean_relative_error: Vec<f64>,
    /// Per algorithm: runs whose plan has no term at the penalty.
    pub feasible: Vec<usize>,
}

/// What the benchmark suite's results.json holds.
#[derive(Clone, Debug, Serialize)]
pub struct BenchSuiteData {
    /// Algorithms, in column order.
    pub algorithms: Vec<String>,
    /// Seeds per instance and algorithm.
    pub runs: u64,
    /// Population size.
    pub agents: usize,
    /// Iterations.
    pub iterations: usize,
    /// Every instance.
    pub instances: Vec<BenchInstance>,
    /// Per algorithm: the mean over the instances of its mean relative error.
    pub mean_relative_error: Vec<f64>,
    /// Per algorithm: instances where its best run found the best.
    pub best_found: Vec<usize>,
    /// Friedman's test of the mean costs over the instances.
    pub friedman: Friedman,
    /// Nemenyi's critical difference at alpha = 0.05.
    pub critical_difference: f64,
    /// The best-ranked algorithm against each other one (None where equal throughout).
    pub wilcoxon: Vec<Option<Wilcoxon>>,
}

/// Runs the benchmark suite report into `args.out`.
pub fn run_bench_suite(args: &ReportArgs, dir: &Path) -> Result<()> {
    let vehicle = VehicleParams::default();
    let mut spec = Spec::new(
        super::suite::suite_files(dir)?,
        &Algorithm::ALL,
        args.runs,
        args.agents,
        args.iters,
    );
    spec.fly = false;
    spec.convergence = true;
    spec.objective = SpecObjective::Spso;
    spec.validate().context("report --suite --objective spso")?;
    let maps = spec_maps(&spec, &vehicle)?;
    // Every map an instance of a suite, checked before any runs: costs of one kind, all finite.
    if let Some((label, _)) = maps.iter().find(|(_, p)| p.map().benchmark.is_none()) {
        anyhow::bail!(
            "--suite {}: {label} has no [benchmark] table, not a suite instance",
            dir.display()
        );
    }
    let problems = Problems::new(&spec, maps.clone())?;
    let staging = staging_for(&args.out, args.force)?;
    let out = staging.path().to_path_buf();
    let options = Options {
        timed: false,
        unit: "plans",
    };
    let records = run_jobs(&spec, &problems, Shard::ALL, &[], options, &|_| Ok(()))?;
    let per_cell = args.runs as usize;
    let k = Algorithm::ALL.len();
    // Jobs run map, then algorithm, then seed.
    let cell = |m: usize, a: usize| &records[(m * k + a) * per_cell..(m * k + a + 1) * per_cell];
    let mut instances = Vec::new();
    for (m, (label, _)) in maps.iter().enumerate() {
        let best = (0..k)
            .flat_map(|a| cell(m, a))
            .map(|r| r.cost)
            .fold(f64::INFINITY, f64::min);
        instances.push(BenchInstance {
            map: label.clone(),
            best_found: best,
            mean_cost: (0..k).map(|a| mean(cell(m, a).iter().map(|r| r.cost))).collect(),
            mean_relative_error: (0..k)
                .map(|a| mean(cell(m, a).iter().map(|r| (r.cost - best) / best.abs())))
                .collect(),
            feasible: (0..k)
                .map(|a| cell(m, a).iter().filter(|r| r.plan_collision_free).count())
                .collect(),
        });
    }
    let table: Vec<Vec<f64>> = instances.iter().map(|i| i.mean_cost.clone()).collect();
    let test = friedman(&table).context("the Friedman test needs at least 2 instances with finite mean costs")?;
    let cd = nemenyi_cd(k, maps.len()).context("Nemenyi's table covers 2-10 algorithms")?;
    let leader = (0..k)
        .min_by(|&a, &b| test.mean_ranks[a].total_cmp(&test.mean_ranks[b]))
        .expect("five algorithms");
    let column = |a: usize| table.iter().map(|row| row[a]).collect::<Vec<f64>>();
    let data = BenchSuiteData {
        algorithms: Algorithm::ALL.iter().map(|a| a.name().to_string()).collect(),
        runs: args.runs,
        agents: args.agents,
        iterations: args.iters,
        mean_relative_error: (0..k)
            .map(|a| mean(instances.iter().map(|i| i.mean_relative_error[a])))
            .collect(),
        best_found: (0..k)
            .map(|a| {
                (0..maps.len())
                    .filter(|&m| {
                        let own = cell(m, a).iter().map(|r| r.cost).fold(f64::INFINITY, f64::min);
                        own - instances[m].best_found <= SAME_BEST_REL * instances[m].best_found.abs()
                    })
                    .count()
            })
            .collect(),
        wilcoxon: (0..k)
            .map(|a| {
                (a != leader)
                    .then(|| wilcoxon_signed_rank(&column(leader), &column(a)))
                    .flatten()
            })
            .collect(),
        instances,
        friedman: test,
        critical_difference: cd,
    };
    write_atomic(&out.join("results.json"), &serde_json::to_string_pretty(&data)?)?;
    super::suite::cd_diagram(
        &out.join("cd_diagram.png"),
        &data.friedman,
        cd,
        &data.algorithms,
        "instances",
    )?;
    convergence(&out.join("convergence.png"), &data, &records, per_cell)?;
    let doc = bench_doc(&data, dir, leader);
    write_atomic(&out.join("index.md"), doc.markdown())?;
    write_atomic(&out.join("index.html"), &doc.html_page("quadplan benchmark suite"))?;
    move_into_place(staging, &args.out)?;
    summary!(
        "wrote {} (index.md, index.html, results.json, cd_diagram.png, convergence.png)",
        args.out.display()
    );
    Ok(())
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    sum / n as f64
}

fn bench_doc(data: &BenchSuiteData, dir: &Path, leader: usize) -> Doc {
    let mut doc = Doc::default();
    let f = &data.friedman;
    doc.heading(1, "quadplan benchmark suite");
    doc.para(&format!(
        "{} instances from {}; {} seeds per instance and algorithm, {} agents x {} iterations ({} evaluations \
         each), on each instance's own benchmark cost. Per instance: the best value any run found, and each \
         algorithm's mean relative error to it over the seeds. Across the instances: that error's mean, the \
         instances where the algorithm's best run found the best, Friedman's mean ranks of the mean costs \
         (1 = best) with the tie correction, and Nemenyi's critical difference at alpha = 0.05.",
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
            let feasible: usize = data.instances.iter().map(|i| i.feasible[a]).sum();
            vec![
                data.algorithms[a].clone(),
                format!("{:.5}", data.mean_relative_error[a]),
                format!("{}/{}", data.best_found[a], f.n),
                format!("{:.2}", f.mean_ranks[a]),
                format!("{feasible}/{}", f.n * data.runs as usize),
            ]
        })
        .collect();
    doc.table(
        &[
            "algorithm",
            "mean relative error",
            "best found",
            "mean rank",
            "runs without a penalty",
        ],
        &rows,
    );
    doc.para(&format!(
        "Friedman chi-square {:.3} with {} degrees of freedom, p = {:.3e}; Nemenyi critical difference {:.3}.",
        f.chi2,
        f.k - 1,
        f.p_value,
        data.critical_difference
    ));
    for (a, w) in data.wilcoxon.iter().enumerate() {
        if let Some(w) = w {
            doc.para(&format!(
                "Wilcoxon signed-rank, {} against {} over the instances' mean costs: W+ {:.1}, W- {:.1}, p = {:.3e}{}.",
                data.algorithms[leader],
                data.algorithms[a],
                w.w_plus,
                w.w_minus,
                w.p_value,
                if w.exact { " (exact)" } else { "" }
            ));
        }
    }
    doc.image("cd_diagram.png", "Critical-difference diagram: mean rank per algorithm (left is better); a bar joins algorithms whose mean ranks differ by less than the CD");
    doc.image("convergence.png", "Convergence: per evaluation, the mean over the instances of the median over the seeds of the relative error of the best cost so far to the instance's best found (log)");
    let mut header = vec!["instance".to_string(), "best found".into()];
    header.extend(data.algorithms.iter().map(|a| format!("{a} mean rel. error")));
    let rows: Vec<Vec<String>> = data
        .instances
        .iter()
        .map(|i| {
            let mut row = vec![i.map.clone(), format!("{:.3}", i.best_found)];
            row.extend(i.mean_relative_error.iter().map(|e| format!("{e:.5}")));
            row
        })
        .collect();
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    doc.table(&header, &rows);
    doc
}

/// Per algorithm, the mean over the instances of the median over the seeds
/// of (best so far - best found) / |best found|, against the evaluations.
fn convergence(path: &Path, data: &BenchSuiteData, records: &[Record], per_cell: usize) -> Result<()> {
    let budget = data.agents * (data.iterations + 1);
    let grid: Vec<usize> = (0..=100)
        .map(|s| data.agents + (budget - data.agents) * s / 100)
        .collect();
    let k = data.algorithms.len();
    let floor = 1e-6;
    let curves: Vec<Vec<(f64, f64)>> = (0..k)
        .map(|a| {
            grid.iter()
                .map(|&e| {
                    let per_instance = data.instances.iter().enumerate().map(|(m, inst)| {
                        let runs = &records[(m * k + a) * per_cell..(m * k + a + 1) * per_cell];
                        let errs: Vec<f64> = runs
                            .iter()
                            .map(|r| (best_at(&r.convergence, e) - inst.best_found) / inst.best_found.abs())
                            .collect();
                        median(&errs)
                    });
                    (e as f64, mean(per_instance).max(floor))
                })
                .collect()
        })
        .collect();
    let hi = curves.iter().flatten().map(|p| p.1).fold(floor, f64::max) * 1.5;
    let lo = (curves.iter().flatten().map(|p| p.1).fold(hi, f64::min) * 0.7).max(floor);
    let ticks = quadplan::ticks::log_ticks(lo, hi);
    let bold: Vec<f64> = ticks.iter().filter(|t| t.labelled()).map(|t| t.value).collect();
    let light: Vec<f64> = ticks.iter().filter(|t| !t.labelled()).map(|t| t.value).collect();
    save(path, (W, 700), |root| {
        let y_axis = (lo..hi).log_scale().with_key_points(bold).with_light_points(light);
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!(
                    "Convergence over {} instances ({} seeds)",
                    data.instances.len(),
                    data.runs
                ),
                (FONT, 28),
            )
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(90)
            .build_cartesian_2d(0f64..budget as f64, y_axis)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("objective evaluations")
            .y_desc("mean relative error to the best found (log)")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| quadplan::ticks::plain_number(*y, 4))
            .label_style((FONT, 18))
            .axis_desc_style((FONT, 20))
            .draw()
            .map_err(err)?;
        for (a, rows) in curves.iter().enumerate() {
            let c = color(Algorithm::ALL[a]);
            chart
                .draw_series(LineSeries::new(rows.iter().copied(), c.stroke_width(3)))
                .map_err(err)?
                .label(data.algorithms[a].as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3)));
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight, 20)?;
        Ok(())
    })
}
