//! `quadplan.benchmark("spso")`: SPSO's UAV benchmark (Phung and Ha 2021)
//! as its authors' MyCost.m computes it, over the reference's own vector
//! layout, for any Python optimiser. Its DEM (Christmas Island, 1045 x 879
//! float32, BSD-style licence in the repository's `maps/sites/terrain/`) is
//! embedded. `quadplan.benchmark("shehadeh-kudela", instance=K,
//! cylinders=N)`: instance K (1-4) with N (15 or 30) threats of the
//! Shehadeh–Kůdela suite shipped in `maps/suite-sk/` (embedded, 5.9 MB of
//! terrains), or `instance=PATH`, any instance map; its cost as metaevobox
//! 2.0.2's `Terrain.func` computes it. Batches are scored as the planning
//! objective's are ([`crate::problem::scores`]).

use std::path::PathBuf;
use std::sync::Arc;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use quadplan::planning::Map;
use quadplan::planning::spso::{DIMENSION, Rules, SpsoModel};
use quadplan::world::TerrainFiles;

use crate::arrays;
use crate::errors::{IntoPy, invalid};

/// SPSO's DEM, as shipped with the site map.
const DEM: &[u8] = include_bytes!("../../maps/sites/terrain/ChrismasTerrain.tif");

/// The shipped suite instances: ((terrain, threats), map text).
const SK_MAPS: [((i64, i64), &str); 8] = [
    ((1, 15), include_str!("../../maps/suite-sk/sk-01-15.toml")),
    ((1, 30), include_str!("../../maps/suite-sk/sk-01-30.toml")),
    ((2, 15), include_str!("../../maps/suite-sk/sk-02-15.toml")),
    ((2, 30), include_str!("../../maps/suite-sk/sk-02-30.toml")),
    ((3, 15), include_str!("../../maps/suite-sk/sk-03-15.toml")),
    ((3, 30), include_str!("../../maps/suite-sk/sk-03-30.toml")),
    ((4, 15), include_str!("../../maps/suite-sk/sk-04-15.toml")),
    ((4, 30), include_str!("../../maps/suite-sk/sk-04-30.toml")),
];

/// Their terrains, as the maps name them.
const SK_TERRAINS: [(&str, &[u8]); 4] = [
    (
        "terrain/sk-01.tif",
        include_bytes!("../../maps/suite-sk/terrain/sk-01.tif"),
    ),
    (
        "terrain/sk-02.tif",
        include_bytes!("../../maps/suite-sk/terrain/sk-02.tif"),
    ),
    (
        "terrain/sk-03.tif",
        include_bytes!("../../maps/suite-sk/terrain/sk-03.tif"),
    ),
    (
        "terrain/sk-04.tif",
        include_bytes!("../../maps/suite-sk/terrain/sk-04.tif"),
    ),
];

/// SPSO's benchmark problem: cost 5 J1 + J2 + 10 J3 + J4 of a vector
/// [r1, psi1, phi1, ..., r10, psi10, phi10] (+inf where the reference gives
/// it), + J5 on a Shehadeh–Kůdela instance (finite penalties there); `bounds`
/// the reference's box. Calling the problem is `evaluate`.
#[pyclass(name = "SpsoProblem", module = "quadplan", frozen)]
pub struct PySpsoProblem {
    model: Arc<SpsoModel>,
    name: String,
}

