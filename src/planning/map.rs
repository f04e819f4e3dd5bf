//! Map files: spherical obstacles, the mission's start / hold / release points and the search box.
//!
//! The schema is documented in `maps/README.md`. Parsing reports TOML syntax
//! errors with line and column; [`Map::validate`] then names the offending
//! field (`obstacles[2].radius_m`, `mission.hold_m`, ...). A map is only used
//! after it validates against the vehicle's collision radius.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, check_coord3, check_finite3};

/// The most obstacles a map may hold (the planner's cost is linear in it).
pub const MAX_OBSTACLES: usize = 256;

/// The largest side of a map's search box (m): a mission across it stays
/// within the simulator's duration limit at the default cruise speed.
pub const MAX_EXTENT_M: f64 = 1000.0;

/// How far outside the search box a flown waypoint may lie (m): a user's
/// waypoint file may step a little beyond the planner's box, not kilometres.
pub const WAYPOINT_MARGIN_M: f64 = 10.0;

/// A spherical obstacle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Centre (m, world).
    pub center_m: DVec3,
    /// Radius (m).
    pub radius_m: f64,
}

/// The mission's fixed points.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionPoints {
    /// Waypoint 1, reached by a vertical climb from (x, y, 0) (m).
    pub start_m: DVec3,
    /// Waypoint 5: payload pick-up (m).
    pub hold_m: DVec3,
    /// Waypoint 9: payload release (m).
    pub release_m: DVec3,
}

impl MissionPoints {
    /// The ground point below the start, where the vehicle takes off.
    pub fn takeoff_m(&self) -> DVec3 {
        DVec3::new(self.start_m.x, self.start_m.y, 0.0)
    }
}

/// Axis-aligned search box for the free waypoints.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    /// Lower corner (m).
    pub min_m: DVec3,
    /// Upper corner (m).
    pub max_m: DVec3,
}

impl Bounds {
    /// True when `p` lies in the box (inclusive).
    pub fn contains(&self, p: DVec3) -> bool {
        p.cmpge(self.min_m).all() && p.cmple(self.max_m).all()
    }
}

/// A result published in the paper (Tables 2-5), for side-by-side comparison.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperResult {
    /// Algorithm name: `pso`, `gwo`, `hho` or `hho-gwo`.
    pub algo: String,
    /// Planned path length, waypoint 1 to 9 (m).
    pub path_length_m: f64,
    /// Flown path including the climb (m).
    pub total_path_m: f64,
    /// The paper's "RMSE" (Eq. 52 as printed, a mean Euclidean error) (m).
    pub rmse_m: f64,
    /// Mission time (s).
    pub mission_time_s: f64,
    /// Energy efficiency, Eq. 53 (%).
    pub energy_efficiency_pct: f64,
    /// The nine published waypoints (m).
    pub waypoints_m: Vec<DVec3>,
}

/// The best-known plan of a map: a reference for judging planners that does
/// not come from the contest itself (written by `quadplan bench best-known`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BestKnown {
    /// Planned length, waypoint 1 to 9 (m).
    pub length_m: f64,
    /// Objective value J at these waypoints.
    pub cost: f64,
    /// Exact clearance of the reference curve (m).
    pub min_clearance_m: f64,
    /// Safety margin of the objective it was found with (m).
    pub safety_margin_m: f64,
    /// UAV collision radius it was found with (m).
    pub uav_radius_m: f64,
    /// How it was found.
    pub method: String,
    /// The nine waypoints (m).
    pub waypoints_m: Vec<DVec3>,
}

/// A planning map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Map {
    /// Display name.
    pub name: String,
    /// Fixed mission points.
    pub mission: MissionPoints,
    /// Search box.
    pub bounds: Bounds,
    /// Spherical obstacles.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// Obstacles that move or appear during the flight (see [`super::moving`]):
    /// not known at take-off, sensed in flight.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub moving_obstacles: Vec<super::moving::MovingObstacle>,
    /// The paper's published results on this map, if any.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub paper: Vec<PaperResult>,
    /// The best-known plan, if computed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub best_known: Option<BestKnown>,
    /// The wind flights on this map meet unless told otherwise (`fly --wind` overrides it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind: Option<crate::model::WindConfig>,
    /// How a generated map was made and how hard it measured (`quadplan maps generate`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generated: Option<super::generate::Generated>,
    /// Where the local frame's origin lies on Earth (east-north-up from it),
    /// for missions and logs in latitude and longitude (`quadplan export`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geo: Option<crate::geo::GeoOrigin>,
}

