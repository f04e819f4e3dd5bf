//! The cases of PX4's `zero_order_hover_thrust_ekf_test.cpp`, with its step
//! (dt = 0.02 s), its simulation times and its pass criteria. The filter
//! starts at PX4's class defaults (hover thrust 0.5, 1σ 0.1, process noise
//! 1σ 0.0035 / s: `_process_var` 12.5e-6) with the clamp PX4 applies in
//! `setHoverThrust`, [0.1, 0.9]. The noise comes from a seeded generator of
//! this crate, not from `std::default_random_engine`, so the samples differ.

use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

use super::*;

const DT_S: f64 = 0.02;
/// The lowest learnt acceleration variance, as the test names it.
const ACCEL_NOISE_VAR_MIN: f64 = 1.0;

struct Bench {
    ekf: HoverThrustEkf,
    rng: crate::control::sensors::SensorRng,
}

impl Bench {
    fn new() -> Self {
        let settings = HoverThrustSettings {
            process_noise_per_s: 12.5e-6f64.sqrt(),
            ..HoverThrustSettings::default()
        };
        // PX4's test filter is clamped only by setHoverThrust's [0.1, 0.9].
        let mut ekf = HoverThrustEkf::new(0.5, &settings);
        ekf.hover_thrust_min = 0.1;
        ekf.hover_thrust_max = 0.9;
        Self {
            ekf,
            rng: crate::control::sensors::SensorRng::seed_from_u64(42),
        }
    }

    /// Runs the filter for `time_s` at `thrust` with the true hover thrust, as
    /// the test's `runEkf` does (its loop `for t = 0; t <= time; t += dt`).
    fn run(&mut self, hover_thrust_true: f64, thrust: f64, time_s: f64, accel_noise: f64, thr_noise: f64) {
        let steps = (time_s / DT_S).floor() as usize + 1;
        for _ in 0..steps {
            self.ekf.predict(DT_S);
            let n: f64 = StandardNormal.sample(&mut self.rng);
            let noisy_thrust = thrust + thr_noise * n;
            let accel = GRAVITY_M_S2 * thrust / hover_thrust_true - GRAVITY_M_S2;
            let m: f64 = StandardNormal.sample(&mut self.rng);
            self.ekf.fuse_acc_z(accel + accel_noise * m, noisy_thrust);
        }
    }

    fn check(&self, hover_thrust_true: f64, ht_tol: f64, noise_var: f64, noise_tol: f64) {
        let e = &self.ekf;
        assert!(
            (e.hover_thrust() - hover_thrust_true).abs() <= ht_tol,
            "hover thrust {} vs {hover_thrust_true}",
            e.hover_thrust()
        );
        assert!(e.hover_thrust_var().abs() <= 1e-3, "variance {}", e.hover_thrust_var());
        assert!(
            (e.accel_noise_var() - noise_var).abs() <= noise_tol,
            "accel noise var {} vs {noise_var}",
            e.accel_noise_var()
        );
    }
}

#[test]
fn static_case() {
    let mut b = Bench::new();
    b.run(0.5, 0.5, 2.0, 0.0, 0.0);
    b.check(0.5, 1e-4, ACCEL_NOISE_VAR_MIN, 1.0);
}

#[test]
fn static_convergence() {
    let mut b = Bench::new();
    b.run(0.72, 0.72, 2.0, 0.0, 0.0);
    b.check(0.72, 1e-2, ACCEL_NOISE_VAR_MIN, 1.0);
}

#[test]
fn static_convergence_with_noise() {
    let mut b = Bench::new();
    b.run(0.72, 0.72, 10.0, 3.0, 0.0);
    b.check(0.72, 5e-2, 9.0, 0.2 * 9.0);
}

#[test]
fn large_accel_noise_and_bias() {
    let mut b = Bench::new();
    b.run(0.72, 0.4, 15.0, 7.0, 0.0);
    b.check(0.72, 7e-2, 49.0, 0.2 * 49.0);
}

#[test]
fn thrust_and_accel_noise() {
    let mut b = Bench::new();
    b.run(0.6, 0.72, 15.0, 2.0, 0.01);
    b.check(0.6, 5e-2, 4.0, 0.4 * 4.0);
}

