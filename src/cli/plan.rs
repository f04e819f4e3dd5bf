//! `quadplan plan`: run one optimiser on a map and print the plan.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;

use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, GwoLeaderRule, HhoSchedule, OptimizerConfig};
use quadplan::planning::{PlanOutcome, PlanningProblem, start};

use super::common::{load_map, parse_algorithm, problem_for, write_json};
use super::outputs::PlanJson;

/// Options shared by every command that plans.
///
/// Equal budgets: every algorithm gets agents x (iterations + 1) objective
/// evaluations, the initial population included, and stops when they are
/// spent. HHO's rapid dives and CMA-ES's smaller generations count against
/// the same budget, so their iteration counts differ; only
/// `--hho-paper-iterations` lifts the rule, for plain HHO.
#[derive(Debug, Clone, clap::Args)]
pub struct PlanOptions {
    /// Optimiser: cma-es (recommended: cooperative CMA-ES restarted from roadmap routes, not in the
    /// paper), or the paper's pso, gwo, hho, hho-gwo.
    #[arg(long, default_value = "cma-es", value_parser = parse_algorithm, num_args = 0..=1, default_missing_value = "cma-es")]
    pub algo: Algorithm,
    /// Seed of the optimiser.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Population size (for cma-es: the evaluated start population; its own
    /// generations are 4 + 3 ln(9) = 10 points, one leg at a time).
    #[arg(long, default_value_t = 30)]
    pub agents: usize,
    /// Iterations: the evaluation budget is agents x (iterations + 1) for every algorithm.
    #[arg(long, default_value_t = 500)]
    pub iters: usize,
    /// hho-gwo only: share of the budget HHO spends before GWO takes over [default: 0.5].
    #[arg(long)]
    pub hho_share: Option<f64>,
    /// gwo and hho-gwo only: how alpha, beta and delta are updated.
    #[arg(long, value_enum)]
    pub gwo_leaders: Option<GwoLeadersArg>,
    /// hho only: run the paper's way, a fixed number of iterations with the
    /// rapid dives' evaluations not counted (up to agents x (2 iterations + 1)).
    #[arg(long)]
    pub hho_paper_iterations: bool,
}

/// `--gwo-leaders`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum GwoLeadersArg {
    /// The authors' GWO.m: each leader replaced in turn, no shifting down (default).
    Authors,
    /// The three best distinct points seen so far.
    BestDistinct,
}

impl PlanOptions {
    /// Defaults for `algo`: seed 1, 30 agents, 500 iterations.
    pub fn new(algo: Algorithm) -> Self {
        Self {
            algo,
            seed: 1,
            agents: 30,
            iters: 500,
            hho_share: None,
            gwo_leaders: None,
            hho_paper_iterations: false,
        }
    }

    /// The optimiser configuration; an option the chosen algorithm does not
    /// take is an error that names it.
    pub fn config(&self) -> Result<OptimizerConfig> {
        let a = self.algo;
        let refuse =
            |option: &str, takers: &str| anyhow::anyhow!("{option} applies to {takers} only, not to --algo {a}");
        if self.hho_share.is_some() && a != Algorithm::HhoGwo {
            return Err(refuse("--hho-share", "hho-gwo"));
        }
        if self.gwo_leaders.is_some() && !matches!(a, Algorithm::Gwo | Algorithm::HhoGwo) {
            return Err(refuse("--gwo-leaders", "gwo and hho-gwo"));
        }
        if self.hho_paper_iterations && a != Algorithm::Hho {
            return Err(refuse("--hho-paper-iterations", "hho"));
        }
        let mut c = OptimizerConfig::new(a)
            .agents(self.agents)
            .iterations(self.iters)
            .seed(self.seed);
        if let Some(share) = self.hho_share {
            c = c.hho_share(share).map_err(|e| anyhow::anyhow!("--hho-share: {e}"))?;
        }
        if self.gwo_leaders == Some(GwoLeadersArg::BestDistinct) {
            c = c.gwo_leaders(GwoLeaderRule::BestDistinct);
        }
        if self.hho_paper_iterations {
            c = c.hho_schedule(HhoSchedule::Iterations);
        }
        Ok(c)
    }
}

/// What `plan --help` says about budgets and the algorithms.
pub const PLAN_NOTES: &str = "Equal budgets: every algorithm gets agents x (iterations + 1) objective evaluations, \
the initial population included, and stops when they are spent; HHO's rapid dives and CMA-ES's generations count \
against the same budget, so their iteration counts differ. Only --hho-paper-iterations lifts the rule, for plain HHO. \
cma-es (cooperative CMA-ES with restarts, the first from the routes of probabilistic roadmaps on the map, which cost no \
evaluations) is the recommended planner and is not in the paper; pso, gwo, hho and hho-gwo are the paper's \
algorithms as their authors define them.";

/// Arguments of `plan`.
#[derive(Debug, Clone, clap::Args)]
#[command(after_help = PLAN_NOTES)]
pub struct PlanArgs {
    /// Map file (TOML, see maps/README.md).
    #[arg(long, default_value = "maps/map1.toml")]
    pub map: PathBuf,
    #[command(flatten)]
    pub plan: PlanOptions,
    /// The objective: the paper's J on the map's mission, or SPSO's
    /// benchmark cost (Phung and Ha 2021, as their MyCost.m computes it) on
    /// its Christmas Island scenario (with --map maps/sites/spso-christmas-island.toml).
    #[arg(long, value_enum, default_value = "paper")]
    pub objective: ObjectiveArg,
    /// With --objective spso: fly the path found (straight lines through the
    /// nodes, from a take-off below the start) at this cruise speed (m/s)
    /// through the simulator, over the terrain, and report the flight.
    #[arg(long, value_name = "M_S")]
    pub fly_speed: Option<f64>,
    /// Write JSON to FILE, or to stdout with `-`.
    #[arg(long)]
    pub json: Option<String>,
}

