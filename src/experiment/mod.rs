//! Experiments: a spec (maps x algorithms x seeds x budget, stored as TOML)
//! expands deterministically into numbered jobs; each job plans and flies one
//! seed and gives one [`Record`]. Jobs can be split into shards (job j runs in
//! shard j mod N), each shard's records written as a self-describing JSON
//! Lines file that carries the spec and its hash, and shards merged back:
//! same spec, every job exactly once. The aggregation into rows is written
//! once here, for `reproduce` and `merge` alike.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::model::VehicleParams;
use crate::optim::{Algorithm, OptimizerConfig};
use crate::planning::{PlanningProblem, plan};
use crate::sim::{FlightConfig, fly_mission};
use crate::stats::{mean_std, median};

/// The most seeds per map and algorithm.
pub const MAX_SEEDS: u64 = 100_000;

/// What to run: every map x algorithm x seed 1..=seeds at one budget.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Map files (as given; `maps/map1.toml` .. `map3` fall back to the embedded maps).
    pub maps: Vec<String>,
    /// Algorithm names.
    pub algorithms: Vec<String>,
    /// Seeds 1..=seeds.
    pub seeds: u64,
    /// Population size.
    pub agents: usize,
    /// Iterations (budget agents x (iterations + 1)).
    pub iterations: usize,
}

/// One numbered job.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Job {
    /// Its number, 0-based, in expansion order (map, then algorithm, then seed).
    pub index: usize,
    /// Index into [`Spec::maps`].
    pub map: usize,
    /// Which algorithm.
    pub algo: Algorithm,
    /// Optimiser and sensor-noise seed.
    pub seed: u64,
}

impl Spec {
    /// Parses and checks a spec file.
    pub fn from_toml(text: &str) -> Result<Self> {
        let spec: Spec = toml::from_str(text).map_err(|e| Error::invalid("spec", e.to_string()))?;
        spec.validate()?;
        Ok(spec)
    }

    /// The spec as TOML (the canonical text its hash is taken of).
    pub fn to_toml(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| Error::invalid("spec", e.to_string()))
    }

    /// FNV-1a 64 of the canonical TOML, as 16 hex digits: shards of the same spec share it.
    pub fn hash(&self) -> Result<String> {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in self.to_toml()?.bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        Ok(format!("{h:016x}"))
    }

    /// The algorithms, parsed.
    pub fn algorithms(&self) -> Result<Vec<Algorithm>> {
        self.algorithms.iter().map(|a| a.parse()).collect()
    }

    /// Rejects empty lists, unknown algorithms and budgets no algorithm accepts.
    pub fn validate(&self) -> Result<()> {
        if self.maps.is_empty() {
            return Err(Error::invalid("spec.maps", "name at least one map file"));
        }
        let algos = self.algorithms()?;
        if algos.is_empty() {
            return Err(Error::invalid("spec.algorithms", "name at least one algorithm"));
        }
        if !(1..=MAX_SEEDS).contains(&self.seeds) {
            return Err(Error::invalid(
                "spec.seeds",
                format!("need 1..={MAX_SEEDS}, got {}", self.seeds),
            ));
        }
        for a in algos {
            OptimizerConfig::new(a)
                .agents(self.agents)
                .iterations(self.iterations)
                .validate_for_dim(crate::planning::objective::DECISION_DIM)?;
        }
        Ok(())
    }

    /// Every job, numbered in expansion order.
    pub fn jobs(&self) -> Result<Vec<Job>> {
        let algos = self.algorithms()?;
        let mut out = Vec::new();
        for map in 0..self.maps.len() {
            for &algo in &algos {
                for seed in 1..=self.seeds {
                    out.push(Job {
                        index: out.len(),
                        map,
                        algo,
                        seed,
                    });
                }
            }
        }
        Ok(out)
    }
}

/// Shard K of N (K counted from 0): job j runs in shard j mod N.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard.
    pub k: usize,
    /// Shards in all.
    pub n: usize,
}

impl Shard {
    /// The whole experiment as one shard.
    pub const ALL: Shard = Shard { k: 0, n: 1 };

    /// True when `job` belongs to this shard.
    pub fn contains(&self, job: &Job) -> bool {
        job.index % self.n == self.k
    }
}

impl std::str::FromStr for Shard {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        let bad = || Error::invalid("shard", format!("{s:?}: expected K/N with 0 <= K < N, e.g. 0/4"));
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if n == 0 || k >= n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }
}

