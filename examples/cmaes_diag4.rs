use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::{Map, ObjectiveWeights, PlanningProblem, planner};
fn main() {
    let vehicle = VehicleParams::default();
    let n: usize = std::env::var("MAP").ok().and_then(|v| v.parse().ok()).unwrap_or(2);
    let l0: usize = std::env::var("L0").ok().and_then(|v| v.parse().ok()).unwrap_or(12);
    let it: usize = std::env::var("IT").ok().and_then(|v| v.parse().ok()).unwrap_or(3000);
    let map = Map::builtin(n, vehicle.uav_radius_m()).unwrap();
    let problem = PlanningProblem::new(map, &vehicle, 1.0, ObjectiveWeights::default()).unwrap();
    let mut c = OptimizerConfig::new(Algorithm::Cmaes).seed(1).iterations(it);
    c.parallel = false;
    c.cmaes.lambda0 = Some(l0);
    c.cmaes.tol_fun_rel = 1e-13;
    c.cmaes.tol_x = 1e-12;
    let out = planner::plan(&problem, c, None).unwrap();
    println!("len {:.3}", out.summary.length_m);
}
