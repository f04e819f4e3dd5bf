//! The one record per job, the records file (JSON Lines: a header with the
//! spec and its hash, then one record per line), its CSV view, and the merge
//! of shards.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::{Shard, Spec};
use crate::error::{Error, Result};
use crate::sim::FlightOutcome;

/// The figures of a plan's one flight.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct FlightFigures {
    /// Clear of obstacles and the ground, not diverged.
    pub collision_free: bool,
    /// Mean tracking error, Eq. 52 (m).
    pub mean_error_m: f64,
    /// RMS tracking error (m).
    pub rmse_m: f64,
    /// Largest tracking error (m).
    pub max_error_m: f64,
    /// Flown path incl. climb (m).
    pub total_path_m: f64,
    /// Mission time (s).
    pub mission_time_s: f64,
    /// Energy drawn (J).
    pub energy_j: f64,
    /// Eq. 53 (%).
    pub energy_efficiency_pct: f64,
}

/// One planned (and, as the spec says, flown) job.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Record {
    /// Job number.
    pub job: usize,
    /// Map label (the file's stem).
    pub map: String,
    /// The move of the map (m), for the jobs of the translation test.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub translation_m: Option<[f64; 3]>,
    /// Algorithm.
    pub algo: String,
    /// Seed.
    pub seed: u64,
    /// Evaluations used.
    pub evaluations: usize,
    /// Planned length (m); under the spso objective J1, the path over the
    /// ground's heights at the nodes.
    pub path_length_m: f64,
    /// Objective value.
    pub cost: f64,
    /// Exact clearance of the plan (m); +inf (null) on a map without
    /// obstacles, and under the spso objective (not measured).
    #[serde(with = "crate::serde_inf")]
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub min_clearance_m: f64,
    /// Plan clear of obstacles and the ground (under the spso objective: no
    /// term at the penalty or +inf).
    pub plan_collision_free: bool,
    /// The nine waypoints (m); under the spso objective the start, the 10
    /// nodes and the goal, above sea level.
    pub waypoints_m: Vec<[f64; 3]>,
    /// The one flight, when the spec flies the plans.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flight: Option<FlightFigures>,
    /// Best J after each iteration, as (evaluations, J), when the spec keeps it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub convergence: Vec<(usize, f64)>,
    /// The robustness flights, when the spec has them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub robust_flights: Vec<FlightOutcome>,
    /// Planning wall time on one thread (ms), when the runner was given a
    /// clock: the only field that varies between runs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plan_ms: Option<f64>,
}

impl Record {
    /// The plan is collision-free, and so is its flight where it was flown.
    pub fn success(&self) -> bool {
        self.plan_collision_free && self.flight.is_none_or(|f| f.collision_free)
    }

    /// The flight's figures; NaN throughout for a plan that was not flown.
    pub fn flown(&self) -> FlightFigures {
        self.flight.unwrap_or(FlightFigures {
            collision_free: false,
            mean_error_m: f64::NAN,
            rmse_m: f64::NAN,
            max_error_m: f64::NAN,
            total_path_m: f64::NAN,
            mission_time_s: f64::NAN,
            energy_j: f64::NAN,
            energy_efficiency_pct: f64::NAN,
        })
    }

    /// The nine waypoints as vectors.
    pub fn waypoints(&self) -> Vec<glam::DVec3> {
        self.waypoints_m.iter().map(|w| glam::DVec3::from_array(*w)).collect()
    }
}

/// A record as one CSV row: the scalars (waypoints, convergence and the
/// robustness flights are in the JSON Lines file). The clock stays the last column.
#[derive(Serialize)]
struct CsvRow<'a> {
    job: usize,
    map: &'a str,
    translation_m: String,
    algo: &'a str,
    seed: u64,
    evaluations: usize,
    path_length_m: f64,
    cost: f64,
    min_clearance_m: f64,
    plan_collision_free: bool,
    flight_collision_free: Option<bool>,
    mean_error_m: Option<f64>,
    rmse_m: Option<f64>,
    max_error_m: Option<f64>,
    total_path_m: Option<f64>,
    mission_time_s: Option<f64>,
    energy_j: Option<f64>,
    energy_efficiency_pct: Option<f64>,
    robust_flights: usize,
    robust_collisions: usize,
    plan_ms: Option<f64>,
}

/// The records as CSV (through the `csv` crate), one row per record.
pub fn records_csv(records: &[Record]) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in records {
        let f = r.flight.as_ref();
        w.serialize(CsvRow {
            job: r.job,
            map: &r.map,
            translation_m: r
                .translation_m
                .map_or_else(String::new, |t| format!("{} {} {}", t[0], t[1], t[2])),
            algo: &r.algo,
            seed: r.seed,
            evaluations: r.evaluations,
            path_length_m: r.path_length_m,
            cost: r.cost,
            min_clearance_m: r.min_clearance_m,
            plan_collision_free: r.plan_collision_free,
            flight_collision_free: f.map(|f| f.collision_free),
            mean_error_m: f.map(|f| f.mean_error_m),
            rmse_m: f.map(|f| f.rmse_m),
            max_error_m: f.map(|f| f.max_error_m),
            total_path_m: f.map(|f| f.total_path_m),
            mission_time_s: f.map(|f| f.mission_time_s),
            energy_j: f.map(|f| f.energy_j),
            energy_efficiency_pct: f.map(|f| f.energy_efficiency_pct),
            robust_flights: r.robust_flights.len(),
            robust_collisions: r.robust_flights.iter().filter(|o| o.collided).count(),
            plan_ms: r.plan_ms,
        })
        .map_err(|e| Error::invalid("records.csv", e.to_string()))?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| Error::invalid("records.csv", e.to_string()))?;
    String::from_utf8(bytes).map_err(|e| Error::invalid("records.csv", e.to_string()))
}

/// The first line of a records file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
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
    header
        .spec
        .validate()
        .map_err(|e| Error::invalid(format!("{name}:1"), e.to_string()))?;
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
