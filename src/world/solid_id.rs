//! [`SolidId`]: which static shape of a map, by kind and index, written
//! as its name.

use serde::{Deserialize, Serialize};

/// What kind of static shape, and its index in its own list of the map;
/// written as its name, `obstacle 2`, `cylinder 0`, `box 1`, `no-fly 0`,
/// or `terrain` for the map's terrain (which flight reports name beside
/// the shapes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(into = "String", try_from = "String")]
pub enum SolidId {
    /// `obstacles[i]`: a sphere.
    Obstacle(usize),
    /// `cylinders[i]`.
    Cylinder(usize),
    /// `boxes[i]`.
    Box(usize),
    /// `no_fly[i]`: a no-fly zone.
    NoFly(usize),
    /// The map's terrain.
    Terrain,
}

impl From<SolidId> for String {
    fn from(id: SolidId) -> Self {
        id.to_string()
    }
}

impl TryFrom<String> for SolidId {
    type Error = String;

    fn try_from(name: String) -> std::result::Result<Self, String> {
        let bad = || format!("not a shape's name (obstacle N, cylinder N, box N, no-fly N or terrain): {name:?}");
        if name == "terrain" {
            return Ok(Self::Terrain);
        }
        let (kind, index) = name.split_once(' ').ok_or_else(bad)?;
        let index: usize = index.parse().map_err(|_| bad())?;
        match kind {
            "obstacle" => Ok(Self::Obstacle(index)),
            "cylinder" => Ok(Self::Cylinder(index)),
            "box" => Ok(Self::Box(index)),
            "no-fly" => Ok(Self::NoFly(index)),
            _ => Err(bad()),
        }
    }
}

impl std::fmt::Display for SolidId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Obstacle(i) => write!(f, "obstacle {i}"),
            Self::Cylinder(i) => write!(f, "cylinder {i}"),
            Self::Box(i) => write!(f, "box {i}"),
            Self::NoFly(i) => write!(f, "no-fly {i}"),
            Self::Terrain => f.write_str("terrain"),
        }
    }
}
