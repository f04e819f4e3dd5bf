//! The crate's optimisers on any objective: a Python function, a
//! `PlanningProblem` (scored natively, the GIL released), or the caller
//! itself through ask and tell. The Python package's `Optimizer` and
//! `minimize` wrap the class here.

use std::cell::RefCell;
use std::sync::{Arc, Mutex};

use numpy::PyArray2;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use quadplan::optim::problem::ObjectiveRef;
use quadplan::optim::{Leaders, Objective, Run, SearchSpace, State};

use crate::arrays;
use crate::asktell::Driver;
use crate::errors::{IntoPy, invalid};
use crate::objective::PyObjective;
use crate::options::config;
use crate::problem::PyPlanningProblem;

/// A run whose objective the Rust side calls.
struct Direct {
    run: Run<'static, dyn Objective + Send>,
    /// The Python function, when it is one (else the objective is native).
    python: Option<Arc<PyObjective>>,
}

enum Mode {
    Direct(Box<Direct>),
    AskTell(Box<Driver>),
}

/// A steppable run of one of the crate's optimisers (the Python package's
/// `Optimizer` wraps it).
#[pyclass(name = "NativeOptimizer", module = "quadplan._quadplan")]
pub struct PyOptimizer {
    mode: Mutex<Mode>,
    dim: usize,
    /// Set when the objective raised: the run is over.
    failed: bool,
}

#[pymethods]
impl PyOptimizer {
    /// `fun`: a Python callable, a PlanningProblem, or None for ask and tell.
    #[new]
    #[pyo3(signature = (fun, lower, upper, algorithm, agents, iterations, seed, vectorized, initial = None, maxfevals = None, options = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        fun: Option<&Bound<'_, PyAny>>,
        lower: &Bound<'_, PyAny>,
        upper: &Bound<'_, PyAny>,
        algorithm: &str,
        agents: usize,
        iterations: usize,
        seed: u64,
        vectorized: bool,
        initial: Option<&Bound<'_, PyAny>>,
        maxfevals: Option<usize>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let lower = arrays::read("bounds", lower)?.values;
        let upper = arrays::read("bounds", upper)?.values;
        let space = SearchSpace::new(lower, upper).py_err()?;
        let dim = space.dim();
        let config = config(algorithm, agents, iterations, seed, maxfevals, options, true)?;
        config.validate_for_dim(dim).py_err()?;
        let initial = match initial {
            Some(x0) => Some(arrays::rows("x0", x0, dim, true)?.0),
            None => None,
        };
        let mode = match fun {
            None => Mode::AskTell(Box::new(Driver::start(space, config, initial))),
            Some(f) => {
                let (objective, python, config): (Arc<dyn Objective + Send>, _, _) =
                    if let Ok(p) = f.cast::<PyPlanningProblem>() {
                        (p.get().problem.clone(), None, config)
                    } else {
                        if !f.is_callable() {
                            return Err(invalid(
                                "fun",
                                "must be callable, a PlanningProblem, or None (ask and tell)",
                            ));
                        }
                        let o = Arc::new(PyObjective::new(f.clone().unbind(), vectorized, dim));
                        // Python code never runs on rayon's threads.
                        (o.clone(), Some(o), config.parallel(false))
                    };
                if python.is_none() && dim != quadplan::planning::objective::DECISION_DIM {
                    return Err(invalid(
                        "bounds",
                        format!("a PlanningProblem has 18 coordinates, the bounds {dim}"),
                    ));
                }
                let run = Run::with_ref(ObjectiveRef::Shared(objective), space, config, initial.as_deref());
                // The start population is scored here: what fun raised comes first.
                if let Some(e) = python.as_ref().and_then(|p| p.take_error()) {
                    return Err(e);
                }
                Mode::Direct(Box::new(Direct {
                    run: run.py_err()?,
                    python,
                }))
            }
        };
        Ok(Self {
            mode: Mutex::new(mode),
            dim,
            failed: false,
        })
    }

    /// Runs one iteration; False (nothing done) once the budget is spent.
    /// Re-raises what the objective raised.
    fn step(&mut self, py: Python<'_>) -> PyResult<bool> {
        if self.failed {
            return Err(PyRuntimeError::new_err(
                "the objective raised an exception: this run is over",
            ));
        }
        let mut mode = self
            .mode
            .lock()
            .map_err(|_| PyRuntimeError::new_err("optimizer lock poisoned"))?;
        let Mode::Direct(d) = &mut *mode else {
            return Err(PyRuntimeError::new_err(
                "an ask-and-tell optimizer (fun=None) is stepped by ask() and tell()",
            ));
        };
        let stepped = match &d.python {
            Some(p) => {
                // The GIL is held (fun runs on this thread): Ctrl-C is looked
                // for between the long parts of the iteration, and a raising
                // fun ends it there too.
                let signal: RefCell<Option<PyErr>> = RefCell::new(None);
                let interrupted = || {
                    if signal.borrow().is_some() || p.failed() {
                        return true;
                    }
                    match py.check_signals() {
                        Ok(()) => false,
                        Err(e) => {
                            *signal.borrow_mut() = Some(e);
                            true
                        }
                    }
                };
                let stepped = d.run.step_until(&interrupted);
                if let Some(e) = p.take_error().or_else(|| signal.take()) {
                    self.failed = true;
                    return Err(e);
                }
                stepped.unwrap_or(false)
            }
            None => {
                let run = &mut d.run;
                py.detach(|| run.step())
            }
        };
        Ok(stepped)
    }

    /// True once the budget is spent.
    fn is_done(&self) -> PyResult<bool> {
        let mut mode = self
            .mode
            .lock()
            .map_err(|_| PyRuntimeError::new_err("optimizer lock poisoned"))?;
        Ok(self.failed
            || match &mut *mode {
                Mode::Direct(d) => d.run.is_done(),
                Mode::AskTell(t) => t.stop(),
            })
    }

    /// The points to score next, an (n, d) array (ask and tell only).
    fn ask<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let mut mode = self
            .mode
            .lock()
            .map_err(|_| PyRuntimeError::new_err("optimizer lock poisoned"))?;
        let Mode::AskTell(t) = &mut *mode else {
            return Err(PyRuntimeError::new_err("ask() needs an optimizer made without fun"));
        };
        let batch = py.detach(|| t.ask());
        match batch {
            Some(xs) => arrays::array2(py, &xs, self.dim),
            None => Err(PyRuntimeError::new_err("the budget is spent: stop() is True")),
        }
    }

    /// Hands back the values of the points of the last ask(), in order.
    fn tell(&mut self, py: Python<'_>, x: &Bound<'_, PyAny>, values: &Bound<'_, PyAny>) -> PyResult<()> {
        let mut mode = self
            .mode
            .lock()
            .map_err(|_| PyRuntimeError::new_err("optimizer lock poisoned"))?;
        let Mode::AskTell(t) = &mut *mode else {
            return Err(PyRuntimeError::new_err("tell() needs an optimizer made without fun"));
        };
        let Some(pending) = t.pending() else {
            return Err(PyRuntimeError::new_err("tell() without ask(): call ask() first"));
        };
        let n = pending.len();
        let (told, _) = arrays::rows("X", x, self.dim, false)?;
        if told.as_slice() != pending {
            return Err(invalid(
                "X",
                "must be the points of the last ask(), in order (these optimisers choose their own points)",
            ));
        }
        let values = arrays::read("values", values)?;
        if values.shape != [n] {
            return Err(invalid("values", format!("need {n} values, one per point asked")));
        }
        // NaN counts as +inf, as in every run.
        let values: Vec<f64> = values
            .values
            .into_iter()
            .map(|v| if v.is_nan() { f64::INFINITY } else { v })
            .collect();
        py.detach(|| t.tell(values));
        Ok(())
    }

    /// The state after the last iteration, as a dict.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mut mode = self
            .mode
            .lock()
            .map_err(|_| PyRuntimeError::new_err("optimizer lock poisoned"))?;
        let state = match &mut *mode {
            Mode::Direct(d) => d.run.state().clone(),
            // Before the start population is told, there is no state yet.
            Mode::AskTell(t) => t.state.clone().ok_or_else(|| {
                PyRuntimeError::new_err("no state before the start population is told: call ask() and tell() first")
            })?,
        };
        state_dict(py, &state, self.dim)
    }
}

