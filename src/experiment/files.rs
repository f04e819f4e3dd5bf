//! The files of an experiment (native only): the spec's maps loaded from
//! their paths, and the records file a run streams into, one record per
//! line as each job completes, so that an interrupted run keeps every
//! complete record and `resume` runs only the rest. The command line and the
//! Python package both run sweeps through it; what drives the jobs (a
//! progress bar, Ctrl-C) stays with them.

use std::io::Write as _;
use std::path::Path;
use std::sync::Mutex;

use super::record::{Record, parse_records, records_jsonl};
use super::{Shard, Spec};
use crate::error::{Error, Result};
use crate::model::VehicleParams;
use crate::planning::{Map, ObjectiveWeights, PlanningProblem};
use crate::sim::ReferenceParams;

/// The label of a map file in records and tables: its file stem.
pub fn label_of(path: &Path) -> String {
    path.file_stem()
        .map_or_else(|| path.display().to_string(), |s| s.to_string_lossy().into_owned())
}

/// The planning problem of a map for `vehicle` with the default reference
/// speed and objective weights: what every command and sweep plans on.
pub fn default_problem(map: Map, vehicle: &VehicleParams) -> Result<PlanningProblem> {
    PlanningProblem::new(
        map,
        vehicle,
        ReferenceParams::default().cruise_speed_m_s,
        ObjectiveWeights::default(),
    )
}

/// The spec's maps, loaded ([`Map::load_or_embedded`]) and labelled by file
/// stem, with the number of the embedded map each fell back to, if any.
pub fn load_spec_maps(spec: &Spec, vehicle: &VehicleParams) -> Result<Vec<(String, PlanningProblem, Option<usize>)>> {
    spec.maps
        .iter()
        .map(|m| {
            let path = Path::new(m);
            let (map, embedded) = Map::load_or_embedded(path, vehicle.uav_radius_m())?;
            Ok((label_of(path), default_problem(map, vehicle)?, embedded))
        })
        .collect()
}

/// A records file being written: the header and the records kept from an
/// earlier run, then each new record appended as a line as it arrives
/// ([`RecordsFile::append`], callable from any thread), and at the end the
/// whole file rewritten in job order ([`RecordsFile::finish`]), so that an
/// unsharded file equals a merged one.
#[derive(Debug)]
pub struct RecordsFile {
    spec: Spec,
    shard: Shard,
    path: std::path::PathBuf,
    kept: Vec<Record>,
    file: Mutex<std::fs::File>,
}

impl RecordsFile {
    /// Starts the records file of `shard` at `path`. With `resume`, the
    /// complete records of an earlier run of the same spec and shard are
    /// kept (a line cut by an interruption is dropped); a file of another
    /// spec or shard is refused. The file is rewritten at once (atomically)
    /// with what is kept.
    pub fn open(spec: &Spec, shard: Shard, path: &Path, resume: bool) -> Result<Self> {
        let name = path.display().to_string();
        let io = |e: std::io::Error| Error::Io {
            path: name.clone(),
            message: e.to_string(),
        };
        let mut kept = Vec::new();
        if resume && path.exists() {
            let text = crate::fsio::read_text(path).map_err(io)?;
            let complete = text.rfind('\n').map_or("", |end| &text[..=end]);
            if !complete.is_empty() {
                let (header, records) = parse_records(&name, complete)?;
                if header.spec_hash != spec.hash()? || header.shard != shard {
                    return Err(Error::invalid(
                        name,
                        format!(
                            "cannot resume: the file holds shard {}/{} of spec {}, not shard {}/{} of spec {}",
                            header.shard.k,
                            header.shard.n,
                            header.spec_hash,
                            shard.k,
                            shard.n,
                            spec.hash()?
                        ),
                    ));
                }
                kept = records;
            }
        }
        crate::fsio::write_atomic(path, records_jsonl(spec, shard, &kept)?.as_bytes()).map_err(io)?;
        let file = std::fs::OpenOptions::new().append(true).open(path).map_err(io)?;
        Ok(Self {
            spec: spec.clone(),
            shard,
            path: path.to_path_buf(),
            kept,
            file: Mutex::new(file),
        })
    }

    /// The records kept from an earlier run, in job order.
    pub fn kept(&self) -> &[Record] {
        &self.kept
    }

    /// The jobs already done: those of the kept records.
    pub fn done(&self) -> Vec<usize> {
        self.kept.iter().map(|r| r.job).collect()
    }

    /// Appends one record as a line, flushed.
    pub fn append(&self, record: &Record) -> Result<()> {
        let mut line = serde_json::to_string(record).map_err(|e| Error::invalid("records", e.to_string()))?;
        line.push('\n');
        let mut f = self
            .file
            .lock()
            .map_err(|_| Error::invalid("records", "the records file's lock is poisoned"))?;
        f.write_all(line.as_bytes())
            .and_then(|()| f.flush())
            .map_err(|e| Error::Io {
                path: self.path.display().to_string(),
                message: e.to_string(),
            })
    }

    /// Rewrites the file with the kept and the `new` records in job order and
    /// returns them all.
    pub fn finish(self, new: Vec<Record>) -> Result<Vec<Record>> {
        let mut all = self.kept;
        all.extend(new);
        all.sort_by_key(|r| r.job);
        crate::fsio::write_atomic(&self.path, records_jsonl(&self.spec, self.shard, &all)?.as_bytes()).map_err(
            |e| Error::Io {
                path: self.path.display().to_string(),
                message: e.to_string(),
            },
        )?;
        Ok(all)
    }
}

/// Reads and merges records files ([`super::merge`]): one spec, every job once.
pub fn merge_files(paths: &[impl AsRef<Path>]) -> Result<(Spec, Vec<Record>)> {
    let files = paths
        .iter()
        .map(|p| {
            let p = p.as_ref();
            let name = p.display().to_string();
            let text = crate::fsio::read_text(p).map_err(|e| Error::Io {
                path: name.clone(),
                message: e.to_string(),
            })?;
            let (header, records) = parse_records(&name, &text)?;
            Ok((name, header, records))
        })
        .collect::<Result<Vec<_>>>()?;
    super::merge(files)
}
