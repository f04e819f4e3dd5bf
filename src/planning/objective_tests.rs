//! Unit tests of the planning objective (`objective.rs`).

use super::super::path::{OBJECTIVE_SAMPLES_PER_SEGMENT as PER_SEGMENT, spline_raw_into};
use super::*;
use crate::world::penetration_depth_m;
use rand::SeedableRng;

/// The violation of Eq. 24-25 summed over every segment and every
/// obstacle, with no bounding-ball culling.
fn unpruned_violation(problem: &PlanningProblem, x: &[f64]) -> f64 {
    let wps = problem.waypoints(x);
    let inflate = problem.inflate_m();
    let (mut length, mut weighted) = (0.0, 0.0);
    for points in [&wps[..=HOLD_INDEX], &wps[HOLD_INDEX..]] {
        let mut pos = Vec::new();
        spline_raw_into(points, PER_SEGMENT, &mut |s| pos.push(s.pos_m));
        for w in pos.windows(2) {
            let ds = w[0].distance(w[1]);
            length += ds;
            for o in &problem.map.obstacles {
                weighted += penetration_depth_m(w[0], w[1], o, inflate) * ds / o.radius_m;
            }
            weighted += (-w[0].z.min(w[1].z)).max(0.0) * ds;
        }
    }
    weighted / length
}

#[test]
fn a_batch_sharing_legs_gives_the_values_of_single_evaluations_bit_for_bit() {
    let v = VehicleParams::default();
    let map = Map::builtin(2, v.uav_radius_m()).unwrap();
    let problem = PlanningProblem::new(map, &v, 1.0, ObjectiveWeights::default()).unwrap();
    let space = problem.space();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    // Candidates as the cooperative planner makes them (one leg moved,
    // the other shared), then independent ones, then repeats.
    let base = space.sample(&mut rng);
    let mut xs = Vec::new();
    for k in 0..12 {
        let mut x = base.clone();
        let moved = space.sample(&mut rng);
        let leg = if k < 6 { 0..9 } else { 9..18 };
        x[leg.clone()].copy_from_slice(&moved[leg]);
        xs.push(x);
    }
    xs.extend((0..4).map(|_| space.sample(&mut rng)));
    xs.push(base.clone());
    xs.push(base);
    let mut batch = vec![0.0; xs.len()];
    problem.evaluate_batch(&xs, &mut batch);
    for (x, f) in xs.iter().zip(&batch) {
        assert_eq!(f.to_bits(), problem.evaluate(x).to_bits());
    }
}

/// J on 2000 random decision vectors per built-in map, folded into one
/// hash of the values' bits. The hashes were recorded at commit 1a61937,
/// before the leg's sums moved to `leg_sums.rs`; any change to the order
/// or kind of J's floating-point operations changes them. Update them
/// only when J is meant to change, and say so.
#[test]
fn objective_values_are_those_recorded_to_the_bit() {
    let expected: [(u64, u64); 3] = [
        (0x40d7_b044_f631_4874, 0x2a48_282b_f74c_2edb),
        (0x40d4_210d_a47f_c542, 0x584d_0caa_2bb3_60d7),
        (0x40ca_cd63_e826_f14b, 0xd12e_5646_08b0_cbb8),
    ];
    let v = VehicleParams::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
    for (map_number, (first, hash)) in (1..=3).zip(expected) {
        let map = Map::builtin(map_number, v.uav_radius_m()).unwrap();
        let problem = PlanningProblem::new(map, &v, 1.0, ObjectiveWeights::default()).unwrap();
        let space = problem.space();
        let values: Vec<f64> = (0..2000).map(|_| problem.evaluate(&space.sample(&mut rng))).collect();
        let folded = values.iter().fold(0u64, |h, f| h.rotate_left(7) ^ f.to_bits());
        assert_eq!(
            values[0].to_bits(),
            first,
            "map {map_number}: first value {}",
            values[0]
        );
        assert_eq!(folded, hash, "map {map_number}: hash {folded:#018x}");
    }
}

#[test]
fn pruned_violation_equals_the_unpruned_sum_on_random_paths() {
    let v = VehicleParams::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let mut colliding = 0;
    for map_number in 1..=3 {
        let mut map = Map::builtin(map_number, v.uav_radius_m()).unwrap();
        // Let some paths dip below the ground, to exercise that term too.
        map.bounds.min_m.z = -3.0;
        let problem = PlanningProblem::new(map, &v, 1.0, ObjectiveWeights::default()).unwrap();
        let space = problem.space();
        for _ in 0..300 {
            let x = space.sample(&mut rng);
            let pruned = problem.terms(&x).violation;
            let full = unpruned_violation(&problem, &x);
            assert!(
                (pruned - full).abs() <= 1e-12 * full.max(1e-300) + 1e-15,
                "map {map_number}: pruned {pruned} vs unpruned {full}"
            );
            colliding += usize::from(full > 0.0);
        }
    }
    assert!(
        colliding > 300,
        "the random paths must hit obstacles: {colliding} of 900"
    );
}
