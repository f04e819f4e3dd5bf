//! Unit tests of the moving obstacles and their clearance (`moving.rs`).

use super::*;

fn sphere(motion: Option<Motion>) -> MovingObstacle {
    MovingObstacle {
        center_m: DVec3::new(0.0, -5.0, 1.0),
        radius_m: 1.0,
        motion,
        appear_s: None,
        vanish_s: None,
    }
}

/// Dense sampling (1e-5 s) of the same trajectory, for comparison.
fn sampled(t_s: &[f64], p: &[DVec3], o: &MovingObstacle, r: f64) -> f64 {
    let mut best = f64::INFINITY;
    for k in 0..t_s.len() - 1 {
        let n = ((t_s[k + 1] - t_s[k]) / 1e-5).ceil() as usize;
        for i in 0..=n {
            let f = i as f64 / n as f64;
            let t = t_s[k] + f * (t_s[k + 1] - t_s[k]);
            if o.present(t) {
                best = best.min(p[k].lerp(p[k + 1], f).distance(o.center_at(t)) - o.radius_m - r);
            }
        }
    }
    best
}

#[test]
fn exact_clearance_matches_dense_sampling() {
    let t: Vec<f64> = (0..=20).map(|k| k as f64 * 0.25).collect();
    let p: Vec<DVec3> = t
        .iter()
        .map(|t| DVec3::new(-3.0 + 1.2 * t, 0.2 * t, 1.0 + 0.1 * t))
        .collect();
    let motions = [
        None,
        Some(Motion::Velocity {
            velocity_m_s: DVec3::new(0.0, 1.1, 0.0),
        }),
        Some(Motion::Keyframes {
            keyframes: vec![
                Keyframe {
                    t_s: 0.3,
                    center_m: DVec3::new(0.0, -5.0, 1.0),
                },
                Keyframe {
                    t_s: 2.6,
                    center_m: DVec3::new(0.5, 0.5, 1.2),
                },
                Keyframe {
                    t_s: 4.1,
                    center_m: DVec3::new(3.0, 0.4, 1.4),
                },
            ],
        }),
        Some(Motion::Circle {
            center_m: DVec3::new(0.0, 0.0, 1.2),
            radius_m: 2.5,
            period_s: 3.0,
            phase_rad: 1.0,
        }),
    ];
    for (k, motion) in motions.into_iter().enumerate() {
        for appear in [None, Some(1.3)] {
            let o = MovingObstacle {
                appear_s: appear,
                vanish_s: None,
                ..sphere(motion.clone())
            };
            let exact = min_clearance_moving_m(&t, &p, std::slice::from_ref(&o), 0.3);
            let dense = sampled(&t, &p, &o, 0.3);
            // Exact is at most the sampled minimum, and within what sampling at 1e-5 s can miss.
            assert!(exact <= dense + 1e-12, "{k} {appear:?}: exact {exact} dense {dense}");
            assert!(dense - exact < 1e-4, "{k} {appear:?}: exact {exact} dense {dense}");
        }
    }
}

#[test]
fn positions_follow_the_motions() {
    let v = sphere(Some(Motion::Velocity {
        velocity_m_s: DVec3::new(1.0, 0.0, 0.0),
    }));
    assert_eq!(v.center_at(2.0), DVec3::new(2.0, -5.0, 1.0));
    let k = sphere(Some(Motion::Keyframes {
        keyframes: vec![
            Keyframe {
                t_s: 1.0,
                center_m: DVec3::ZERO,
            },
            Keyframe {
                t_s: 3.0,
                center_m: DVec3::new(2.0, 0.0, 0.0),
            },
        ],
    }));
    assert_eq!(k.center_at(0.0), DVec3::ZERO, "held before the first");
    assert_eq!(k.center_at(2.0), DVec3::new(1.0, 0.0, 0.0));
    assert_eq!(k.center_at(9.0), DVec3::new(2.0, 0.0, 0.0), "held after the last");
    let c = sphere(Some(Motion::Circle {
        center_m: DVec3::ZERO,
        radius_m: 2.0,
        period_s: 4.0,
        phase_rad: 0.0,
    }));
    assert!((c.center_at(1.0) - DVec3::new(0.0, 2.0, 0.0)).length() < 1e-12);
    let pop = MovingObstacle {
        appear_s: Some(5.0),
        vanish_s: None,
        ..sphere(None)
    };
    assert!(!pop.present(4.9) && pop.present(5.0));
}

#[test]
fn bad_motions_are_refused_by_name() {
    let bad = [
        (
            Some(Motion::Velocity {
                velocity_m_s: DVec3::new(f64::NAN, 0.0, 0.0),
            }),
            None,
            "m.motion.velocity_m_s",
        ),
        (
            Some(Motion::Velocity {
                velocity_m_s: DVec3::new(80.0, 0.0, 0.0),
            }),
            None,
            "m.motion.velocity_m_s",
        ),
        (
            Some(Motion::Keyframes { keyframes: vec![] }),
            None,
            "m.motion.keyframes",
        ),
        (
            Some(Motion::Keyframes {
                keyframes: vec![
                    Keyframe {
                        t_s: 2.0,
                        center_m: DVec3::ZERO,
                    },
                    Keyframe {
                        t_s: 1.0,
                        center_m: DVec3::ZERO,
                    },
                ],
            }),
            None,
            "m.motion.keyframes[1].t_s",
        ),
        (
            Some(Motion::Circle {
                center_m: DVec3::ZERO,
                radius_m: 1.0,
                period_s: 0.0,
                phase_rad: 0.0,
            }),
            None,
            "m.motion.period_s",
        ),
        (None, Some(-1.0), "m.appear_s"),
    ];
    for (motion, appear_s, field) in bad {
        let o = MovingObstacle {
            appear_s,
            ..sphere(motion)
        };
        match o.validate("m") {
            Err(Error::Invalid { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
    let vanishes_first = MovingObstacle {
        appear_s: Some(4.0),
        vanish_s: Some(3.0),
        ..sphere(None)
    };
    assert!(matches!(
        vanishes_first.validate("m"),
        Err(Error::Invalid { field, .. }) if field == "m.vanish_s"
    ));
}

#[test]
fn a_vanished_obstacle_is_not_counted_after_it_is_gone() {
    let o = MovingObstacle {
        center_m: DVec3::new(1.0, 0.0, 0.0),
        vanish_s: Some(1.0),
        ..sphere(None)
    };
    assert!(o.present(0.5) && !o.present(1.0));
    // Straight through the sphere after it vanished: never touched.
    let t = [1.0, 2.0];
    let p = [DVec3::ZERO, DVec3::new(2.0, 0.0, 0.0)];
    assert!(min_clearance_moving_m(&t, &p, std::slice::from_ref(&o), 0.0) > 0.0);
    // Across its vanishing: counted up to it only.
    let t = [0.0, 2.0];
    let c = min_clearance_moving_m(&t, &p, std::slice::from_ref(&o), 0.0);
    assert!((c - (0.0 - o.radius_m)).abs() < 1e-12, "{c}");
}
