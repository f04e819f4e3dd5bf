use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::{Map, ObjectiveWeights, PlanningProblem, planner};

fn main() {
    let vehicle = VehicleParams::default();
    let n: usize = std::env::var("MAP").ok().and_then(|v| v.parse().ok()).unwrap_or(2);
    let map = Map::builtin(n, vehicle.uav_radius_m()).unwrap();
    let problem = PlanningProblem::new(map, &vehicle, 1.0, ObjectiveWeights::default()).unwrap();
    for seed in 1..=6 {
        let mut c = OptimizerConfig::new(Algorithm::Cmaes).seed(seed);
        c.parallel = false;
        let out = planner::plan(&problem, c.clone(), None).unwrap();
        let x = out.state.best_position.clone();
        let mut line = format!(
            "seed {seed}: len {:.3} J {:.3}",
            out.summary.length_m, out.state.best_fitness
        );
        for sg in [0.03, 0.01, 0.003] {
            let mut c2 = c.clone();
            c2.agents = 2;
            c2.iterations = 50000;
            c2.cmaes.sigma0_fraction = sg;
            c2.cmaes.tol_fun_rel = 1e-13;
            c2.cmaes.tol_x = 1e-12;
            c2.cmaes.lambda_growth = 1.0;
            let o2 = planner::plan(&problem, c2, Some(&[x.clone(), x.clone()])).unwrap();
            line += &format!(
                " | s{sg}: len {:.3} J {:.3}",
                o2.summary.length_m, o2.state.best_fitness
            );
        }
        println!("{line}");
    }
}
