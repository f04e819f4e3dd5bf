//! QGroundControl's plan file (`.plan`, JSON), as its documentation
//! (dev.qgroundcontrol.com, "Plan File Format") gives it: `fileType`
//! "Plan", `version` 1, and a `mission` (version 2) with `firmwareType`,
//! `vehicleType`, `cruiseSpeed`, `hoverSpeed`, `plannedHomePosition` and
//! `items` of `SimpleItem`s (`command`, `frame`, `params`, `autoContinue`,
//! `doJumpId`). NaN parameters are written as `null`, as QGC writes them.

use serde_json::{Value, json};

use super::geo_mission::{Firmware, GeoItem, GeoMission};
use super::mission::frame;
use crate::error::{Error, Result};
use crate::geo::Geodetic;

/// MAV_TYPE_QUADROTOR.
const QUADROTOR: u8 = 2;

fn number_or_null(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

/// The mission as a plan file's JSON.
pub fn to_plan(mission: &GeoMission, firmware: Firmware) -> Value {
    let items: Vec<Value> = mission
        .items
        .iter()
        .enumerate()
        .map(|(k, it)| {
            let altitude = it.params[6];
            // QGC's AltitudeMode: 1 relative to home, 2 above mean sea level.
            let mode = if it.frame == frame::GLOBAL { 2 } else { 1 };
            json!({
                "type": "SimpleItem",
                "autoContinue": true,
                "command": it.command,
                "doJumpId": k + 1,
                "frame": it.frame,
                "params": it.params.iter().map(|p| number_or_null(*p)).collect::<Vec<_>>(),
                "Altitude": altitude,
                "AltitudeMode": mode,
                "AMSLAltAboveTerrain": Value::Null,
            })
        })
        .collect();
    let amsl = mission.items.iter().any(|it| it.frame == frame::GLOBAL);
    json!({
        "fileType": "Plan",
        "version": 1,
        "groundStation": "quadplan",
        "mission": {
            "version": 2,
            "firmwareType": firmware.mav_autopilot(),
            "vehicleType": QUADROTOR,
            "cruiseSpeed": mission.cruise_speed_m_s,
            "hoverSpeed": mission.cruise_speed_m_s,
            "globalPlanAltitudeMode": if amsl { 2 } else { 1 },
            "plannedHomePosition": [mission.home.lat_deg, mission.home.lon_deg, mission.home.alt_m],
            "items": items,
        },
        "geoFence": { "version": 2, "circles": [], "polygons": [] },
        "rallyPoints": { "version": 2, "points": [] },
    })
}

fn field<'a>(v: &'a Value, path: &str) -> Result<&'a Value> {
    let mut at = v;
    for key in path.split('.') {
        at = at
            .get(key)
            .ok_or_else(|| Error::invalid(path, "missing from the plan file"))?;
    }
    Ok(at)
}

fn number(v: &Value, name: &str) -> Result<f64> {
    match v {
        Value::Null => Ok(f64::NAN),
        _ => v
            .as_f64()
            .ok_or_else(|| Error::invalid(name, format!("must be a number, got {v}"))),
    }
}

/// Reads a plan file's mission (simple items only).
pub fn from_plan(text: &str) -> Result<GeoMission> {
    let v: Value = serde_json::from_str(text).map_err(|e| Error::Parse {
        what: "plan file".into(),
        message: e.to_string(),
    })?;
    if field(&v, "fileType")?.as_str() != Some("Plan") {
        return Err(Error::invalid("fileType", "must be \"Plan\""));
    }
    let home = field(&v, "mission.plannedHomePosition")?
        .as_array()
        .filter(|a| a.len() == 3)
        .ok_or_else(|| Error::invalid("mission.plannedHomePosition", "must be [latitude, longitude, altitude]"))?;
    let home = Geodetic {
        lat_deg: number(&home[0], "mission.plannedHomePosition[0]")?,
        lon_deg: number(&home[1], "mission.plannedHomePosition[1]")?,
        alt_m: number(&home[2], "mission.plannedHomePosition[2]")?,
    };
    let cruise_speed_m_s = number(field(&v, "mission.cruiseSpeed")?, "mission.cruiseSpeed")?;
    let items = field(&v, "mission.items")?
        .as_array()
        .ok_or_else(|| Error::invalid("mission.items", "must be a list"))?
        .iter()
        .enumerate()
        .map(|(k, it)| {
            let name = |f: &str| format!("mission.items[{k}].{f}");
            if it.get("type").and_then(Value::as_str) != Some("SimpleItem") {
                return Err(Error::invalid(
                    name("type"),
                    "only SimpleItem is read (a survey or other complex item is not)",
                ));
            }
            let command = it
                .get("command")
                .and_then(Value::as_u64)
                .and_then(|c| u16::try_from(c).ok())
                .ok_or_else(|| Error::invalid(name("command"), "must be a MAV_CMD number"))?;
            let frame = it
                .get("frame")
                .and_then(Value::as_u64)
                .and_then(|f| u8::try_from(f).ok())
                .ok_or_else(|| Error::invalid(name("frame"), "must be a MAV_FRAME number"))?;
            let params = it
                .get("params")
                .and_then(Value::as_array)
                .filter(|p| p.len() == 7)
                .ok_or_else(|| Error::invalid(name("params"), "must be 7 numbers or nulls"))?;
            let mut out = [0.0; 7];
            for (i, p) in params.iter().enumerate() {
                out[i] = number(p, &name(&format!("params[{i}]")))?;
            }
            Ok(GeoItem {
                command,
                frame,
                params: out,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(GeoMission {
        home,
        cruise_speed_m_s,
        items,
    })
}
