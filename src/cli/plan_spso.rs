//! `quadplan plan --objective spso`: one optimiser on SPSO's benchmark
//! cost (Phung and Ha 2021, as their MyCost.m computes it), on its
//! Christmas Island scenario, and the path it finds.

use std::time::Instant;

use anyhow::Result;
use serde::Serialize;

use quadplan::optim::Run;
use quadplan::planning::Map;
use quadplan::planning::spso::{NODES, Nodes, Rules, SpsoModel};

use super::common::write_json;
use super::plan::PlanArgs;

/// `plan --objective spso --json`.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct SpsoPlanJson {
    /// The map file whose terrain is SPSO's DEM.
    pub map: String,
    /// "spso" (SPSO's MyCost.m on its site) or "shehadeh-kudela" (metaevobox's
    /// Terrain.func on a suite instance).
    pub objective: String,
    /// Optimiser.
    pub algo: String,
    /// Its seed.
    pub seed: u64,
    /// Population size.
    pub agents: usize,
    /// Evaluations spent.
    pub evaluations: usize,
    /// The cost of the best vector: 5 J1 + J2 + 10 J3 + J4 (SPSO), + J5 on a
    /// suite instance; null when +inf (no vector found that misses every threat).
    #[cfg_attr(feature = "schema", schemars(with = "Option<f64>"))]
    pub cost: f64,
    /// J1 (length over the ground's heights at the nodes), J2 (threats),
    /// J3 (height band), J4 (smoothness), J5 (terrain: 0 under SPSO's own
    /// rules, the penalty on a suite instance whose path does not clear the
    /// ground); null where +inf.
    #[cfg_attr(feature = "schema", schemars(with = "[Option<f64>; 5]"))]
    pub terms: [f64; 5],
    /// The best decision vector, the reference's own: [r1, psi1, phi1, ..., r10, psi10, phi10].
    pub vector: Vec<f64>,
    /// Its 10 nodes as SphericalToCart.m decodes them: [x, y, z above the ground].
    pub nodes: Vec<[f64; 3]>,
    /// Best cost after each iteration, from the start population on (null while +inf).
    #[cfg_attr(feature = "schema", schemars(with = "Vec<Option<f64>>"))]
    pub convergence: Vec<f64>,
    /// Wall time (ms).
    pub elapsed_ms: f64,
}

/// Runs `plan --objective spso` on `map` (SPSO's site).
pub fn run(args: &PlanArgs, map: &Map) -> Result<()> {
    let model = SpsoModel::from_map(map)?;
    let config = args.plan.config()?;
    let space = model.search_space();
    config.validate_for_dim(space.dim())?;
    let bar = super::progress::bar(config.budget(), "evaluations");
    let t0 = Instant::now();
    let state = Run::new(&model, space, config, None)?.run_observed(|s| bar.set_position(s.evaluations as u64));
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    bar.finish_and_clear();
    let nodes = model.decode(&state.best_position);
    let cost = model.cost(&nodes);
    let terms = model.terms(&nodes).unwrap_or([f64::INFINITY; 5]);
    let (objective, formula) = model.objective_name();
    let value = SpsoPlanJson {
        map: args.map.display().to_string(),
        objective: objective.into(),
        algo: args.plan.algo.name().into(),
        seed: args.plan.seed,
        agents: args.plan.agents,
        evaluations: state.evaluations,
        cost,
        terms,
        vector: state.best_position.clone(),
        nodes: nodes.to_vec(),
        convergence: state.history.iter().map(|r| r.best_fitness).collect(),
        elapsed_ms: ms,
    };
    match &args.json {
        Some(target) => write_json(target, &serde_json::to_value(&value)?)?,
        None => {
            outln!(
                "{}: {formula}, {} seed {}, {} agents, {} evaluations, {ms:.1} ms",
                map.name,
                args.plan.algo,
                args.plan.seed,
                args.plan.agents,
                state.evaluations
            );
            for (i, p) in nodes.iter().enumerate() {
                outln!(
                    "  node {:2}: ({:8.3}, {:8.3}, {:7.3} above the ground)",
                    i + 1,
                    p[0],
                    p[1],
                    p[2]
                );
            }
            let [j1, j2, j3, j4, j5] = terms;
            let terrain = match model.rules {
                Rules::Matlab => String::new(),
                Rules::MetaEvoBox { .. } => format!(", J5 terrain {j5:.3}"),
            };
            outln!(
                "  cost {cost:.3}: J1 length {j1:.3}, J2 threats {j2:.3}, J3 altitude {j3:.3}, J4 smoothness {j4:.3}{terrain}"
            );
            if cost.is_infinite() {
                outln!("  no path found that misses every threat (the cost is +inf)");
            }
        }
    }
    if let Some(speed) = args.fly_speed {
        fly_path(map, &model, &nodes, speed)?;
    }
    summary!(
        "plan: {} {objective} {} seed {}: cost {cost:.3} over {NODES} nodes, {} evaluations in {ms:.0} ms{}",
        map.name,
        args.plan.algo,
        args.plan.seed,
        state.evaluations,
        super::progress::dest(&[args.json.as_deref()])
    );
    Ok(())
}

