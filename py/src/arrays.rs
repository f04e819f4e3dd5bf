//! numpy in and out: array-likes of any float-convertible dtype are read
//! into plain vectors with their shape checked, and every refusal is a
//! `quadplan.InvalidInput` naming the argument; results leave as new
//! float64 arrays.

use glam::DVec3;
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLikeDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

use crate::errors::invalid;

/// An array-like's values (C order) and shape.
pub struct Read {
    /// The values, row-major.
    pub values: Vec<f64>,
    /// The shape.
    pub shape: Vec<usize>,
}

/// Values copied between two looks for Ctrl-C: a large batch (10^7 rows of
/// 18) is read in about a second, and a signal stops it part way.
const SIGNAL_CHECK_VALUES: usize = 1 << 20;

/// Reads any array-like of numbers.
pub fn read(field: &str, obj: &Bound<'_, PyAny>) -> PyResult<Read> {
    let array: PyArrayLikeDyn<'_, f64, AllowTypeChange> = obj
        .extract()
        .map_err(|e| invalid(field, format!("must be an array of numbers ({e})")))?;
    let shape = array.shape().to_vec();
    let view = array.as_array();
    let mut values = Vec::with_capacity(view.len());
    match view.as_slice() {
        Some(flat) => {
            for part in flat.chunks(SIGNAL_CHECK_VALUES) {
                obj.py().check_signals()?;
                values.extend_from_slice(part);
            }
        }
        None => {
            for (k, v) in view.iter().enumerate() {
                if k % SIGNAL_CHECK_VALUES == 0 {
                    obj.py().check_signals()?;
                }
                values.push(*v);
            }
        }
    }
    Ok(Read { values, shape })
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// Refuses the first non-finite value, naming its index.
fn check_finite(field: &str, r: &Read) -> PyResult<()> {
    if let Some(k) = r.values.iter().position(|v| !v.is_finite()) {
        let at = match r.shape.as_slice() {
            [_, cols] => format!("{field}[{}, {}]", k / cols, k % cols),
            _ => format!("{field}[{k}]"),
        };
        return Err(invalid(&at, format!("must be finite, got {}", r.values[k])));
    }
    Ok(())
}

/// Exactly `n` finite numbers (an array of shape (n,)).
pub fn vector(field: &str, obj: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<f64>> {
    let r = read(field, obj)?;
    if r.shape != [n] {
        return Err(invalid(
            field,
            format!("must have shape ({n},), got {}", shape_text(&r.shape)),
        ));
    }
    check_finite(field, &r)?;
    Ok(r.values)
}

/// A point: three finite numbers.
pub fn point(field: &str, obj: &Bound<'_, PyAny>) -> PyResult<DVec3> {
    let v = vector(field, obj, 3)?;
    Ok(DVec3::new(v[0], v[1], v[2]))
}

/// Finite rows of `cols` numbers: an array of shape (k, cols); with `one_row`
/// a 1-D array of `cols` numbers is read as one row. Returns the rows and
/// whether the input was 1-D.
pub fn rows(field: &str, obj: &Bound<'_, PyAny>, cols: usize, one_row: bool) -> PyResult<(Vec<Vec<f64>>, bool)> {
    let r = read(field, obj)?;
    let flat = match r.shape.as_slice() {
        [n] if one_row && *n == cols => true,
        [_, c] if *c == cols => false,
        // An empty list has no rows, whatever their width.
        [0] => false,
        _ => {
            let want = if one_row {
                format!("({cols},) or (n, {cols})")
            } else {
                format!("(n, {cols})")
            };
            return Err(invalid(
                field,
                format!("must have shape {want}, got {}", shape_text(&r.shape)),
            ));
        }
    };
    check_finite(field, &r)?;
    let mut rows = Vec::new();
    if let Some(n) = r.values.len().checked_div(cols) {
        rows.reserve(n);
        for part in r.values.chunks(SIGNAL_CHECK_VALUES.next_multiple_of(cols)) {
            obj.py().check_signals()?;
            rows.extend(part.chunks(cols).map(<[f64]>::to_vec));
        }
    }
    Ok((rows, flat))
}

/// Points: an array of shape (k, 3).
pub fn points(field: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<DVec3>> {
    Ok(rows(field, obj, 3, false)?
        .0
        .into_iter()
        .map(|p| DVec3::new(p[0], p[1], p[2]))
        .collect())
}

/// A 1-D float64 array.
pub fn array1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A (k, cols) float64 array from rows of length `cols` (a row of another
/// length is an internal error, raised rather than hidden).
pub fn array2<'py>(
    py: Python<'py>,
    rows: impl IntoIterator<Item = impl AsRef<[f64]>>,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mut flat = Vec::new();
    let mut k = 0;
    for r in rows {
        flat.extend_from_slice(r.as_ref());
        k += 1;
    }
    let array = Array2::from_shape_vec((k, cols), flat)
        .map_err(|e| PyRuntimeError::new_err(format!("quadplan: rows of unequal length ({e})")))?;
    Ok(array.into_pyarray(py))
}

/// A (k, 3) array of points.
pub fn points_array<'py>(py: Python<'py>, points: &[DVec3]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    array2(py, points.iter().map(|p| p.to_array()), 3)
}

/// A search box as a (d, 2) array of (lower, upper) per coordinate.
pub fn bounds<'py>(py: Python<'py>, space: &quadplan::optim::SearchSpace) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows = space.lower().iter().zip(space.upper()).map(|(lo, hi)| [*lo, *hi]);
    array2(py, rows, 2)
}
