//! The cascaded PID flight controller (Eq. 7-20) with its state estimator.
//!
//! Loops and rates (the physics steps at 1 kHz):
//! - position x/y, 50 Hz (Eq. 10-11): PID on the estimated position error with
//!   the reference velocity (through the D term) and acceleration as
//!   feed-forward, giving a desired world acceleration; turned into desired
//!   roll/pitch for the current yaw, with the tilt limited.
//! - altitude, 250 Hz (Eq. 12): PID + m g feed-forward, divided by
//!   cos(roll) cos(pitch) for tilt compensation, gives the thrust u_1.
//! - attitude, 250 Hz (Eq. 13-15): PID on angle errors gives body-rate setpoints.
//! - body rate, 1 kHz (Eq. 16-18): PID on rate errors gives angular
//!   accelerations, times the nominal inertia gives torques u_2..u_4.
//! - mixing (Eq. 19-20) in [`super::mixer`].
//!
//! The controller knows only the **empty** vehicle's mass and inertia. When the
//! payload is picked up, the altitude integrator (allowed up to 5 m/s^2 of
//! extra acceleration command, enough for a payload of 1.5 kg on this airframe)
//! absorbs the missing m g; no mass is passed in for free. With the
//! hover-thrust estimator on ([`FlightController::with_hover_thrust_estimator`],
//! [`super::hover_thrust`]), the altitude loop's feed-forward is the estimated
//! hover thrust once the estimate is valid, and each new estimate moves the
//! integrator so that the thrust does not jump (PX4's `updateHoverThrust`).

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::hover_thrust::{HoverThrustEstimator, HoverThrustSettings};
use super::kalman::{FilterTuning, RotationFilter, TranslationFilter, wrap_angle};
use super::mixer::{MixOutput, Mixer};
use super::pid::{Pid, PidGains};
use super::sensors::Sensors;
use crate::model::dynamics::quat_from_euler_zyx;
use crate::model::{GRAVITY_M_S2, MassProperties, Quadcopter, VehicleParams, VehicleState, Wrench};

/// What the controller is asked to track at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Setpoint {
    /// Desired position (m, world).
    pub pos_world_m: DVec3,
    /// Desired velocity (m/s, world), used as feed-forward.
    pub vel_world_m_s: DVec3,
    /// Desired acceleration (m/s^2, world), used as feed-forward.
    pub acc_world_m_s2: DVec3,
    /// Desired yaw (rad).
    pub yaw_rad: f64,
}

/// Gains and limits of every loop.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerGains {
    /// Position x/y: error (m) -> acceleration (m/s^2).
    pub pos_xy: PidGains,
    /// Altitude: error (m) -> acceleration (m/s^2).
    pub pos_z: PidGains,
    /// Roll/pitch: angle error (rad) -> body rate (rad/s).
    pub att_rp: PidGains,
    /// Yaw: angle error (rad) -> body rate (rad/s).
    pub att_yaw: PidGains,
    /// Roll/pitch rate: rate error (rad/s) -> angular acceleration (rad/s^2).
    pub rate_rp: PidGains,
    /// Yaw rate: rate error (rad/s) -> angular acceleration (rad/s^2).
    pub rate_yaw: PidGains,
    /// Maximum tilt commanded by the position loop (rad).
    pub max_tilt_rad: f64,
    /// Physics steps per attitude/altitude update (1 kHz / 4 = 250 Hz).
    pub attitude_every: u32,
    /// Physics steps per position update (1 kHz / 20 = 50 Hz).
    pub position_every: u32,
}

impl Default for ControllerGains {
    fn default() -> Self {
        let pid = |kp, ki, kd, i_limit, out_limit, i_zone| PidGains {
            kp,
            ki,
            kd,
            i_limit,
            out_limit,
            i_zone,
        };
        let all = f64::INFINITY;
        Self {
            // Natural frequency 2 rad/s, damping 0.9: well under the attitude loop's 8 rad/s.
            pos_xy: pid(4.0, 0.4, 3.6, 1.5, 6.0, 0.3),
            // 5 rad/s, critically damped; Ki < Kp Kd keeps the third-order loop stable.
            pos_z: pid(25.0, 15.0, 10.0, 5.0, 10.0, 0.3),
            att_rp: pid(8.0, 0.5, 0.0, 0.2, 4.0, all),
            att_yaw: pid(3.0, 0.2, 0.0, 0.2, 1.5, all),
            // 30 rad/s bandwidth, under the 50 rad/s motor lag.
            rate_rp: pid(30.0, 10.0, 0.0, 10.0, 200.0, all),
            rate_yaw: pid(10.0, 2.0, 0.0, 5.0, 20.0, all),
            max_tilt_rad: 30f64.to_radians(),
            attitude_every: 4,
            position_every: 20,
        }
    }
}

