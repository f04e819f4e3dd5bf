//! PX4's hover-thrust estimator in the flight loop: the altitude error around
//! pick-up with it on and off, and the flight unchanged when it is off.

use quadplan::control::HoverThrustSettings;
use quadplan::model::VehicleParams;
use quadplan::planning::Map;
use quadplan::sim::{FlightConfig, FlightReport, fly_mission};

/// The largest |z - z_ref| in the `window_s` after `t0_s` (m).
fn peak_altitude_error_m(r: &FlightReport, t0_s: f64, window_s: f64) -> f64 {
    r.telemetry
        .iter()
        .filter(|row| row.t_s >= t0_s && row.t_s <= t0_s + window_s)
        .map(|row| (row.pos_m.z - row.ref_m.z).abs())
        .fold(0.0, f64::max)
}

fn fly(payload_kg: f64, estimator: bool) -> FlightReport {
    let p = VehicleParams::default().with_payload_kg(payload_kg).unwrap();
    let map = Map::builtin(1, p.uav_radius_m()).unwrap();
    let wps = map.paper_result("hho-gwo").unwrap().waypoints_m.clone();
    let cfg = FlightConfig {
        hover_thrust: estimator.then(HoverThrustSettings::default),
        ..FlightConfig::default()
    };
    fly_mission(&p, &map, &wps, &cfg).unwrap()
}

/// The mean |z - z_ref| from `from_s` to `to_s` (m).
fn mean_altitude_error_m(r: &FlightReport, from_s: f64, to_s: f64) -> f64 {
    let e: Vec<f64> = r
        .telemetry
        .iter()
        .filter(|row| row.t_s >= from_s && row.t_s <= to_s)
        .map(|row| (row.pos_m.z - row.ref_m.z).abs())
        .collect();
    e.iter().sum::<f64>() / e.len() as f64
}

#[test]
fn the_estimate_finds_the_payload_and_the_altitude_error_after_pick_up_shrinks() {
    for payload_kg in [1.0, 2.0] {
        let off = fly(payload_kg, false);
        let on = fly(payload_kg, true);
        let t0 = on.hold_time_s;
        assert_eq!(t0, off.hold_time_s);
        let peak = (
            peak_altitude_error_m(&off, t0, 10.0),
            peak_altitude_error_m(&on, t0, 10.0),
        );
        let late = (
            mean_altitude_error_m(&off, t0 + 3.0, t0 + 10.0),
            mean_altitude_error_m(&on, t0 + 3.0, t0 + 10.0),
        );
        println!(
            "{payload_kg} kg: peak altitude error in the 10 s after pick-up {:.3} m off, {:.3} m on; \
             mean from 3 to 10 s {:.3} m off, {:.3} m on",
            peak.0, peak.1, late.0, late.1
        );
        assert!(on.diverged.is_none() && off.diverged.is_none());
        // 10 s after pick-up the estimate is valid and has covered at least
        // 2/3 of the way from the empty vehicle's hover thrust to the loaded
        // one's (m g / T_max, drag aside). At PX4's process noise it learns a
        // step in ~20 s, not at once: the integrator carries the payload first.
        let p = VehicleParams::default().with_payload_kg(payload_kg).unwrap();
        let g = quadplan::model::GRAVITY_M_S2;
        let truth = p.mass_properties(true).mass_kg * g / p.max_thrust_n();
        let nominal = p.mass_properties(false).mass_kg * g / p.max_thrust_n();
        let row = on.telemetry.iter().find(|row| row.t_s >= t0 + 10.0).unwrap();
        let h = row.hover_thrust.expect("the estimate is in the telemetry");
        println!(
            "   estimate {:.3} (σ {:.4}) at pick-up + 10 s; empty {nominal:.3}, loaded {truth:.3}",
            h.estimate, h.std
        );
        assert!(
            h.valid && (h.estimate - truth).abs() <= (nominal - truth).abs() / 3.0,
            "{h:?} vs {truth}"
        );
        assert!(off.telemetry.iter().all(|row| row.hover_thrust.is_none()));
        // With 2 kg the integrator alone leaves a standing error (it sits
        // near its limit); with the estimate's feed-forward it is halved.
        if payload_kg == 2.0 {
            assert!(late.1 <= 0.5 * late.0, "{payload_kg} kg: {late:?}");
        }
    }
}

#[test]
fn without_the_estimator_the_flight_is_the_one_it_always_was() {
    // `hover_thrust: None` is the default: the same telemetry as a config
    // that never heard of it (FlightConfig::default()).
    let a = fly(1.0, false);
    let p = VehicleParams::default();
    let map = Map::builtin(1, p.uav_radius_m()).unwrap();
    let wps = map.paper_result("hho-gwo").unwrap().waypoints_m.clone();
    let b = fly_mission(&p, &map, &wps, &FlightConfig::default()).unwrap();
    assert_eq!(a.telemetry, b.telemetry);
    // With it on, the flight differs (the estimator does act).
    assert_ne!(fly(1.0, true).telemetry, a.telemetry);
}

#[test]
fn the_csv_and_the_ulog_carry_the_estimate_only_when_it_runs() {
    use quadplan::autopilot::{csv::telemetry_csv, ulog};
    let on = fly(1.0, true);
    let off = fly(1.0, false);
    let csv_on = telemetry_csv(&on).unwrap();
    let csv_off = telemetry_csv(&off).unwrap();
    let header = csv_on.lines().next().unwrap();
    assert!(
        header.ends_with(",hover_thrust,hover_thrust_std,hover_thrust_valid"),
        "{header}"
    );
    assert!(!csv_off.lines().next().unwrap().contains("hover_thrust"));
    // The last row's estimate is the telemetry's, to the digits written.
    let last = csv_on.lines().last().unwrap();
    let h = on.telemetry.last().unwrap().hover_thrust.unwrap();
    let cells: Vec<&str> = last.rsplitn(4, ',').collect();
    assert_eq!(cells[2].parse::<f64>().unwrap(), h.estimate);
    assert_eq!(cells[1].parse::<f64>().unwrap(), h.std);
    assert_eq!(cells[0], if h.valid { "true" } else { "false" });
    let p = VehicleParams::default();
    let ctx = ulog::LogContext {
        battery_energy_j: p.energy.battery_energy_j,
        max_motor_rad_s: p.rotor.max_speed_rad_s,
        payload_kg: 1.0,
        origin: None,
    };
    let has_topic = |r: &FlightReport| {
        let bytes = ulog::flight_log(r, &ctx);
        bytes.windows(22).any(|w| w == b"hover_thrust_estimate:")
    };
    assert!(has_topic(&on));
    assert!(!has_topic(&off));
}