/// The paper's three maps, embedded (the web build has no file system).
pub const BUILTIN_MAPS: [(&str, &str); 3] = [
    ("map1", include_str!("../../maps/map1.toml")),
    ("map2", include_str!("../../maps/map2.toml")),
    ("map3", include_str!("../../maps/map3.toml")),
];

impl Map {
    /// Parses a TOML document without validating it.
    pub fn parse(text: &str) -> Result<Self> {
        toml::from_str(text).map_err(|e| Error::Parse {
            what: "map".into(),
            message: e.to_string(),
        })
    }

    /// Parses and validates against a vehicle of collision radius `uav_radius_m`.
    pub fn from_toml(text: &str, uav_radius_m: f64) -> Result<Self> {
        let map = Self::parse(text)?;
        map.validate(uav_radius_m)?;
        Ok(map)
    }

    /// Reads, parses and validates a map file.
    pub fn load(path: &std::path::Path, uav_radius_m: f64) -> Result<Self> {
        let text = crate::fsio::read_text(path).map_err(|e| Error::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml(&text, uav_radius_m).map_err(|e| e.in_file(path))
    }

    /// Like [`Self::load`], except that `maps/map1.toml` .. `maps/map3.toml`
    /// fall back to the embedded copies when the file is not there (a run
    /// outside the repository); the number of the embedded map used, if any.
    pub fn load_or_embedded(path: &std::path::Path, uav_radius_m: f64) -> Result<(Self, Option<usize>)> {
        let embedded = (1..=BUILTIN_MAPS.len()).find(|n| path == std::path::Path::new(&format!("maps/map{n}.toml")));
        match embedded {
            Some(n) if !path.exists() => Ok((Self::builtin(n, uav_radius_m)?, Some(n))),
            _ => Ok((Self::load(path, uav_radius_m)?, None)),
        }
    }

    /// One of the paper's maps by number (1-3), validated.
    pub fn builtin(number: usize, uav_radius_m: f64) -> Result<Self> {
        let (_, text) = BUILTIN_MAPS
            .get(number.wrapping_sub(1))
            .ok_or_else(|| Error::invalid("map", format!("built-in maps are 1-3, got {number}")))?;
        Self::from_toml(text, uav_radius_m)
    }

    /// Serialises to TOML (for saving an edited map).
    pub fn to_toml(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| Error::Parse {
            what: "map (serialising)".into(),
            message: e.to_string(),
        })
    }

