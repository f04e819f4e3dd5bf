//! One flight, a step at a time: the closed loop of [`super::mission`]
//! (plant, sensors, filters, cascade, payload events, watchdog, telemetry)
//! held in a value, so a caller can fly it to the end at once
//! ([`super::mission::fly_reference_observed`]) or a few steps per frame (a
//! live flight in the browser, which has no threads). Either way the steps
//! and their arithmetic are the same: so is the flight.

use rand::SeedableRng;

use super::mission::{
    Divergence, FlightConfig, FlightReport, GROUND_TOLERANCE_AWAY_M, GROUND_TOLERANCE_M, MAX_TRACKING_ERROR_M,
    PayloadEvent, Reference, TOUCHDOWN_HEIGHT_M, TelemetryRow,
};
use crate::control::{FlightController, SensorRng, Sensors, Setpoint};
use crate::model::{Quadcopter, VehicleParams, VehicleState, WindField};

/// A flight in progress.
pub struct FlightSim {
    params: VehicleParams,
    dt_s: f64,
    quad: Quadcopter,
    cursor: usize,
    state: VehicleState,
    sensors: Sensors,
    fc: FlightController,
    steps: u64,
    record_every: u64,
    r: FlightReport,
    wind: Option<WindField>,
    wind_sum: f64,
    last_k: u64,
    err_sum: f64,
    err2_sum: f64,
    held: bool,
    power_w: f64,
    sp: Setpoint,
    until_record: u64,
    k: u64,
    done: bool,
    /// The terrain, where the ground is not flat (z = 0).
    ground: Option<std::sync::Arc<crate::world::Terrain>>,
}

impl FlightSim {
    /// A flight of `reference` from rest at its first point (motors at hover speed).
    pub fn new(params: &VehicleParams, reference: &impl Reference, cfg: &FlightConfig) -> Self {
        let quad = Quadcopter::new(params.clone());
        let mut cursor = 0;
        let start = reference.sample(0.0, &mut cursor).pos_world_m;
        let hover = params.hover_speed_rad_s(quad.mass_properties().mass_kg);
        let state = VehicleState::at_rest(start, hover);
        let sensors = Sensors::new(cfg.noise, SensorRng::seed_from_u64(cfg.seed));
        let mut fc = FlightController::new(params.clone(), cfg.gains.clone(), &sensors, &state);
        if let Some(settings) = cfg.hover_thrust {
            fc = fc.with_hover_thrust_estimator(params, settings);
        }
        // Re-read every step: a replanning flight's reference grows as it flies.
        let steps = (reference.duration_s() / cfg.dt_s).ceil() as u64;
        let record_every = u64::from(cfg.record_every.max(1));
        // Bounded whatever the caller passes ([`super::fly_mission`] refuses long missions).
        let rows = (steps / record_every + 2).min(1 << 22) as usize;
        let r = FlightReport {
            mission_time_s: steps as f64 * cfg.dt_s,
            telemetry: Vec::with_capacity(rows),
            ..FlightReport::empty()
        };
        let wind = (!cfg.wind.is_calm()).then(|| WindField::new(&cfg.wind, cfg.wind_seed));
        let power_w = quad.power_w(&state.motor_rad_s);
        Self {
            params: params.clone(),
            dt_s: cfg.dt_s,
            quad,
            cursor,
            state,
            sensors,
            fc,
            steps,
            record_every,
            r,
            wind,
            wind_sum: 0.0,
            last_k: steps,
            err_sum: 0.0,
            err2_sum: 0.0,
            held: false,
            power_w,
            sp: Setpoint::default(),
            until_record: 0,
            k: 0,
            done: false,
            ground: None,
        }
    }

    /// The same flight over a terrain (`None`: a flat ground at z = 0): the
    /// ground a crash and the lowest altitude are measured from.
    pub fn with_ground(mut self, ground: Option<std::sync::Arc<crate::world::Terrain>>) -> Self {
        self.ground = ground;
        self
    }

    /// The time of the next step (s).
    pub fn t_s(&self) -> f64 {
        self.k as f64 * self.dt_s
    }

    /// The figures so far and the telemetry recorded so far.
    pub fn report(&self) -> &FlightReport {
        &self.r
    }

