//! The optimisers on standard 30-dimensional test functions with known optima,
//! at 30 agents x 500 iterations (15 030 evaluations each, the same for all five).
//! These functions are centred on the origin, which favours GWO and HHO
//! (tests/translation.rs moves them). CMA-ES's bounds sit one to two orders
//! above its measured medians here (1e-12, 19, 23, 2e-7, 1e-12), since its
//! literature runs use far larger budgets.
//!
//! Bounds are on the median of three seeds and are set from the literature's
//! 30-D results at the same population and iteration count:
//! GWO: Mirjalili et al. 2014, Table 2 (F1 sphere 6.6e-28, F5 Rosenbrock 26.8,
//! F9 Rastrigin 0.31 +- 47, F10 Ackley 1.1e-13, F11 Griewank 0.0045);
//! HHO: Heidari et al. 2019, Table 3 (3.95e-97, 1.3e-2, 0, 8.9e-16, 0);
//! PSO: the GWO paper's PSO column (1.4e-4, 96.7, 46.7, 0.28, 0.0092).
//! Each bound leaves room of about one or two orders of magnitude (or two
//! standard deviations) above the published mean, because HHO gets fewer
//! iterations here (its dives count against the shared budget) and PSO's
//! coefficients differ; a broken update rule misses them by far more.

use quadplan::optim::{Algorithm, OptimizerConfig, Run, SearchSpace, State, minimize};
use std::f64::consts::{E, PI};

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}
fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (w[0] - 1.0).powi(2))
        .sum()
}
fn rastrigin(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v - 10.0 * (2.0 * PI * v).cos() + 10.0).sum()
}
fn ackley(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let s1: f64 = x.iter().map(|v| v * v).sum();
    let s2: f64 = x.iter().map(|v| (2.0 * PI * v).cos()).sum();
    -20.0 * (-0.2 * (s1 / n).sqrt()).exp() - (s2 / n).exp() + 20.0 + E
}
fn griewank(x: &[f64]) -> f64 {
    let s: f64 = x.iter().map(|v| v * v).sum::<f64>() / 4000.0;
    let p: f64 = x
        .iter()
        .enumerate()
        .map(|(i, v)| (v / ((i + 1) as f64).sqrt()).cos())
        .product();
    s - p + 1.0
}

type TestFn = fn(&[f64]) -> f64;

/// (name, function, half-width of the box, bounds for PSO, GWO, HHO, HHO-GWO, CMA-ES)
const CASES: [(&str, TestFn, f64, [f64; 5]); 5] = [
    ("sphere", sphere, 100.0, [0.1, 1e-25, 1e-60, 1e-40, 1e-10]),
    ("rosenbrock", rosenbrock, 30.0, [200.0, 29.0, 0.5, 1.0, 30.0]),
    ("rastrigin", rastrigin, 5.12, [100.0, 25.0, 1e-10, 1e-10, 60.0]),
    ("ackley", ackley, 32.0, [3.0, 1e-12, 1e-14, 1e-14, 1e-5]),
    ("griewank", griewank, 600.0, [0.2, 0.05, 1e-12, 1e-12, 1e-6]),
];

