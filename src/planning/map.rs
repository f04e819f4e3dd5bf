//! Map files: spherical obstacles, cylinders, boxes and no-fly zones, the mission's start / hold / release points and the search box.
//!
//! The schema is documented in `maps/README.md`. Parsing reports TOML syntax
//! errors with line and column; [`Map::validate`] then names the offending
//! field (`obstacles[2].radius_m`, `mission.hold_m`, ...; in `map_check`). A map is only used
//! after it validates against the vehicle's collision radius.

use glam::DVec3;
use serde::{Deserialize, Serialize};

pub use super::map_notes::{BestKnown, PaperResult};
use crate::error::{Error, Result};
pub use crate::world::Obstacle;
use crate::world::{Building, Cylinder, NoFlyZone, Solid, SolidId, Terrain, TerrainSpec};

/// The most obstacles a map may hold (the planner's cost is linear in it).
pub const MAX_OBSTACLES: usize = 256;

/// The largest side of a map's search box (m): a site of 5 km a side; a
/// mission too long for the simulator's duration limit is refused when flown.
pub const MAX_EXTENT_M: f64 = 5000.0;

/// How far outside the search box a flown waypoint may lie (m): a user's
/// waypoint file may step a little beyond the planner's box, not kilometres.
pub const WAYPOINT_MARGIN_M: f64 = 10.0;

/// The mission's fixed points.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionPoints {
    /// Waypoint 1, reached by a vertical climb from the ground below it (m).
    pub start_m: DVec3,
    /// Waypoint 5: payload pick-up (m).
    pub hold_m: DVec3,
    /// Waypoint 9: payload release (m).
    pub release_m: DVec3,
}

impl MissionPoints {
    /// The point below the start on a flat ground (z = 0); on a map,
    /// [`Map::takeoff_m`] stands on its terrain.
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
    /// Vertical cylinders: masts, poles, trees.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cylinders: Vec<Cylinder>,
    /// Boxes: buildings.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub boxes: Vec<Building>,
    /// No-fly zones: prisms over a polygon, between a floor and a ceiling.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub no_fly: Vec<NoFlyZone>,
    /// The ground's heights, where it is not flat (z = 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain: Option<TerrainSpec>,
    /// `terrain` loaded ([`Map::parse_in`] reads it); `None` on a flat ground.
    #[serde(skip)]
    pub ground: Option<std::sync::Arc<Terrain>>,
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
    pub generated: Option<super::map_notes::Generated>,
    /// A benchmark instance's own definition (`quadplan plan --objective spso`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub benchmark: Option<super::spso_suite::BenchmarkSpec>,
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
    /// Parses a TOML document without validating it; a terrain's files are
    /// read relative to the working directory.
    pub fn parse(text: &str) -> Result<Self> {
        Self::parse_in(text, std::path::Path::new("."))
    }

    /// Parses a TOML document and reads its terrain's files relative to
    /// `dir` (the map file's folder), without validating the rest.
    pub fn parse_in(text: &str, dir: &std::path::Path) -> Result<Self> {
        Self::parse_from(text, crate::world::TerrainFiles::Folder(dir))
    }

    /// Parses a TOML document and reads its terrain's files from `files`
    /// (a folder, or the bytes of a map embedded with its files).
    pub fn parse_from(text: &str, files: crate::world::TerrainFiles<'_>) -> Result<Self> {
        let mut map: Self = toml::from_str(text).map_err(|e| Error::Parse {
            what: "map".into(),
            message: e.to_string(),
        })?;
        if let Some(spec) = &map.terrain {
            map.ground = Some(std::sync::Arc::new(spec.load_from(files)?));
        }
        Ok(map)
    }

    /// The ground's height below `xy` (m): the terrain's, or 0 on a flat ground.
    pub fn ground_height_m(&self, xy: glam::DVec2) -> f64 {
        self.ground.as_ref().map_or(0.0, |t| t.height_m(xy))
    }

    /// Where a cylinder with no `bottom_m` stands (m): z = 0 on a flat
    /// ground, or the lowest terrain under its disc, so that it meets the
    /// ground all round.
    pub fn cylinder_ground_m(&self, c: &crate::world::Cylinder) -> f64 {
        self.ground.as_ref().map_or(0.0, |t| {
            let r = glam::DVec2::splat(c.radius_m);
            t.lowest_within_m(c.center_xy_m - r, c.center_xy_m + r)
        })
    }

    /// A cylinder's bottom (m): its own, or the ground's ([`Self::cylinder_ground_m`]).
    pub fn cylinder_bottom_m(&self, c: &crate::world::Cylinder) -> f64 {
        c.bottom_or_m(self.cylinder_ground_m(c))
    }

