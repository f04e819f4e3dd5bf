//! What real autopilots read and write: a plan as a MAVLink mission
//! (QGroundControl's `.plan`, the `QGC WPL 110` waypoint file, a CSV of the
//! timed reference), such a mission flown back through the simulator, and a
//! flight as a PX4 ULog or a telemetry CSV.
//!
//! Pure: missions and logs are built in memory from the core's types and
//! returned as text or bytes (the command line and the app write them). The
//! map's local frame is east-north-up from its `[geo]` origin
//! ([`crate::geo`]); MAVLink's and PX4's frames are converted here, once.

pub mod csv;
pub mod fly;
pub mod geo_mission;
mod ground_lines;
mod mavlink;
pub mod mission;
pub mod path_mission;
pub mod qgc;
pub mod ulog;
pub mod wpl;

pub use fly::fly_items;
pub use geo_mission::{Firmware, GeoItem, GeoMission};
pub use mission::{End, Item, Mission, Options, build};
