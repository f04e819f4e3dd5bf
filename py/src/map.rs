//! `quadplan.Map`: a validated planning map. Immutable: every edit returns a
//! new map, validated like a map file (and without the stored best-known
//! path, which belongs to the map as it was).

use std::path::PathBuf;

use glam::DVec3;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use quadplan::model::VehicleParams;
use quadplan::planning::{Map, Obstacle};

use crate::arrays;
use crate::errors::{IntoPy, integer, invalid};

/// The collision radius maps are validated against: the default airframe's.
pub fn uav_radius_m() -> f64 {
    VehicleParams::default().uav_radius_m()
}

/// A planning map: spherical obstacles, the mission's start, hold and
/// release points and the search box of the free waypoints, in metres,
/// world frame Z up. Validated against the default airframe's collision
/// radius; immutable (edits return a new map).
#[pyclass(name = "Map", module = "quadplan", frozen, eq)]
#[derive(Clone, Debug, PartialEq)]
pub struct PyMap {
    pub map: Map,
}

impl PyMap {
    /// A validated copy of `map` after an edit, without the stale best-known path.
    fn edited(&self, edit: impl FnOnce(&mut Map)) -> PyResult<Self> {
        let mut map = self.map.clone();
        edit(&mut map);
        map.best_known = None;
        map.validate(uav_radius_m()).py_err()?;
        Ok(Self { map })
    }

    fn obstacle_index(&self, index: &Bound<'_, PyAny>) -> PyResult<usize> {
        let index = integer("index", index, i64::MIN, i64::MAX)?;
        let n = self.map.obstacles.len();
        let i = if index < 0 { index + n as i64 } else { index };
        usize::try_from(i).ok().filter(|&i| i < n).ok_or_else(|| {
            invalid(
                &format!("obstacles[{index}]"),
                format!("no such obstacle: the map has {n}"),
            )
        })
    }
}

fn obstacle(center: &Bound<'_, PyAny>, radius_m: f64, field: &str) -> PyResult<Obstacle> {
    Ok(Obstacle {
        center_m: arrays::point(&format!("{field}.center_m"), center)?,
        radius_m,
    })
}

#[pymethods]
impl PyMap {
    /// One of the paper's three maps, by number (1-3).
    #[staticmethod]
    fn builtin(number: &Bound<'_, PyAny>) -> PyResult<Self> {
        // Out of range is the library's refusal ("map"), as for 4.
        let number = usize::try_from(integer("number", number, i64::MIN, i64::MAX)?).unwrap_or(usize::MAX);
        Ok(Self {
            map: Map::builtin(number, uav_radius_m()).py_err()?,
        })
    }