    /// The flight is over (the reference's end, the watchdog, or the ground).
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Flies one step of `reference`: `observe(t, state, so_far)` first
    /// (with the true state), then `payload(t)` decides the payload on
    /// board. False once the flight is over (nothing is flown then).
    pub fn step(
        &mut self,
        reference: &impl Reference,
        payload: impl Fn(f64) -> PayloadEvent,
        observe: impl FnOnce(f64, &VehicleState, &FlightReport),
    ) -> bool {
        if self.done {
            return false;
        }
        let k = self.k;
        let t = k as f64 * self.dt_s;
        observe(t, &self.state, &self.r);
        self.steps = (reference.duration_s() / self.dt_s).ceil() as u64;
        match payload(t) {
            PayloadEvent::Held if !self.held => {
                self.held = true;
                self.quad.set_payload(true);
                self.r.hold_time_s = t;
            }
            PayloadEvent::Released if self.held => {
                self.held = false;
                self.quad.set_payload(false);
                self.r.release_time_s = t;
            }
            _ => {}
        }
        // The full setpoint only when a loop that reads it runs; the tracking
        // error needs the reference position every step.
        let ref_m = if self.fc.needs_setpoint() {
            self.sp = reference.sample(t, &mut self.cursor);
            self.sp.pos_world_m
        } else {
            reference.position(t, &mut self.cursor)
        };
        let state = &self.state;
        let r = &mut self.r;
        let err = state.pos_world_m.distance(ref_m);
        self.err_sum += err;
        self.err2_sum += err * err;
        r.max_error_m = r.max_error_m.max(err);
        // Heights above the ground below: z itself on a flat ground.
        let (altitude_m, ref_altitude_m) = match &self.ground {
            None => (state.pos_world_m.z, ref_m.z),
            Some(t) => (t.height_above_m(state.pos_world_m), t.height_above_m(ref_m)),
        };
        r.min_altitude_m = r.min_altitude_m.min(altitude_m);
        let stop = if !(err.is_finite() && state.is_finite()) {
            r.diverged = Some(Divergence {
                t_s: t,
                cause: "the vehicle's state is no longer finite".into(),
            });
            true
        } else if err > MAX_TRACKING_ERROR_M {
            r.diverged = Some(Divergence {
                t_s: t,
                cause: format!("tracking error {err:.1} m beyond {MAX_TRACKING_ERROR_M} m"),
            });
            true
        } else if altitude_m
            < -if ref_altitude_m < TOUCHDOWN_HEIGHT_M {
                GROUND_TOLERANCE_M
            } else {
                GROUND_TOLERANCE_AWAY_M
            }
        {
            r.collided = true;
            r.collision_cause = Some("ground".into());
            true
        } else {
            false
        };
        // A countdown rather than k % record_every: no 64-bit division per step.
        if self.until_record == 0 {
            self.until_record = self.record_every - 1;
            r.telemetry.push(TelemetryRow {
                t_s: t,
                pos_m: state.pos_world_m,
                vel_m_s: state.vel_world_m_s,
                ref_m,
                mass_kg: self.quad.mass_properties().mass_kg,
                world_from_body: state.world_from_body,
                motor_rad_s: state.motor_rad_s,
                energy_j: r.energy_j,
                hover_thrust: self.fc.hover_thrust(),
            });
        } else {
            self.until_record -= 1;
        }
        if stop || k >= self.steps {
            self.last_k = k;
            self.done = true;
            return false;
        }
        if let Some(w) = self.wind.as_mut() {
            let air = w.sample_and_step(t, state.pos_world_m.z, self.dt_s);
            let speed = air.length();
            self.wind_sum += speed;
            r.wind_max_m_s = r.wind_max_m_s.max(speed);
            self.quad.set_wind(air);
        }
        let out = self
            .fc
            .step(&mut self.sensors, &self.quad, &self.state, &self.sp, self.dt_s);
        self.r.saturated_steps += u64::from(out.saturated);
        let next = self.quad.step_rk4(&self.state, &out.motor_rad_s, self.dt_s);
        self.r.total_path_m += next.pos_world_m.distance(self.state.pos_world_m);
        // Trapezoidal integration of Eq. 23.
        let next_power_w = self.quad.power_w(&next.motor_rad_s);
        self.r.energy_j += 0.5 * (self.power_w + next_power_w) * self.dt_s;
        self.power_w = next_power_w;
        self.state = next;
        self.k += 1;
        true
    }

    /// Ends the flight where it is (a bound reached): nothing more is flown.
    pub fn end_early(&mut self) {
        if !self.done {
            self.last_k = self.k;
            self.done = true;
        }
    }

    /// The report of the flight as flown so far (all of it once done).
    pub fn finish(self) -> FlightReport {
        let mut r = self.r;
        let last_k = if self.done { self.last_k } else { self.k };
        let n = (last_k + 1) as f64;
        r.mission_time_s = self.steps as f64 * self.dt_s;
        if last_k < self.steps {
            r.mission_time_s = last_k as f64 * self.dt_s; // ended early
        }
        r.mean_error_m = self.err_sum / n;
        r.wind_mean_m_s = if last_k > 0 { self.wind_sum / last_k as f64 } else { 0.0 };
        r.rmse_m = (self.err2_sum / n).sqrt();
        let battery = self.params.energy.battery_energy_j;
        r.energy_efficiency_pct = (battery - r.energy_j) / battery * 100.0;
        r
    }
}
