//! The one aggregator of records: the rows of `reproduce` (and `merge`), the
//! report's groups, best runs and Wilcoxon comparisons against the hybrid,
//! the translation test's medians and the pooled robustness figures.

use serde::{Deserialize, Serialize};

use super::record::Record;
use crate::optim::Algorithm;
use crate::sim::{FlightOutcome, Robustness};
use crate::stats::{Wilcoxon, mean_std, median, wilcoxon_signed_rank};

/// The (map, algorithm) pairs of `records`, in the order they first appear.
fn cells<'a>(records: impl Iterator<Item = &'a Record>) -> Vec<(&'a str, &'a str)> {
    let mut keys: Vec<(&str, &str)> = Vec::new();
    for r in records {
        let key = (r.map.as_str(), r.algo.as_str());
        if !keys.contains(&key) {
            keys.push(key);
        }
    }
    keys
}

/// The records of `algo` on `map` as it is (not moved), in seed order.
pub fn group<'a>(records: &'a [Record], map: &str, algo: &str) -> Vec<&'a Record> {
    let mut g: Vec<&Record> = records
        .iter()
        .filter(|r| r.translation_m.is_none() && r.map == map && r.algo == algo)
        .collect();
    g.sort_by_key(|r| r.seed);
    g
}

/// The best run: the shortest successful one (or the shortest, if none succeeded).
pub fn best<'a>(g: &[&'a Record]) -> Option<&'a Record> {
    let pick = |ok: bool| {
        g.iter()
            .filter(|r| !ok || r.success())
            .min_by(|a, b| a.path_length_m.total_cmp(&b.path_length_m))
            .copied()
    };
    pick(true).or_else(|| pick(false))
}

/// Statistics of one map x algorithm.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Map label.
    pub map: String,
    /// Algorithm.
    pub algo: String,
    /// Seeds run.
    pub runs: usize,
    /// Evaluations per run.
    pub evaluations: usize,
    /// Fraction of runs whose plan (and flight, where flown) is collision-free.
    pub success_rate: f64,
    /// Planned length mean (m).
    pub path_length_mean_m: f64,
    /// Sample standard deviation (m).
    pub path_length_std_m: f64,
    /// Shortest (m).
    pub path_length_best_m: f64,
    /// Longest (m).
    pub path_length_worst_m: f64,
    /// Median (m).
    pub path_length_median_m: f64,
    /// Objective mean.
    pub cost_mean: f64,
    /// Objective standard deviation.
    pub cost_std: f64,
    /// Mean of the flights' mean errors (m); none when no plan was flown.
    pub mean_error_mean_m: Option<f64>,
    /// Mean of the flights' RMSE (m).
    pub rmse_mean_m: Option<f64>,
    /// Mean mission time (s).
    pub mission_time_mean_s: Option<f64>,
    /// Mean efficiency (%).
    pub energy_efficiency_mean_pct: Option<f64>,
    /// Median planning time (ms; wall clock), when the runs were timed.
    pub plan_ms_median: Option<f64>,
}

/// One row per map x algorithm of the maps as they are, in the order they first appear in `records`.
pub fn rows(records: &[Record]) -> Vec<Row> {
    cells(records.iter().filter(|r| r.translation_m.is_none()))
        .into_iter()
        .map(|(map, algo)| {
            let g = group(records, map, algo);
            let col = |f: fn(&Record) -> f64| g.iter().map(|r| f(r)).collect::<Vec<f64>>();
            let flown: Vec<_> = g.iter().filter_map(|r| r.flight).collect();
            let flight_mean = |f: fn(&super::FlightFigures) -> f64| {
                (!flown.is_empty()).then(|| mean_std(&flown.iter().map(f).collect::<Vec<_>>()).0)
            };
            let lengths = col(|r| r.path_length_m);
            let (lm, ls) = mean_std(&lengths);
            let (cm, cs) = mean_std(&col(|r| r.cost));
            let times: Vec<f64> = g.iter().filter_map(|r| r.plan_ms).collect();
            Row {
                map: map.to_string(),
                algo: algo.to_string(),
                runs: g.len(),
                evaluations: g[0].evaluations,
                success_rate: g.iter().filter(|r| r.success()).count() as f64 / g.len() as f64,
                path_length_mean_m: lm,
                path_length_std_m: ls,
                path_length_best_m: lengths.iter().copied().fold(f64::INFINITY, f64::min),
                path_length_worst_m: lengths.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                path_length_median_m: median(&lengths),
                cost_mean: cm,
                cost_std: cs,
                mean_error_mean_m: flight_mean(|f| f.mean_error_m),
                rmse_mean_m: flight_mean(|f| f.rmse_m),
                mission_time_mean_s: flight_mean(|f| f.mission_time_s),
                energy_efficiency_mean_pct: flight_mean(|f| f.energy_efficiency_pct),
                plan_ms_median: (!times.is_empty()).then(|| median(&times)),
            }
        })
        .collect()
}

