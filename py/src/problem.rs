//! `quadplan.PlanningProblem`: the paper's objective J on one map, for any
//! Python optimiser. Batches are scored with the GIL released, on rayon's
//! threads when they are large, and every value equals the crate's J bit
//! for bit.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::Ordering;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use quadplan::optim::Objective;
use quadplan::planning::objective::DECISION_DIM;
use quadplan::planning::{ObjectiveWeights, PlanSummary, PlanningProblem};
use quadplan::sim::ReferenceParams;

use crate::arrays;
use crate::errors::IntoPy;
use crate::interrupt::interruptible;
use crate::map::PyMap;

/// Batches at least this large are scored on rayon's threads (measured: a
/// smaller batch costs less than handing it out).
const PARALLEL_FROM: usize = 512;
/// Rows scored between two looks for Ctrl-C (about 10 ms of work).
const SCORE_CHUNK: usize = 2048;

/// The planning objective J = (d + w_E E)(1 + zeta V) of one map over the 18
/// coordinates of the six free waypoints (2-4 and 6-8, x y z each, m).
///
/// `margin_m` is the clearance demanded beyond the UAV radius (m);
/// `payload_kg` the payload carried after the hold point (None: the
/// airframe's, 1 kg); `vehicle` a vehicle TOML file (None: the embedded
/// airframe). Usable directly as `fun` by scipy, pycma or mealpy: calling the
/// problem is `evaluate`.
#[pyclass(name = "PlanningProblem", module = "quadplan", frozen)]
pub struct PyPlanningProblem {
    pub problem: Arc<PlanningProblem>,
    map: PyMap,
}

impl PyPlanningProblem {
    /// The problem CLI commands plan on, for a map and an airframe.
    pub fn build(map: &PyMap, margin_m: f64, payload_kg: Option<f64>, vehicle: Option<PathBuf>) -> PyResult<Self> {
        let base = crate::flight::vehicle(vehicle.as_deref(), payload_kg)?;
        let weights = ObjectiveWeights {
            safety_margin_m: margin_m,
            ..ObjectiveWeights::default()
        };
        let problem = PlanningProblem::new(
            map.map.clone(),
            &base,
            ReferenceParams::default().cruise_speed_m_s,
            weights,
        )
        .py_err()?;
        Ok(Self {
            problem: Arc::new(problem),
            map: map.clone(),
        })
    }
}

/// Scores rows of `objective` with the GIL released: in parallel chunks for
/// large batches, each chunk through the objective's batch evaluation, so
/// the values equal the crate's bit for bit; Ctrl-C stops a large batch.
pub fn scores<O: Objective + ?Sized>(py: Python<'_>, objective: &O, xs: &[Vec<f64>]) -> PyResult<Vec<f64>> {
    if xs.len() < PARALLEL_FROM {
        let mut out = vec![0.0; xs.len()];
        py.detach(|| objective.evaluate_batch(xs, &mut out));
        return Ok(out);
    }
    // In chunks on all cores, each checking for Ctrl-C first; a chunk
    // takes well under a second, and chunking leaves the values' bits alone.
    interruptible(py, |stop| {
        let mut out = vec![0.0; xs.len()];
        out.par_chunks_mut(SCORE_CHUNK)
            .zip(xs.par_chunks(SCORE_CHUNK))
            .try_for_each(|(out, xs)| {
                if stop.load(Ordering::Relaxed) {
                    return Err(quadplan::Error::Interrupted);
                }
                objective.evaluate_batch(xs, out);
                Ok(())
            })
            .map(|()| out)
    })?
    .py_err()
}

#[pymethods]
impl PyPlanningProblem {
    #[new]
    #[pyo3(signature = (map, margin_m = 0.2, payload_kg = None, vehicle = None))]
    fn new(map: PyRef<'_, PyMap>, margin_m: f64, payload_kg: Option<f64>, vehicle: Option<PathBuf>) -> PyResult<Self> {
        Self::build(&map, margin_m, payload_kg, vehicle)
    }

    /// The map.
    #[getter]
    fn map(&self) -> PyMap {
        self.map.clone()
    }

    /// Number of decision variables: 18.
    #[getter]
    fn dim(&self) -> usize {
        DECISION_DIM
    }