/// A state as the dict the Python layer reads.
pub fn state_dict<'py>(py: Python<'py>, s: &State, dim: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("iteration", s.iteration)?;
    d.set_item("evaluations", s.evaluations)?;
    d.set_item("budget", s.budget)?;
    d.set_item("phase", s.phase)?;
    d.set_item("population", arrays::array2(py, &s.population.positions, dim)?)?;
    d.set_item("population_fun", arrays::array1(py, &s.population.fitness))?;
    let (kind, leaders) = match &s.leaders {
        Leaders::GlobalBest(_) => ("global-best", s.leaders.positions()),
        Leaders::Wolves { .. } => ("wolves", s.leaders.positions()),
        Leaders::Rabbit(_) => ("rabbit", s.leaders.positions()),
        Leaders::Mean(_) => ("mean", s.leaders.positions()),
    };
    d.set_item("leaders_kind", kind)?;
    d.set_item("leaders", arrays::array2(py, leaders, dim)?)?;
    d.set_item("x", arrays::array1(py, &s.best_position))?;
    d.set_item("fun", s.best_fitness)?;
    let best: Vec<f64> = s.history.iter().map(|h| h.best_fitness).collect();
    let nfev: Vec<i64> = s.history.iter().map(|h| h.evaluations as i64).collect();
    d.set_item("history", arrays::array1(py, &best))?;
    d.set_item("history_nfev", numpy::PyArray1::from_vec(py, nfev))?;
    d.set_item("stop", s.stop)?;
    let runs = PyList::empty(py);
    for r in &s.runs {
        let run = PyDict::new(py);
        run.set_item("regime", r.regime)?;
        run.set_item("popsize", r.popsize)?;
        run.set_item("sigma0_fraction", r.sigma0)?;
        run.set_item("nfev", r.evaluations)?;
        run.set_item("generations", r.generations)?;
        run.set_item("fun", r.best)?;
        run.set_item("stop", r.stop.clone())?;
        runs.append(run)?;
    }
    d.set_item("runs", runs)?;
    Ok(d)
}
