//! `quadplan bench spso --suite DIR`: quadplan's planners and SPSO's own
//! PSO on every instance map of a Shehadeh–Kůdela suite (`maps/suite-sk/`),
//! on the suite's cost at SPSO_MAIN.m's budget, ranked as Shehadeh and
//! Kůdela rank optimisers: on each instance, the mean over the runs of the
//! relative error to the best value any run found; over the instances, how
//! many each planner's best run found that best; then Friedman's mean ranks
//! of the mean costs with Nemenyi's critical difference, and Wilcoxon's
//! signed-rank test of the best-ranked planner against each other one.

use std::path::Path;

use anyhow::{Context, Result};
use rayon::prelude::*;

use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, Objective, OptimizerConfig, Run};
use quadplan::planning::spso::SpsoModel;
use quadplan::planning::spso_pso::{SpsoPsoSettings, spso_pso};
use quadplan::ranking::{friedman, nemenyi_cd};
use quadplan::stats::wilcoxon_signed_rank;

use super::common::load_map;

/// Two costs count as the same best where within this relative distance.
const SAME_BEST_REL: f64 = 1e-9;

/// One instance's results: `costs[planner][seed]`.
struct Instance {
    name: String,
    costs: Vec<Vec<f64>>,
}

/// Runs the planners in `algos` (default all five) and SPSO's PSO over
/// seeds 1..=`seeds` on every `*.toml` in `dir` with a `[benchmark]` table.
pub fn bench_spso_suite(seeds: u64, algos: &[Algorithm], dir: &Path) -> Result<()> {
    anyhow::ensure!((1..=10_000).contains(&seeds), "--seeds must be 1..=10000, got {seeds}");
    let algos = if algos.is_empty() { &Algorithm::ALL[..] } else { algos };
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .with_context(|| format!("--suite {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    anyhow::ensure!(!paths.is_empty(), "--suite {}: no .toml maps there", dir.display());
    let mut names: Vec<String> = algos.iter().map(|a| a.name().to_string()).collect();
    names.push("SPSO's PSO".into());
    let spso = SpsoPsoSettings::default();
    // Every instance is loaded and checked before any runs.
    let mut models = Vec::new();
    for path in &paths {
        let map = load_map(path, VehicleParams::default().uav_radius_m())?;
        anyhow::ensure!(
            map.benchmark.is_some(),
            "{}: no [benchmark] table, not a suite instance",
            path.display()
        );
        models.push(SpsoModel::from_map(&map).with_context(|| path.display().to_string())?);
    }
    let mut instances = Vec::new();
    for (path, model) in paths.iter().zip(&models) {
        let space = model.search_space();
        let mut costs = Vec::new();
        for &a in algos {
            costs.push(
                (1..=seeds)
                    .into_par_iter()
                    .map(|s| {
                        let config = OptimizerConfig::new(a)
                            .agents(spso.particles)
                            .iterations(spso.iterations)
                            .seed(s)
                            .parallel(false);
                        let state = Run::new(model, space.clone(), config, None)?.run();
                        Ok(model.evaluate(&state.best_position))
                    })
                    .collect::<Result<Vec<f64>>>()?,
            );
        }
        costs.push(
            (1..=seeds)
                .into_par_iter()
                .map(|s| Ok(spso_pso(model, &space, 3, spso, s)?.best_cost))
                .collect::<Result<Vec<f64>>>()?,
        );
        let stem = path
            .file_stem()
            .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
        note!("{stem}: done");
        instances.push(Instance { name: stem, costs });
    }
    outln!(
        "{} instances of {}, seeds 1..={seeds}, {} x {} each (SPSO_MAIN.m's budget); the suite's cost",
        instances.len(),
        dir.display(),
        spso.particles,
        spso.iterations
    );
    per_instance(&instances, &names)?;
    ranking(&instances, &names)
}

/// The best found on each instance, and each planner's mean relative error to it.
fn per_instance(instances: &[Instance], names: &[String]) -> Result<()> {
    let head: String = names.iter().map(|n| format!(" {n:>11}")).collect();
    outln!("  mean relative error to the best found, per instance:");
    outln!("  {:<10} {:>11}{head}", "instance", "best found");
    for inst in instances {
        let best = best_found(inst);
        let cells: String = inst
            .costs
            .iter()
            .map(|c| format!(" {:>11.5}", mean_rel_error(c, best)))
            .collect();
        outln!("  {:<10} {best:>11.3}{cells}", inst.name);
    }
    Ok(())
}

/// The lowest cost any run found on `inst`.
fn best_found(inst: &Instance) -> f64 {
    inst.costs.iter().flatten().copied().fold(f64::INFINITY, f64::min)
}

/// Mean over the runs of (cost - best) / |best|.
fn mean_rel_error(costs: &[f64], best: f64) -> f64 {
    costs.iter().map(|c| (c - best) / best.abs()).sum::<f64>() / costs.len() as f64
}

/// Over the instances: mean relative error, best-found counts, Friedman's
/// mean ranks of the mean costs, Nemenyi's CD, and Wilcoxon's tests.
fn ranking(instances: &[Instance], names: &[String]) -> Result<()> {
    let k = names.len();
    let mut mre = vec![0.0; k];
    let mut found = vec![0usize; k];
    let mut table = Vec::new();
    for inst in instances {
        let best = best_found(inst);
        for (p, c) in inst.costs.iter().enumerate() {
            mre[p] += mean_rel_error(c, best) / instances.len() as f64;
            let own = c.iter().copied().fold(f64::INFINITY, f64::min);
            found[p] += usize::from((own - best) <= SAME_BEST_REL * best.abs());
        }
        table.push(
            inst.costs
                .iter()
                .map(|c| c.iter().sum::<f64>() / c.len() as f64)
                .collect::<Vec<f64>>(),
        );
    }
    let test = friedman(&table);
    outln!("  over the instances:");
    outln!(
        "  {:<12} {:>12} {:>11} {:>10}",
        "planner",
        "mean rel err",
        "best found",
        "mean rank"
    );
    for p in 0..k {
        let rank = test.as_ref().map_or(f64::NAN, |t| t.mean_ranks[p]);
        outln!(
            "  {:<12} {:>12.5} {:>7}/{:<3} {rank:>10.2}",
            names[p],
            mre[p],
            found[p],
            instances.len()
        );
    }
    let Some(test) = test else {
        outln!("  (Friedman's test needs at least 2 instances)");
        return Ok(());
    };
    let cd = nemenyi_cd(k, instances.len()).map_or_else(|| "n/a".into(), |cd| format!("{cd:.2}"));
    outln!(
        "  Friedman chi2 {:.2}, p = {:.2e} over {} instances; Nemenyi's CD (alpha 0.05) {cd}",
        test.chi2,
        test.p_value,
        test.n
    );
    let leader = (0..k)
        .min_by(|&a, &b| test.mean_ranks[a].total_cmp(&test.mean_ranks[b]))
        .expect("k >= 2");
    let column = |p: usize| table.iter().map(|row| row[p]).collect::<Vec<f64>>();
    for p in (0..k).filter(|&p| p != leader) {
        if let Some(w) = wilcoxon_signed_rank(&column(leader), &column(p)) {
            outln!(
                "  Wilcoxon {} vs {}: W+ {:.1}, W- {:.1}, p = {:.2e}{}",
                names[leader],
                names[p],
                w.w_plus,
                w.w_minus,
                w.p_value,
                if w.exact { " (exact)" } else { "" }
            );
        }
    }
    Ok(())
}