    /// The box as an (18, 2) array of (lower, upper) per coordinate (m):
    /// the map's search box for each of the six free waypoints.
    #[getter]
    fn bounds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        arrays::bounds(py, &self.problem.space())
    }

    /// Clearance demanded beyond the UAV radius (m).
    #[getter]
    fn margin_m(&self) -> f64 {
        self.problem.safety_margin_m()
    }

    /// The UAV's collision radius (m).
    #[getter]
    fn uav_radius_m(&self) -> f64 {
        self.problem.uav_radius_m()
    }

    /// The map's best-known length for this radius and margin (m), or None.
    #[getter]
    fn best_known_m(&self) -> Option<f64> {
        self.problem.best_known_m()
    }

    /// The numbers J is made of beyond the map, for a port of the objective:
    /// `cruise_speed_m_s`, `energy_weight_m_per_j`, `zeta`, `inflate_m`,
    /// `mass_empty_kg`, `mass_loaded_kg`, `drag_n_s_per_m` (3,),
    /// `power_per_thrust_pow_1_5` and `samples_per_segment`.
    #[getter]
    fn constants<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.problem.constants();
        let d = PyDict::new(py);
        d.set_item("cruise_speed_m_s", c.cruise_speed_m_s)?;
        d.set_item("energy_weight_m_per_j", c.energy_weight_m_per_j)?;
        d.set_item("zeta", c.zeta)?;
        d.set_item("inflate_m", c.inflate_m)?;
        d.set_item("mass_empty_kg", c.mass_empty_kg)?;
        d.set_item("mass_loaded_kg", c.mass_loaded_kg)?;
        d.set_item("drag_n_s_per_m", arrays::array1(py, &c.drag_n_s_per_m))?;
        d.set_item("power_per_thrust_pow_1_5", c.power_per_thrust_pow_1_5)?;
        d.set_item("samples_per_segment", c.samples_per_segment)?;
        Ok(d)
    }

    /// J at `x`: a float for one point of shape (18,), a float64 array of
    /// shape (n,) for rows of shape (n, 18). Equal bit for bit to the crate's
    /// objective; scored with the GIL released, in parallel for large n.
    /// Non-finite input raises `InvalidInput` naming the element.
    fn evaluate<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (rows, single) = arrays::rows("x", x, DECISION_DIM, true)?;
        let values = scores(py, &*self.problem, &rows)?;
        if single {
            Ok(values[0].into_pyobject(py)?.into_any())
        } else {
            Ok(PyArray1::from_vec(py, values).into_any())
        }
    }

    /// Same as `evaluate`.
    fn __call__<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        self.evaluate(py, x)
    }

    /// The plan at `x` (18,), decoded and checked exactly: a dict with
    /// `length_m` (of the flown reference), `energy_j`, `violation`, `cost`
    /// (J), `min_clearance_m` (exact, UAV radius included; inf without
    /// obstacles), `min_altitude_m`, `collision_free`, `waypoints` (9, 3) and
    /// `reference` (k, 3), the dense curve that is flown.
    fn summary<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let x = arrays::vector("x", x, DECISION_DIM)?;
        let problem = &*self.problem;
        let s = py.detach(|| problem.summarize(&x));
        let d = PyDict::new(py);
        summary_into(&d, &s)?;
        Ok(d)
    }

    /// The nine waypoints (9, 3) of a decision vector (18,): the map's start,
    /// hold and release at rows 0, 4 and 8.
    fn waypoints<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let x = arrays::vector("x", x, DECISION_DIM)?;
        arrays::points_array(py, &self.problem.waypoints(&x))
    }

    /// The decision vector (18,) of nine waypoints (9, 3): rows 1-3 and 5-7.
    /// Rows 0, 4 and 8 must be the map's start, hold and release points.
    fn decision_vector<'py>(
        &self,
        py: Python<'py>,
        waypoints: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let points = arrays::points("waypoints", waypoints)?;
        let wps = quadplan::sim::mission::check_waypoints(self.problem.map(), &points).py_err()?;
        Ok(PyArray1::from_vec(py, PlanningProblem::decision_vector(&wps)))
    }

    fn __repr__(&self) -> String {
        format!(
            "PlanningProblem({:?}, margin_m={}, dim={DECISION_DIM})",
            self.problem.map().name,
            self.problem.safety_margin_m()
        )
    }
}

/// The figures of a checked plan, into `d` (the `summary` dict and `plan`'s).
pub fn summary_into(d: &Bound<'_, PyDict>, s: &PlanSummary) -> PyResult<()> {
    let py = d.py();
    d.set_item("length_m", s.length_m)?;
    d.set_item("energy_j", s.terms.energy_j)?;
    d.set_item("violation", s.terms.violation)?;
    d.set_item("cost", s.terms.cost)?;
    d.set_item("min_clearance_m", s.min_clearance_m)?;
    d.set_item("min_altitude_m", s.min_altitude_m)?;
    d.set_item("collision_free", s.collision_free)?;
    d.set_item("waypoints", arrays::points_array(py, &s.waypoints_m)?)?;
    d.set_item("reference", arrays::points_array(py, &s.reference_m)?)?;
    Ok(())
}
