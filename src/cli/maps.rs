//! `quadplan maps generate`: seeded benchmark maps with measured difficulty.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use rayon::prelude::*;

use quadplan::model::VehicleParams;
use quadplan::planning::generate::{Difficulty, MAX_GENERATED_OBSTACLES, generate, generate_terrain};
use quadplan::sim::replan::families::{Family, family_scenario};

/// Most maps one call may generate.
pub const MAX_COUNT: usize = 1000;

/// Map tools.
#[derive(Debug, Clone, clap::Subcommand)]
pub enum MapsCommand {
    /// Write N seeded maps whose mission points are feasible by construction,
    /// each with its measured difficulty and best path found.
    Generate(GenerateArgs),
}

/// Arguments of `maps generate`.
#[derive(Debug, Clone, clap::Args)]
pub struct GenerateArgs {
    /// Seed of the series.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Number of maps.
    #[arg(long, default_value_t = 10)]
    pub count: usize,
    /// Obstacles per map.
    #[arg(long, default_value_t = 8)]
    pub obstacles: usize,
    /// easy | medium | hard.
    #[arg(long, default_value = "medium")]
    pub difficulty: String,
    /// Output folder (created; existing files of the same names are replaced).
    #[arg(long)]
    pub out: PathBuf,
    /// Write terrain sites instead: a terrain of seeded hills (an inline
    /// grid, higher with the difficulty) and --obstacles vertical cylinders
    /// standing on it (half the spheres' radii; a third with no top), the
    /// hold on the ground (`terrain-medium-01.toml`, ...).
    #[arg(long, conflicts_with = "moving")]
    pub terrain: bool,
    /// Write moving-obstacle scenarios instead: each a built-in map (1, 2,
    /// 3 in turn) with one sphere crossing the recommended planner's path
    /// on a collision course, at --speed or a speed drawn in 0.25-2 m/s
    /// (`moving-01.toml`, ...), or --family's obstacles (`orbit-hold-01.toml`,
    /// ...); --obstacles and --difficulty do not apply.
    #[arg(long)]
    pub moving: bool,
    /// The crossing speed of --moving scenarios (m/s).
    #[arg(long, requires = "moving")]
    pub speed: Option<f64>,
    /// The family of --moving scenarios (crossing, orbit_hold,
    /// orbit_release, orbit_leg, zigzag, reversal, stop_and_leave, pop_up,
    /// multi, sweep): with `--seed 2026`, `bench replan --family`'s
    /// scenarios in its order.
    #[arg(long, requires = "moving", default_value = "crossing")]
    pub family: String,
}

/// Runs `maps`.
pub fn run(cmd: &MapsCommand) -> Result<()> {
    match cmd {
        MapsCommand::Generate(args) => generate_maps(args),
    }
}

/// The file name of map `index` of a series.
pub fn file_name(difficulty: Difficulty, index: usize) -> String {
    format!("{}-{:02}.toml", difficulty.name(), index + 1)
}

