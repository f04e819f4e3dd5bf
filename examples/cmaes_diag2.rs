use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, Objective, OptimizerConfig};
use quadplan::planning::{Map, ObjectiveWeights, PlanningProblem, planner};

fn main() {
    let vehicle = VehicleParams::default();
    let n: usize = std::env::var("MAP").ok().and_then(|v| v.parse().ok()).unwrap_or(1);
    let algo: Algorithm = std::env::var("ALGO")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(Algorithm::Cmaes);
    let map = Map::builtin(n, vehicle.uav_radius_m()).unwrap();
    let problem = PlanningProblem::new(map, &vehicle, 1.0, ObjectiveWeights::default()).unwrap();
    for seed in 1..=8 {
        let mut c = OptimizerConfig::new(algo).seed(seed);
        c.parallel = false;
        let mut run = planner::start(&problem, c, None).unwrap();
        let mut marks = vec![];
        let mut next = 1000;
        while run.step() {
            if run.state().evaluations >= next {
                marks.push(format!("{:.3}", run.state().best_fitness));
                next += 2000;
            }
        }
        let s = run.state();
        let sum = problem.summarize(&s.best_position);
        // polish by compass search
        let mut x = s.best_position.clone();
        let mut f = problem.evaluate(&x);
        let mut step = 0.5;
        let space = problem.space();
        while step > 1e-5 {
            let mut imp = false;
            for j in 0..18 {
                for d in [1.0, -1.0] {
                    let mut y = x.clone();
                    y[j] += d * step;
                    space.clamp(&mut y);
                    let fy = problem.evaluate(&y);
                    if fy < f {
                        x = y;
                        f = fy;
                        imp = true;
                    }
                }
            }
            if !imp {
                step *= 0.5;
            }
        }
        let ps = problem.summarize(&x);
        println!(
            "seed {seed}: J {:.3} len {:.3} | polished J {:.3} len {:.3} | {}",
            s.best_fitness,
            sum.length_m,
            f,
            ps.length_m,
            marks.join(" ")
        );
    }
}
