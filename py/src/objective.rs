//! A Python callable as the crate's [`Objective`]. It is only ever called on
//! the thread that holds the GIL (runs on it are never parallel), one row at
//! a time as a (d,) array, or, vectorized, once per batch with an (n, d)
//! array. The first exception it raises is kept, every later evaluation of
//! the run scores +inf without calling it, and the driver re-raises the
//! exception (traceback included) as soon as the step returns.

use std::sync::Mutex;

use numpy::{AllowTypeChange, PyArray1, PyArrayLike1, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use quadplan::optim::Objective;

use crate::arrays;

/// A Python function to minimise.
pub struct PyObjective {
    fun: Py<PyAny>,
    vectorized: bool,
    dim: usize,
    error: Mutex<Option<PyErr>>,
}

impl PyObjective {
    /// `fun(x)` of a (d,) array returns a number; with `vectorized`,
    /// `fun(X)` of an (n, d) array returns n numbers.
    pub fn new(fun: Py<PyAny>, vectorized: bool, dim: usize) -> Self {
        Self {
            fun,
            vectorized,
            dim,
            error: Mutex::new(None),
        }
    }

    /// The exception `fun` raised, if any (taken: the next call finds none).
    pub fn take_error(&self) -> Option<PyErr> {
        self.error.lock().ok().and_then(|mut e| e.take())
    }

    /// True once `fun` has raised (the error not yet taken).
    pub fn failed(&self) -> bool {
        self.error.lock().map_or(true, |e| e.is_some())
    }

    fn keep(&self, e: PyErr) {
        if let Ok(mut slot) = self.error.lock()
            && slot.is_none()
        {
            *slot = Some(e);
        }
    }

    fn call_rows(&self, py: Python<'_>, xs: &[Vec<f64>], out: &mut [f64]) -> PyResult<()> {
        let fun = self.fun.bind(py);
        if self.vectorized {
            let batch = arrays::array2(py, xs, self.dim)?;
            let values: PyArrayLike1<'_, f64, AllowTypeChange> =
                fun.call1((batch,))?.extract().map_err(|e: PyErr| {
                    PyValueError::new_err(format!(
                        "a vectorized fun must return one number per row of its (n, d) argument: {e}"
                    ))
                })?;
            if values.len() != xs.len() {
                return Err(PyValueError::new_err(format!(
                    "a vectorized fun returned {} values for {} rows",
                    values.len(),
                    xs.len()
                )));
            }
            for (f, v) in out.iter_mut().zip(values.as_array().iter()) {
                *f = *v;
            }
        } else {
            for (x, f) in xs.iter().zip(out.iter_mut()) {
                let value = fun.call1((PyArray1::from_slice(py, x),))?;
                *f = value.extract::<f64>().map_err(|e| {
                    PyValueError::new_err(format!("fun must return a number, got {}: {e}", value.get_type()))
                })?;
            }
        }
        Ok(())
    }
}

impl Objective for PyObjective {
    fn evaluate(&self, x: &[f64]) -> f64 {
        let mut out = [f64::INFINITY];
        self.evaluate_batch(&[x.to_vec()], &mut out);
        out[0]
    }

    fn evaluate_batch(&self, xs: &[Vec<f64>], out: &mut [f64]) {
        out.fill(f64::INFINITY);
        if self.failed() {
            return;
        }
        // Attaching on the thread that already holds the GIL only counts it.
        Python::attach(|py| {
            if let Err(e) = self.call_rows(py, xs, out) {
                out.fill(f64::INFINITY);
                self.keep(e);
            }
        });
    }
}
