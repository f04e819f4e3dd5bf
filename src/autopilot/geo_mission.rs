//! A mission in geographic coordinates, as both mission file formats hold
//! it: MAVLink items with latitude, longitude and altitude above home, and
//! the home position. Converted to and from the local items of
//! [`super::mission`] through a map's origin.

use glam::DVec3;

use super::mission::{Item, Mission, frame};
use crate::error::{Error, Result};
use crate::geo::{ALT_RANGE_M, GeoOrigin, Geodetic};

/// How far from the map's origin a mission item may lie (m, horizontally):
/// past any map (at most 5000 m a side), and a bound on the legs the
/// simulator samples.
pub const MAX_MISSION_RANGE_M: f64 = 10_000.0;

/// The autopilot a mission is written for (MAV_AUTOPILOT).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Firmware {
    /// MAV_AUTOPILOT_PX4 (12).
    Px4,
    /// MAV_AUTOPILOT_ARDUPILOTMEGA (3).
    ArduPilot,
}

impl Firmware {
    /// The MAV_AUTOPILOT value.
    pub fn mav_autopilot(self) -> u8 {
        match self {
            Firmware::Px4 => 12,
            Firmware::ArduPilot => 3,
        }
    }
}

impl std::str::FromStr for Firmware {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "px4" => Ok(Firmware::Px4),
            "ardupilot" => Ok(Firmware::ArduPilot),
            _ => Err(Error::invalid("firmware", format!("use px4 or ardupilot, got {s:?}"))),
        }
    }
}

/// One MAVLink mission item: command, frame and param1-7 (x = latitude,
/// y = longitude in degrees, z = altitude in metres, for items with a position).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeoItem {
    /// MAV_CMD.
    pub command: u16,
    /// MAV_FRAME.
    pub frame: u8,
    /// param1-7.
    pub params: [f64; 7],
}

/// A mission as the files hold it.
#[derive(Clone, Debug, PartialEq)]
pub struct GeoMission {
    /// The planned home position: latitude, longitude (degrees), altitude (m, AMSL).
    pub home: Geodetic,
    /// Cruise speed (m/s).
    pub cruise_speed_m_s: f64,
    /// The items, in order.
    pub items: Vec<GeoItem>,
}

impl GeoMission {
    /// The mission of local items through `origin`: altitudes above the home.
    pub fn from_local(mission: &Mission, origin: &GeoOrigin) -> Self {
        let home = origin.to_geodetic(mission.home_m);
        let items = mission
            .items
            .iter()
            .map(|it| {
                let [p1, p2, p3, p4] = it.params;
                let (x, y, z) = match it.pos_m {
                    Some(p) => {
                        let g = origin.to_geodetic(p);
                        (g.lat_deg, g.lon_deg, g.alt_m - home.alt_m)
                    }
                    None => (0.0, 0.0, 0.0),
                };
                GeoItem {
                    command: it.command,
                    frame: it.frame(),
                    params: [p1, p2, p3, p4, x, y, z],
                }
            })
            .collect();
        Self {
            home,
            cruise_speed_m_s: mission.cruise_speed_m_s,
            items,
        }
    }

    /// The same mission with every positioned item in the global frame
    /// (MAV_FRAME_GLOBAL): altitudes above mean sea level, the home's added
    /// to each relative one. For autopilots and terrain-following set-ups
    /// that take AMSL altitudes; flown back, it is the same path.
    pub fn to_amsl(&self) -> Self {
        let mut out = self.clone();
        for it in &mut out.items {
            if it.frame == frame::GLOBAL_RELATIVE_ALT {
                it.frame = frame::GLOBAL;
                it.params[6] += self.home.alt_m;
            }
        }
        out
    }

    /// The local items through `origin` (altitudes above home or, in the
    /// global frame, above mean sea level; items without a position keep none).
    pub fn to_local(&self, origin: &GeoOrigin) -> Result<Vec<Item>> {
        self.items
            .iter()
            .enumerate()
            .map(|(k, it)| {
                let [p1, p2, p3, p4, x, y, z] = it.params;
                let alt_m = match it.frame {
                    frame::MISSION => None,
                    frame::GLOBAL_RELATIVE_ALT => Some(self.home.alt_m + z),
                    frame::GLOBAL => Some(z),
                    f => {
                        return Err(Error::invalid(
                            format!("items[{k}].frame"),
                            format!("frame {f} is not read: use 3 (relative altitude), 0 (global) or 2 (mission)"),
                        ));
                    }
                };
                let pos_m = match alt_m {
                    Some(alt_m) => {
                        if ![x, y, alt_m].iter().all(|v| v.is_finite()) || x.abs() > 90.0 || y.abs() > 180.0 {
                            return Err(Error::invalid(
                                format!("items[{k}]"),
                                format!("needs a finite latitude, longitude and altitude, got {x}, {y}, {z}"),
                            ));
                        }
                        let (lo, hi) = ALT_RANGE_M;
                        if !(lo..=hi).contains(&alt_m) {
                            return Err(Error::invalid(
                                format!("items[{k}].altitude"),
                                format!("{alt_m} m above mean sea level is outside {lo}..{hi} m"),
                            ));
                        }
                        let local = origin.to_local(&Geodetic {
                            lat_deg: x,
                            lon_deg: y,
                            alt_m,
                        });
                        let range_m = local.x.hypot(local.y);
                        if range_m.is_nan() || range_m > MAX_MISSION_RANGE_M {
                            return Err(Error::invalid(
                                format!("items[{k}]"),
                                format!(
                                    "lies {range_m:.0} m from the map's origin; a mission stays within {MAX_MISSION_RANGE_M} m"
                                ),
                            ));
                        }
                        Some(DVec3::new(local.x, local.y, local.z))
                    }
                    None => None,
                };
                Ok(Item {
                    command: it.command,
                    params: [p1, p2, p3, p4],
                    pos_m,
                })
            })
            .collect()
    }

    /// An origin that puts the home at `home_local_m` (the map's take-off
    /// point), for a mission read without one: within a micrometre of the
    /// origin it was written with, for take-off points within a kilometre.
    pub fn origin_from_home(&self, home_local_m: DVec3) -> Result<GeoOrigin> {
        let home = GeoOrigin::new(self.home.lat_deg, self.home.lon_deg, self.home.alt_m)
            .map_err(|e| Error::invalid("plannedHomePosition", e.to_string()))?;
        // The origin is where the home's tangent frame puts -home_local_m; one
        // correction step takes out the difference between the two tangent frames.
        let mut g = home.to_geodetic(-home_local_m);
        for _ in 0..2 {
            let origin = GeoOrigin::new(g.lat_deg, g.lon_deg, g.alt_m)?;
            let err = origin.to_local(&self.home) - home_local_m;
            g = origin.to_geodetic(err);
        }
        GeoOrigin::new(g.lat_deg, g.lon_deg, g.alt_m)
    }
}
