//! A flight as a PX4 ULog (`.ulg`), the log format PX4 Flight Review,
//! PlotJuggler and pyulog read, written from its specification (PX4 User
//! Guide, "ULog File Format", docs.px4.io/main/en/dev_log/ulog_file_format):
//! no maintained Rust crate writes ULog (px4-ulog and yule_log parse it;
//! yule_log can re-emit what it parsed, but has no way to define topics
//! from scratch).
//!
//! Layout: the 16-byte header (magic, version 1, start timestamp), a flag
//! bits message, information messages, one format message per topic, then
//! the data section: a subscription per topic and its data messages, whose
//! first field is the `uint64_t timestamp` in microseconds, with logged
//! text messages for the payload events. Fields are packed as the formats
//! declare them, little-endian.
//!
//! Topics and field names are PX4's (`msg/*.msg`): `vehicle_local_position`
//! and `vehicle_attitude` (the true state), `trajectory_setpoint` (the
//! reference), `actuator_motors` (motor speeds as a fraction of the
//! maximum) at the telemetry's 100 Hz, `battery_status` (energy) at
//! 10 Hz, and, when the flight ran the hover-thrust estimator,
//! `hover_thrust_estimate` (its estimate, variance and validity) at
//! 100 Hz. PX4's frames: positions and velocities north-east-down from the
//! map's origin, the attitude as the rotation from the body's
//! forward-right-down axes to north-east-down, `q[0]` the scalar. PX4's
//! fields are single precision: a position of a few tens of metres is kept
//! to a micrometre.

use glam::{DMat3, DQuat, DVec3};

use crate::geo::GeoOrigin;
use crate::sim::{FlightReport, TelemetryRow};

/// The file magic: "ULog", then 0x01 0x12 0x35.
const MAGIC: [u8; 7] = [0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35];
/// The file format version written (with flag bits).
const VERSION: u8 = 1;

/// What a log needs beyond the flight's telemetry.
#[derive(Clone, Copy, Debug)]
pub struct LogContext {
    /// The battery's energy (J), for `battery_status`.
    pub battery_energy_j: f64,
    /// The motors' top speed (rad/s), for `actuator_motors`.
    pub max_motor_rad_s: f64,
    /// The payload mass (kg), for the logged events.
    pub payload_kg: f64,
    /// The map's origin on Earth, for `ref_lat` and `ref_lon` (else not global).
    pub origin: Option<GeoOrigin>,
}

/// North-east-down of an east-north-up vector.
fn ned(v: DVec3) -> [f32; 3] {
    [v.y as f32, v.x as f32, -v.z as f32]
}

/// PX4's attitude quaternion [w, x, y, z] (body forward-right-down to
/// north-east-down) of a rotation from body forward-left-up to east-north-up.
fn px4_attitude(world_from_body: DQuat) -> [f32; 4] {
    let ned_from_enu = DQuat::from_mat3(&DMat3::from_cols(
        DVec3::new(0.0, 1.0, 0.0),
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(0.0, 0.0, -1.0),
    ));
    let flu_from_frd = DQuat::from_rotation_x(std::f64::consts::PI);
    let q = (ned_from_enu * world_from_body * flu_from_frd).normalize();
    // One hemisphere: w >= 0.
    let q = if q.w < 0.0 { -q } else { q };
    [q.w as f32, q.x as f32, q.y as f32, q.z as f32]
}

/// One ULog message type's fields, in order: (C type, name).
struct Topic {
    name: &'static str,
    fields: &'static [(&'static str, &'static str)],
}

const LOCAL_POSITION: Topic = Topic {
    name: "vehicle_local_position",
    fields: &[
        ("uint64_t", "timestamp"),
        ("uint64_t", "timestamp_sample"),
        ("bool", "xy_valid"),
        ("bool", "z_valid"),
        ("bool", "v_xy_valid"),
        ("bool", "v_z_valid"),
        ("float", "x"),
        ("float", "y"),
        ("float", "z"),
        ("float", "vx"),
        ("float", "vy"),
        ("float", "vz"),
        ("float", "heading"),
        ("bool", "xy_global"),
        ("bool", "z_global"),
        ("uint64_t", "ref_timestamp"),
        ("double", "ref_lat"),
        ("double", "ref_lon"),
        ("float", "ref_alt"),
    ],
};

const ATTITUDE: Topic = Topic {
    name: "vehicle_attitude",
    fields: &[
        ("uint64_t", "timestamp"),
        ("uint64_t", "timestamp_sample"),
        ("float[4]", "q"),
    ],
};

const SETPOINT: Topic = Topic {
    name: "trajectory_setpoint",
    fields: &[
        ("uint64_t", "timestamp"),
        ("float[3]", "position"),
        ("float[3]", "velocity"),
        ("float[3]", "acceleration"),
        ("float[3]", "jerk"),
        ("float", "yaw"),
        ("float", "yawspeed"),
    ],
};

