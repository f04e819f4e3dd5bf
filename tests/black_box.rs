//! The black-box CMA-ES (`OptimizerConfig::cmaes_black_box`): pycma's
//! termination, BIPOP restarts, the bound transform, and no dependence on
//! an additive constant in the objective.

use quadplan::optim::{
    Algorithm, BlackBoxParams, OptimizerConfig, Restarts, Run, SearchSpace, Sigma0, State, minimize,
};

fn config(params: BlackBoxParams, budget: usize, seed: u64) -> OptimizerConfig {
    OptimizerConfig::new(Algorithm::Cmaes)
        .agents(1)
        .seed(seed)
        .max_evaluations(budget)
        .parallel(false)
        .cmaes_black_box(params)
        .unwrap()
}

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| (v - 1.0) * (v - 1.0)).sum()
}

/// BBOB's f2 shape: an ellipsoid of condition 10^6, shifted.
fn ellipsoid(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    x.iter()
        .enumerate()
        .map(|(i, v)| 10f64.powf(6.0 * i as f64 / (n - 1.0)) * (v - 0.5).powi(2))
        .sum()
}

#[test]
fn reaches_the_target_on_the_sphere_and_the_ellipsoid_in_5d() {
    let space = SearchSpace::uniform(5, -5.0, 5.0).unwrap();
    let params = BlackBoxParams {
        ftarget: 1e-8,
        ..BlackBoxParams::default()
    };
    for (name, f) in [("sphere", sphere as fn(&[f64]) -> f64), ("ellipsoid", ellipsoid)] {
        let s = minimize(&f, space.clone(), config(params, 50_000, 3)).unwrap();
        assert!(s.best_fitness <= 1e-8, "{name}: {}", s.best_fitness);
        assert_eq!(s.stop, Some("ftarget"), "{name}");
        assert!(s.evaluations < 20_000, "{name}: {} evaluations", s.evaluations);
    }
}

#[test]
fn restarts_spend_the_budget_with_bipop_regimes() {
    // Rastrigin: many local optima, so runs end and restart.
    let space = SearchSpace::uniform(4, -5.0, 5.0).unwrap();
    let rastrigin = |x: &[f64]| {
        10.0 * x.len() as f64
            + x.iter()
                .map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos())
                .sum::<f64>()
    };
    let s = minimize(&rastrigin, space, config(BlackBoxParams::default(), 40_000, 1)).unwrap();
    assert_eq!(s.stop, Some("maxfevals"));
    assert_eq!(s.evaluations, 40_000);
    assert!(s.runs.len() > 3, "{} runs", s.runs.len());
    assert_eq!(s.runs[0].regime, "first");
    assert_eq!(s.runs[1].regime, "large", "the first restart is large");
    assert_eq!(s.runs[1].popsize, 2 * s.runs[0].popsize);
    assert!(s.runs.iter().any(|r| r.regime == "small"));
    let last = s.runs.len() - 1;
    for r in &s.runs[..last] {
        assert!(!r.stop.is_empty(), "every finished run says why: {r:?}");
    }
    assert!(s.best_fitness < 2.0, "{}", s.best_fitness);
    // IPOP only grows, from pycma's unrounded first population 4 + 3 ln 4
    // = 8.16: 8, 16, 32, 65, 130 (a rounded 8 would double to 64, 128).
    let ipop = BlackBoxParams {
        restarts: Restarts::Ipop,
        ..BlackBoxParams::default()
    };
    let space = SearchSpace::uniform(4, -5.0, 5.0).unwrap();
    let s = minimize(&rastrigin, space, config(ipop, 40_000, 1)).unwrap();
    let sizes: Vec<usize> = s.runs.iter().map(|r| r.popsize).collect();
    assert!(sizes.len() >= 4, "{sizes:?}");
    assert_eq!(sizes[..4], [8, 16, 32, 65], "{:?}", s.runs);
    let popsize0 = 4.0 + 3.0 * 4f64.ln();
    for (k, n) in sizes.iter().enumerate() {
        assert_eq!(*n, (popsize0 * 2f64.powi(k as i32)) as usize, "run {k}: {sizes:?}");
    }
    // No restarts: the first run's criteria end the search.
    let none = BlackBoxParams {
        restarts: Restarts::None,
        ..BlackBoxParams::default()
    };
    let space = SearchSpace::uniform(4, -5.0, 5.0).unwrap();
    let s = minimize(&rastrigin, space, config(none, 40_000, 1)).unwrap();
    assert_eq!(s.stop, Some("restarts"));
    assert_eq!(s.runs.len(), 1);
    assert!(s.evaluations < 40_000);
}

