//! `quadplan bench`: benchmark figures printed as medians (not timed tests).

use std::time::Instant;

use anyhow::Result;

use quadplan::control::SensorNoise;
use quadplan::model::VehicleParams;
use quadplan::planning::Map;
use quadplan::sim::{FlightConfig, fly_mission};

/// Arguments of `bench`.
#[derive(Debug, Clone, clap::Args)]
pub struct BenchArgs {
    /// Which benchmark.
    #[arg(value_enum, default_value_t = BenchKind::Flight)]
    pub kind: BenchKind,
    /// Repetitions; the median is reported.
    #[arg(long, default_value_t = 21)]
    pub runs: usize,
}

/// Available benchmarks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchKind {
    /// The paper's map-1 hybrid mission at 1 kHz with control, sensors and filters.
    Flight,
}

/// Median and spread of a list of durations (ms).
pub fn summarize_ms(mut samples: Vec<f64>) -> (f64, f64, f64) {
    samples.sort_by(f64::total_cmp);
    let n = samples.len();
    if n == 0 {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let median = if n % 2 == 1 {
        samples[n / 2]
    } else {
        0.5 * (samples[n / 2 - 1] + samples[n / 2])
    };
    (median, samples[0], samples[n - 1])
}

/// Runs `bench`.
pub fn run(args: &BenchArgs) -> Result<()> {
    anyhow::ensure!(args.runs >= 1, "--runs must be at least 1");
    match args.kind {
        BenchKind::Flight => bench_flight(args.runs),
    }
}

fn bench_flight(runs: usize) -> Result<()> {
    let vehicle = VehicleParams::default();
    let map = Map::builtin(1, vehicle.uav_radius_m())?;
    let wps = map
        .paper_result("hho-gwo")
        .map(|p| p.waypoints_m.clone())
        .unwrap_or_default();
    let cfg = FlightConfig {
        noise: SensorNoise::DEFAULT,
        ..FlightConfig::default()
    };
    // Warm-up (page faults, caches).
    let first = fly_mission(&vehicle, &map, &wps, &cfg)?;
    let steps = (first.mission_time_s / cfg.dt_s).round();
    let mut times = Vec::with_capacity(runs);
    for seed in 0..runs as u64 {
        let cfg = FlightConfig { seed, ..cfg.clone() };
        let t0 = Instant::now();
        let r = fly_mission(&vehicle, &map, &wps, &cfg)?;
        times.push(t0.elapsed().as_secs_f64() * 1e3);
        std::hint::black_box(r);
    }
    let (median, min, max) = summarize_ms(times);
    println!(
        "flight: map 1 hybrid waypoints, {:.1} s mission, {steps} steps at {:.0} Hz, sensors + Kalman + cascade, one thread",
        first.mission_time_s,
        1.0 / cfg.dt_s
    );
    println!(
        "  runs {runs}: median {median:.2} ms (min {min:.2}, max {max:.2}), {:.0} x real time, {:.0} ns/step",
        first.mission_time_s * 1e3 / median,
        median * 1e6 / steps
    );
    Ok(())
}