/// One planned and flown job.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Job number.
    pub job: usize,
    /// Map label (the file's stem).
    pub map: String,
    /// Algorithm.
    pub algo: String,
    /// Seed.
    pub seed: u64,
    /// Evaluations used.
    pub evaluations: usize,
    /// Planned length (m).
    pub path_length_m: f64,
    /// Objective value.
    pub cost: f64,
    /// Exact clearance of the plan (m).
    pub min_clearance_m: f64,
    /// Plan clear of obstacles.
    pub plan_collision_free: bool,
    /// Flight clear of obstacles and the ground, not diverged.
    pub flight_collision_free: bool,
    /// Mean tracking error, Eq. 52 (m).
    pub mean_error_m: f64,
    /// RMS tracking error (m).
    pub rmse_m: f64,
    /// Flown path incl. climb (m).
    pub total_path_m: f64,
    /// Mission time (s).
    pub mission_time_s: f64,
    /// Eq. 53 (%).
    pub energy_efficiency_pct: f64,
    /// Planning wall time on one thread (ms): the only field that varies between runs.
    pub plan_ms: f64,
}

/// Plans and flies `job` on `problem` (labelled `label`); `clock_ms` reads
/// the wall clock (ms) around the planning, injected so the core reads none.
pub fn run_job(
    spec: &Spec,
    label: &str,
    problem: &PlanningProblem,
    vehicle: &VehicleParams,
    job: &Job,
    clock_ms: &dyn Fn() -> f64,
) -> Result<Record> {
    let config = OptimizerConfig::new(job.algo)
        .agents(spec.agents)
        .iterations(spec.iterations)
        .seed(job.seed)
        .parallel(false);
    let t0 = clock_ms();
    let out = plan(problem, config, None)?;
    let plan_ms = clock_ms() - t0;
    let s = &out.summary;
    let flight = fly_mission(
        vehicle,
        problem.map(),
        &s.waypoints_m,
        &FlightConfig {
            seed: job.seed,
            ..FlightConfig::default()
        },
    )?;
    Ok(Record {
        job: job.index,
        map: label.to_string(),
        algo: job.algo.name().to_string(),
        seed: job.seed,
        evaluations: out.state.evaluations,
        path_length_m: s.length_m,
        cost: s.terms.cost,
        min_clearance_m: s.min_clearance_m,
        plan_collision_free: s.collision_free,
        flight_collision_free: !flight.collided && flight.diverged.is_none(),
        mean_error_m: flight.mean_error_m,
        rmse_m: flight.rmse_m,
        total_path_m: flight.total_path_m,
        mission_time_s: flight.mission_time_s,
        energy_efficiency_pct: flight.energy_efficiency_pct,
        plan_ms,
    })
}

/// The first line of a records file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RecordsHeader {
    /// The experiment.
    pub spec: Spec,
    /// Its hash.
    pub spec_hash: String,
    /// Which shard these records are.
    pub shard: Shard,
}

/// A records file: the header line, then one record per line (JSON Lines).
pub fn records_jsonl(spec: &Spec, shard: Shard, records: &[Record]) -> Result<String> {
    let header = RecordsHeader {
        spec: spec.clone(),
        spec_hash: spec.hash()?,
        shard,
    };
    let mut out = serde_json::to_string(&header).map_err(|e| Error::invalid("records", e.to_string()))?;
    out.push('\n');
    for r in records {
        out += &serde_json::to_string(r).map_err(|e| Error::invalid("records", e.to_string()))?;
        out.push('\n');
    }
    Ok(out)
}

/// Parses a records file; `name` labels errors (a truncated line names its number).
pub fn parse_records(name: &str, text: &str) -> Result<(RecordsHeader, Vec<Record>)> {
    let mut lines = text.lines().enumerate();
    let (_, first) = lines
        .next()
        .ok_or_else(|| Error::invalid(name.to_string(), "empty records file"))?;
    let header: RecordsHeader = serde_json::from_str(first)
        .map_err(|e| Error::invalid(format!("{name}:1"), format!("not a records header: {e}")))?;
    let records = lines
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            serde_json::from_str::<Record>(l)
                .map_err(|e| Error::invalid(format!("{name}:{}", i + 1), format!("not a complete record: {e}")))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((header, records))
}

