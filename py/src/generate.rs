//! `quadplan.generate_maps`: seeded benchmark maps, as `quadplan maps
//! generate` writes them, made in parallel and stoppable by Ctrl-C.

use pyo3::prelude::*;
use rayon::prelude::*;

use quadplan::model::VehicleParams;
use quadplan::planning::generate::{Difficulty, MAX_GENERATED_OBSTACLES, generate};

use crate::errors::{IntoPy, invalid};
use crate::interrupt::interruptible;
use crate::map::PyMap;

/// Most maps one `generate_maps` call makes (as `quadplan maps generate --count`).
const MAX_COUNT: usize = 1000;

/// Seeded benchmark maps whose mission points are feasible by
/// construction, each with its measured difficulty and best path found:
/// map `i` of the series is the file `quadplan maps generate --seed SEED
/// --count COUNT --obstacles OBSTACLES --difficulty DIFFICULTY` writes as
/// `DIFFICULTY-{i+1:02}.toml`. `difficulty` is `easy`, `medium` or `hard`.
/// Runs in parallel with the GIL released; Ctrl-C stops it.
#[pyfunction]
#[pyo3(signature = (seed = 1, count = 10, obstacles = 8, difficulty = "medium"))]
pub fn generate_maps(
    py: Python<'_>,
    seed: u64,
    count: usize,
    obstacles: usize,
    difficulty: &str,
) -> PyResult<Vec<PyMap>> {
    let difficulty: Difficulty = difficulty.parse().py_err()?;
    if !(1..=MAX_COUNT).contains(&count) {
        return Err(invalid("count", format!("need 1..={MAX_COUNT}, got {count}")));
    }
    if !(1..=MAX_GENERATED_OBSTACLES).contains(&obstacles) {
        return Err(invalid(
            "obstacles",
            format!("need 1..={MAX_GENERATED_OBSTACLES}, got {obstacles}"),
        ));
    }
    let vehicle = VehicleParams::default();
    let maps = interruptible(py, |stop| {
        (0..count)
            .into_par_iter()
            .map(|i| {
                if stop.load(std::sync::atomic::Ordering::Relaxed) {
                    return Err(quadplan::Error::Interrupted);
                }
                generate(seed, i, obstacles, difficulty, &vehicle)
            })
            .collect::<quadplan::Result<Vec<_>>>()
    })?
    .py_err()?;
    Ok(maps.into_iter().map(|map| PyMap { map }).collect())
}