#[test]
fn hover_thrust_jump() {
    let mut b = Bench::new();
    b.run(0.8, 0.8, 10.0, 2.0, 0.01);
    // An extreme jump: the vehicle's velocity controller follows at once.
    b.run(0.3, 0.3, 10.0, 2.0, 0.01);
    b.check(0.3, 5e-2, 4.0, 2.0 * 4.0);
}

#[test]
fn a_jump_is_recovered_from_by_inflating_the_variance() {
    // After the jump every measurement fails the gate; predictions alone would
    // grow the variance by q² dt² (5e-9) a step, so it would take hours to
    // admit them. The recovery bumps it by 1000 q² dt² a step once the
    // low-passed test ratio passes 0.2.
    let mut b = Bench::new();
    b.run(0.8, 0.8, 10.0, 2.0, 0.01);
    let settled = b.ekf.hover_thrust_var();
    assert!((b.ekf.hover_thrust() - 0.8).abs() < 0.05);
    let mut peak_var = settled;
    let mut rejected = 0;
    for _ in 0..500 {
        b.run(0.3, 0.3, 0.0, 2.0, 0.01);
        peak_var = peak_var.max(b.ekf.hover_thrust_var());
        rejected += usize::from(b.ekf.innovation_test_ratio() >= 1.0);
    }
    assert!(rejected > 10, "{rejected} measurements rejected after the jump");
    let by_prediction_alone = 500.0 * 12.5e-6 * DT_S * DT_S;
    assert!(
        peak_var - settled > 20.0 * by_prediction_alone,
        "variance {settled} -> peak {peak_var}"
    );
    assert!((b.ekf.hover_thrust() - 0.3).abs() < 0.05);
}

#[test]
fn the_estimate_stays_in_its_range() {
    let settings = HoverThrustSettings::default();
    let mut ekf = HoverThrustEkf::new(0.4, &settings);
    for _ in 0..2000 {
        ekf.predict(DT_S);
        // A hover thrust of 0.9 in truth: the range caps the estimate at 0.6.
        ekf.fuse_acc_z(GRAVITY_M_S2 * 0.5 / 0.9 - GRAVITY_M_S2, 0.5);
    }
    assert!((ekf.hover_thrust() - 0.6).abs() < 1e-12, "{}", ekf.hover_thrust());
}

#[test]
fn valid_after_two_seconds_of_small_variance() {
    let mut est = HoverThrustEstimator::new(0.5, HoverThrustSettings::default());
    let mut became_valid_at = None;
    for k in 1..=500 {
        est.update(DT_S, 0.0, 0.5, 0.0, 0.0);
        if est.is_valid() && became_valid_at.is_none() {
            became_valid_at = Some(k);
        }
    }
    let k = became_valid_at.expect("valid within 10 s of noiseless hover");
    // The variance drops under 0.001 within a few steps; validity needs 2 s more.
    assert!((100..=130).contains(&k), "valid at step {k}");
    // A NaN measurement is ignored, not fused.
    let before = est.ekf().clone();
    est.update(DT_S, f64::NAN, 0.5, 0.0, 0.0);
    assert_eq!(est.ekf(), &before);
}

#[test]
fn speed_scales_the_measurement_noise() {
    let settings = HoverThrustSettings::default();
    let mut slow = HoverThrustEstimator::new(0.5, settings);
    let mut fast = HoverThrustEstimator::new(0.5, settings);
    slow.update(DT_S, 0.5, 0.5, 0.0, 1.0);
    fast.update(DT_S, 0.5, 0.5, 0.0, 4.0);
    // 4 m/s climbing is 2 m/s over HTE_VZ_THR: the noise's σ is 3x, R 9x
    // (5 -> 45 (m/s²)²); 1 m/s is under it. H P H is the same in both.
    let r_slow = slow.ekf().innovation_var();
    let r_fast = fast.ekf().innovation_var();
    assert!((r_fast - r_slow - 8.0 * 5.0).abs() < 1e-9, "{r_slow} vs {r_fast}");
}