    /// Checks every field; the first problem is returned with its field name.
    pub fn validate(&self, uav_radius_m: f64) -> Result<()> {
        if let Some(w) = &self.wind {
            w.validate()?;
        }
        if let Some(g) = &self.geo {
            g.validate("geo")?;
        }
        if self.moving_obstacles.len() > super::moving::MAX_MOVING {
            return Err(Error::invalid(
                "moving_obstacles",
                format!(
                    "{} moving obstacles, at most {} are supported",
                    self.moving_obstacles.len(),
                    super::moving::MAX_MOVING
                ),
            ));
        }
        for (i, o) in self.moving_obstacles.iter().enumerate() {
            o.validate(&format!("moving_obstacles[{i}]"))?;
        }
        if self.obstacles.len() > MAX_OBSTACLES {
            return Err(Error::invalid(
                "obstacles",
                format!(
                    "{} obstacles, at most {MAX_OBSTACLES} are supported",
                    self.obstacles.len()
                ),
            ));
        }
        let b = &self.bounds;
        check_finite3("bounds.min_m", b.min_m.to_array())?;
        check_finite3("bounds.max_m", b.max_m.to_array())?;
        if !b.min_m.cmplt(b.max_m).all() {
            return Err(Error::invalid(
                "bounds",
                format!("min_m {:?} must be below max_m {:?} on every axis", b.min_m, b.max_m),
            ));
        }
        if (b.max_m - b.min_m).max_element() > MAX_EXTENT_M {
            return Err(Error::invalid(
                "bounds",
                format!(
                    "the box {:?} .. {:?} is larger than {MAX_EXTENT_M} m on a side",
                    b.min_m, b.max_m
                ),
            ));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            check_coord3(&format!("obstacles[{i}].center_m"), o.center_m.to_array())?;
            if !(o.radius_m.is_finite() && o.radius_m > 0.0) {
                return Err(Error::invalid(
                    format!("obstacles[{i}].radius_m"),
                    format!("obstacle {i} radius must be a finite number > 0, got {}", o.radius_m),
                ));
            }
        }
        let m = &self.mission;
        for (field, p) in [
            ("mission.start_m", m.start_m),
            ("mission.hold_m", m.hold_m),
            ("mission.release_m", m.release_m),
        ] {
            check_finite3(field, p.to_array())?;
            if p.z < 0.0 {
                return Err(Error::invalid(
                    field,
                    format!("{p:?} lies below the ground (z = 0); the world frame is Z up"),
                ));
            }
            if !b.contains(p) {
                return Err(Error::invalid(
                    field,
                    format!("{p:?} lies outside the bounds {:?} .. {:?}", b.min_m, b.max_m),
                ));
            }
            if let Some((i, o)) = self
                .obstacles
                .iter()
                .enumerate()
                .find(|(_, o)| p.distance(o.center_m) < o.radius_m + uav_radius_m)
            {
                return Err(Error::invalid(
                    field,
                    format!(
                        "{p:?} is inside obstacle {i} (centre {:?}, radius {} m) inflated by the UAV radius {uav_radius_m:.3} m",
                        o.center_m, o.radius_m
                    ),
                ));
            }
        }
        if let Some(b) = &self.best_known {
            check_finite_fields(
                "best_known",
                &[
                    ("length_m", b.length_m),
                    ("cost", b.cost),
                    ("min_clearance_m", b.min_clearance_m),
                    ("safety_margin_m", b.safety_margin_m),
                    ("uav_radius_m", b.uav_radius_m),
                ],
            )?;
            self.check_waypoint_list("best_known.waypoints_m", &b.waypoints_m)?;
        }
        if m.start_m.distance(m.hold_m) < 1e-6
            || m.hold_m.distance(m.release_m) < 1e-6
            || m.start_m.distance(m.release_m) < 1e-6
        {
            return Err(Error::invalid(
                "mission",
                "start, hold and release must be distinct points",
            ));
        }
        for (i, p) in self.paper.iter().enumerate() {
            check_finite_fields(
                &format!("paper[{i}]"),
                &[
                    ("path_length_m", p.path_length_m),
                    ("total_path_m", p.total_path_m),
                    ("rmse_m", p.rmse_m),
                    ("mission_time_s", p.mission_time_s),
                    ("energy_efficiency_pct", p.energy_efficiency_pct),
                ],
            )?;
            self.check_waypoint_list(&format!("paper[{i}].waypoints_m"), &p.waypoints_m)?;
        }
        Ok(())
    }

    /// Nine finite waypoints within the bounds grown by [`WAYPOINT_MARGIN_M`].
    fn check_waypoint_list(&self, field: &str, waypoints_m: &[DVec3]) -> Result<()> {
        if waypoints_m.len() != 9 {
            return Err(Error::invalid(
                field,
                format!("need 9 waypoints, got {}", waypoints_m.len()),
            ));
        }
        for (i, w) in waypoints_m.iter().enumerate() {
            self.check_waypoint(&format!("{field}[{i}]"), *w)?;
        }
        Ok(())
    }

