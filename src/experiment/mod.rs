//! Experiments: a spec (maps x algorithms x seeds x budget, plus what to do
//! with each plan: fly it in still air or in wind, keep its convergence,
//! plan the maps again moved as a whole, fly it many times under wind; stored
//! as TOML) expands deterministically into numbered jobs; each job gives one
//! [`Record`]. Jobs can be split into shards (job j runs in shard j mod N),
//! each shard's records written as a self-describing JSON Lines file that
//! carries the spec and its hash, and shards merged back: same spec, every
//! job exactly once. The aggregation of records into rows, comparisons,
//! translation and robustness figures is written once, in `aggregate`, for
//! `reproduce`, `report`, `bench quality` and `merge` alike.
//!
//! The core reads no clock, and no files outside `files` (native only: the
//! spec's maps loaded from their paths, the records file streamed as jobs
//! complete, records files merged): the caller hands the loaded maps in
//! ([`Problems`]) and, where it wants planning times, a clock.

mod aggregate;
#[cfg(not(target_arch = "wasm32"))]
mod files;
mod record;
mod run;
mod spec_check;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::model::WindConfig;
use crate::optim::Algorithm;

pub use aggregate::{
    Comparison, RobustRow, Row, TranslationRow, best, comparisons, group, robustness_rows, rows, translation_rows,
};
#[cfg(not(target_arch = "wasm32"))]
pub use files::{RecordsFile, default_problem, label_of, load_spec_maps, merge_files};
pub use record::{FlightFigures, Record, RecordsHeader, merge, parse_records, records_csv, records_jsonl};
pub use run::{Problems, run, run_job};

/// The most seeds per map and algorithm.
pub const MAX_SEEDS: u64 = 100_000;
/// The most robustness flights per plan (their seeds are 1000 s + 1 ..= 1000 s + flights).
pub const MAX_ROBUST_FLIGHTS: usize = 1000;
/// The most translations of the maps in one spec.
pub const MAX_TRANSLATIONS: usize = 16;

/// What to run: every map x algorithm x seed 1..=seeds at one budget, and
/// what to do with each plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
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
    /// Fly each plan once, with the sensor-noise seed of its job (default
    /// true); false plans only.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub fly: bool,
    /// The wind of that flight: a preset (calm, light, moderate, severe; default calm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind: Option<String>,
    /// Keep each run's convergence (best J after each iteration) in its record.
    #[serde(default, skip_serializing_if = "is_false")]
    pub convergence: bool,
    /// Plan every map again, moved as a whole by each offset (m): plans only,
    /// the translation test of the paper's optimisers.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub translations_m: Vec<[f64; 3]>,
    /// What `merge` writes from the records: reproduce's rows, or the report.
    #[serde(default, skip_serializing_if = "Output::is_rows")]
    pub output: Output,
    /// Fly every plan (of the maps as they are) again, many times under wind.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robustness: Option<RobustSpec>,
    /// What is planned on: the paper's J (default), or `"spso"`, the SPSO
    /// family's benchmark cost of each map (SPSO's on its site, the suite's on
    /// an instance map), plans only.
    #[serde(default, skip_serializing_if = "SpecObjective::is_paper")]
    pub objective: SpecObjective,
}

/// The objective of a spec's jobs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub enum SpecObjective {
    /// The paper's J on the map's mission.
    #[default]
    Paper,
    /// [`crate::planning::spso::SpsoModel::from_map`]'s cost over its 30 variables.
    Spso,
}

impl SpecObjective {
    fn is_paper(&self) -> bool {
        *self == SpecObjective::Paper
    }
}

/// The robustness flights of every plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct RobustSpec {
    /// Wind preset.
    pub wind: String,
    /// Flights per plan, each with its own noise and turbulence seed
    /// (1000 s + 1, 1000 s + 2, ... for the plan of seed s).
    pub flights: usize,
}

/// The files an experiment's records become.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub enum Output {
    /// records.jsonl, records.csv, rows.json and rows.csv (`reproduce --out`).
    #[default]
    Rows,
    /// The report folder (`report`).
    Report,
}

impl Output {
    fn is_rows(&self) -> bool {
        *self == Output::Rows
    }
}

fn yes() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

fn is_false(b: &bool) -> bool {
    !*b
}

/// One numbered job.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Job {
    /// Its number, 0-based, in expansion order (map, then translation, then algorithm, then seed).
    pub index: usize,
    /// Index into [`Spec::maps`].
    pub map: usize,
    /// Index into [`Spec::translations_m`]; `None` for the map as it is.
    pub translation: Option<usize>,
    /// Which algorithm.
    pub algo: Algorithm,
    /// Optimiser and sensor-noise seed.
    pub seed: u64,
}

