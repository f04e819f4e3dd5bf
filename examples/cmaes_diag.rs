use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::{Map, ObjectiveWeights, PlanningProblem, planner};
use rayon::prelude::*;

fn env(name: &str, d: f64) -> f64 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(d)
}

fn main() {
    let vehicle = VehicleParams::default();
    let seeds = env("SEEDS", 20.0) as u64;
    for n in 1..=3 {
        let map = Map::builtin(n, vehicle.uav_radius_m()).unwrap();
        let problem = PlanningProblem::new(map, &vehicle, 1.0, ObjectiveWeights::default()).unwrap();
        let mut res: Vec<(f64, f64, usize)> = (1..=seeds)
            .into_par_iter()
            .map(|seed| {
                let mut c = OptimizerConfig::new(Algorithm::Cmaes).seed(seed);
                c.parallel = false;
                c.cmaes.sigma0_fraction = env("SIGMA", 0.3);
                c.cmaes.tol_fun_rel = env("TOLF", 1e-10);
                c.cmaes.tol_x = env("TOLX", 1e-9);
                c.cmaes.lambda_growth = env("GROW", 2.0);
                c.cmaes.active = env("ACTIVE", 1.0) > 0.5;
                let l0 = env("L0", 0.0) as usize;
                if l0 > 0 {
                    c.cmaes.lambda0 = Some(l0);
                }
                c.agents = env("AGENTS", 30.0) as usize;
                c.iterations = 15030 / c.agents - 1;
                let out = planner::plan(&problem, c, None).unwrap();
                (out.summary.length_m, out.state.best_fitness, out.state.population.len())
            })
            .collect();
        res.sort_by(|a, b| a.0.total_cmp(&b.0));
        let lens: Vec<f64> = res.iter().map(|r| r.0).collect();
        println!(
            "map{n} best {:.3} median {:.3} worst {:.3}  pops {:?}",
            lens[0],
            lens[lens.len() / 2],
            lens[lens.len() - 1],
            res.iter().map(|r| r.2).collect::<Vec<_>>()
        );
    }
}