const MOTORS: Topic = Topic {
    name: "actuator_motors",
    fields: &[
        ("uint64_t", "timestamp"),
        ("uint64_t", "timestamp_sample"),
        ("uint16_t", "reversible_flags"),
        ("float[12]", "control"),
    ],
};

const BATTERY: Topic = Topic {
    name: "battery_status",
    fields: &[
        ("uint64_t", "timestamp"),
        ("bool", "connected"),
        ("float", "remaining"),
        ("float", "full_charge_capacity_wh"),
        ("float", "remaining_capacity_wh"),
    ],
};

/// PX4's `hover_thrust_estimate`: the fields quadplan's estimator has
/// (written only when it runs).
const HOVER_THRUST: Topic = Topic {
    name: "hover_thrust_estimate",
    fields: &[
        ("uint64_t", "timestamp"),
        ("uint64_t", "timestamp_sample"),
        ("float", "hover_thrust"),
        ("float", "hover_thrust_var"),
        ("bool", "valid"),
    ],
};

const TOPICS: [&Topic; 5] = [&LOCAL_POSITION, &ATTITUDE, &SETPOINT, &MOTORS, &BATTERY];

/// A ULog being written into memory.
struct Writer {
    bytes: Vec<u8>,
}

impl Writer {
    fn message(&mut self, kind: u8, body: &[u8]) {
        // A message's body is at most u16::MAX bytes; the ones written here are far smaller.
        self.bytes.extend_from_slice(&(body.len() as u16).to_le_bytes());
        self.bytes.push(kind);
        self.bytes.extend_from_slice(body);
    }

    fn info(&mut self, key: &str, value: &str) {
        let key = format!("char[{}] {key}", value.len());
        let mut body = vec![key.len() as u8];
        body.extend_from_slice(key.as_bytes());
        body.extend_from_slice(value.as_bytes());
        self.message(b'I', &body);
    }

    fn text(&mut self, level: u8, t_us: u64, text: &str) {
        let mut body = vec![level];
        body.extend_from_slice(&t_us.to_le_bytes());
        body.extend_from_slice(text.as_bytes());
        self.message(b'L', &body);
    }
}

/// A data message's body, built field by field.
#[derive(Default)]
struct Row(Vec<u8>);

impl Row {
    fn u64(mut self, v: u64) -> Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn u16(mut self, v: u16) -> Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn bool(mut self, v: bool) -> Self {
        self.0.push(u8::from(v));
        self
    }
    fn f32(mut self, v: f32) -> Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn f64(mut self, v: f64) -> Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn f32s(self, vs: &[f32]) -> Self {
        vs.iter().fold(self, |r, v| r.f32(*v))
    }
}

fn micros(t_s: f64) -> u64 {
    (t_s * 1e6).round().max(0.0) as u64
}

