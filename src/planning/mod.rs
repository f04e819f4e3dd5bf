//! Planning geometry: maps, the reference curve through waypoints, exact collision checks.

pub mod collision;
pub mod map;
pub mod path;

pub use map::{Bounds, Map, MissionPoints, Obstacle};