fn generate_maps(args: &GenerateArgs) -> Result<()> {
    if args.moving {
        return generate_moving(args);
    }
    let difficulty: Difficulty = args.difficulty.parse().context("--difficulty")?;
    if !(1..=MAX_COUNT).contains(&args.count) {
        bail!("--count {}: need 1..={MAX_COUNT}", args.count);
    }
    if !(1..=MAX_GENERATED_OBSTACLES).contains(&args.obstacles) {
        bail!("--obstacles {}: need 1..={MAX_GENERATED_OBSTACLES}", args.obstacles);
    }
    let vehicle = VehicleParams::default();
    // Everything is generated before anything is written: a request that
    // cannot be met leaves no folder behind.
    let bar = super::progress::bar(args.count, "maps");
    let maps = (0..args.count)
        .into_par_iter()
        .map(|i| {
            let map = if args.terrain {
                generate_terrain(args.seed, i, args.obstacles, difficulty, &vehicle)
            } else {
                generate(args.seed, i, args.obstacles, difficulty, &vehicle)
            };
            bar.inc(1);
            map
        })
        .collect::<quadplan::Result<Vec<_>>>()?;
    bar.finish_and_clear();
    std::fs::create_dir_all(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
    for (i, map) in maps.iter().enumerate() {
        let g = map.generated.as_ref().context("generated maps carry [generated]")?;
        let text = format!(
            "# {}: quadplan maps generate --seed {} --count {} --obstacles {} --difficulty {}{}\n\
             # Measured: {:.1} % of the straight start-hold-release line blocked; best path found {:.3} x that line.\n\
             # Schema: maps/README.md. Units: metres, world frame Z up.\n\n{}",
            map.name,
            args.seed,
            args.count,
            args.obstacles,
            difficulty.name(),
            if args.terrain { " --terrain" } else { "" },
            100.0 * g.blocked_fraction,
            g.detour_ratio,
            map.to_toml()?
        );
        let prefix = if args.terrain { "terrain-" } else { "" };
        let path = args.out.join(format!("{prefix}{}", file_name(difficulty, i)));
        quadplan::fsio::write_atomic(&path, text.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    let blocked: Vec<f64> = maps
        .iter()
        .filter_map(|m| m.generated.as_ref())
        .map(|g| g.blocked_fraction)
        .collect();
    let detour: Vec<f64> = maps
        .iter()
        .filter_map(|m| m.generated.as_ref())
        .map(|g| g.detour_ratio)
        .collect();
    summary!(
        "wrote {} {} {} to {}: blocked share median {:.1} %, detour median {:.3}",
        maps.len(),
        difficulty.name(),
        if args.terrain { "terrain sites" } else { "maps" },
        args.out.display(),
        100.0 * quadplan::stats::median(&blocked),
        quadplan::stats::median(&detour)
    );
    Ok(())
}

/// `maps generate --moving`.
fn generate_moving(args: &GenerateArgs) -> Result<()> {
    if args.obstacles != 8 || args.difficulty != "medium" {
        bail!("--obstacles and --difficulty do not apply to --moving scenarios");
    }
    if !(1..=MAX_COUNT).contains(&args.count) {
        bail!("--count {}: need 1..={MAX_COUNT}", args.count);
    }
    let vehicle = VehicleParams::default();
    let params = quadplan::sim::FlightConfig::default().reference;
    let bases = (1..=3)
        .map(|n| -> Result<_> {
            let map = quadplan::planning::Map::builtin(n, vehicle.uav_radius_m())?;
            let problem = quadplan::experiment::default_problem(map.clone(), &vehicle)?;
            let cfg = quadplan::optim::OptimizerConfig::new(quadplan::optim::Algorithm::Cmaes)
                .agents(30)
                .iterations(500)
                .seed(1);
            Ok((map, quadplan::planning::plan(&problem, cfg, None)?.summary.waypoints_m))
        })
        .collect::<Result<Vec<_>>>()?;
    let family = Family::from_name(&args.family)?;
    if args.speed.is_some() && family != Family::Crossing {
        bail!(
            "--speed applies to the crossing family only; {}'s speeds are drawn",
            family.name()
        );
    }
    let maps = (0..args.count)
        .map(|i| {
            let (base, wps) = &bases[i % bases.len()];
            match family {
                Family::Crossing => {
                    quadplan::sim::replan::scenario::crossing_scenario(base, wps, &params, args.seed, i, args.speed)
                }
                f => family_scenario(base, wps, &params, f, args.seed, i).map(|(m, _)| m),
            }
        })
        .collect::<quadplan::Result<Vec<_>>>()?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
    for (i, map) in maps.iter().enumerate() {
        let text = format!(
            "# {}: quadplan maps generate --moving --seed {} --count {}{}{}\n\
             # The obstacles meet the path `quadplan fly --algo` plans here; fly it with `--algo --replan`.\n\
             # Schema: maps/README.md. Units: metres, seconds, world frame Z up.\n\n{}",
            map.name,
            args.seed,
            args.count,
            args.speed.map_or(String::new(), |s| format!(" --speed {s}")),
            if family == Family::Crossing {
                String::new()
            } else {
                format!(" --family {}", family.name())
            },
            map.to_toml()?
        );
        let path = match family {
            Family::Crossing => args.out.join(format!("moving-{:02}.toml", i + 1)),
            f => args
                .out
                .join(format!("{}-{:02}.toml", f.name().replace('_', "-"), i + 1)),
        };
        quadplan::fsio::write_atomic(&path, text.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    summary!(
        "wrote {} moving-obstacle scenarios to {}",
        maps.len(),
        args.out.display()
    );
    Ok(())
}