/// Merges shards: one spec (by hash), every job exactly once. Returns the
/// spec and the records in job order.
pub fn merge(files: Vec<(String, RecordsHeader, Vec<Record>)>) -> Result<(Spec, Vec<Record>)> {
    let (first_name, first, _) = files
        .first()
        .ok_or_else(|| Error::invalid("records", "no records files given"))?;
    let spec = first.spec.clone();
    let hash = spec.hash()?;
    let jobs = spec.jobs()?.len();
    let mut slots: Vec<Option<Record>> = vec![None; jobs];
    for (name, header, records) in &files {
        if header.spec_hash != hash || header.spec.hash()? != hash {
            return Err(Error::invalid(
                name.clone(),
                format!(
                    "from another experiment (spec {}), not the one of {first_name} (spec {hash})",
                    header.spec_hash
                ),
            ));
        }
        for r in records {
            let slot = slots.get_mut(r.job).ok_or_else(|| {
                Error::invalid(name.clone(), format!("job {} is outside the spec's {jobs} jobs", r.job))
            })?;
            if slot.is_some() {
                return Err(Error::invalid(
                    name.clone(),
                    format!("job {} appears twice (a shard given twice?)", r.job),
                ));
            }
            *slot = Some(r.clone());
        }
    }
    let missing: Vec<usize> = (0..jobs).filter(|&j| slots[j].is_none()).collect();
    if !missing.is_empty() {
        let mut list = String::new();
        for j in missing.iter().take(10) {
            let _ = write!(list, "{j} ");
        }
        return Err(Error::invalid(
            "records",
            format!(
                "{} of {jobs} jobs missing (a shard not given?): {}{}",
                missing.len(),
                list.trim_end(),
                if missing.len() > 10 { " ..." } else { "" }
            ),
        ));
    }
    Ok((spec, slots.into_iter().flatten().collect()))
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
    /// Fraction of runs whose plan and flight are collision-free.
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
    /// Mean of the flights' mean errors (m).
    pub mean_error_mean_m: f64,
    /// Mean of the flights' RMSE (m).
    pub rmse_mean_m: f64,
    /// Mean mission time (s).
    pub mission_time_mean_s: f64,
    /// Mean efficiency (%).
    pub energy_efficiency_mean_pct: f64,
    /// Median planning time (ms; wall clock).
    pub plan_ms_median: f64,
}

/// One row per map x algorithm, in the order they first appear in `records`.
pub fn rows(records: &[Record]) -> Vec<Row> {
    let mut keys: Vec<(String, String)> = Vec::new();
    for r in records {
        let key = (r.map.clone(), r.algo.clone());
        if !keys.contains(&key) {
            keys.push(key);
        }
    }
    keys.iter()
        .map(|(map, algo)| {
            let g: Vec<&Record> = records.iter().filter(|r| &r.map == map && &r.algo == algo).collect();
            let col = |f: fn(&Record) -> f64| g.iter().map(|r| f(r)).collect::<Vec<f64>>();
            let lengths = col(|r| r.path_length_m);
            let (lm, ls) = mean_std(&lengths);
            let (cm, cs) = mean_std(&col(|r| r.cost));
            let ok = g
                .iter()
                .filter(|r| r.plan_collision_free && r.flight_collision_free)
                .count();
            Row {
                map: map.clone(),
                algo: algo.clone(),
                runs: g.len(),
                evaluations: g[0].evaluations,
                success_rate: ok as f64 / g.len() as f64,
                path_length_mean_m: lm,
                path_length_std_m: ls,
                path_length_best_m: lengths.iter().copied().fold(f64::INFINITY, f64::min),
                path_length_worst_m: lengths.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                path_length_median_m: median(&lengths),
                cost_mean: cm,
                cost_std: cs,
                mean_error_mean_m: mean_std(&col(|r| r.mean_error_m)).0,
                rmse_mean_m: mean_std(&col(|r| r.rmse_m)).0,
                mission_time_mean_s: mean_std(&col(|r| r.mission_time_s)).0,
                energy_efficiency_mean_pct: mean_std(&col(|r| r.energy_efficiency_pct)).0,
                plan_ms_median: median(&col(|r| r.plan_ms)),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> Spec {
        Spec {
            maps: vec!["maps/map1.toml".into(), "maps/map2.toml".into()],
            algorithms: vec!["pso".into(), "cma-es".into()],
            seeds: 3,
            agents: 10,
            iterations: 20,
        }
    }

    #[test]
    fn jobs_expand_in_order_and_shards_partition_them() {
        let jobs = spec().jobs().unwrap();
        assert_eq!(jobs.len(), 2 * 2 * 3);
        assert_eq!((jobs[4].map, jobs[4].algo, jobs[4].seed), (0, Algorithm::Cmaes, 2));
        let shards: Vec<Shard> = (0..3).map(|k| format!("{k}/3").parse().unwrap()).collect();
        for j in &jobs {
            assert_eq!(shards.iter().filter(|s| s.contains(j)).count(), 1);
        }
        for bad in ["4/3", "0/0", "3/3", "a/3", "1"] {
            assert!(bad.parse::<Shard>().unwrap_err().to_string().contains("K/N"), "{bad}");
        }
    }

    #[test]
    fn the_hash_follows_the_spec() {
        let a = spec();
        let mut b = spec();
        assert_eq!(a.hash().unwrap(), b.hash().unwrap());
        b.seeds = 4;
        assert_ne!(a.hash().unwrap(), b.hash().unwrap());
        assert_eq!(Spec::from_toml(&a.to_toml().unwrap()).unwrap(), a);
        assert!(
            Spec::from_toml("maps = []\nalgorithms = [\"pso\"]\nseeds = 1\nagents = 10\niterations = 20\n").is_err()
        );
    }
}