/// `--objective`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ObjectiveArg {
    /// The paper's J: length and energy, times 1 + zeta x the obstacle violation.
    Paper,
    /// SPSO's 5 J1 + J2 + 10 J3 + J4 over 10 nodes in spherical coordinates
    /// (+ J5 on a Shehadeh–Kůdela instance, whose map has a [benchmark] table).
    Spso,
}

/// Plans as [`quadplan::planning::plan`] does, with a bar of the evaluations
/// spent, and measures the wall time (ms).
pub fn timed_plan(problem: &PlanningProblem, config: OptimizerConfig) -> Result<(PlanOutcome, f64)> {
    config.validate_for_dim(problem.space().dim())?;
    let bar = super::progress::bar(config.budget(), "evaluations");
    let t0 = Instant::now();
    let state = start(problem, config, None)?.run_observed(|s| bar.set_position(s.evaluations as u64));
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    bar.finish_and_clear();
    let out = PlanOutcome {
        summary: problem.summarize(&state.best_position),
        state,
    };
    Ok((out, ms))
}

/// The plan as the documented JSON object.
pub fn plan_json(
    map_label: &str,
    opts: &PlanOptions,
    problem: &PlanningProblem,
    out: &PlanOutcome,
    ms: f64,
) -> PlanJson {
    let s = &out.summary;
    PlanJson {
        map: map_label.to_string(),
        algo: opts.algo.name().to_string(),
        seed: opts.seed,
        agents: opts.agents,
        iterations: out.state.iteration,
        evaluations: out.state.evaluations,
        uav_radius_m: problem.uav_radius_m(),
        safety_margin_m: problem.safety_margin_m(),
        best_known_m: problem.best_known_m(),
        waypoints: s.waypoints_m.iter().map(|w| w.to_array()).collect(),
        reference: s.reference_m.iter().map(|w| w.to_array()).collect(),
        path_length_m: s.length_m,
        energy_j: s.terms.energy_j,
        violation: s.terms.violation,
        cost: s.terms.cost,
        min_clearance_m: s.min_clearance_m,
        min_altitude_m: s.min_altitude_m,
        collision_free: s.collision_free,
        convergence: out.state.history.iter().map(|r| r.best_fitness).collect(),
        convergence_evaluations: out.state.history.iter().map(|r| r.evaluations).collect(),
        elapsed_ms: ms,
    }
}

/// Runs `plan`.
pub fn run(args: &PlanArgs) -> Result<()> {
    let vehicle = VehicleParams::default();
    let map = load_map(&args.map, vehicle.uav_radius_m())?;
    if args.objective == ObjectiveArg::Spso {
        return super::plan_spso::run(args, &map);
    }
    anyhow::ensure!(
        args.fly_speed.is_none(),
        "--fly-speed applies to --objective spso only (fly flies the paper's plans)"
    );
    let problem = problem_for(map, &vehicle)?;
    let (out, ms) = timed_plan(&problem, args.plan.config()?)?;
    let value = plan_json(&args.map.display().to_string(), &args.plan, &problem, &out, ms);
    match &args.json {
        Some(target) => write_json(target, &serde_json::to_value(&value)?)?,
        None => print_plan(&problem, &args.plan, &out, ms)?,
    }
    let s = &out.summary;
    summary!(
        "plan: {} {} seed {}: {:.3} m, cost {:.3}, min clearance {:.3} m, collision-free {}, {} evaluations in {ms:.0} ms{}",
        problem.map().name,
        args.plan.algo,
        args.plan.seed,
        s.length_m,
        s.terms.cost,
        s.min_clearance_m,
        s.collision_free,
        out.state.evaluations,
        super::progress::dest(&[args.json.as_deref()])
    );
    Ok(())
}

fn print_plan(problem: &PlanningProblem, opts: &PlanOptions, out: &PlanOutcome, ms: f64) -> anyhow::Result<()> {
    let s = &out.summary;
    outln!(
        "{}: {} seed {}, {} agents, {} iterations, {} evaluations, {ms:.1} ms",
        problem.map().name,
        opts.algo,
        opts.seed,
        opts.agents,
        out.state.iteration,
        out.state.evaluations
    );
    for (i, w) in s.waypoints_m.iter().enumerate() {
        outln!("  waypoint {}: ({:7.3}, {:7.3}, {:7.3})", i + 1, w.x, w.y, w.z);
    }
    outln!(
        "  planned length {:.3} m, energy {:.0} J, violation {:.2e}, cost {:.3}",
        s.length_m,
        s.terms.energy_j,
        s.terms.violation,
        s.terms.cost
    );
    outln!(
        "  exact min clearance {:.3} m (UAV radius {:.3} m), lowest point {:.3} m{}: {}",
        s.min_clearance_m,
        problem.uav_radius_m(),
        s.min_altitude_m,
        if problem.map().ground.is_some() {
            " above the terrain"
        } else {
            ""
        },
        if s.collision_free {
            "collision-free"
        } else if s.min_clearance_m >= 0.0 {
            "COLLIDES with the ground"
        } else {
            "COLLIDES"
        }
    );
    if let Some(known) = problem.best_known_m() {
        outln!(
            "  best-known path {known:.3} m: this plan is {:+.2} %",
            (s.length_m / known - 1.0) * 100.0
        );
    }
    if let Some(p) = problem.map().paper_result(opts.algo.name()) {
        outln!("  paper ({}): {:.2} m", opts.algo, p.path_length_m);
    }
    Ok(())
}