/// The benchmark problem called `name`: "spso" (SPSO's Christmas Island
/// scenario, its cost and encoding), or "shehadeh-kudela": the shipped
/// instance `instance` (1-4) with `cylinders` (15 or 30) threats, or the
/// instance map at the path `instance`.
#[pyfunction]
#[pyo3(signature = (name, instance = None, cylinders = None))]
pub fn benchmark(name: &str, instance: Option<&Bound<'_, PyAny>>, cylinders: Option<i64>) -> PyResult<PySpsoProblem> {
    if instance.is_some_and(|i| i.is_instance_of::<pyo3::types::PyBool>()) {
        return Err(invalid(
            "instance",
            "a shipped instance's number (1-4) or a map's path, not a bool",
        ));
    }
    if name == "spso" && instance.is_some() {
        return Err(invalid(
            "instance",
            "\"spso\" is SPSO's own scenario; instances belong to \"shehadeh-kudela\"",
        ));
    }
    if name == "shehadeh-kudela"
        && let Some(k) = instance.and_then(|i| i.extract::<i64>().ok())
    {
        return Ok(PySpsoProblem {
            model: Arc::new(shipped(k, cylinders)?),
            name: name.to_string(),
        });
    }
    if cylinders.is_some() {
        return Err(invalid(
            "cylinders",
            "goes with a shipped instance's number: benchmark(\"shehadeh-kudela\", instance=1, cylinders=30)",
        ));
    }
    let instance: Option<PathBuf> = instance.map(|i| i.extract()).transpose()?;
    let model = match (name, &instance) {
        ("spso", _) => SpsoModel::christmas_island_tiff(DEM).py_err()?,
        ("shehadeh-kudela", Some(path)) => {
            let map = Map::load(path, crate::map::uav_radius_m()).py_err()?;
            if map.benchmark.is_none() {
                return Err(invalid(
                    "instance",
                    format!(
                        "{} has no [benchmark] table: not a Shehadeh–Kůdela instance",
                        path.display()
                    ),
                ));
            }
            SpsoModel::from_map(&map).py_err()?
        }
        ("shehadeh-kudela", None) => {
            return Err(invalid(
                "instance",
                "\"shehadeh-kudela\" needs instance=K (1-4, with cylinders=15 or 30) or instance=PATH, an instance map",
            ));
        }
        _ => {
            return Err(invalid(
                "name",
                format!("no benchmark {name:?}: there are \"spso\" and \"shehadeh-kudela\""),
            ));
        }
    };
    Ok(PySpsoProblem {
        model: Arc::new(model),
        name: name.to_string(),
    })
}

/// Shipped instance `k` with `cylinders` threats.
fn shipped(k: i64, cylinders: Option<i64>) -> PyResult<SpsoModel> {
    let n = cylinders.ok_or_else(|| invalid("cylinders", "give 15 or 30 with a shipped instance's number"))?;
    let text = SK_MAPS
        .iter()
        .find(|(key, _)| *key == (k, n))
        .map(|(_, text)| *text)
        .ok_or_else(|| {
            invalid(
                "instance",
                format!("no shipped instance {k} with {n} cylinders: instances 1-4, with 15 or 30"),
            )
        })?;
    let map = Map::parse_from(text, TerrainFiles::Embedded(&SK_TERRAINS)).py_err()?;
    map.validate(crate::map::uav_radius_m()).py_err()?;
    SpsoModel::from_map(&map).py_err()
}

#[pymethods]
impl PySpsoProblem {
    /// Number of decision variables: 30.
    #[getter]
    fn dim(&self) -> usize {
        DIMENSION
    }

    /// The box as a (30, 2) array of (lower, upper): r in [0, 2 |SE| / 10],
    /// psi within ±pi/4, phi within atan2(dy, dx) ± pi/4, node by node.
    #[getter]
    fn bounds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        arrays::bounds(py, &self.model.search_space())
    }

    /// The cost at `x`: a float for one vector (30,), a float64 array (n,)
    /// for rows (n, 30). Out-of-box vectors are decoded as the reference
    /// decodes them (each node clipped); non-finite input raises `InvalidInput`.
    fn evaluate<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (rows, single) = arrays::rows("x", x, DIMENSION, true)?;
        let values = crate::problem::scores(py, &*self.model, &rows)?;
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

    /// The 10 nodes (10, 3) SphericalToCart.m decodes from `x` (30,): x, y,
    /// and z above the ground.
    fn nodes<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let x = arrays::vector("x", x, DIMENSION)?;
        arrays::array2(py, self.model.decode(&x), 3)
    }

    /// MyCost.m's terms at `x` (30,): a dict of `j1` (length), `j2`
    /// (threats), `j3` (altitude), `j4` (smoothness), on a Shehadeh–Kůdela
    /// instance `j5` (terrain), and `cost`.
    fn terms<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let x = arrays::vector("x", x, DIMENSION)?;
        let nodes = self.model.decode(&x);
        let j = self.model.terms(&nodes).unwrap_or([f64::INFINITY; 5]);
        let names: &[&str] = match self.model.rules {
            Rules::Matlab => &["j1", "j2", "j3", "j4"],
            Rules::MetaEvoBox { .. } => &["j1", "j2", "j3", "j4", "j5"],
        };
        let d = PyDict::new(py);
        for (k, v) in names.iter().zip(j) {
            d.set_item(*k, v)?;
        }
        d.set_item("cost", self.model.cost(&nodes))?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!("SpsoProblem({:?}, dim={DIMENSION})", self.name)
    }
}
