//! `quadplan bench quality` and `bench best-known`: planning quality over
//! many seeds against each map's stored best-known path, and the long runs
//! that recompute that path.

use std::time::Instant;

use super::sweep::{Options, run_jobs, spec_maps};
use anyhow::{Context, Result};
use glam::DVec3;
use quadplan::experiment::{Problems, Record, Shard, Spec, group};
use quadplan::model::VehicleParams;
use quadplan::optim::Algorithm;
use quadplan::planning::Map;
use quadplan::planning::map::BestKnown;

pub fn bench_best_known(starts: u64) -> Result<()> {
    anyhow::ensure!(
        (1..=10_000).contains(&starts),
        "--starts must be 1..=10000, got {starts}"
    );
    let vehicle = VehicleParams::default();
    for n in 1..=3 {
        let problem = super::common::problem_for(Map::builtin(n, vehicle.uav_radius_m())?, &vehicle)?;
        let t0 = Instant::now();
        let (b, _) = quadplan::planning::best_known::compute(&problem, starts)?;
        outln!("# maps/map{n}.toml ({:.1} s)", t0.elapsed().as_secs_f64());
        let table = toml::to_string(&BestKnownTable { best_known: b })?;
        outln!("{table}");
    }
    Ok(())
}

#[derive(serde::Serialize)]
struct BestKnownTable {
    best_known: BestKnown,
}

/// Median and worst planned length of `records`, and how many were collision-free.
fn quality_of<'a>(records: impl Iterator<Item = &'a Record>) -> (f64, f64, usize) {
    let (mut lengths, mut free) = (Vec::new(), 0);
    for r in records {
        lengths.push(r.path_length_m);
        free += usize::from(r.plan_collision_free);
    }
    let worst = lengths.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (quadplan::stats::median(&lengths), worst, free)
}

/// Parses `DX,DY,DZ` (m).
fn parse_offset(s: &str) -> Result<DVec3> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .with_context(|| format!("--translate {s:?}: need three numbers DX,DY,DZ"))?;
    anyhow::ensure!(
        v.len() == 3 && v.iter().all(|x| x.is_finite() && x.abs() <= 1e6),
        "--translate {s:?}: need three finite numbers DX,DY,DZ within 1e6 m"
    );
    Ok(DVec3::new(v[0], v[1], v[2]))
}

pub fn bench_quality(seeds: u64, algos: &[Algorithm], translate: Option<&str>) -> Result<()> {
    anyhow::ensure!((1..=10_000).contains(&seeds), "--seeds must be 1..=10000, got {seeds}");
    let algos = if algos.is_empty() { &Algorithm::ALL[..] } else { algos };
    let offset = translate.map(parse_offset).transpose()?;
    let vehicle = VehicleParams::default();
    // The benchmark is an experiment: plans only, the three paper maps (and
    // their moved copies), every seed in parallel, one progress bar.
    let mut spec = Spec::new(
        (1..=3).map(|n| format!("maps/map{n}.toml")).collect(),
        algos,
        seeds,
        30,
        500,
    );
    spec.fly = false;
    spec.translations_m = offset.iter().map(|d| d.to_array()).collect();
    spec.validate().context("bench quality")?;
    let problems = Problems::new(&spec, spec_maps(&spec, &vehicle)?)?;
    let options = Options {
        timed: false,
        unit: "plans",
    };
    let records = run_jobs(&spec, &problems, Shard::ALL, &[], options, &|_| Ok(()))?;
    outln!(
        "quality: median and worst planned length over seeds 1..={seeds} (30 agents x 500 iterations, 15 030 \
         evaluations each) against the best-known path stored in each map; same objective and 0.2 m margin"
    );
    if let Some(d) = offset {
        outln!(
            "translated: every map moved as a whole by ({}, {}, {}) m",
            d.x,
            d.y,
            d.z
        );
        outln!(
            "{:<6} {:<8} {:>11} {:>9} {:>13} {:>9} {:>9}",
            "map",
            "algo",
            "median m",
            "vs known",
            "moved med m",
            "vs known",
            "free"
        );
    } else {
        outln!(
            "{:<6} {:<8} {:>10} {:>9} {:>10} {:>9} {:>9} {:>8}",
            "map",
            "algo",
            "median m",
            "vs known",
            "worst m",
            "vs known",
            "free",
            "known m"
        );
    }
    for (label, problem) in problems.iter() {
        let known = problem
            .best_known_m()
            .with_context(|| format!("{label} has no best-known plan for this airframe and margin"))?;
        let gap = |len: f64| (len / known - 1.0) * 100.0;
        for &algo in algos {
            let (median, worst, free) = quality_of(group(&records, label, algo.name()).into_iter());
            if offset.is_some() {
                let (m2, _, free2) = quality_of(
                    records
                        .iter()
                        .filter(|r| r.translation_m.is_some() && r.map == label && r.algo == algo.name()),
                );
                outln!(
                    "{label:<6} {:<8} {median:>11.3} {:>8.2}% {m2:>13.3} {:>8.2}% {:>4}/{seeds}",
                    algo.name(),
                    gap(median),
                    gap(m2),
                    free.min(free2)
                );
            } else {
                outln!(
                    "{label:<6} {:<8} {median:>10.3} {:>8.2}% {worst:>10.3} {:>8.2}% {free:>4}/{seeds} {known:>8.3}",
                    algo.name(),
                    gap(median),
                    gap(worst)
                );
            }
        }
    }
    Ok(())
}