/// A Wilcoxon comparison of one algorithm against the hybrid on one map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// Map label.
    pub map: String,
    /// The algorithm compared with the hybrid.
    pub algo: String,
    /// `path_length_m` or `cost`.
    pub metric: String,
    /// Median of (algo - hybrid) over seeds.
    pub median_difference: f64,
    /// The test.
    pub test: Wilcoxon,
    /// Plain words.
    pub verdict: String,
}

/// Wilcoxon signed-rank tests of each algorithm against the hybrid, paired
/// by seed, on each of `maps` (labels) as it is.
pub fn comparisons(records: &[Record], maps: &[String]) -> Vec<Comparison> {
    let hybrid = Algorithm::HhoGwo.name();
    let mut out = Vec::new();
    for map in maps {
        let h = group(records, map, hybrid);
        for algo in Algorithm::ALL.iter().filter(|a| a.name() != hybrid) {
            let g = group(records, map, algo.name());
            if g.len() != h.len() || g.is_empty() {
                continue;
            }
            for metric in ["path_length_m", "cost"] {
                let value = |r: &Record| if metric == "cost" { r.cost } else { r.path_length_m };
                let a: Vec<f64> = g.iter().map(|r| value(r)).collect();
                let b: Vec<f64> = h.iter().map(|r| value(r)).collect();
                let Some(test) = wilcoxon_signed_rank(&a, &b) else {
                    continue;
                };
                let diffs: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
                let md = median(&diffs);
                let what = if metric == "cost" { "cost" } else { "planned length" };
                let verdict = if test.p_value < 0.05 {
                    format!(
                        "{} is {} than the hybrid on {what} (p = {:.4}, median difference {md:+.3})",
                        algo.name(),
                        if md < 0.0 { "better (lower)" } else { "worse (higher)" },
                        test.p_value
                    )
                } else {
                    format!(
                        "no significant difference between {} and the hybrid on {what} (p = {:.4})",
                        algo.name(),
                        test.p_value
                    )
                };
                out.push(Comparison {
                    map: map.clone(),
                    algo: algo.name().to_string(),
                    metric: metric.to_string(),
                    median_difference: md,
                    test,
                    verdict,
                });
            }
        }
    }
    out
}

/// One algorithm's median planned length on a map and on the same map moved.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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

/// Per offset, then map, then algorithm: the median planned length as it is and moved.
pub fn translation_rows(records: &[Record], offsets_m: &[[f64; 3]]) -> Vec<TranslationRow> {
    let keys = cells(records.iter().filter(|r| r.translation_m.is_none()));
    let mut out = Vec::new();
    for offset in offsets_m {
        for &(map, algo) in &keys {
            let moved: Vec<f64> = records
                .iter()
                .filter(|r| r.translation_m == Some(*offset) && r.map == map && r.algo == algo)
                .map(|r| r.path_length_m)
                .collect();
            if moved.is_empty() {
                continue;
            }
            let original: Vec<f64> = group(records, map, algo).iter().map(|r| r.path_length_m).collect();
            out.push(TranslationRow {
                map: map.to_string(),
                algo: algo.to_string(),
                offset_m: *offset,
                median_m: median(&original),
                median_moved_m: median(&moved),
            });
        }
    }
    out
}

/// One map and algorithm under wind.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobustRow {
    /// Map label.
    pub map: String,
    /// Algorithm.
    pub algo: String,
    /// Plans flown (one per seed).
    pub plans: usize,
    /// The pooled figures of every flight of those plans.
    pub robustness: Robustness,
    /// Every flight's minimum clearance (m), sorted (the CDF).
    pub min_clearances_m: Vec<f64>,
}

/// Per map and algorithm with robustness flights: the flights of every seed's plan pooled.
pub fn robustness_rows(records: &[Record]) -> Vec<RobustRow> {
    cells(records.iter().filter(|r| !r.robust_flights.is_empty()))
        .into_iter()
        .map(|(map, algo)| {
            let runs: Vec<&Record> = group(records, map, algo)
                .into_iter()
                .filter(|r| !r.robust_flights.is_empty())
                .collect();
            let groups: Vec<(f64, &[FlightOutcome])> = runs
                .iter()
                .map(|r| (r.min_clearance_m, r.robust_flights.as_slice()))
                .collect();
            let mut min_clearances_m: Vec<f64> = runs
                .iter()
                .flat_map(|r| r.robust_flights.iter().map(|o| o.min_clearance_m))
                .collect();
            min_clearances_m.sort_by(f64::total_cmp);
            RobustRow {
                map: map.to_string(),
                algo: algo.to_string(),
                plans: runs.len(),
                robustness: Robustness::pooled(&groups),
                min_clearances_m,
            }
        })
        .collect()
}
