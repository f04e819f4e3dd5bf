//! Closed-loop flight tests: each asserts a property of the vehicle + controller
//! that a broken model, controller or filter would fail.

use glam::DVec3;
use quadplan::control::{ControllerGains, FlightController, SensorNoise, SensorRng, Sensors, Setpoint};
use quadplan::model::{GRAVITY_M_S2, Quadcopter, VehicleParams, VehicleState};
use quadplan::planning::Map;
use quadplan::sim::{FlightConfig, PayloadEvent, Reference, fly_mission, fly_reference};
use rand::SeedableRng;

/// Hover at `from` until `t_step_s`, then at `to`.
struct Step {
    from: DVec3,
    to: DVec3,
    t_step_s: f64,
    duration_s: f64,
}

impl Reference for Step {
    fn sample(&self, t_s: f64, _cursor: &mut usize) -> Setpoint {
        Setpoint {
            pos_world_m: if t_s < self.t_step_s { self.from } else { self.to },
            ..Setpoint::default()
        }
    }
    fn duration_s(&self) -> f64 {
        self.duration_s
    }
}

fn hover(at: DVec3, duration_s: f64) -> Step {
    Step {
        from: at,
        to: at,
        t_step_s: 0.0,
        duration_s,
    }
}

fn quiet() -> FlightConfig {
    FlightConfig {
        noise: SensorNoise::NONE,
        record_every: 1,
        ..FlightConfig::default()
    }
}

const AT: DVec3 = DVec3::new(0.0, 0.0, 10.0);

#[test]
fn hover_at_3_kg_holds_altitude_within_1_cm() {
    let r = fly_reference(&VehicleParams::default(), &hover(AT, 10.0), &quiet(), |_| {
        PayloadEvent::None
    });
    let worst = r
        .telemetry
        .iter()
        .map(|row| (row.pos_m.z - AT.z).abs())
        .fold(0.0, f64::max);
    assert!(worst < 0.01, "altitude error {worst} m");
    assert!(r.telemetry.iter().all(|row| row.mass_kg == 3.0));
}

#[test]
fn hover_at_4_kg_holds_altitude_within_1_cm_once_the_integrator_has_the_payload() {
    // The controller is told only the empty mass: the payload is on board from
    // t = 0 and the altitude integrator has 10 s to absorb it; then 10 s are checked.
    let r = fly_reference(&VehicleParams::default(), &hover(AT, 20.0), &quiet(), |_| {
        PayloadEvent::Held
    });
    let checked: Vec<_> = r.telemetry.iter().filter(|row| row.t_s >= 10.0).collect();
    assert!(checked.iter().all(|row| row.mass_kg == 4.0));
    let worst = checked.iter().map(|row| (row.pos_m.z - AT.z).abs()).fold(0.0, f64::max);
    assert!(worst < 0.01, "altitude error {worst} m");
}

/// Overshoot (fraction of the step) and 5 % settling time after a 1 m step along `axis`.
fn step_response(axis: DVec3) -> (f64, f64) {
    let t_step_s = 1.0;
    let reference = Step {
        from: AT,
        to: AT + axis,
        t_step_s,
        duration_s: 12.0,
    };
    let r = fly_reference(&VehicleParams::default(), &reference, &quiet(), |_| PayloadEvent::None);
    let progress: Vec<(f64, f64)> = r
        .telemetry
        .iter()
        .map(|row| (row.t_s, (row.pos_m - AT).dot(axis)))
        .collect();
    let overshoot = progress.iter().map(|(_, p)| p - 1.0).fold(0.0, f64::max);
    let settle = progress
        .iter()
        .rev()
        .find(|(_, p)| (p - 1.0).abs() > 0.05)
        .map_or(0.0, |(t, _)| t - t_step_s);
    (overshoot, settle)
}

#[test]
fn one_metre_steps_overshoot_under_10_percent_and_settle_within_3_s() {
    let mut results = Vec::new();
    for (name, axis) in [("x", DVec3::X), ("y", DVec3::Y), ("z", DVec3::Z)] {
        let (overshoot, settle_s) = step_response(axis);
        println!(
            "step {name}: overshoot {:.1} %, 5 % settling {settle_s:.2} s",
            overshoot * 100.0
        );
        results.push((name, overshoot, settle_s));
    }
    for (name, overshoot, settle_s) in results {
        assert!(overshoot < 0.10, "{name}: overshoot {overshoot}");
        assert!(settle_s < 3.0, "{name}: settling time {settle_s} s");
    }
}

#[test]
fn payload_pickup_in_hover_dips_under_30_cm_and_recovers_within_3_s() {
    let t_pick_s = 5.0;
    let r = fly_reference(&VehicleParams::default(), &hover(AT, 15.0), &quiet(), |t| {
        if t >= t_pick_s {
            PayloadEvent::Held
        } else {
            PayloadEvent::None
        }
    });
    let after: Vec<_> = r.telemetry.iter().filter(|row| row.t_s >= t_pick_s).collect();
    let dip = after.iter().map(|row| AT.z - row.pos_m.z).fold(0.0, f64::max);
    let recovered_at = after
        .iter()
        .rev()
        .find(|row| (row.pos_m.z - AT.z).abs() > 0.05)
        .map_or(t_pick_s, |row| row.t_s);
    println!(
        "pick-up dip {dip:.3} m, back within 5 cm after {:.2} s",
        recovered_at - t_pick_s
    );
    assert!(dip > 0.01, "a 1 kg step must show some dip: {dip}");
    assert!(dip < 0.3, "dip {dip} m");
    assert!(
        recovered_at - t_pick_s < 3.0,
        "recovery took {} s",
        recovered_at - t_pick_s
    );
}

