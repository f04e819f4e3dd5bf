//! `fly --mission FILE`: an exported mission (QGroundControl `.plan` or
//! `QGC WPL 110`) read back and flown through the simulator.

use std::path::Path;

use anyhow::{Context, Result};

use quadplan::autopilot::{GeoMission, fly_items, qgc, wpl};

use super::outputs::MissionJson;
use quadplan::model::VehicleParams;
use quadplan::planning::Map;
use quadplan::sim::{FlightConfig, FlightReport};

/// Reads a mission file of either format.
pub fn read_mission(path: &Path, default_cruise_m_s: f64) -> Result<GeoMission> {
    let text = quadplan::fsio::read_text(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mission = if text.trim_start().starts_with(wpl::HEADER) {
        wpl::from_wpl(&text, default_cruise_m_s)
    } else {
        qgc::from_plan(&text)
    };
    mission.with_context(|| path.display().to_string())
}

/// Flies the mission in `path` on `map`; also returns what was read.
pub fn fly_file(
    path: &Path,
    origin: Option<&str>,
    vehicle: &VehicleParams,
    map: &Map,
    cfg: &FlightConfig,
) -> Result<(FlightReport, MissionJson)> {
    let mission = read_mission(path, cfg.reference.cruise_speed_m_s)?;
    let origin = match super::export::origin_of(origin, map)? {
        Some(o) => o,
        None => mission
            .origin_from_home(map.takeoff_m())
            .with_context(|| format!("{}: plannedHomePosition", path.display()))?,
    };
    let items = mission.to_local(&origin).with_context(|| path.display().to_string())?;
    let (report, reference) =
        fly_items(vehicle, map, &items, mission.cruise_speed_m_s, cfg).with_context(|| path.display().to_string())?;
    let path_m = reference.polyline_m();
    let info = MissionJson {
        file: path.display().to_string(),
        items: items.len(),
        waypoints: items
            .iter()
            .filter(|i| i.command == quadplan::autopilot::mission::cmd::NAV_WAYPOINT)
            .count(),
        cruise_speed_m_s: mission.cruise_speed_m_s,
        origin: [origin.lat_deg, origin.lon_deg, origin.alt_m],
        path_clearance_m: map.clearance_m(&path_m, vehicle.uav_radius_m()),
    };
    Ok((report, info))
}