fn median_of_three(f: TestFn, half: f64, algo: Algorithm) -> f64 {
    let mut v: Vec<f64> = (1..=3)
        .map(|seed| {
            let space = SearchSpace::uniform(30, -half, half).unwrap();
            let s = minimize(&f, space, OptimizerConfig::new(algo).seed(seed)).unwrap();
            assert_eq!(s.evaluations, 30 * 501, "{algo}: equal budgets");
            s.best_fitness
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v[1]
}

#[test]
fn every_algorithm_reaches_its_bound_on_every_function() {
    let mut failures = Vec::new();
    for (name, f, half, bounds) in CASES {
        for (algo, bound) in Algorithm::ALL.into_iter().zip(bounds) {
            let got = median_of_three(f, half, algo);
            println!("{name:<10} {algo:<8} median {got:.3e} (bound {bound:.0e})");
            if got.is_nan() || got >= bound {
                failures.push(format!("{name} {algo}: {got:e} >= {bound:e}"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

fn run_in_pool(threads: usize, algo: Algorithm) -> State {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let space = SearchSpace::uniform(10, -5.12, 5.12).unwrap();
        minimize(
            &rastrigin,
            space,
            OptimizerConfig::new(algo).agents(20).iterations(100).seed(42),
        )
        .unwrap()
    })
}

#[test]
fn same_seed_is_bit_identical_on_one_and_two_threads() {
    for algo in Algorithm::ALL {
        let a = run_in_pool(1, algo);
        let b = run_in_pool(2, algo);
        assert_eq!(a, b, "{algo}");
        let c = {
            let space = SearchSpace::uniform(10, -5.12, 5.12).unwrap();
            let cfg = OptimizerConfig::new(algo)
                .agents(20)
                .iterations(100)
                .seed(43)
                .parallel(false);
            minimize(&rastrigin, space, cfg).unwrap()
        };
        assert_ne!(a.best_position, c.best_position, "{algo}: another seed, another run");
    }
}

#[test]
fn hybrid_hands_hho_population_to_gwo_once_at_its_share() {
    let space = SearchSpace::uniform(30, -100.0, 100.0).unwrap();
    let cfg = OptimizerConfig::new(Algorithm::HhoGwo).agents(30).iterations(100);
    let budget = cfg.budget();
    let mut run = Run::new(&sphere, space, cfg, None).unwrap();
    let mut phases = vec![run.state().phase];
    let mut before_switch = None;
    loop {
        let prev = run.state().clone();
        if !run.step() {
            break;
        }
        if prev.phase == "hho" && run.state().phase == "gwo" {
            before_switch = Some(prev);
        }
        if phases.last() != Some(&run.state().phase) {
            phases.push(run.state().phase);
        }
    }
    assert_eq!(phases, ["hho", "gwo"]);
    let prev = before_switch.unwrap();
    // HHO stopped once it had spent its half (one HHO iteration costs at most 2 x 30).
    assert!(
        prev.evaluations >= budget / 2 && prev.evaluations < budget / 2 + 60,
        "{}",
        prev.evaluations
    );
    // GWO started from HHO's best: the best value never got worse across the hand-off.
    let h = &run.state().history;
    assert!(h.windows(2).all(|w| w[1].best_fitness <= w[0].best_fitness));
    assert_eq!(run.state().evaluations, budget);
}

#[test]
fn warm_start_uses_the_given_population() {
    let space = SearchSpace::uniform(3, -1.0, 1.0).unwrap();
    let initial = vec![vec![0.5, 0.5, 0.5], vec![2.0, -2.0, 0.0]];
    let run = Run::new(
        &sphere,
        space,
        OptimizerConfig::new(Algorithm::Gwo).agents(5),
        Some(&initial),
    )
    .unwrap();
    let pop = &run.state().population;
    assert_eq!(pop.positions[0], vec![0.5, 0.5, 0.5]);
    assert_eq!(pop.positions[1], vec![1.0, -1.0, 0.0], "clamped into the box");
    assert_eq!(pop.len(), 5);
    assert!((pop.fitness[0] - 0.75).abs() < 1e-12);
}

#[test]
fn bad_configurations_are_named_errors() {
    let space = SearchSpace::uniform(3, -1.0, 1.0).unwrap();
    let err = minimize(&sphere, space.clone(), OptimizerConfig::new(Algorithm::Pso).agents(0)).unwrap_err();
    assert!(err.to_string().contains("agents"), "{err}");
    let err = minimize(
        &sphere,
        space.clone(),
        OptimizerConfig::new(Algorithm::Pso).iterations(0),
    )
    .unwrap_err();
    assert!(err.to_string().contains("iterations"), "{err}");
    assert!(SearchSpace::new(vec![1.0], vec![0.0]).is_err());
    assert!(SearchSpace::new(vec![f64::NAN], vec![0.0]).is_err());
    assert!(
        "foo"
            .parse::<Algorithm>()
            .unwrap_err()
            .to_string()
            .contains("unknown algorithm")
    );
    // An objective that returns NaN does not poison the run.
    let nan = |_: &[f64]| f64::NAN;
    let s = minimize(
        &nan,
        space,
        OptimizerConfig::new(Algorithm::Hho).agents(4).iterations(3),
    )
    .unwrap();
    assert_eq!(s.best_fitness, f64::INFINITY);
}

#[test]
fn gwo_uses_the_authors_leader_update_by_default() {
    use quadplan::optim::{GwoLeaderRule, Leaders};
    // Wolves evaluated in falling order of fitness: under GWO.m's rule each one
    // replaces alpha and never pushes the old alpha down, so beta and delta
    // stay at their initial position, the origin.
    let space = SearchSpace::uniform(2, 1.0, 10.0).unwrap();
    let initial = vec![vec![9.0, 9.0], vec![7.0, 7.0], vec![5.0, 5.0], vec![3.0, 3.0]];
    let run = |rule| {
        let cfg = OptimizerConfig::new(Algorithm::Gwo)
            .agents(4)
            .iterations(1)
            .gwo_leaders(rule);
        Run::new(&sphere, space.clone(), cfg, Some(&initial)).unwrap()
    };
    let authors = run(GwoLeaderRule::default());
    let Leaders::Wolves { alpha, beta, delta } = authors.state().leaders.clone() else {
        panic!("GWO has wolves")
    };
    assert_eq!(alpha, vec![3.0, 3.0]);
    assert_eq!((beta, delta), (vec![0.0, 0.0], vec![0.0, 0.0]));
    let ranked = run(GwoLeaderRule::BestDistinct);
    let Leaders::Wolves { alpha, beta, delta } = ranked.state().leaders.clone() else {
        panic!("GWO has wolves")
    };
    assert_eq!((alpha, beta, delta), (vec![3.0, 3.0], vec![5.0, 5.0], vec![7.0, 7.0]));
}

#[test]
fn hho_paper_schedule_runs_fixed_iterations_with_uncounted_dives() {
    use quadplan::optim::HhoSchedule;
    let space = SearchSpace::uniform(10, -100.0, 100.0).unwrap();
    let cfg = OptimizerConfig::new(Algorithm::Hho).agents(30).iterations(100);
    let equal = minimize(&sphere, space.clone(), cfg.clone()).unwrap();
    assert_eq!(equal.evaluations, 30 * 101, "equal budgets by default");
    assert!(equal.iteration < 100, "dives cost iterations: {}", equal.iteration);
    let mut cfg = cfg.hho_schedule(HhoSchedule::Iterations);
    let paper = minimize(&sphere, space.clone(), cfg.clone()).unwrap();
    assert_eq!(paper.iteration, 100);
    assert!(
        paper.evaluations > 30 * 101 && paper.evaluations <= 30 * 201,
        "{}",
        paper.evaluations
    );
    cfg.algorithm = Algorithm::HhoGwo;
    let err = minimize(&sphere, space, cfg).unwrap_err().to_string();
    assert!(err.contains("hho_schedule"), "{err}");
}

#[test]
fn cmaes_restarts_with_a_larger_population_and_keeps_the_budget() {
    // Rastrigin has many local minima, so runs converge and CMA-ES restarts
    // them; with IPOP's growth (not the default) each restart doubles the population.
    let space = SearchSpace::uniform(5, -5.12, 5.12).unwrap();
    let ipop = quadplan::optim::CmaesParams {
        lambda_growth: 2.0,
        ..Default::default()
    };
    let cfg = OptimizerConfig::new(Algorithm::Cmaes)
        .agents(10)
        .iterations(999)
        .cmaes(ipop)
        .unwrap();
    let mut run = Run::new(&rastrigin, space.clone(), cfg.clone(), None).unwrap();
    let mut sizes = vec![];
    while run.step() {
        let n = run.state().population.len();
        if sizes.last() != Some(&n) {
            sizes.push(n);
        }
        assert!(
            run.state()
                .population
                .positions
                .iter()
                .flatten()
                .all(|v| v.abs() <= 5.12)
        );
    }
    assert_eq!(run.state().evaluations, 10 * 1000);
    assert_eq!(sizes[0], 8, "4 + floor(3 ln 5) = 8");
    assert!(sizes.contains(&16), "restarted with twice the population: {sizes:?}");
    let err = minimize(&sphere, space, cfg.agents(10).iterations(1))
        .unwrap_err()
        .to_string();
    assert!(err.contains("iterations") && err.contains("cma-es"), "{err}");
}

#[test]
fn any_two_engines_compose_and_the_hybrid_is_such_a_composition() {
    use quadplan::optim::problem::ObjectiveRef;
    use quadplan::optim::{CmaesParams, GwoLeaderRule, Method, PsoParams, Sequence};
    let space = SearchSpace::uniform(10, -100.0, 100.0).unwrap();
    let cfg = OptimizerConfig::new(Algorithm::Pso).agents(20).iterations(100).seed(3);
    let budget = cfg.budget();
    // PSO for 30 % of the budget, then CMA-ES from PSO's best point.
    let run = Run::with_engine(ObjectiveRef::Borrowed(&sphere), space.clone(), cfg, None, |s, p, b| {
        Box::new(Sequence::new(
            Method::Pso(PsoParams::default()).start(s, p, b, false),
            Method::Cmaes(CmaesParams::default()),
            0.3,
        ))
    })
    .unwrap();
    let mut phases = vec![(run.state().phase, 0)];
    let state = run.run_observed(|s| {
        if phases.last().unwrap().0 != s.phase {
            phases.push((s.phase, s.evaluations));
        }
    });
    assert_eq!(phases.iter().map(|p| p.0).collect::<Vec<_>>(), ["pso", "cma-es"]);
    let switched_after = phases[1].1;
    assert!(
        switched_after >= budget * 3 / 10 && switched_after <= budget * 3 / 10 + 2 * 20,
        "switch at {switched_after} of {budget}"
    );
    assert_eq!(state.evaluations, budget);
    assert!(state.best_fitness < 1e-3, "{}", state.best_fitness);

    // The paper's hybrid built by hand from the public pieces is bit-identical to Algorithm::HhoGwo.
    let hybrid = OptimizerConfig::new(Algorithm::HhoGwo)
        .agents(20)
        .iterations(100)
        .seed(3);
    let by_name = minimize(&sphere, space.clone(), hybrid.clone()).unwrap();
    let by_hand = Run::with_engine(ObjectiveRef::Borrowed(&sphere), space, hybrid, None, |s, p, b| {
        Box::new(Sequence::new(
            Method::Hho.start(s, p, b, false),
            Method::Gwo(GwoLeaderRule::Authors),
            0.5,
        ))
    })
    .unwrap()
    .run();
    assert_eq!(by_hand, by_name);
}

#[test]
fn builder_methods_refuse_out_of_range_values_by_name() {
    use quadplan::optim::{CmaesParams, PsoParams};
    let cfg = OptimizerConfig::new(Algorithm::HhoGwo);
    for share in [0.0, 1.0, -0.5, f64::NAN] {
        let err = cfg.clone().hho_share(share).unwrap_err().to_string();
        assert!(err.contains("hho_share"), "{err}");
    }
    assert!(cfg.clone().hho_share(0.25).is_ok());
    let negative_inertia = PsoParams {
        w_start: -0.1,
        ..PsoParams::default()
    };
    let err = cfg.clone().pso(negative_inertia).unwrap_err().to_string();
    assert!(err.contains("pso.w_start"), "{err}");
    let no_velocity = PsoParams {
        v_max_fraction: 0.0,
        ..PsoParams::default()
    };
    assert!(
        cfg.clone()
            .pso(no_velocity)
            .unwrap_err()
            .to_string()
            .contains("pso.v_max_fraction")
    );
    let tiny = CmaesParams {
        lambda0: Some(2),
        ..CmaesParams::default()
    };
    assert!(
        cfg.clone()
            .cmaes(tiny)
            .unwrap_err()
            .to_string()
            .contains("cmaes.lambda0")
    );
    let no_step = CmaesParams {
        sigma0_fraction: 0.0,
        ..CmaesParams::default()
    };
    assert!(
        cfg.cmaes(no_step)
            .unwrap_err()
            .to_string()
            .contains("cmaes.sigma0_fraction")
    );
}

#[test]
fn groups_and_points_of_a_search_space_are_checked() {
    let space = SearchSpace::uniform(6, -1.0, 1.0).unwrap();
    let groups = space.clone().with_groups(&[3, 3]).unwrap();
    assert_eq!(groups.groups(), vec![0..3, 3..6]);
    assert_eq!(
        space.groups(),
        std::iter::once(0..6).collect::<Vec<_>>(),
        "no groups: one group of all"
    );
    for bad in [&[3, 2][..], &[6, 0], &[2, 2, 3]] {
        let err = space.clone().with_groups(bad).unwrap_err().to_string();
        assert!(err.contains("groups"), "{bad:?}: {err}");
    }
    assert_eq!(groups.clone().with_point_dim(3).unwrap().point_dim(), Some(3));
    let err = groups.with_point_dim(2).unwrap_err().to_string();
    assert!(err.contains("point_dim") && err.contains("whole points"), "{err}");
}

#[test]
fn cooperative_cmaes_moves_one_group_at_a_time_and_solves_a_separable_function() {
    // Two groups of 4: every candidate of a generation differs from the best
    // point found before it only inside one group, and the groups alternate.
    let space = SearchSpace::uniform(8, -5.0, 5.0)
        .unwrap()
        .with_groups(&[4, 4])
        .unwrap();
    let shifted = |x: &[f64]| x.iter().map(|v| (v - 1.5).powi(2)).sum::<f64>();
    let cfg = OptimizerConfig::new(Algorithm::Cmaes).agents(10).iterations(400);
    let mut run = Run::new(&shifted, space.clone(), cfg, None).unwrap();
    let mut moved_groups = Vec::new();
    for _ in 0..6 {
        let before = run.state().best_position.clone();
        run.step();
        let groups: std::collections::BTreeSet<usize> = run
            .state()
            .population
            .positions
            .iter()
            .flat_map(|x| (0..8).filter(|&j| x[j] != before[j]).map(|j| j / 4).collect::<Vec<_>>())
            .collect();
        assert_eq!(groups.len(), 1, "one group per generation: {groups:?}");
        moved_groups.extend(groups);
    }
    assert_eq!(moved_groups, [0, 1, 0, 1, 0, 1]);
    let end = run.run();
    assert_eq!(end.evaluations, 10 * 401);
    assert!(end.best_fitness < 1e-8, "{}", end.best_fitness);
}

#[test]
fn starts_of_a_search_space_are_checked() {
    let space = SearchSpace::uniform(3, -1.0, 1.0).unwrap();
    assert!(space.starts().is_empty());
    let ok = space.clone().with_starts(vec![vec![0.5, -1.0, 1.0]]).unwrap();
    assert_eq!(ok.starts(), &[vec![0.5, -1.0, 1.0]]);
    for (bad, why) in [
        (vec![0.0, 0.0], "coordinates"),
        (vec![0.0, 2.0, 0.0], "outside"),
        (vec![0.0, f64::NAN, 0.0], "outside"),
    ] {
        let err = space
            .clone()
            .with_starts(vec![vec![0.0; 3], bad.clone()])
            .unwrap_err()
            .to_string();
        assert!(err.contains("starts[1]") && err.contains(why), "{bad:?}: {err}");
    }
}

#[test]
fn cmaes_restarts_from_the_space_starts_first() {
    // A wide shallow bowl with a narrow deep well far from it: runs started
    // at random fall into the bowl; a start inside the well finds the well.
    let well = [3.7, -4.1, 2.9, 4.4];
    let f = |x: &[f64]| {
        let bowl: f64 = x.iter().map(|v| v * v).sum::<f64>() * 0.01;
        let d2: f64 = x.iter().zip(&well).map(|(a, b)| (a - b).powi(2)).sum();
        bowl - 10.0 * (-d2 / 0.02).exp()
    };
    let space = SearchSpace::uniform(4, -5.0, 5.0).unwrap();
    let cfg = OptimizerConfig::new(Algorithm::Cmaes).agents(10).iterations(1000);
    let plain = Run::new(&f, space.clone(), cfg.clone(), None).unwrap().run();
    assert!(
        plain.best_fitness > -1.0,
        "without starts the well is missed here: {}",
        plain.best_fitness
    );
    let near = well.iter().map(|v| v - 0.05).collect();
    let seeded = space.clone().with_starts(vec![near]).unwrap();
    let found = Run::new(&f, seeded.clone(), cfg.clone(), None).unwrap().run();
    assert!(found.best_fitness < -9.0, "{}", found.best_fitness);
    // `space_starts: false` ignores them.
    let off = cfg
        .cmaes(quadplan::optim::CmaesParams {
            space_starts: false,
            ..Default::default()
        })
        .unwrap();
    let ignored = Run::new(&f, seeded, off, None).unwrap().run();
    assert_eq!(ignored.best_fitness, plain.best_fitness);
}
