//! Translation invariance, measured on benchmark functions whose optimum and
//! box are moved away from the origin together (a pure translation of the
//! problem, the CEC convention of shifted functions).
//!
//! A translation-invariant optimiser (PSO, CMA-ES) finds the same values on
//! the moved problem as on the centred one, seed for seed up to round-off.
//! The original GWO and HHO update rules are not invariant: they pull towards
//! the origin of the coordinates, where the centred optimum happens to be.
//! The tests below describe that bias as it is; they do not hide it.

use quadplan::optim::{Algorithm, OptimizerConfig, SearchSpace, minimize};
use std::f64::consts::PI;

const DIM: usize = 10;

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}
fn rastrigin(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v - 10.0 * (2.0 * PI * v).cos() + 10.0).sum()
}
fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (w[0] - 1.0).powi(2))
        .sum()
}

type TestFn = fn(&[f64]) -> f64;

/// Median over three seeds of the best value, with the function and its box moved by `shift`.
fn median_best(f: TestFn, half: f64, shift: f64, algo: Algorithm) -> f64 {
    let mut v: Vec<f64> = (1..=3)
        .map(|seed| {
            let space = SearchSpace::uniform(DIM, shift - half, shift + half).unwrap();
            let moved = move |x: &[f64]| {
                let y: Vec<f64> = x.iter().map(|v| v - shift).collect();
                f(&y)
            };
            let config = OptimizerConfig::new(algo).agents(30).iterations(300).seed(seed);
            minimize(&moved, space, config).unwrap().best_fitness
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v[1]
}

const CASES: [(&str, TestFn, f64); 3] = [
    ("sphere", sphere, 100.0),
    ("rastrigin", rastrigin, 5.12),
    ("rosenbrock", rosenbrock, 30.0),
];

/// Values below this count as "at the optimum" (round-off of coordinates near 30).
const FLOOR: f64 = 1e-10;

#[test]
fn pso_and_cmaes_are_translation_invariant() {
    for algo in [Algorithm::Pso, Algorithm::Cmaes] {
        for (name, f, half) in CASES {
            let centred = median_best(f, half, 0.0, algo).max(FLOOR);
            let moved = median_best(f, half, 30.0, algo).max(FLOOR);
            let ratio = moved / centred;
            println!("{algo:<8} {name:<10} centred {centred:.3e} moved {moved:.3e} ratio {ratio:.2}");
            assert!((0.1..=10.0).contains(&ratio), "{algo} {name}: {centred:e} vs {moved:e}");
        }
    }
}

#[test]
fn gwo_and_hho_lose_many_orders_of_magnitude_when_the_optimum_leaves_the_origin() {
    // Measured (3 seeds, 10-D, 9 030 evaluations): on the sphere, GWO reaches
    // 2e-34 at the origin and 1e-2 once the same problem is moved by 30, HHO
    // 5e-60 and 3e-2, the hybrid 2e-50 and 5e-2. PSO and CMA-ES reach the same
    // values either way.
    for algo in [Algorithm::Gwo, Algorithm::Hho, Algorithm::HhoGwo] {
        let centred = median_best(sphere, 100.0, 0.0, algo);
        let moved = median_best(sphere, 100.0, 30.0, algo);
        println!("{algo:<8} sphere centred {centred:.3e} moved {moved:.3e}");
        assert!(centred < 1e-20, "{algo}: centred sphere {centred:e}");
        assert!(
            moved > 1e6 * centred.max(1e-300),
            "{algo}: moved {moved:e} vs centred {centred:e}"
        );
    }
}

#[test]
fn on_rastrigin_gwo_and_hho_find_the_origin_exactly_but_not_the_moved_optimum() {
    for algo in [Algorithm::Gwo, Algorithm::Hho] {
        let centred = median_best(rastrigin, 5.12, 0.0, algo);
        let moved = median_best(rastrigin, 5.12, 30.0, algo);
        println!("{algo:<8} rastrigin centred {centred:.3e} moved {moved:.3e}");
        // Measured: both reach 0 at the origin; moved, GWO stays near 46 and HHO near 2e-3.
        assert!(centred < 1e-12, "{algo}: centred rastrigin {centred:e}");
        assert!(moved > 1e-4, "{algo}: {centred:e} vs {moved:e}");
    }
}