    /// Reads and validates a map file (TOML, the format of `maps/README.md`).
    /// Raises `OSError` when it cannot be read, `InvalidInput` naming the
    /// field when it does not validate.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        Ok(Self {
            map: Map::load(&path, uav_radius_m()).py_err()?,
        })
    }

    /// Parses and validates a map from TOML text.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Ok(Self {
            map: Map::from_toml(text, uav_radius_m()).py_err()?,
        })
    }

    /// The map as TOML text (what `save` writes and `from_toml` reads back).
    fn to_toml(&self) -> PyResult<String> {
        self.map.to_toml().py_err()
    }

    /// Writes the map as TOML, atomically: a reader sees the old file or the
    /// new one, and a failed write leaves the old file as it was.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        crate::sweep::write_text(py, path, &self.to_toml()?)
    }

    /// Display name.
    #[getter]
    fn name(&self) -> &str {
        &self.map.name
    }

    /// Obstacles as an (n, 4) array: centre x, y, z and radius (m).
    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows = self.map.obstacles.iter().map(|o| {
            let c = o.center_m;
            [c.x, c.y, c.z, o.radius_m]
        });
        arrays::array2(py, rows, 4)
    }

    /// The obstacles that move or appear (`[[moving_obstacles]]`), each a
    /// dict of its map-file fields: `center_m`, `radius_m`, and `motion`,
    /// `appear_s`, `vanish_s` where set.
    #[getter]
    fn moving_obstacles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::flight::to_python(py, &self.map.moving_obstacles)
    }

    /// The vertical cylinders (`[[cylinders]]`), each a dict of its
    /// map-file fields: `center_xy_m`, `radius_m`, and `bottom_m` and
    /// `top_m` where the file gives them (with no `bottom_m` it stands on
    /// the ground, the terrain's lowest under it on a map with terrain).
    #[getter]
    fn cylinders<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::flight::to_python(py, &self.map.cylinders)
    }

    /// The boxes (`[[boxes]]`), each a dict of its map-file fields:
    /// `center_m`, `half_extents_m`, `yaw_deg`.
    #[getter]
    fn boxes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::flight::to_python(py, &self.map.boxes)
    }

    /// The terrain's heights as a (ny, nx) array (m), row j along +y from
    /// `terrain_origin_xy_m`, column i along +x, `terrain_cell_m` apart;
    /// None on a flat ground (z = 0).
    #[getter]
    fn terrain<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        let Some(t) = &self.map.ground else {
            return Ok(None);
        };
        let (nx, ny) = t.size();
        let rows = (0..ny).map(|j| (0..nx).map(|i| t.grid_height_m(i, j)).collect::<Vec<f64>>());
        arrays::array2(py, rows, nx).map(Some)
    }

    /// The terrain's grid spacing (m); None on a flat ground.
    #[getter]
    fn terrain_cell_m(&self) -> Option<f64> {
        self.map.ground.as_ref().map(|t| t.cell_m())
    }

    /// The local x, y of the terrain's first height, `terrain[0, 0]` (m);
    /// None on a flat ground.
    #[getter]
    fn terrain_origin_xy_m(&self) -> Option<(f64, f64)> {
        self.map.ground.as_ref().map(|t| {
            let (lo, _) = t.footprint_m();
            (lo.x, lo.y)
        })
    }

    /// The ground's height below (x, y) (m): on the terrain's triangles, or 0 on a flat ground.
    fn ground_height_m(&self, x: f64, y: f64) -> f64 {
        self.map.ground_height_m(glam::DVec2::new(x, y))
    }

    /// The no-fly zones (`[[no_fly]]`), each a dict of its map-file
    /// fields: `polygon_xy_m` or `polygon_lat_lon_deg`, `floor_m`, and
    /// `ceiling_m` and `name` where it has them.
    #[getter]
    fn no_fly<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::flight::to_python(py, &self.map.no_fly)
    }

    /// Waypoint 1, reached by a vertical climb from the ground below it (m).
    #[getter]
    fn start_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arrays::array1(py, &self.map.mission.start_m.to_array())
    }

    /// Waypoint 5, where the payload is picked up (m).
    #[getter]
    fn hold_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arrays::array1(py, &self.map.mission.hold_m.to_array())
    }

    /// Waypoint 9, where the payload is released (m).
    #[getter]
    fn release_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arrays::array1(py, &self.map.mission.release_m.to_array())
    }

    /// The search box of the free waypoints as a (2, 3) array: the lower
    /// corner, then the upper corner (m).
    #[getter]
    fn bounds_m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let b = &self.map.bounds;
        arrays::array2(py, [b.min_m.to_array(), b.max_m.to_array()], 3)
    }

    /// The stored best-known plan (a dict: `length_m`, `cost`,
    /// `min_clearance_m`, `safety_margin_m`, `uav_radius_m`, `method`,
    /// `waypoints_m` (9, 3)), or None.
    #[getter]
    fn best_known<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(b) = &self.map.best_known else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("length_m", b.length_m)?;
        d.set_item("cost", b.cost)?;
        d.set_item("min_clearance_m", b.min_clearance_m)?;
        d.set_item("safety_margin_m", b.safety_margin_m)?;
        d.set_item("uav_radius_m", b.uav_radius_m)?;
        d.set_item("method", &b.method)?;
        d.set_item("waypoints_m", arrays::points_array(py, &b.waypoints_m)?)?;
        Ok(Some(d))
    }

    /// The best-known length (m) when it was found with this collision
    /// radius and safety margin (m), else None.
    #[pyo3(signature = (margin_m = 0.2))]
    fn best_known_m(&self, margin_m: f64) -> Option<f64> {
        self.map.best_known_m(uav_radius_m(), margin_m)
    }

    /// The paper's published results on this map: a dict by algorithm name
    /// (`pso`, `gwo`, `hho`, `hho-gwo`) of dicts with `path_length_m`,
    /// `total_path_m`, `rmse_m`, `mission_time_s`, `energy_efficiency_pct`
    /// and `waypoints_m` (9, 3). Empty for maps that are not the paper's.
    #[getter]
    fn paper<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for p in &self.map.paper {
            let d = PyDict::new(py);
            d.set_item("path_length_m", p.path_length_m)?;
            d.set_item("total_path_m", p.total_path_m)?;
            d.set_item("rmse_m", p.rmse_m)?;
            d.set_item("mission_time_s", p.mission_time_s)?;
            d.set_item("energy_efficiency_pct", p.energy_efficiency_pct)?;
            d.set_item("waypoints_m", arrays::points_array(py, &p.waypoints_m)?)?;
            out.set_item(&p.algo, d)?;
        }
        Ok(out)
    }

    /// A copy with obstacle `index` moved to `center` (3,) and given
    /// `radius_m`; negative indices count from the end.
    fn with_obstacle(&self, index: &Bound<'_, PyAny>, center: &Bound<'_, PyAny>, radius_m: f64) -> PyResult<Self> {
        let i = self.obstacle_index(index)?;
        let o = obstacle(center, radius_m, &format!("obstacles[{i}]"))?;
        self.edited(|m| m.obstacles[i] = o)
    }

    /// A copy with one more obstacle.
    fn add_obstacle(&self, center: &Bound<'_, PyAny>, radius_m: f64) -> PyResult<Self> {
        let o = obstacle(center, radius_m, &format!("obstacles[{}]", self.map.obstacles.len()))?;
        self.edited(|m| m.obstacles.push(o))
    }

    /// A copy without obstacle `index`.
    fn without_obstacle(&self, index: &Bound<'_, PyAny>) -> PyResult<Self> {
        let i = self.obstacle_index(index)?;
        self.edited(|m| {
            m.obstacles.remove(i);
        })
    }

    /// A copy whose obstacles are the rows of an (n, 4) array: centre x, y, z, radius (m).
    fn with_obstacles(&self, obstacles: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (rows, _) = arrays::rows("obstacles", obstacles, 4, false)?;
        let list = rows
            .iter()
            .map(|r| Obstacle {
                center_m: DVec3::new(r[0], r[1], r[2]),
                radius_m: r[3],
            })
            .collect();
        self.edited(|m| m.obstacles = list)
    }

    /// A copy with other mission points (each (3,), m); those not given stay.
    #[pyo3(signature = (start = None, hold = None, release = None))]
    fn with_mission(
        &self,
        start: Option<&Bound<'_, PyAny>>,
        hold: Option<&Bound<'_, PyAny>>,
        release: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut mission = self.map.mission;
        if let Some(p) = start {
            mission.start_m = arrays::point("mission.start_m", p)?;
        }
        if let Some(p) = hold {
            mission.hold_m = arrays::point("mission.hold_m", p)?;
        }
        if let Some(p) = release {
            mission.release_m = arrays::point("mission.release_m", p)?;
        }
        self.edited(|m| m.mission = mission)
    }

    /// A copy with another search box: lower and upper corners, each (3,) (m).
    fn with_bounds(&self, lower: &Bound<'_, PyAny>, upper: &Bound<'_, PyAny>) -> PyResult<Self> {
        let min_m = arrays::point("bounds.min_m", lower)?;
        let max_m = arrays::point("bounds.max_m", upper)?;
        self.edited(|m| m.bounds = quadplan::planning::Bounds { min_m, max_m })
    }

    /// Where the local origin lies on Earth: (latitude, longitude in
    /// degrees, altitude in m above mean sea level), or None. The local frame
    /// is then east-north-up from it.
    #[getter]
    fn geo(&self) -> Option<(f64, f64, f64)> {
        self.map.geo.map(|g| (g.lat_deg, g.lon_deg, g.alt_m))
    }

    /// A copy placed on Earth (`geo.lat_deg` beyond +-90 and the like are
    /// refused by name), or not (all None).
    #[pyo3(signature = (lat_deg = None, lon_deg = None, alt_m = None))]
    fn with_geo(&self, lat_deg: Option<f64>, lon_deg: Option<f64>, alt_m: Option<f64>) -> PyResult<Self> {
        let geo = match (lat_deg, lon_deg, alt_m) {
            (None, None, None) => None,
            (Some(lat_deg), Some(lon_deg), Some(alt_m)) => Some(quadplan::geo::GeoOrigin {
                lat_deg,
                lon_deg,
                alt_m,
            }),
            _ => return Err(invalid("geo", "give lat_deg, lon_deg and alt_m, or none of them")),
        };
        let mut map = self.map.clone();
        map.geo = geo;
        map.validate(uav_radius_m()).py_err()?;
        Ok(Self { map })
    }

    /// A copy with another display name.
    fn with_name(&self, name: String) -> PyResult<Self> {
        self.edited(|m| m.name = name)
    }

    /// The whole map moved by `offset_m` (3,): obstacles, mission points,
    /// box and stored paths alike (the translation test of the optimisers).
    fn translated(&self, offset_m: &Bound<'_, PyAny>) -> PyResult<Self> {
        let offset = arrays::point("offset_m", offset_m)?;
        let map = self.map.translated(offset);
        map.validate(uav_radius_m()).py_err()?;
        Ok(Self { map })
    }

    fn __repr__(&self) -> String {
        format!(
            "Map({:?}, {} obstacles, start {:?}, hold {:?}, release {:?})",
            self.map.name,
            self.map.obstacles.len(),
            self.map.mission.start_m.to_array(),
            self.map.mission.hold_m.to_array(),
            self.map.mission.release_m.to_array()
        )
    }
}