#[test]
fn hover_energy_matches_the_analytic_hover_power() {
    let p = VehicleParams::default();
    let r = fly_reference(&p, &hover(AT, 10.0), &quiet(), |_| PayloadEvent::None);
    let w_hover = p.hover_speed_rad_s(3.0);
    let analytic_j = 4.0 * p.power_coeff_w_s3() * w_hover.powi(3) * 10.0;
    let rel = (r.energy_j - analytic_j).abs() / analytic_j;
    assert!(rel < 0.01, "simulated {} J vs analytic {analytic_j} J", r.energy_j);
    // And it is a plausible hover power for a 3 kg multirotor (~100-250 W/kg).
    let w_per_kg = analytic_j / 10.0 / 3.0;
    assert!((100.0..250.0).contains(&w_per_kg), "{w_per_kg} W/kg");
    let _ = GRAVITY_M_S2;
}

#[test]
fn kalman_estimate_beats_the_raw_position_fix() {
    let p = VehicleParams::default();
    let quad = Quadcopter::new(p.clone());
    let noise = SensorNoise::DEFAULT;
    let mut sensors = Sensors::new(noise, SensorRng::seed_from_u64(7));
    let mut raw = Sensors::new(noise, SensorRng::seed_from_u64(8));
    let mut state = VehicleState::at_rest(AT, p.hover_speed_rad_s(3.0));
    let mut fc = FlightController::new(p.clone(), ControllerGains::default(), &sensors, &state);
    let (mut est2, mut raw2, mut n) = (0.0, 0.0, 0.0);
    for k in 0..20_000u32 {
        // A slow circle so the filter has motion to follow.
        let t = f64::from(k) * 1e-3;
        let sp = Setpoint {
            pos_world_m: AT + DVec3::new((0.3 * t).cos() - 1.0, (0.3 * t).sin(), 0.0),
            vel_world_m_s: 0.3 * DVec3::new(-(0.3 * t).sin(), (0.3 * t).cos(), 0.0),
            ..Setpoint::default()
        };
        let out = fc.step(&mut sensors, &quad, &state, &sp, 1e-3);
        state = quad.step_rk4(&state, &out.motor_rad_s, 1e-3);
        if k % 20 == 0 && k > 2000 {
            est2 += fc.estimated_pos_world_m().distance_squared(state.pos_world_m);
            raw2 += raw.position(&state).distance_squared(state.pos_world_m);
            n += 1.0;
        }
    }
    let (est_rms, raw_rms) = ((est2 / n).sqrt(), (raw2 / n).sqrt());
    println!("position error RMS: Kalman {est_rms:.4} m, raw fix {raw_rms:.4} m");
    assert!(est_rms < 0.6 * raw_rms, "Kalman {est_rms} vs raw {raw_rms}");
}

#[test]
fn paper_map1_hybrid_waypoints_are_tracked_closely() {
    let p = VehicleParams::default();
    let map = Map::builtin(1, p.uav_radius_m()).unwrap();
    let wps = map.paper_result("hho-gwo").unwrap().waypoints_m.clone();
    let r = fly_mission(&p, &map, &wps, &FlightConfig::default()).unwrap();
    println!("{r:?}");
    assert!(r.mean_error_m < 0.15, "mean error {}", r.mean_error_m);
    assert!(r.max_error_m < 0.5, "max error {}", r.max_error_m);
    assert!(r.rmse_m >= r.mean_error_m && r.rmse_m <= r.max_error_m);
    assert!(r.hold_time_s < r.release_time_s);
    assert!(r.telemetry.iter().any(|row| row.mass_kg == 3.0));
    assert!(r.telemetry.iter().any(|row| row.mass_kg == 4.0));
    // 35.7 m planned (our spline through the paper's waypoints is a little
    // longer than their polyline) + 15 m climb.
    assert!((r.total_path_m - 50.7).abs() < 2.0, "total path {}", r.total_path_m);
    // The paper's own waypoints cut into obstacles once the UAV radius counts.
    assert!(r.collided && r.min_clearance_m < 0.0);
    assert!(r.energy_efficiency_pct > 0.0 && r.energy_efficiency_pct < 100.0);
}

#[test]
fn same_seed_same_flight() {
    let p = VehicleParams::default();
    let map = Map::builtin(2, p.uav_radius_m()).unwrap();
    let wps = map.paper_result("hho-gwo").unwrap().waypoints_m.clone();
    let a = fly_mission(&p, &map, &wps, &FlightConfig::default()).unwrap();
    let b = fly_mission(&p, &map, &wps, &FlightConfig::default()).unwrap();
    assert_eq!(a.telemetry, b.telemetry);
    let c = fly_mission(
        &p,
        &map,
        &wps,
        &FlightConfig {
            seed: 2,
            ..FlightConfig::default()
        },
    )
    .unwrap();
    assert_ne!(a.telemetry, c.telemetry);
}