    /// A flown waypoint: finite, and inside the bounds grown by
    /// [`WAYPOINT_MARGIN_M`] on every side.
    pub fn check_waypoint(&self, field: &str, w: DVec3) -> Result<()> {
        check_finite3(field, w.to_array())?;
        let grow = DVec3::splat(WAYPOINT_MARGIN_M);
        let (lo, hi) = (self.bounds.min_m - grow, self.bounds.max_m + grow);
        if !(w.cmpge(lo).all() && w.cmple(hi).all()) {
            return Err(Error::invalid(
                field,
                format!("{w:?} lies outside the map's bounds grown by {WAYPOINT_MARGIN_M} m ({lo:?} .. {hi:?})"),
            ));
        }
        Ok(())
    }

    /// The same map moved by `offset_m` as a whole: obstacles, mission
    /// points, bounds, and the stored waypoints (the ground stays at z = 0).
    pub fn translated(&self, offset_m: DVec3) -> Map {
        let mut m = self.clone();
        for o in &mut m.obstacles {
            o.center_m += offset_m;
        }
        let mp = &mut m.mission;
        for p in [&mut mp.start_m, &mut mp.hold_m, &mut mp.release_m] {
            *p += offset_m;
        }
        m.bounds.min_m += offset_m;
        m.bounds.max_m += offset_m;
        for p in &mut m.paper {
            p.waypoints_m.iter_mut().for_each(|w| *w += offset_m);
        }
        if let Some(b) = &mut m.best_known {
            b.waypoints_m.iter_mut().for_each(|w| *w += offset_m);
        }
        m.name = format!("{} moved by ({}, {}, {}) m", m.name, offset_m.x, offset_m.y, offset_m.z);
        m
    }

    /// The stored best-known length, if it was found with this collision
    /// radius and safety margin (a reference for other settings would mislead).
    pub fn best_known_m(&self, uav_radius_m: f64, safety_margin_m: f64) -> Option<f64> {
        self.best_known
            .as_ref()
            .filter(|b| {
                (b.uav_radius_m - uav_radius_m).abs() < 1e-9 && (b.safety_margin_m - safety_margin_m).abs() < 1e-9
            })
            .map(|b| b.length_m)
    }

    /// The paper's published result for `algo`, if the map carries one.
    pub fn paper_result(&self, algo: &str) -> Option<&PaperResult> {
        self.paper.iter().find(|p| p.algo == algo)
    }
}

/// Every named number of a table must be finite; the error names `table.field`.
fn check_finite_fields(table: &str, fields: &[(&str, f64)]) -> Result<()> {
    match fields.iter().find(|(_, v)| !v.is_finite()) {
        Some((field, v)) => Err(Error::invalid(
            format!("{table}.{field}"),
            format!("must be a finite number, got {v}"),
        )),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: f64 = 0.377;

    #[test]
    fn builtin_maps_validate() {
        for n in 1..=3 {
            let m = Map::builtin(n, R).unwrap();
            assert_eq!(m.obstacles.len(), 7);
            assert_eq!(m.paper.len(), 3);
        }
        assert!(Map::builtin(4, R).is_err());
    }

    #[test]
    fn bad_radius_names_the_obstacle() {
        let text = BUILTIN_MAPS[0].1.replacen("radius_m = 2.0", "radius_m = -1.0", 1);
        let err = Map::from_toml(&text, R).unwrap_err().to_string();
        assert!(err.contains("obstacles[0].radius_m"), "{err}");
    }

    #[test]
    fn hold_inside_obstacle_is_rejected() {
        let mut m = Map::builtin(1, R).unwrap();
        m.obstacles[0].center_m = m.mission.hold_m + DVec3::new(0.0, 0.0, 2.2);
        let err = m.validate(R).unwrap_err().to_string();
        assert!(err.contains("mission.hold_m") && err.contains("obstacle 0 "), "{err}");
    }

    #[test]
    fn syntax_error_has_a_line_number() {
        let err = Map::parse("name = \"x\"\n[mission\n").unwrap_err().to_string();
        assert!(err.contains("line 2"), "{err}");
    }

    #[test]
    fn toml_round_trip() {
        let m = Map::builtin(2, R).unwrap();
        let again = Map::from_toml(&m.to_toml().unwrap(), R).unwrap();
        assert_eq!(m, again);
    }
}
