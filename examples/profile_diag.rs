use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, Objective, OptimizerConfig};
use quadplan::planning::{Map, ObjectiveWeights, PlanningProblem, planner};
fn main() {
    let vehicle = VehicleParams::default();
    let map = Map::builtin(2, vehicle.uav_radius_m()).unwrap();
    let problem = PlanningProblem::new(map, &vehicle, 1.0, ObjectiveWeights::default()).unwrap();
    let mut c = OptimizerConfig::new(Algorithm::Cmaes).seed(1);
    c.parallel = false;
    let out = planner::plan(&problem, c, None).unwrap();
    let x0 = out.state.best_position.clone();
    let t = problem.terms(&x0);
    println!("terms {:?}", t);
    for j in [0usize, 4, 8, 11] {
        let mut line = format!("dim {j}:");
        for k in -5i32..=5 {
            let mut x = x0.clone();
            x[j] += k as f64 * 1e-3;
            let tt = problem.terms(&x);
            line += &format!(
                " {:.5}/{:.2e}",
                problem.evaluate(&x) - out.state.best_fitness,
                tt.violation
            );
        }
        println!("{line}");
    }
}