/// Estimator + cascade: reads the sensors on its own schedule and returns motor commands.
#[derive(Clone, Debug)]
pub struct FlightController {
    gains: ControllerGains,
    mixer: Mixer,
    nominal: MassProperties,
    inv_nominal_inertia: DVec3,
    tuning: FilterTuning,
    translation: TranslationFilter,
    rotation: RotationFilter,
    pid_pos: [Pid; 3],
    pid_att: [Pid; 3],
    pid_rate: [Pid; 3],
    acc_cmd_world: DVec3,
    euler_cmd_rad: DVec3,
    rates_cmd_rad_s: DVec3,
    thrust_cmd_n: f64,
    /// The altitude loop sat at its output or integrator limit at its last update.
    altitude_limited: bool,
    ang_accel_cmd: DVec3,
    /// Steps until the attitude/altitude loop and the position loop run next
    /// (0 = this step); countdowns, because a 64-bit modulo per step costs
    /// more than the rate loop's arithmetic.
    att_countdown: u32,
    pos_countdown: u32,
    /// The hover-thrust estimator, when it is on.
    hover: Option<HoverEstimation>,
}

/// The hover-thrust estimator's state in the controller.
#[derive(Clone, Debug)]
struct HoverEstimation {
    estimator: HoverThrustEstimator,
    /// The collective thrust of normalised thrust 1 (N).
    max_thrust_n: f64,
    /// The hover thrust the altitude loop feeds forward (N).
    hover_thrust_n: f64,
    /// The last vertical acceleration measured (m/s^2, world, up).
    acc_z_m_s2: f64,
    /// cos(roll) cos(pitch) at the last attitude update.
    cos_tilt: f64,
    /// The collective thrust the mixer produced at the last step (N).
    achieved_thrust_n: f64,
}

/// What the hover-thrust estimator says at one instant, for telemetry.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HoverThrustReading {
    /// The estimate (normalised thrust).
    pub estimate: f64,
    /// Its standard deviation (normalised thrust).
    pub std: f64,
    /// Whether the controller uses it.
    pub valid: bool,
}

impl FlightController {
    /// A controller for `params`, its filters started at `start` (known at take-off).
    pub fn new(params: VehicleParams, gains: ControllerGains, sensors: &Sensors, start: &VehicleState) -> Self {
        let n = sensors.noise();
        let tuning = FilterTuning {
            pos_std_m: n.pos_std_m,
            att_std_rad: n.att_std_rad,
            gyro_std_rad_s: n.gyro_std_rad_s,
            accel_psd: 0.05 + 0.02 * n.accel_std_m_s2,
            ang_accel_psd: 400.0,
        };
        let nominal = params.mass_properties(false);
        Self {
            gains,
            nominal,
            inv_nominal_inertia: nominal.inertia_kg_m2.recip(),
            tuning,
            translation: TranslationFilter::new(start.pos_world_m),
            rotation: RotationFilter::new(start.euler_rad().z),
            pid_pos: Default::default(),
            pid_att: Default::default(),
            pid_rate: Default::default(),
            acc_cmd_world: DVec3::ZERO,
            euler_cmd_rad: DVec3::new(0.0, 0.0, start.euler_rad().z),
            rates_cmd_rad_s: DVec3::ZERO,
            thrust_cmd_n: nominal.mass_kg * GRAVITY_M_S2,
            altitude_limited: false,
            ang_accel_cmd: DVec3::ZERO,
            att_countdown: 0,
            pos_countdown: 0,
            mixer: Mixer::new(&params),
            hover: None,
        }
    }

    /// The same controller with PX4's hover-thrust estimator, started at the
    /// nominal (empty) hover thrust of `params`.
    pub fn with_hover_thrust_estimator(mut self, params: &VehicleParams, settings: HoverThrustSettings) -> Self {
        let max_thrust_n = params.max_thrust_n();
        let hover_thrust_n = self.nominal.mass_kg * GRAVITY_M_S2;
        self.hover = Some(HoverEstimation {
            estimator: HoverThrustEstimator::new(hover_thrust_n / max_thrust_n, settings),
            max_thrust_n,
            hover_thrust_n,
            acc_z_m_s2: 0.0,
            cos_tilt: 1.0,
            achieved_thrust_n: hover_thrust_n,
        });
        self
    }