    /// Where the vehicle takes off: the ground below the start.
    pub fn takeoff_m(&self) -> DVec3 {
        let s = self.mission.start_m;
        DVec3::new(s.x, s.y, self.ground_height_m(s.truncate()))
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
        let dir = path.parent().unwrap_or(std::path::Path::new("."));
        let map = Self::parse_in(&text, dir).map_err(|e| e.in_file(path))?;
        map.validate(uav_radius_m).map_err(|e| e.in_file(path))?;
        Ok(map)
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

    /// Every static shape, placed: the spheres, the cylinders, the boxes, then the no-fly zones.
    pub fn solids(&self) -> Vec<Solid> {
        let mut out: Vec<Solid> = self
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| Solid::sphere(i, o))
            .collect();
        out.extend(self.shaped_solids());
        out
    }

    /// Smallest clearance of `polyline` to every static shape, minus
    /// `uav_radius_m` (m): +inf on a map without obstacles.
    pub fn clearance_m(&self, polyline: &[DVec3], uav_radius_m: f64) -> f64 {
        crate::world::static_clearance_m(polyline, &self.obstacles, &self.shaped_solids(), uav_radius_m)
    }

    /// [`Map::clearance_m`], and which static shape holds it on a map with
    /// cylinders, boxes or no-fly zones (`None` on a sphere-only map, whose reports name
    /// none, as before).
    pub fn nearest_static(&self, polyline: &[DVec3], uav_radius_m: f64) -> (f64, Option<SolidId>) {
        crate::world::nearest_static(polyline, &self.obstacles, &self.shaped_solids(), uav_radius_m)
    }

    /// [`Map::clearance_m`], and each shape's own clearance in the map's
    /// order (spheres, cylinders, boxes, no-fly zones) on a map with
    /// cylinders, boxes, no-fly zones or a terrain; none on a map of
    /// spheres above a flat ground, whose reports name none, as before.
    pub fn clearance_by_shape(&self, polyline: &[DVec3], uav_radius_m: f64) -> (f64, Vec<(SolidId, f64)>) {
        let solids = self.shaped_solids();
        if solids.is_empty() && self.ground.is_none() {
            return (self.nearest_static(polyline, uav_radius_m).0, Vec::new());
        }
        let each = crate::world::clearance_by_shape(polyline, &self.obstacles, &solids, uav_radius_m);
        (each.iter().map(|s| s.1).fold(f64::INFINITY, f64::min), each)
    }

    /// The start, hold and release that stand within `within_m` of the
    /// map's terrain (none on a flat ground), local x, y: where the
    /// vehicle lands.
    pub fn stops_on_ground_xy(&self, within_m: f64) -> Vec<glam::DVec2> {
        let Some(t) = &self.ground else {
            return Vec::new();
        };
        let m = &self.mission;
        [m.start_m, m.hold_m, m.release_m]
            .into_iter()
            .filter(|p| t.height_above_m(*p) < within_m)
            .map(|p| p.truncate())
            .collect()
    }

    /// The cylinders, boxes and no-fly zones, placed (the shapes that are
    /// not spheres). A zone whose corners do not convert (a map that did
    /// not validate) is left out.
    pub fn shaped_solids(&self) -> Vec<Solid> {
        let ceiling_m = self.bounds.max_m.z;
        let cylinders = self
            .cylinders
            .iter()
            .enumerate()
            .map(|(i, c)| Solid::cylinder(i, c, self.cylinder_ground_m(c), ceiling_m));
        let zones = self.no_fly.iter().enumerate().filter_map(|(i, z)| {
            let ring = z.polygon_m(&format!("no_fly[{i}]"), self.geo.as_ref()).ok()?;
            (ring.len() >= 3).then(|| Solid::no_fly(i, z, &ring, ceiling_m))
        });
        cylinders
            .chain(self.boxes.iter().enumerate().map(|(i, b)| Solid::building(i, b)))
            .chain(zones)
            .collect()
    }

    /// The same map moved by `offset_m` as a whole: obstacles, mission
    /// points, bounds, the terrain, and the stored waypoints (a flat ground stays at z = 0).
    pub fn translated(&self, offset_m: DVec3) -> Map {
        let mut m = self.clone();
        m.terrain = m.terrain.map(|t| t.translated(offset_m));
        m.ground = m.ground.map(|g| std::sync::Arc::new(g.translated(offset_m)));
        for o in &mut m.obstacles {
            o.center_m += offset_m;
        }
        for c in &mut m.cylinders {
            c.center_xy_m += offset_m.truncate();
            c.bottom_m = c.bottom_m.map(|b| b + offset_m.z);
            c.top_m = c.top_m.map(|t| t + offset_m.z);
        }
        for b in &mut m.boxes {
            b.center_m += offset_m;
        }
        // A zone in latitude and longitude moves as local corners (the origin stays).
        for (i, z) in m.no_fly.iter_mut().enumerate() {
            if let Ok(ring) = z.polygon_m(&format!("no_fly[{i}]"), self.geo.as_ref()) {
                z.polygon_xy_m = Some(ring.iter().map(|&p| p + offset_m.truncate()).collect());
                z.polygon_lat_lon_deg = None;
            }
            z.floor_m += offset_m.z;
            z.ceiling_m = z.ceiling_m.map(|c| c + offset_m.z);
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