impl Spec {
    /// A spec of maps x algorithms x seeds that plans and flies each once in
    /// still air, and nothing more.
    pub fn new(maps: Vec<String>, algorithms: &[Algorithm], seeds: u64, agents: usize, iterations: usize) -> Self {
        Self {
            maps,
            algorithms: algorithms.iter().map(|a| a.name().to_string()).collect(),
            seeds,
            agents,
            iterations,
            fly: true,
            wind: None,
            convergence: false,
            translations_m: Vec::new(),
            output: Output::Rows,
            robustness: None,
            objective: SpecObjective::Paper,
        }
    }

    /// Parses and checks a spec file.
    pub fn from_toml(text: &str) -> Result<Self> {
        let spec: Spec = toml::from_str(text).map_err(|e| Error::invalid("spec", e.to_string()))?;
        spec.validate()?;
        Ok(spec)
    }

    /// The spec as TOML (the canonical text its hash is taken of; options
    /// left at their defaults are not written, so adding an option keeps the
    /// hash of the specs that do not use it).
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

    /// The wind of the one flight per plan.
    pub fn flight_wind(&self) -> Result<WindConfig> {
        match &self.wind {
            Some(w) => WindConfig::preset(w).map_err(|e| Error::invalid("spec.wind", e.to_string())),
            None => Ok(WindConfig::calm()),
        }
    }

    /// Every job, numbered in expansion order.
    pub fn jobs(&self) -> Result<Vec<Job>> {
        let algos = self.algorithms()?;
        let translations: Vec<Option<usize>> = std::iter::once(None)
            .chain((0..self.translations_m.len()).map(Some))
            .collect();
        let mut out = Vec::new();
        for map in 0..self.maps.len() {
            for &translation in &translations {
                for &algo in &algos {
                    for seed in 1..=self.seeds {
                        out.push(Job {
                            index: out.len(),
                            map,
                            translation,
                            algo,
                            seed,
                        });
                    }
                }
            }
        }
        Ok(out)
    }
}

/// Shard K of N (K counted from 0): job j runs in shard j mod N.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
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

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> Spec {
        Spec::new(
            vec!["maps/map1.toml".into(), "maps/map2.toml".into()],
            &[Algorithm::Pso, Algorithm::Cmaes],
            3,
            10,
            20,
        )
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
    fn translations_come_after_the_map_as_it_is() {
        let mut s = spec();
        s.translations_m = vec![[200.0, 200.0, 200.0]];
        let jobs = s.jobs().unwrap();
        assert_eq!(jobs.len(), 2 * 2 * 2 * 3);
        assert_eq!(jobs[5].translation, None);
        assert_eq!((jobs[6].map, jobs[6].translation, jobs[6].seed), (0, Some(0), 1));
        assert_eq!((jobs[12].map, jobs[12].translation), (1, None));
    }

    #[test]
    fn the_hash_follows_the_spec_and_ignores_defaults() {
        let a = spec();
        let mut b = spec();
        assert_eq!(a.hash().unwrap(), b.hash().unwrap());
        b.seeds = 4;
        assert_ne!(a.hash().unwrap(), b.hash().unwrap());
        assert_eq!(Spec::from_toml(&a.to_toml().unwrap()).unwrap(), a);
        // The canonical text of a plain spec holds only the five plain fields.
        assert_eq!(a.to_toml().unwrap().lines().count(), 5, "{}", a.to_toml().unwrap());
        let mut full = spec();
        full.fly = true;
        full.wind = Some("light".into());
        full.convergence = true;
        full.translations_m = vec![[1.0, 2.0, 3.0]];
        full.output = Output::Report;
        full.robustness = Some(RobustSpec {
            wind: "moderate".into(),
            flights: 5,
        });
        assert_eq!(Spec::from_toml(&full.to_toml().unwrap()).unwrap(), full);
        assert_ne!(full.hash().unwrap(), a.hash().unwrap());
        assert!(
            Spec::from_toml("maps = []\nalgorithms = [\"pso\"]\nseeds = 1\nagents = 10\niterations = 20\n").is_err()
        );
    }

    #[test]
    fn bad_options_name_their_field() {
        let plain = "maps = [\"m\"]\nalgorithms = [\"pso\"]\nseeds = 1\nagents = 10\niterations = 20\n";
        for (extra, field) in [
            ("wind = \"gale\"\n", "spec.wind"),
            ("fly = false\nwind = \"light\"\n", "spec.wind"),
            ("translations_m = [[1e300, 0, 0]]\n", "spec.translations_m[0]"),
            (
                "[robustness]\nwind = \"moderate\"\nflights = 0\n",
                "spec.robustness.flights",
            ),
            ("[robustness]\nwind = \"breeze\"\nflights = 3\n", "spec.robustness.wind"),
            ("colour = 3\n", "unknown field"),
        ] {
            let e = Spec::from_toml(&format!("{plain}{extra}")).unwrap_err().to_string();
            assert!(e.contains(field), "{extra:?}: {e}");
        }
    }
}
