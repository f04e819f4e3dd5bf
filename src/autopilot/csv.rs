//! Tables through the csv crate: a flight's telemetry (`fly --csv`) and the
//! dense timed reference of a plan (`export --format csv`), in the map's
//! local east-north-up frame, with latitude and longitude when the map has
//! an origin.

use serde::Serialize;

use crate::control::Setpoint;
use crate::error::{Error, Result};
use crate::geo::GeoOrigin;
use crate::sim::{FlightReport, MissionReference};

fn finish(w: csv::Writer<Vec<u8>>, what: &str) -> Result<String> {
    let bytes = w.into_inner().map_err(|e| Error::invalid(what, e.to_string()))?;
    String::from_utf8(bytes).map_err(|e| Error::invalid(what, e.to_string()))
}

/// One telemetry row of `fly --csv`.
#[derive(Serialize)]
struct TelemetryCsv {
    t_s: f64,
    x_m: f64,
    y_m: f64,
    z_m: f64,
    ref_x_m: f64,
    ref_y_m: f64,
    ref_z_m: f64,
    vx_m_s: f64,
    vy_m_s: f64,
    vz_m_s: f64,
    qx: f64,
    qy: f64,
    qz: f64,
    qw: f64,
    motor1_rad_s: f64,
    motor2_rad_s: f64,
    motor3_rad_s: f64,
    motor4_rad_s: f64,
    mass_kg: f64,
    energy_j: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    hover_thrust: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    hover_thrust_std: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    hover_thrust_valid: Option<bool>,
}

/// The flight's telemetry (100 Hz rows): time, true position, reference,
/// velocity, attitude quaternion (world from body, scalar last), motor
/// speeds, mass and energy used; with the hover-thrust estimator on, its
/// estimate (normalised thrust), σ and validity.
pub fn telemetry_csv(report: &FlightReport) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in &report.telemetry {
        let q = r.world_from_body;
        let [m1, m2, m3, m4] = r.motor_rad_s;
        w.serialize(TelemetryCsv {
            t_s: r.t_s,
            x_m: r.pos_m.x,
            y_m: r.pos_m.y,
            z_m: r.pos_m.z,
            ref_x_m: r.ref_m.x,
            ref_y_m: r.ref_m.y,
            ref_z_m: r.ref_m.z,
            vx_m_s: r.vel_m_s.x,
            vy_m_s: r.vel_m_s.y,
            vz_m_s: r.vel_m_s.z,
            qx: q.x,
            qy: q.y,
            qz: q.z,
            qw: q.w,
            motor1_rad_s: m1,
            motor2_rad_s: m2,
            motor3_rad_s: m3,
            motor4_rad_s: m4,
            mass_kg: r.mass_kg,
            energy_j: r.energy_j,
            hover_thrust: r.hover_thrust.map(|h| h.estimate),
            hover_thrust_std: r.hover_thrust.map(|h| h.std),
            hover_thrust_valid: r.hover_thrust.map(|h| h.valid),
        })
        .map_err(|e| Error::invalid("telemetry csv", e.to_string()))?;
    }
    finish(w, "telemetry csv")
}

/// One row of the reference table.
#[derive(Serialize)]
struct ReferenceCsv {
    t_s: f64,
    x_m: f64,
    y_m: f64,
    z_m: f64,
    vx_m_s: f64,
    vy_m_s: f64,
    vz_m_s: f64,
    yaw_rad: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    lat_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    lon_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    alt_m: Option<f64>,
}

/// The timed reference sampled every `1 / rate_hz` seconds, the end
/// included: time, position, velocity, yaw (0: facing east) and, with an
/// origin, latitude, longitude and altitude above mean sea level.
pub fn reference_csv(reference: &MissionReference, origin: Option<&GeoOrigin>, rate_hz: f64) -> Result<String> {
    if !(rate_hz.is_finite() && rate_hz > 0.0 && rate_hz <= 1000.0) {
        return Err(Error::invalid(
            "rate_hz",
            format!("must be in (0, 1000], got {rate_hz}"),
        ));
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    let steps = (reference.duration_s() * rate_hz).ceil() as usize;
    let mut cursor = 0;
    for k in 0..=steps {
        let t_s = (k as f64 / rate_hz).min(reference.duration_s());
        let Setpoint {
            pos_world_m: p,
            vel_world_m_s: v,
            yaw_rad,
            ..
        } = reference.sample_with_cursor(t_s, &mut cursor);
        let g = origin.map(|o| o.to_geodetic(p));
        w.serialize(ReferenceCsv {
            t_s,
            x_m: p.x,
            y_m: p.y,
            z_m: p.z,
            vx_m_s: v.x,
            vy_m_s: v.y,
            vz_m_s: v.z,
            yaw_rad,
            lat_deg: g.map(|g| g.lat_deg),
            lon_deg: g.map(|g| g.lon_deg),
            alt_m: g.map(|g| g.alt_m),
        })
        .map_err(|e| Error::invalid("reference csv", e.to_string()))?;
    }
    finish(w, "reference csv")
}