/// A run's points, values and stop reasons, every iteration.
fn trace(f: &(dyn Fn(&[f64]) -> f64 + Sync), params: BlackBoxParams, budget: usize) -> (Vec<Vec<Vec<f64>>>, State) {
    let space = SearchSpace::uniform(3, -5.0, 5.0).unwrap();
    let objective = |x: &[f64]| f(x);
    let mut run = Run::new(&objective, space, config(params, budget, 11), None).unwrap();
    let mut points = Vec::new();
    while run.step() {
        points.push(run.state().population.positions.clone());
    }
    (points, run.state().clone())
}

#[test]
fn an_added_constant_changes_nothing() {
    // Integer values: f + 10^6 is exact, so the search must be the same to the bit,
    // restarts and stop reasons included (flat fitness fires on these plateaus).
    let stepped = |x: &[f64]| (1e3 * sphere(x)).floor();
    let params = BlackBoxParams::default();
    let (plain, a) = trace(&stepped, params, 6_000);
    let (shifted, b) = trace(&|x| stepped(x) + 1e6, params, 6_000);
    assert!(a.runs.len() > 2, "restarts happen: {}", a.runs.len());
    assert_eq!(plain, shifted);
    assert_eq!(a.best_position, b.best_position);
    assert_eq!(a.best_fitness + 1e6, b.best_fitness);
    let why = |s: &State| {
        s.runs
            .iter()
            .map(|r| (r.popsize, r.generations, r.stop.clone()))
            .collect::<Vec<_>>()
    };
    assert_eq!(why(&a), why(&b));
    // On the smooth sphere, the same while the values are far above f + c's round-off.
    let (plain, _) = trace(&sphere, params, 400);
    let (shifted, _) = trace(&|x| sphere(x) + 1e6, params, 400);
    assert_eq!(plain, shifted);
}

#[test]
fn the_box_holds_every_point_and_an_optimum_on_the_bound_is_found() {
    // The optimum at the corner (5, 5, 5) of the box.
    let corner = |x: &[f64]| x.iter().map(|v| (v - 7.0).powi(2)).sum::<f64>();
    let (points, s) = trace(&corner, BlackBoxParams::default(), 3_000);
    assert!(points.iter().flatten().flatten().all(|v| (-5.0..=5.0).contains(v)));
    assert!(
        s.best_position.iter().all(|v| (v - 5.0).abs() < 1e-6),
        "{:?}",
        s.best_position
    );
}

#[test]
fn sigma0_in_the_objective_units_and_bad_settings_are_refused_by_field() {
    let space = SearchSpace::new(vec![0.0, -100.0], vec![1.0, 100.0]).unwrap();
    let params = BlackBoxParams {
        sigma0: Sigma0::Absolute(0.3),
        ftarget: 1e-10,
        ..BlackBoxParams::default()
    };
    let f = |x: &[f64]| (x[0] - 0.3).powi(2) + (x[1] - 42.0).powi(2);
    let s = minimize(&f, space, config(params, 20_000, 2)).unwrap();
    assert!(s.best_fitness <= 1e-10, "{}", s.best_fitness);
    for (bad, field) in [
        (
            BlackBoxParams {
                sigma0: Sigma0::Fraction(0.0),
                ..Default::default()
            },
            "sigma0",
        ),
        (
            BlackBoxParams {
                popsize: Some(1),
                ..Default::default()
            },
            "popsize",
        ),
        (
            BlackBoxParams {
                incpopsize: f64::NAN,
                ..Default::default()
            },
            "incpopsize",
        ),
        (
            BlackBoxParams {
                ftarget: f64::NAN,
                ..Default::default()
            },
            "ftarget",
        ),
        (
            BlackBoxParams {
                tolx: -1.0,
                ..Default::default()
            },
            "tolx",
        ),
    ] {
        let err = OptimizerConfig::new(Algorithm::Cmaes).cmaes_black_box(bad).unwrap_err();
        assert!(err.to_string().contains(field), "{err}");
    }
    let err = OptimizerConfig::new(Algorithm::Pso)
        .cmaes_black_box(BlackBoxParams::default())
        .unwrap()
        .validate()
        .unwrap_err();
    assert!(err.to_string().contains("cma-es"), "{err}");
    let err = OptimizerConfig::new(Algorithm::Cmaes)
        .agents(5)
        .max_evaluations(5)
        .validate()
        .unwrap_err();
    assert!(err.to_string().contains("maxfevals"), "{err}");
}
