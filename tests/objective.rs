//! The planning objective J (Eq. 22-29) against facts computed here, not by
//! the crate: momentum-theory power for a straight level path, J = 2 d at the
//! documented energy weight, and a violation that grows as an obstacle closes in.

use glam::DVec3;
use quadplan::model::VehicleParams;
use quadplan::model::params::GRAVITY_M_S2;
use quadplan::planning::{Map, ObjectiveWeights, Obstacle, PlanningProblem};
use std::f64::consts::PI;

/// A map whose nine waypoints lie 2 m apart on the line y = 0, z = 15.
fn line_map(obstacles: Vec<Obstacle>) -> (Map, Vec<f64>) {
    let mut m = Map::builtin(1, 0.377).unwrap();
    m.paper.clear();
    m.best_known = None;
    m.obstacles = obstacles;
    m.mission.start_m = DVec3::new(0.0, 0.0, 15.0);
    m.mission.hold_m = DVec3::new(8.0, 0.0, 15.0);
    m.mission.release_m = DVec3::new(16.0, 0.0, 15.0);
    m.bounds.min_m = DVec3::new(-2.0, -8.0, 0.0);
    m.bounds.max_m = DVec3::new(18.0, 8.0, 20.0);
    let x: Vec<f64> = [2.0, 4.0, 6.0, 10.0, 12.0, 14.0]
        .iter()
        .flat_map(|&x| [x, 0.0, 15.0])
        .collect();
    (m, x)
}

/// Electrical power of four rotors sharing `thrust_n` (momentum theory with a
/// figure of merit and a motor efficiency; the airframe file's own formula).
fn momentum_power_w(v: &VehicleParams, thrust_n: f64) -> f64 {
    let disc_m2 = PI * v.rotor.propeller_radius_m.powi(2);
    let per_rotor_n = thrust_n / 4.0;
    4.0 * per_rotor_n.powf(1.5)
        / ((2.0 * v.energy.air_density_kg_m3 * disc_m2).sqrt() * v.energy.figure_of_merit * v.energy.motor_efficiency)
}

#[test]
fn j_of_a_straight_level_path_is_length_plus_weighted_hover_and_drag_energy() {
    let v = VehicleParams::default();
    let cruise_m_s = 1.0;
    let (map, x) = line_map(vec![]);
    let problem = PlanningProblem::new(map, &v, cruise_m_s, ObjectiveWeights::default()).unwrap();
    let t = problem.terms(&x);
    assert!((t.length_m - 16.0).abs() < 1e-9, "{}", t.length_m);
    assert_eq!(t.violation, 0.0);
    let empty_kg = v.mass_properties(false).mass_kg;
    let loaded_kg = v.mass_properties(true).mass_kg;
    let drag_n = v.drag.linear_n_s_per_m[0] * cruise_m_s;
    let thrust = |m: f64| ((m * GRAVITY_M_S2).powi(2) + drag_n * drag_n).sqrt();
    // 8 m empty to the hold, 8 m loaded to the release, at the cruise speed.
    let energy_j =
        (momentum_power_w(&v, thrust(empty_kg)) * 8.0 + momentum_power_w(&v, thrust(loaded_kg)) * 8.0) / cruise_m_s;
    assert!(
        (t.energy_j - energy_j).abs() < 1e-9 * energy_j,
        "{} vs {energy_j}",
        t.energy_j
    );
    let weight = cruise_m_s / momentum_power_w(&v, empty_kg * GRAVITY_M_S2);
    let expected = 16.0 + weight * energy_j;
    assert!((t.cost - expected).abs() < 1e-9 * expected, "{} vs {expected}", t.cost);
}

#[test]
fn j_is_twice_the_length_for_level_empty_flight_without_drag() {
    let mut v = VehicleParams::default().with_payload_kg(0.0).unwrap();
    v.drag.linear_n_s_per_m = [0.0; 3];
    let (map, x) = line_map(vec![]);
    let problem = PlanningProblem::new(map, &v, 1.0, ObjectiveWeights::default()).unwrap();
    let t = problem.terms(&x);
    assert!((t.cost - 2.0 * 16.0).abs() < 1e-9, "{}", t.cost);
}

#[test]
fn violation_grows_as_an_obstacle_closes_in_on_the_path() {
    let v = VehicleParams::default();
    let reach_m = 1.0 + v.uav_radius_m() + ObjectiveWeights::default().safety_margin_m;
    let (free_map, x_free) = line_map(vec![]);
    let j_clear = PlanningProblem::new(free_map, &v, 1.0, ObjectiveWeights::default())
        .unwrap()
        .terms(&x_free)
        .cost;
    let mut last = -1.0;
    for k in 0..=50 {
        let offset_m = 3.0 - 3.0 * k as f64 / 50.0;
        let ball = Obstacle {
            center_m: DVec3::new(4.0, offset_m, 15.0),
            radius_m: 1.0,
        };
        let (map, x) = line_map(vec![ball]);
        let problem = PlanningProblem::new(map, &v, 1.0, ObjectiveWeights::default()).unwrap();
        let t = problem.terms(&x);
        if offset_m >= reach_m {
            assert_eq!(t.violation, 0.0, "clear at {offset_m} m");
        } else {
            assert!(t.violation > 0.0, "inside at {offset_m} m");
        }
        assert!(
            t.violation >= last,
            "monotone: {} after {last} at {offset_m} m",
            t.violation
        );
        // J carries the penalty: (d + w_E E)(1 + zeta V), zeta = 1000, on the same path.
        let expected = j_clear * (1.0 + 1000.0 * t.violation);
        assert!((t.cost - expected).abs() < 1e-9 * expected, "{} vs {expected}", t.cost);
        last = t.violation;
    }
    assert!(last > 0.0);
}
