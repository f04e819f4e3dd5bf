//! Commands: `fly`, `plan`, `export`, `reproduce`, `screenshot`, `report`, `bench` and `app`.
//!
//! The binary edge: parses arguments with clap, loads files, calls the pure
//! core, prints JSON or a table. Errors are `anyhow` with the file or field named.
//! Everything printed goes through [`outln!`], so a full disk or a closed
//! file on stdout is a "cannot write to stdout" error, never a panic.

/// `println!` that returns a "cannot write to stdout" error from the
/// enclosing function instead of panicking (a full disk, a closed file).
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*)
            .map_err(|e| anyhow::anyhow!("cannot write to stdout: {e}"))?
    }};
}

/// [`outln!`] without the newline (`print!`); flushed, so a write error shows here.
macro_rules! outln_inline {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let mut out = std::io::stdout().lock();
        write!(out, $($arg)*)
            .and_then(|()| out.flush())
            .map_err(|e| anyhow::anyhow!("cannot write to stdout: {e}"))?
    }};
}

/// A command's one summary line on stderr (see [`progress`]): off under `--quiet`.
macro_rules! summary {
    ($($arg:tt)*) => { $crate::cli::progress::summary(format_args!($($arg)*)) };
}

/// A note on stderr (see [`progress`]): written under `--quiet` too.
macro_rules! note {
    ($($arg:tt)*) => { $crate::cli::progress::note(format_args!($($arg)*)) };
}

pub mod bench;
mod bench_quality;
mod bench_replan;
mod bench_replan_table;
mod bench_spso;
mod bench_spso_suite;
pub mod common;
pub mod export;
pub mod fly;
mod fly_table;
pub mod maps;
pub mod mission_fly;
pub mod outputs;
pub mod plan;
pub mod plan_spso;
pub mod progress;
pub mod replan_args;
#[cfg(feature = "report")]
pub mod report;
pub mod reproduce;
pub mod robust;
#[cfg(feature = "render")]
pub mod screenshot;
pub mod sweep;
pub mod wind;

use clap::{Parser, Subcommand};

/// quadplan: plan and fly a quadcopter payload hold-and-release mission.
#[derive(Debug, Parser)]
#[command(name = "quadplan", version, about)]
pub struct Cli {
    /// What to do; without a command, opens the window on map 1 (or, in a build
    /// without the `app` feature, flies map 1 with the paper's hybrid waypoints).
    #[command(subcommand)]
    pub command: Option<Command>,
    /// No progress bars and no summary line on stderr (notes and errors are still written).
    #[arg(long, global = true)]
    pub quiet: bool,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Fly the mission through given waypoints and print the figures.
    Fly(fly::FlyArgs),
    /// Plan a path with one optimiser and print it.
    Plan(plan::PlanArgs),
    /// Export a plan as an autopilot mission (QGroundControl .plan, QGC WPL 110) or its reference as CSV.
    Export(export::ExportArgs),
    /// Plan and fly every map x algorithm x seed, with statistics and the paper's figures.
    Reproduce(reproduce::ReproduceArgs),
    /// Map tools: `maps generate` writes seeded benchmark maps with measured difficulty.
    #[command(subcommand)]
    Maps(maps::MapsCommand),
    /// Join the records files of a sharded `reproduce` or `report` into the files one unsharded run writes.
    Merge(reproduce::MergeArgs),
    /// Fly one plan under many noise and wind seeds: clearance spread, P(collision), the margin needed.
    Robust(robust::RobustArgs),
    /// Render a stage off-screen to a PNG (software rendering works; no window needed).
    #[cfg(feature = "render")]
    Screenshot(screenshot::ScreenshotArgs),
    /// Print benchmark figures (medians).
    Bench(bench::BenchArgs),
    /// Write the JSON Schemas of the JSON outputs (or check the committed ones).
    #[cfg(feature = "schema")]
    Schema(outputs::SchemaArgs),
    /// Write the command-line reference (Markdown) from these definitions (or check the committed one).
    #[command(hide = true)]
    Reference(ReferenceArgs),
    /// Plan and fly every map x algorithm x seed and write tables, statistics, plots and renders.
    #[cfg(feature = "report")]
    Report(report::ReportArgs),
    /// Open the interactive window on map 1 (the default without a command).
    #[cfg(feature = "app")]
    App(AppArgs),
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    progress::set_quiet(cli.quiet);
    match cli.command {
        Some(Command::Fly(args)) => fly::run(&args),
        Some(Command::Plan(args)) => plan::run(&args),
        Some(Command::Export(args)) => export::run(&args),
        Some(Command::Reproduce(args)) => reproduce::run(&args),
        Some(Command::Robust(args)) => robust::run(&args),
        Some(Command::Merge(args)) => reproduce::run_merge(&args),
        Some(Command::Maps(cmd)) => maps::run(&cmd),
        #[cfg(feature = "render")]
        Some(Command::Screenshot(args)) => screenshot::run(&args),
        Some(Command::Bench(args)) => bench::run(&args),
        #[cfg(feature = "schema")]
        Some(Command::Schema(args)) => outputs::run_schema(&args),
        Some(Command::Reference(args)) => run_reference(&args),
        #[cfg(feature = "report")]
        Some(Command::Report(args)) => report::run(&args),
        #[cfg(feature = "app")]
        Some(Command::App(args)) => open_window(&args),
        #[cfg(feature = "app")]
        None => open_window(&AppArgs {
            size: "1400x900".into(),
            autoplan: false,
            bench_frames: None,
            tab: "convergence".into(),
            live_scenario: None,
            map: None,
        }),
        #[cfg(not(feature = "app"))]
        None => fly::run(&fly::FlyArgs::default_demo()),
    }
}

