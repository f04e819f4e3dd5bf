//! Tests of the replan objective: its speed profile against the one first
//! written, to the bit.

use super::*;
use rand::{Rng, SeedableRng};

/// The speed profile as first written (every distance and root taken):
/// the oracle the faster [`Remainder::moving_violation`] must equal to the bit.
fn violation_as_written(r: &Remainder, points: &[[DVec3; LEG_POINTS]]) -> f64 {
    let inflate = r.problem.uav_radius_m() + r.moving_margin_m;
    let p = &r.params;
    let (mut t, mut weighted) = (r.t0_s, 0.0);
    for (k, (leg, pts)) in r.legs.iter().zip(points).enumerate() {
        t += leg.pause_before_s;
        let mut samples = Vec::new();
        spline_into(pts, OBJECTIVE_SAMPLES_PER_SEGMENT, &mut |s| {
            samples.push((s.pos_m, s.curvature_per_m.length()));
        });
        let n = samples.len();
        let mut v: Vec<f64> = samples
            .iter()
            .map(|&(_, kappa)| {
                if kappa > 1e-9 {
                    p.cruise_speed_m_s.min((p.max_lateral_accel_m_s2 / kappa).sqrt())
                } else {
                    p.cruise_speed_m_s
                }
            })
            .collect();
        v[0] = if k == 0 { r.join_speed_m_s } else { 0.0 };
        v[n - 1] = 0.0;
        for i in 1..n {
            let ds = samples[i].0.distance(samples[i - 1].0);
            v[i] = v[i].min((v[i - 1] * v[i - 1] + 2.0 * p.max_accel_m_s2 * ds).sqrt());
        }
        for i in (1..n - 1).rev() {
            let ds = samples[i].0.distance(samples[i + 1].0);
            v[i] = v[i].min((v[i + 1] * v[i + 1] + 2.0 * p.max_accel_m_s2 * ds).sqrt());
        }
        for i in 0..n - 1 {
            let (a, b) = (samples[i].0, samples[i + 1].0);
            let ds = a.distance(b);
            let vsum = v[i] + v[i + 1];
            let dt = if vsum > 0.0 { 2.0 * ds / vsum } else { 0.0 };
            for o in &r.moving {
                if let Some((c, radius_m)) = o.sphere_at(t + 0.5 * dt) {
                    let obstacle = Obstacle { center_m: c, radius_m };
                    weighted += penetration_depth_m(a, b, &obstacle, inflate) * ds / radius_m;
                }
            }
            t += dt;
        }
    }
    weighted
}

#[test]
fn the_moving_violation_is_the_speed_profile_as_written_to_the_bit() {
    let vehicle = crate::model::VehicleParams::default();
    let map = Map::builtin(1, vehicle.uav_radius_m()).unwrap();
    let (hold, release) = (map.mission.hold_m, map.mission.release_m);
    let problem = crate::experiment::default_problem(map, &vehicle).unwrap();
    let predicted = |c0_m: DVec3, velocity_m_s: DVec3, turn_rad_s: DVec3| Predicted {
        radius_m: 1.0,
        c0_m,
        velocity_m_s,
        turn_rad_s,
        t0_s: 10.0,
        appear_s: 0.0,
        script: None,
        growth_m_s: 0.15,
        accel_m_s2: 0.05,
        tube_accel_m_s2: 0.1,
    };
    let join = DVec3::new(2.0, 2.0, 12.0);
    let rem = Remainder {
        problem: &problem,
        legs: vec![
            RemainderLeg {
                fixed: vec![join, join + DVec3::new(0.3, 0.2, -0.1)],
                stop: hold,
                loaded: false,
                pause_before_s: 0.0,
            },
            RemainderLeg {
                fixed: vec![hold],
                stop: release,
                loaded: true,
                pause_before_s: 3.0,
            },
        ],
        t0_s: 10.0,
        params: crate::sim::ReferenceParams::default(),
        join_speed_m_s: 0.8,
        moving: vec![
            predicted(DVec3::new(4.0, 3.0, 8.0), DVec3::new(-0.5, 0.2, 0.0), DVec3::ZERO),
            predicted(
                DVec3::new(6.0, 6.0, 4.0),
                DVec3::new(0.0, 0.7, 0.0),
                DVec3::new(0.0, 0.0, 0.4),
            ),
        ],
        moving_margin_m: 0.4,
    };
    let space = rem.space().unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut hit = 0;
    for _ in 0..3000 {
        let x: Vec<f64> = (0..rem.dim())
            .map(|d| rng.random_range(space.lower()[d]..=space.upper()[d]))
            .collect();
        let pts = rem.points(&x);
        let (fast, written) = (rem.moving_violation(&pts), violation_as_written(&rem, &pts));
        assert_eq!(fast.to_bits(), written.to_bits(), "{fast} against {written} at {x:?}");
        hit += usize::from(fast > 0.0);
    }
    assert!(
        hit > 100,
        "only {hit} of 3000 points meet an obstacle: the test would not see a difference"
    );
}