/// The flight's log, in memory.
pub fn flight_log(report: &FlightReport, ctx: &LogContext) -> Vec<u8> {
    let mut w = Writer { bytes: Vec::new() };
    w.bytes.extend_from_slice(&MAGIC);
    w.bytes.push(VERSION);
    w.bytes.extend_from_slice(&0u64.to_le_bytes());
    // Flag bits: no compatibility or incompatibility flags, no appended data.
    w.message(b'B', &[0u8; 40]);
    w.info("sys_name", "quadplan");
    w.info("ver_sw", concat!("quadplan ", env!("CARGO_PKG_VERSION")));
    w.info("sys_toolchain", "rustc");
    let estimator = report.telemetry.iter().any(|r| r.hover_thrust.is_some());
    let topics: Vec<&Topic> = TOPICS.into_iter().chain(estimator.then_some(&HOVER_THRUST)).collect();
    for t in &topics {
        let fields: String = t.fields.iter().map(|(ty, name)| format!("{ty} {name};")).collect();
        w.message(b'F', format!("{}:{fields}", t.name).as_bytes());
    }
    for (id, t) in topics.iter().enumerate() {
        let mut body = vec![0u8];
        body.extend_from_slice(&(id as u16).to_le_bytes());
        body.extend_from_slice(t.name.as_bytes());
        w.message(b'A', &body);
    }
    let (ref_lat, ref_lon, ref_alt, global) = match ctx.origin {
        Some(o) => (o.lat_deg, o.lon_deg, o.alt_m as f32, true),
        None => (f64::NAN, f64::NAN, f32::NAN, false),
    };
    let data = |id: usize, row: Row| {
        let mut body = (id as u16).to_le_bytes().to_vec();
        body.extend_from_slice(&row.0);
        body
    };
    let rows = &report.telemetry;
    let mut battery_due = 0.0;
    let mut events = [
        (
            report.hold_time_s,
            format!("payload picked up ({:.3} kg)", ctx.payload_kg),
        ),
        (report.release_time_s, "payload released".to_string()),
    ]
    .into_iter()
    .filter(|(t, _)| t.is_finite())
    .peekable();
    for (k, r) in rows.iter().enumerate() {
        let t = micros(r.t_s);
        while let Some((_, text)) = events.next_if(|(te, _)| *te <= r.t_s) {
            w.text(b'6', t, &text);
        }
        let TelemetryRow {
            pos_m,
            vel_m_s,
            ref_m,
            world_from_body,
            motor_rad_s,
            energy_j,
            hover_thrust,
            ..
        } = *r;
        let [x, y, z] = ned(pos_m);
        let [vx, vy, vz] = ned(vel_m_s);
        let forward = ned(world_from_body * DVec3::X);
        let heading = f64::from(forward[1]).atan2(f64::from(forward[0])) as f32;
        let pos = Row::default().u64(t).u64(t).bool(true).bool(true).bool(true).bool(true);
        let pos = pos
            .f32s(&[x, y, z, vx, vy, vz, heading])
            .bool(global)
            .bool(global)
            .u64(0);
        w.message(b'D', &data(0, pos.f64(ref_lat).f64(ref_lon).f32(ref_alt)));
        let att = Row::default().u64(t).u64(t).f32s(&px4_attitude(world_from_body));
        w.message(b'D', &data(1, att));
        let nan3 = [f32::NAN; 3];
        let sp = Row::default()
            .u64(t)
            .f32s(&ned(ref_m))
            .f32s(&nan3)
            .f32s(&nan3)
            .f32s(&nan3);
        // Yaw 0 in the local frame faces east: pi/2 from north.
        w.message(b'D', &data(2, sp.f32(std::f32::consts::FRAC_PI_2).f32(f32::NAN)));
        let mut control = [f32::NAN; 12];
        for (c, m) in control.iter_mut().zip(motor_rad_s) {
            *c = (m / ctx.max_motor_rad_s) as f32;
        }
        w.message(b'D', &data(3, Row::default().u64(t).u64(t).u16(0).f32s(&control)));
        if r.t_s >= battery_due || k + 1 == rows.len() {
            battery_due = r.t_s + 0.1;
            let left_j = ctx.battery_energy_j - energy_j;
            let bat = Row::default()
                .u64(t)
                .bool(true)
                .f32((left_j / ctx.battery_energy_j) as f32);
            let bat = bat
                .f32((ctx.battery_energy_j / 3600.0) as f32)
                .f32((left_j / 3600.0) as f32);
            w.message(b'D', &data(4, bat));
        }
        if let Some(h) = hover_thrust {
            let row = Row::default().u64(t).u64(t).f32(h.estimate as f32);
            w.message(b'D', &data(5, row.f32((h.std * h.std) as f32).bool(h.valid)));
        }
    }
    let end = rows.last().map_or(0, |r| micros(r.t_s));
    if let Some(d) = &report.diverged {
        w.text(b'3', micros(d.t_s), &format!("flight diverged: {}", d.cause));
    }
    if let Some(c) = &report.collision_cause {
        w.text(b'3', end, &format!("collision with the {c}"));
    }
    w.bytes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn level_flight_east_faces_east_in_ned() {
        // Body forward along east, left along north, up along up: the identity in ENU/FLU.
        let q = px4_attitude(DQuat::IDENTITY);
        let q = DQuat::from_xyzw(q[1] as f64, q[2] as f64, q[3] as f64, q[0] as f64);
        // FRD forward (x) points east: NED (0, 1, 0); FRD down (z) points down: NED (0, 0, 1).
        assert!((q * DVec3::X - DVec3::Y).length() < 1e-6);
        assert!((q * DVec3::Z - DVec3::Z).length() < 1e-6);
        assert!(
            (q * DVec3::Y - DVec3::new(-1.0, 0.0, 0.0)).length() < 1e-6,
            "right of east is south"
        );
    }

    #[test]
    fn the_log_starts_with_the_header_and_flag_bits() {
        let report = crate::sim::FlightReport {
            telemetry: Vec::new(),
            ..serde_json::from_str(
                r#"{"total_path_m":0,"mean_error_m":0,"rmse_m":0,"max_error_m":0,"mission_time_s":0,"energy_j":0,
                "energy_efficiency_pct":100,"saturated_steps":0,"min_clearance_m":1,"min_altitude_m":0,"collided":false,
                "collision_cause":null,"diverged":null,"hold_time_s":1,"release_time_s":2,"wind_mean_m_s":0,"wind_max_m_s":0}"#,
            )
            .unwrap()
        };
        let ctx = LogContext {
            battery_energy_j: 1e5,
            max_motor_rad_s: 1e3,
            payload_kg: 1.0,
            origin: None,
        };
        let bytes = flight_log(&report, &ctx);
        assert_eq!(&bytes[..7], &MAGIC);
        assert_eq!(bytes[7], VERSION);
        assert_eq!(&bytes[16..19], &[40, 0, b'B']);
    }
}
