//! The MAVLink waypoint text file (`QGC WPL 110`, mavlink.io "File
//! Formats"), which Mission Planner and ArduPilot's tools read: a first
//! line `QGC WPL 110`, then one tab-separated line per item, `INDEX
//! CURRENT_WP COORD_FRAME COMMAND PARAM1 PARAM2 PARAM3 PARAM4 LATITUDE
//! LONGITUDE ALTITUDE AUTOCONTINUE`, item 0 being the home position
//! (global frame, altitude above mean sea level).

use std::fmt::Write as _;

use super::geo_mission::{GeoItem, GeoMission};
use super::mission::{cmd, frame};
use crate::error::{Error, Result};
use crate::geo::Geodetic;

/// The first line.
pub const HEADER: &str = "QGC WPL 110";

fn param(v: f64) -> String {
    if v.is_nan() { "nan".into() } else { format!("{v}") }
}

/// The mission as a waypoint file: coordinates with ten decimals (about
/// 0.01 mm of latitude), altitudes and parameters exactly.
pub fn to_wpl(mission: &GeoMission) -> String {
    let mut out = format!("{HEADER}\n");
    let h = &mission.home;
    let _ = writeln!(
        out,
        "0\t1\t{}\t{}\t0\t0\t0\t0\t{:.10}\t{:.10}\t{}\t1",
        frame::GLOBAL,
        cmd::NAV_WAYPOINT,
        h.lat_deg,
        h.lon_deg,
        h.alt_m
    );
    for (k, it) in mission.items.iter().enumerate() {
        let [p1, p2, p3, p4, x, y, z] = it.params;
        let _ = writeln!(
            out,
            "{}\t0\t{}\t{}\t{}\t{}\t{}\t{}\t{x:.10}\t{y:.10}\t{}\t1",
            k + 1,
            it.frame,
            it.command,
            param(p1),
            param(p2),
            param(p3),
            param(p4),
            param(z)
        );
    }
    out
}

/// Reads a waypoint file: item 0 is the home; the cruise speed is the first
/// speed item's (else `default_cruise_m_s`).
pub fn from_wpl(text: &str, default_cruise_m_s: f64) -> Result<GeoMission> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    match lines.next() {
        Some((_, l)) if l.trim() == HEADER => {}
        _ => return Err(Error::invalid("waypoints file", format!("must start with {HEADER:?}"))),
    }
    let mut rows = Vec::new();
    for (n, line) in lines {
        let f: Vec<&str> = line.split_whitespace().collect();
        let name = format!("line {}", n + 1);
        if f.len() != 12 {
            return Err(Error::invalid(name, format!("needs 12 fields, has {}", f.len())));
        }
        let num = |i: usize| {
            f[i].parse::<f64>().map_err(|_| {
                Error::invalid(
                    format!("line {} field {}", n + 1, i + 1),
                    format!("not a number: {:?}", f[i]),
                )
            })
        };
        // A whole number in range, not one a cast would wrap or truncate.
        let whole = |i: usize, max: u16, what: &str| -> Result<u16> {
            let v = num(i)?;
            if v.fract() == 0.0 && (0.0..=f64::from(max)).contains(&v) {
                Ok(v as u16)
            } else {
                Err(Error::invalid(
                    format!("line {} field {}", n + 1, i + 1),
                    format!("{what} must be a whole number 0..{max}, got {}", f[i]),
                ))
            }
        };
        let command = whole(3, u16::MAX, "the command")?;
        let frame = whole(2, u16::from(u8::MAX), "the frame")? as u8;
        let mut params = [0.0; 7];
        for (i, p) in params.iter_mut().enumerate() {
            *p = num(4 + i)?;
        }
        rows.push(GeoItem { command, frame, params });
    }
    let Some((home, items)) = rows.split_first() else {
        return Err(Error::invalid("waypoints file", "has no home line"));
    };
    let cruise_speed_m_s = items
        .iter()
        .find(|it| it.command == cmd::DO_CHANGE_SPEED)
        .map_or(default_cruise_m_s, |it| it.params[1]);
    Ok(GeoMission {
        home: Geodetic {
            lat_deg: home.params[4],
            lon_deg: home.params[5],
            alt_m: home.params[6],
        },
        cruise_speed_m_s,
        items: items.to_vec(),
    })
}
