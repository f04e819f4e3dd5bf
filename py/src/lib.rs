//! `quadplan._quadplan`: the Python extension module over quadplan's pure
//! core. It converts, validates and releases the GIL; it holds no planning,
//! flight or optimiser logic of its own. The Python package (`python/quadplan`)
//! adds the thin layer users call: bounds in scipy's forms, `OptimizeResult`,
//! pandas tables.
//!
//! Threads: long work (plan, fly, robust, sweeps, large batches of the
//! planning objective) runs with the GIL released and stops on Ctrl-C
//! (`interrupt`). A Python objective is only ever called on the thread that
//! holds the GIL, never from rayon's workers.

mod arrays;
mod asktell;
mod benchmark;
mod errors;
mod flight;
mod generate;
mod interrupt;
mod map;
mod objective;
mod optimizer;
mod options;
mod plan;
mod problem;
mod replan;
mod sweep;

use pyo3::prelude::*;

/// Native part of the quadplan package; import `quadplan` instead.
#[pymodule]
fn _quadplan(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("InvalidInput", py.get_type::<errors::InvalidInput>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<map::PyMap>()?;
    m.add_class::<problem::PyPlanningProblem>()?;
    m.add_class::<optimizer::PyOptimizer>()?;
    m.add_class::<benchmark::PySpsoProblem>()?;
    m.add_function(wrap_pyfunction!(benchmark::benchmark, m)?)?;
    m.add_function(wrap_pyfunction!(generate::generate_maps, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(flight::fly, m)?)?;
    m.add_function(wrap_pyfunction!(flight::robust, m)?)?;
    m.add_function(wrap_pyfunction!(replan::fly_replan, m)?)?;
    m.add_function(wrap_pyfunction!(replan::replay, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::spec_check, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::spec_to_toml, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::spec_from_toml, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::run_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::parse_records, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::merge_records, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::write_text, m)?)?;
    Ok(())
}
