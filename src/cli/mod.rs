//! Headless commands: `fly`, `plan`, `reproduce` and `bench`.
//!
//! The binary edge: parses arguments with clap, loads files, calls the pure
//! core, prints JSON or a table. Errors are `anyhow` with the file or field named.

pub mod bench;
pub mod fly;
pub mod plan;
pub mod reproduce;
#[cfg(feature = "render")]
pub mod screenshot;

use clap::{Parser, Subcommand};

/// quadplan: plan and fly a quadcopter payload hold-and-release mission.
#[derive(Debug, Parser)]
#[command(name = "quadplan", version, about)]
pub struct Cli {
    /// What to do; without a command, opens the window on map 1 (or, in a build
    /// without the `app` feature, flies map 1 with the paper's hybrid waypoints).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Fly the mission through given waypoints and print the figures.
    Fly(fly::FlyArgs),
    /// Plan a path with one optimiser and print it.
    Plan(plan::PlanArgs),
    /// Plan and fly every map x algorithm x seed, with statistics and the paper's figures.
    Reproduce(reproduce::ReproduceArgs),
    /// Render a stage off-screen to a PNG (software rendering works; no window needed).
    #[cfg(feature = "render")]
    Screenshot(screenshot::ScreenshotArgs),
    /// Print benchmark figures (medians).
    Bench(bench::BenchArgs),
    /// Open the interactive window on map 1 (the default without a command).
    #[cfg(feature = "app")]
    App,
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Some(Command::Fly(args)) => fly::run(&args),
        Some(Command::Plan(args)) => plan::run(&args),
        Some(Command::Reproduce(args)) => reproduce::run(&args),
        #[cfg(feature = "render")]
        Some(Command::Screenshot(args)) => screenshot::run(&args),
        Some(Command::Bench(args)) => bench::run(&args),
        #[cfg(feature = "app")]
        Some(Command::App) | None => {
            quadplan::app::run_native().map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))
        }
        #[cfg(not(feature = "app"))]
        None => fly::run(&fly::FlyArgs::default_demo()),
    }
}