/// Arguments of `reference`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReferenceArgs {
    /// The Markdown file.
    #[arg(long, default_value = "docs/reference/cli.md")]
    pub out: std::path::PathBuf,
    /// Write nothing: fail if the file differs from what these definitions give.
    #[arg(long)]
    pub check: bool,
}

/// The command-line reference as Markdown: every command, option and default.
pub fn reference_markdown() -> String {
    let options = clap_markdown::MarkdownOptions::new()
        .title("Command-line reference".into())
        .show_footer(false);
    let body = clap_markdown::help_markdown_custom::<Cli>(&options);
    format!(
        "<!-- Generated by `quadplan reference` from the clap definitions in src/cli; do not edit. \
         A test fails when it drifts from the code. -->\n\n{body}"
    )
}

fn run_reference(args: &ReferenceArgs) -> anyhow::Result<()> {
    let text = reference_markdown();
    if args.check {
        let committed = std::fs::read_to_string(&args.out).unwrap_or_default();
        anyhow::ensure!(
            committed == text,
            "{} differs from the command-line definitions: run `quadplan reference` and commit it",
            args.out.display()
        );
        return Ok(());
    }
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    quadplan::fsio::write_atomic(&args.out, text.as_bytes())
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", args.out.display()))
}

/// Arguments of `app`.
#[cfg(feature = "app")]
#[derive(Debug, Clone, clap::Args)]
pub struct AppArgs {
    /// Window size in points, WIDTHxHEIGHT.
    #[arg(long, default_value = "1400x900")]
    pub size: String,
    /// Press Plan as soon as the window opens.
    #[arg(long)]
    pub autoplan: bool,
    /// Frame-time benchmark: press Plan, record this many flight-playback
    /// frames, print medians and 95th percentiles, and close.
    #[arg(long)]
    pub bench_frames: Option<usize>,
    /// The bottom panel's tab at start: convergence, tracking, metrics or robustness.
    #[arg(long, default_value = "convergence")]
    pub tab: String,
    /// Replay a live flight saved from the app (Save live flight), live in
    /// the window: its obstacles move when they were dragged, and the
    /// vehicle replans as it did.
    #[arg(long)]
    pub live_scenario: Option<std::path::PathBuf>,
    /// Open on this map file instead of map 1 (TOML, see maps/README.md).
    #[arg(long)]
    pub map: Option<std::path::PathBuf>,
}

#[cfg(feature = "app")]
fn open_window(args: &AppArgs) -> anyhow::Result<()> {
    let (w, h) = screenshot::parse_size(&args.size)?;
    let live_scenario = match &args.live_scenario {
        Some(path) => {
            let text =
                quadplan::fsio::read_text(path).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
            let s = quadplan::sim::replan::live::LiveScenario::parse(&text)
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
            Some((s, path.display().to_string()))
        }
        None => None,
    };
    let map = match &args.map {
        Some(path) => {
            let radius_m = quadplan::model::VehicleParams::default().uav_radius_m();
            let map = quadplan::planning::Map::load(path, radius_m)?;
            Some((map, path.display().to_string()))
        }
        None => None,
    };
    quadplan::app::run_native(quadplan::app::WindowOptions {
        live_scenario,
        map,
        size: [w as f32, h as f32],
        autoplan: args.autoplan,
        bench_frames: args.bench_frames,
        tab: quadplan::app::BottomTab::from_name(&args.tab).map_err(|e| anyhow::anyhow!("--tab: {e}"))?,
    })
    .map_err(|e| {
        anyhow::anyhow!(
            "cannot open the window: {e}\n\
             Without a display the headless commands work: `quadplan plan`, `quadplan fly`, \
             `quadplan screenshot --out shot.png` (software rendering), `quadplan report`; \
             `quadplan --help` lists them all"
        )
    })
}