    /// The hover-thrust estimate, when the estimator is on.
    pub fn hover_thrust(&self) -> Option<HoverThrustReading> {
        self.hover.as_ref().map(|h| {
            let ekf = h.estimator.ekf();
            HoverThrustReading {
                estimate: ekf.hover_thrust(),
                std: ekf.hover_thrust_var().sqrt(),
                valid: h.estimator.is_valid(),
            }
        })
    }

    /// Estimated position (m).
    pub fn estimated_pos_world_m(&self) -> DVec3 {
        self.translation.pos_world_m()
    }

    /// Whether the next [`Self::step`] runs a loop that reads the setpoint
    /// (position or attitude/altitude); the body-rate loop alone does not.
    pub fn needs_setpoint(&self) -> bool {
        self.att_countdown == 0 || self.pos_countdown == 0
    }

    /// One 1 kHz control step: sense, estimate, run the loops due now, mix.
    /// `sp` is read only when [`Self::needs_setpoint`] said so.
    /// `quad` and `truth` stand for the real vehicle: the sensors read them.
    pub fn step(
        &mut self,
        sensors: &mut Sensors,
        quad: &Quadcopter,
        truth: &VehicleState,
        sp: &Setpoint,
        dt_s: f64,
    ) -> MixOutput {
        let g = &self.gains;
        let att_due = tick(&mut self.att_countdown, g.attitude_every);
        let pos_due = tick(&mut self.pos_countdown, g.position_every);

        // Estimation: rotation at 1 kHz; translation driven by the accelerometer
        // at 250 Hz and fixed by position at 50 Hz.
        self.rotation.predict(&self.tuning, self.ang_accel_cmd, dt_s);
        self.rotation.update_gyro(&self.tuning, sensors.gyro(truth));
        let dt_att = dt_s * f64::from(g.attitude_every.max(1));
        let dt_pos = dt_s * f64::from(g.position_every.max(1));
        // cos(roll) cos(pitch) of the attitude estimate, for the altitude loop's tilt compensation.
        let mut cos_tilt = 1.0;
        if att_due {
            self.rotation.update_attitude(&self.tuning, sensors.attitude(truth));
            let e = self.rotation.euler_rad();
            let world_from_body = quat_from_euler_zyx(e);
            // Body z's world z component is cos(roll) cos(pitch): no cos calls.
            let q = world_from_body;
            cos_tilt = 1.0 - 2.0 * (q.x * q.x + q.y * q.y);
            let acc_world = world_from_body * sensors.accelerometer(quad, truth) - DVec3::new(0.0, 0.0, GRAVITY_M_S2);
            self.translation.predict(&self.tuning, acc_world, dt_att);
            if let Some(h) = &mut self.hover {
                h.acc_z_m_s2 = acc_world.z;
                h.cos_tilt = cos_tilt;
            }
        }
        if pos_due {
            self.translation.update_position(&self.tuning, sensors.position(truth));
        }
        let pos = self.translation.pos_world_m();
        let vel = self.translation.vel_world_m_s();
        let euler = self.rotation.euler_rad();
        let rates = self.rotation.rates_body_rad_s();

        if pos_due {
            self.update_hover_thrust(vel, dt_pos);
            self.position_loop(sp, pos, vel, euler.z, dt_pos);
        }
        if att_due {
            self.attitude_altitude_loop(sp, pos, vel, euler, cos_tilt, dt_att);
        }
        // Body-rate loop, every step.
        let g = &self.gains;
        let e = self.rates_cmd_rad_s - rates;
        let alpha = DVec3::new(
            self.pid_rate[0].update(&g.rate_rp, e.x, 0.0, dt_s),
            self.pid_rate[1].update(&g.rate_rp, e.y, 0.0, dt_s),
            self.pid_rate[2].update(&g.rate_yaw, e.z, 0.0, dt_s),
        );
        let j = self.nominal.inertia_kg_m2;
        let demand = Wrench {
            thrust_n: self.thrust_cmd_n,
            torque_body_nm: j * alpha + rates.cross(j * rates),
        };
        let mut out = self.mixer.mix(&demand);
        out.saturated |= self.altitude_limited;
        if let Some(h) = &mut self.hover {
            h.achieved_thrust_n = out.achieved.thrust_n;
        }
        // The filter's input is what the motors were actually asked for.
        self.ang_accel_cmd = out.achieved.torque_body_nm * self.inv_nominal_inertia;
        out
    }

