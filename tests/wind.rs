//! Wind against independent facts: the tilt that balances drag in a steady
//! wind, the Dryden spectrum's variance and integral scale (MIL-F-8785C
//! formulas), the 1 - cosine gust's peak, tracking under the `moderate` preset
//! and the robustness study's thread independence.

use glam::DVec3;
use quadplan::control::{SensorNoise, Setpoint};
use quadplan::model::wind::{DrydenScales, Gust, Turbulence};
use quadplan::model::{GRAVITY_M_S2, VehicleParams, WindConfig, WindField};
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::{Map, ObjectiveWeights, PlanningProblem, plan};
use quadplan::sim::{FlightConfig, PayloadEvent, Reference, fly_many, fly_mission, fly_reference};

struct Hover(DVec3, f64);

impl Reference for Hover {
    fn sample(&self, _t_s: f64, _cursor: &mut usize) -> Setpoint {
        Setpoint {
            pos_world_m: self.0,
            ..Setpoint::default()
        }
    }
    fn duration_s(&self) -> f64 {
        self.1
    }
}

#[test]
fn in_a_steady_wind_the_vehicle_holds_position_tilted_by_atan_drag_over_weight() {
    let v = VehicleParams::default();
    let at = DVec3::new(0.0, 0.0, 10.0);
    let wind_m_s = 8.0;
    let cfg = FlightConfig {
        noise: SensorNoise::NONE,
        record_every: 10,
        wind: WindConfig {
            steady_m_s: [wind_m_s, 0.0, 0.0],
            ..WindConfig::default()
        },
        ..FlightConfig::default()
    };
    let r = fly_reference(&v, &Hover(at, 30.0), &cfg, |_| PayloadEvent::None);
    let last = r.telemetry.last().unwrap();
    // Drag on the still vehicle is K_dx w; the thrust's horizontal part balances it.
    let drag_n = v.drag.linear_n_s_per_m[0] * wind_m_s;
    let weight_n = v.mass_properties(false).mass_kg * GRAVITY_M_S2;
    let expected_rad = (drag_n / weight_n).atan();
    let z_body = last.world_from_body * DVec3::Z;
    let tilt_rad = z_body.angle_between(DVec3::Z);
    assert!(
        (tilt_rad - expected_rad).abs() <= 0.05 * expected_rad,
        "tilt {:.3} deg, expected {:.3} deg",
        tilt_rad.to_degrees(),
        expected_rad.to_degrees()
    );
    assert!(z_body.x < 0.0, "the thrust leans upwind, against the push: {z_body}");
    // The position error returns below 5 cm (and stays there for the last 10 s).
    let settled = r.telemetry.iter().filter(|row| row.t_s >= 20.0);
    let worst = settled.map(|row| row.pos_m.distance(at)).fold(0.0, f64::max);
    assert!(worst < 0.05, "position error {worst} m");
    assert!((r.wind_mean_m_s - wind_m_s).abs() < 1e-9);
}

/// Sample variance and the integral of the sample autocorrelation up to `max_lag` steps.
fn variance_and_integral_scale(x: &[f64], dt_s: f64, max_lag: usize) -> (f64, f64) {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let c: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let var = c.iter().map(|v| v * v).sum::<f64>() / n as f64;
    let mut integral = 0.0;
    for lag in 0..=max_lag {
        let r = c[..n - lag].iter().zip(&c[lag..]).map(|(a, b)| a * b).sum::<f64>() / (n - lag) as f64 / var;
        // Trapezoid rule.
        integral += if lag == 0 || lag == max_lag { 0.5 * r } else { r } * dt_s;
    }
    (var, integral)
}

#[test]
fn dryden_turbulence_has_the_standard_variance_and_integral_scale() {
    // W20 = 20 m/s at 30.48 m (100 ft): L_u = 154 m, L_w = 30.5 m,
    // sigma_u = 3.43 m/s, sigma_w = 2 m/s; time scales L / V with V = W20 (7.7 s and 1.5 s).
    let (w20, h) = (20.0, 30.48);
    let scales = DrydenScales::at(h, w20);
    let wind = WindConfig {
        steady_m_s: [0.0, 0.0, 0.0],
        turbulence: Some(Turbulence { wind_at_6m_m_s: w20 }),
        gusts: Vec::new(),
    };
    let dt_s = 0.05;
    let steps = (20_000.0 / dt_s) as usize;
    let mut field = WindField::new(&wind, 7);
    let samples: Vec<DVec3> = (0..steps)
        .map(|k| field.sample_and_step(k as f64 * dt_s, h, dt_s))
        .collect();
    let t_u = scales.horizontal_length_m / w20;
    let t_w = scales.vertical_length_m / w20;
    // Integrate the autocorrelation to 5 time scales; compare with the same
    // truncated integral of the spec's autocorrelation:
    // u: exp(-t/T) -> T (1 - e^-5); v, w: (1 - t/2T) exp(-t/T) -> T/2 - T e^-5 (1/2 - 5/2) ... written out below.
    let exp5 = (-5.0f64).exp();
    let longitudinal = |t: f64| t * (1.0 - exp5);
    // int_0^{5T} (1 - s/(2T)) e^{-s/T} ds = T (1 - e^-5) - (T/2) (1 - 6 e^-5)
    let lateral = |t: f64| t * (1.0 - exp5) - 0.5 * t * (1.0 - 6.0 * exp5);
    // (axis, component index, sigma, time scale, truncated integral scale)
    let axes = [
        ("u", 0, scales.horizontal_sigma_m_s, t_u, longitudinal(t_u)),
        ("v", 1, scales.horizontal_sigma_m_s, t_u, lateral(t_u)),
        ("w", 2, scales.vertical_sigma_m_s, t_w, lateral(t_w)),
    ];
    for (name, axis, sigma, t, scale_s) in axes {
        let x: Vec<f64> = samples.iter().map(|s| s[axis]).collect();
        let (var, integral_s) = variance_and_integral_scale(&x, dt_s, (5.0 * t / dt_s) as usize);
        let std = var.sqrt();
        eprintln!("{name}: std {std:.3} (spec {sigma:.3}), integral scale {integral_s:.3} s (spec {scale_s:.3})");
        assert!(
            (std - sigma).abs() <= 0.1 * sigma,
            "{name}: std {std:.3} m/s, spec {sigma:.3}"
        );
        assert!(
            (integral_s - scale_s).abs() <= 0.1 * scale_s,
            "{name}: integral scale {integral_s:.2} s, spec {scale_s:.2} s"
        );
    }
}

