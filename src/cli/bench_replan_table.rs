//! `quadplan bench replan`'s table: the variants over all scenarios, then
//! each family's success per speed band.

use super::bench_replan::BenchReplanJson;

/// Prints `v` as tables.
pub fn print_table(v: &BenchReplanJson) -> anyhow::Result<()> {
    let ms = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.2}"));
    outln!(
        "bench replan: {} scenarios ({}; maps 1-3, the recommended plan, obstacles at {}-{} m/s \
         instantaneous), {} flights each, {:.0} s",
        v.scenarios,
        v.family.map_or("every family in turn", |f| f.name()),
        v.speed_range_m_s.0,
        v.speed_range_m_s.1,
        v.variants.len(),
        v.wall_s
    );
    outln!(
        "  {:<9} {:>8} {:>10} {:>26} {:>5} {:>9} {:>8} {:>10} {:>9} {:>16}",
        "",
        "success",
        "p5 clear",
        "replan ms p50 / p95 / p99",
        "late",
        "stops/run",
        "adopted",
        "join jump",
        "overhead",
        "stopped (t/r/past)"
    );
    for x in &v.variants {
        outln!(
            "  {:<9} {:>7.1}% {:>8.3} m {:>26} {:>5} {:>9.3} {:>8.1} {:>10.1e} {:>9} {:>16}",
            x.name,
            100.0 * x.success_rate,
            x.clearance_p5_m,
            format!(
                "{} / {} / {}",
                ms(x.latency_ms.p50),
                ms(x.latency_ms.p95),
                ms(x.latency_ms.p99)
            ),
            x.late,
            x.stops_per_run,
            x.adopted_per_encounter_median,
            x.max_join_jump,
            x.flight_time_overhead_pct_median
                .map_or("-".to_string(), |o| format!("{o:+.1}%")),
            format!("{} / {} / {}", x.stopped_timeout, x.stopped_replan_limit, x.past_bound)
        );
    }
    outln!("  success by family and obstacle speed (m/s; p5 clearance):");
    for f in &v.families {
        outln!("  {} ({} scenarios)", f.family.name(), f.runs);
        for x in &f.variants {
            let bands: Vec<String> = x
                .bands
                .iter()
                .map(|b| {
                    if b.runs == 0 {
                        format!("{}-{}:      - of 0", b.min_m_s, b.max_m_s)
                    } else {
                        format!(
                            "{}-{}: {:5.1}% of {}",
                            b.min_m_s,
                            b.max_m_s,
                            100.0 * b.success_rate,
                            b.runs
                        )
                    }
                })
                .collect();
            outln!(
                "    {:<9} {:5.1}% {:6.3} m   {}",
                x.name,
                100.0 * x.success_rate,
                x.clearance_p5_m,
                bands.join("   ")
            );
        }
    }
    Ok(())
}