    fn position_loop(&mut self, sp: &Setpoint, pos: DVec3, vel: DVec3, yaw: f64, dt: f64) {
        let g = &self.gains;
        let e = sp.pos_world_m - pos;
        let de = sp.vel_world_m_s - vel;
        let ax = sp.acc_world_m_s2.x + self.pid_pos[0].update(&g.pos_xy, e.x, de.x, dt);
        let ay = sp.acc_world_m_s2.y + self.pid_pos[1].update(&g.pos_xy, e.y, de.y, dt);
        self.acc_cmd_world.x = ax;
        self.acc_cmd_world.y = ay;
        // Thrust direction in the yaw frame: f = (a_fwd, a_left, g + a_z).
        let (s, c) = yaw.sin_cos();
        let a_fwd = c * ax + s * ay;
        let a_left = -s * ax + c * ay;
        let fz = (GRAVITY_M_S2 + self.acc_cmd_world.z).max(0.2 * GRAVITY_M_S2);
        let mut horiz = glam::DVec2::new(a_fwd, a_left);
        let max_h = fz * g.max_tilt_rad.tan();
        if horiz.length() > max_h {
            horiz = horiz.normalize() * max_h;
        }
        // Body z in the yaw frame is (sin(pitch) cos(roll), -sin(roll), cos(pitch) cos(roll)).
        let pitch = horiz.x.atan2(fz);
        let roll = (-horiz.y).atan2((horiz.x * horiz.x + fz * fz).sqrt());
        self.euler_cmd_rad = DVec3::new(roll, pitch, sp.yaw_rad);
    }

    fn attitude_altitude_loop(&mut self, sp: &Setpoint, pos: DVec3, vel: DVec3, euler: DVec3, cos_tilt: f64, dt: f64) {
        let g = &self.gains;
        // Altitude (Eq. 12) with the nominal (empty) mass as feed-forward.
        let ez = sp.pos_world_m.z - pos.z;
        let dez = sp.vel_world_m_s.z - vel.z;
        let az_pid = self.pid_pos[2].update(&g.pos_z, ez, dez, dt);
        let az = sp.acc_world_m_s2.z + az_pid;
        self.acc_cmd_world.z = az;
        // At a limit the loop can no longer add thrust: a heavy payload shows here
        // long before the motors saturate.
        self.altitude_limited = az_pid.abs() >= g.pos_z.out_limit
            || self.pid_pos[2].integral_term().abs() >= g.pos_z.i_limit * (1.0 - 1e-9);
        let tilt = cos_tilt.max(0.5);
        self.thrust_cmd_n = match &self.hover {
            None => (self.nominal.mass_kg * (GRAVITY_M_S2 + az) / tilt).max(0.0),
            Some(h) => (h.hover_thrust_n / GRAVITY_M_S2 * (GRAVITY_M_S2 + az) / tilt).max(0.0),
        };
        // Attitude (Eq. 13-15).
        let e = DVec3::new(
            self.euler_cmd_rad.x - euler.x,
            self.euler_cmd_rad.y - euler.y,
            wrap_angle(self.euler_cmd_rad.z - euler.z),
        );
        self.rates_cmd_rad_s = DVec3::new(
            self.pid_att[0].update(&g.att_rp, e.x, 0.0, dt),
            self.pid_att[1].update(&g.att_rp, e.y, 0.0, dt),
            self.pid_att[2].update(&g.att_yaw, e.z, 0.0, dt),
        );
    }
}

impl FlightController {
    /// The estimator's 50 Hz step: the vertical acceleration against the
    /// thrust produced, projected on the vertical; once valid, its estimate
    /// becomes the feed-forward and the altitude integrator takes the
    /// difference, as PX4's `updateHoverThrust` does:
    /// (g + a') Th' = (g + a) Th, so the integrator moves by a' - a.
    fn update_hover_thrust(&mut self, vel: DVec3, dt_s: f64) {
        let Some(h) = &mut self.hover else { return };
        let thrust = h.achieved_thrust_n * h.cos_tilt / h.max_thrust_n;
        let speed_xy = vel.truncate().length();
        h.estimator.update(dt_s, h.acc_z_m_s2, thrust, speed_xy, vel.z);
        if !h.estimator.is_valid() {
            return;
        }
        let new_n = h.estimator.ekf().hover_thrust() * h.max_thrust_n;
        let az = self.acc_cmd_world.z;
        let shifted = (GRAVITY_M_S2 + az) * h.hover_thrust_n / new_n - GRAVITY_M_S2;
        self.pid_pos[2].shift_integral(&self.gains.pos_z, shifted - az);
        self.acc_cmd_world.z = shifted;
        h.hover_thrust_n = new_n;
    }
}

/// Advances a countdown for a loop that runs every `every` steps (0 counts as 1):
/// true when the loop is due this step.
fn tick(countdown: &mut u32, every: u32) -> bool {
    let due = *countdown == 0;
    *countdown = if due { every.max(1) - 1 } else { *countdown - 1 };
    due
}