#[test]
fn a_one_minus_cosine_gust_peaks_at_its_amplitude_halfway() {
    let gust = Gust {
        peak_m_s: [0.0, 6.0, 0.0],
        start_s: 10.0,
        duration_s: 4.0,
    };
    let wind = WindConfig {
        steady_m_s: [1.0, 0.0, 0.0],
        turbulence: None,
        gusts: vec![gust],
    };
    let mut field = WindField::new(&wind, 1);
    let dt = 0.001;
    let (mut peak, mut peak_t) = (0.0, 0.0);
    for k in 0..20_000 {
        let t = k as f64 * dt;
        let w = field.sample_and_step(t, 10.0, dt);
        assert_eq!(w.x, 1.0, "the steady part stays");
        if w.y > peak {
            (peak, peak_t) = (w.y, t);
        }
        if !(10.0..=14.0).contains(&t) {
            assert_eq!(w.y, 0.0, "no gust outside its window at {t}");
        }
    }
    assert!((peak - 6.0).abs() < 1e-6, "peak {peak}");
    assert!((peak_t - 12.0).abs() < 1.5 * dt, "peak at {peak_t} s");
}

#[test]
fn recommended_plans_fly_under_moderate_wind_with_small_mean_error() {
    let v = VehicleParams::default();
    for n in 1..=3 {
        let map = Map::builtin(n, v.uav_radius_m()).unwrap();
        // The recommended planner's plan (cma-es, seed 1, the default budget).
        let problem = PlanningProblem::new(map.clone(), &v, 1.0, ObjectiveWeights::default()).unwrap();
        let out = plan(&problem, OptimizerConfig::new(Algorithm::RECOMMENDED).seed(1), None).unwrap();
        let cfg = FlightConfig {
            wind: WindConfig::preset("moderate").unwrap(),
            ..FlightConfig::default()
        };
        let r = fly_mission(&v.with_payload_kg(1.0).unwrap(), &map, &out.summary.waypoints_m, &cfg).unwrap();
        assert!(r.diverged.is_none(), "map {n}");
        assert!(
            r.wind_mean_m_s > 10.0,
            "map {n}: the wind blew ({:.1} m/s)",
            r.wind_mean_m_s
        );
        assert!(
            r.mean_error_m < 0.3,
            "map {n}: mean tracking error {:.3} m",
            r.mean_error_m
        );
    }
}

#[test]
fn robustness_figures_are_identical_on_one_and_two_threads() {
    let v = VehicleParams::default().with_payload_kg(1.0).unwrap();
    let map = Map::builtin(3, v.uav_radius_m()).unwrap();
    let waypoints = map.best_known.as_ref().unwrap().waypoints_m.clone();
    let base = FlightConfig {
        wind: WindConfig::preset("light").unwrap(),
        ..FlightConfig::default()
    };
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| fly_many(&v, &map, &waypoints, &base, 6, 40, &|| {}).unwrap())
    };
    let one = run(1);
    assert_eq!(one, run(2));
    // Different seeds really give different flights.
    assert!(one.windows(2).all(|w| w[0].min_clearance_m != w[1].min_clearance_m));
    let err = fly_many(&v, &map, &waypoints, &base, 0, 1, &|| {}).unwrap_err();
    assert!(err.to_string().contains("flights"), "{err}");
}

#[test]
fn a_maps_wind_table_is_read_validated_and_written_back() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/maps/map1.toml")).unwrap();
    let windy = format!(
        "{text}\n[wind]\nsteady_m_s = [3.0, 0.0, 0.0]\nturbulence = {{ wind_at_6m_m_s = 7.7 }}\n\
         gusts = [{{ peak_m_s = [0.0, 4.0, 0.0], start_s = 20.0, duration_s = 3.0 }}]\n"
    );
    let map = Map::from_toml(&windy, 0.377).unwrap();
    let w = map.wind.clone().expect("a wind table");
    assert_eq!(w.steady_m_s, [3.0, 0.0, 0.0]);
    assert_eq!(w.gusts.len(), 1);
    assert_eq!(
        Map::from_toml(&map.to_toml().unwrap(), 0.377).unwrap(),
        map,
        "round trip"
    );
    let bad = windy.replace("duration_s = 3.0", "duration_s = -1.0");
    let err = Map::from_toml(&bad, 0.377).unwrap_err().to_string();
    assert!(err.contains("wind.gusts[0].duration_s"), "{err}");
}