/// Acceptance radius of the nodes when the path is flown (m): corners are
/// taken on an arc inside it at the speed it allows.
const ACCEPTANCE_M: f64 = 2.0;

/// Flies the straight lines through the start, the nodes and the goal, at
/// their heights above sea level as MyCost.m takes them, from a take-off
/// straight up from the ground below the start, at `speed_m_s`; prints the
/// flight's figures and its clearance to the threats and the terrain.
fn fly_path(map: &Map, model: &SpsoModel, nodes: &Nodes, speed_m_s: f64) -> Result<()> {
    use quadplan::autopilot::fly::fly_items;
    use quadplan::autopilot::mission::{Item, cmd};
    let path = model
        .path_above_sea(nodes)
        .ok_or_else(|| anyhow::anyhow!("the path leaves the DEM; nothing to fly"))?;
    let at = |p: &[f64; 3]| Some(glam::DVec3::from_array(*p));
    let items: Vec<Item> = std::iter::once(Item {
        command: cmd::NAV_TAKEOFF,
        params: [0.0, 0.0, 0.0, f64::NAN],
        pos_m: at(&path[0]),
    })
    .chain(path[1..].iter().map(|p| Item {
        command: cmd::NAV_WAYPOINT,
        params: [0.0, ACCEPTANCE_M, 0.0, f64::NAN],
        pos_m: at(p),
    }))
    .collect();
    let vehicle = quadplan::model::VehicleParams::default();
    let cfg = quadplan::sim::FlightConfig::default();
    let (report, _) = fly_items(&vehicle, map, &items, speed_m_s, &cfg)?;
    let what = format!(
        "SPSO's path flown at {speed_m_s} m/s, straight lines through its {} points",
        path.len()
    );
    super::fly_table::print_titled(map, &what, &report, None, vehicle.uav_radius_m())?;
    Ok(())
}

/// The best path `algo` finds with `seed` on `map`'s benchmark cost at
/// SPSO_MAIN.m's budget (500 x 200): the start, the nodes and the goal,
/// above sea level, as `MyCost.m` (or the suite's cost) takes them.
pub fn best_path(map: &Map, algo: quadplan::optim::Algorithm, seed: u64) -> Result<Vec<glam::DVec3>> {
    let model = SpsoModel::from_map(map)?;
    let settings = quadplan::planning::spso_pso::SpsoPsoSettings::default();
    let config = quadplan::optim::OptimizerConfig::new(algo)
        .agents(settings.particles)
        .iterations(settings.iterations)
        .seed(seed);
    let state = Run::new(&model, model.search_space(), config, None)?.run();
    let nodes = model.decode(&state.best_position);
    let path = model
        .path_above_sea(&nodes)
        .ok_or_else(|| anyhow::anyhow!("the path leaves the DEM; nothing to export"))?;
    Ok(path.iter().map(|p| glam::DVec3::from_array(*p)).collect())
}
