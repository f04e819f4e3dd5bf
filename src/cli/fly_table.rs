//! `quadplan fly`'s text output: the replans line by line with their
//! totals, and the table of the mission figures.

use quadplan::planning::Map;
use quadplan::sim::FlightReport;

use super::replan_args::ReplanJson;

/// The replans as lines, then their totals.
pub fn print_replans(r: &ReplanJson) -> anyhow::Result<()> {
    for m in &r.moves {
        outln!(
            "obstacle {} moved at {:6.2} s to [{:.2}, {:.2}, {:.2}]",
            m.obstacle,
            m.t_s,
            m.center_m.x,
            m.center_m.y,
            m.center_m.z
        );
    }
    for e in &r.events {
        outln!(
            "replan at {:6.2} s ({:<12}) join {:6.2} s at [{:.2}, {:.2}, {:.2}]: {:<7} {:5} evaluations {:6.2} ms",
            e.t_s,
            e.trigger,
            e.join_t_s,
            e.join_m[0],
            e.join_m[1],
            e.join_m[2],
            e.outcome,
            e.evaluations,
            e.wall_ms
        );
    }
    outln!(
        "{}: {} moving obstacles, {} replans ({} adopted, {} late), {} stops, moving clearance {:.3} m, completed {}{}",
        if r.enabled { "replanning" } else { "flown blind" },
        r.moving_obstacles,
        r.events.len(),
        r.adopted,
        r.late,
        r.stops,
        r.moving_clearance_m,
        r.completed,
        r.stopped_by
            .map(|s| format!(", stopped by {}", s.name()))
            .unwrap_or_default()
    );
    Ok(())
}

pub fn print_table(
    map: &Map,
    r: &FlightReport,
    beside: Option<&FlightReport>,
    uav_radius_m: f64,
) -> anyhow::Result<()> {
    let what = match beside {
        Some(_) => "the mission's straight lines beside the plan's spline",
        None => "flight through 9 waypoints",
    };
    print_titled(map, what, r, beside, uav_radius_m)
}

/// [`print_table`] under the title `what` (what was flown).
pub fn print_titled(
    map: &Map,
    what: &str,
    r: &FlightReport,
    beside: Option<&FlightReport>,
    uav_radius_m: f64,
) -> anyhow::Result<()> {
    outln!("{}: {what} (UAV radius {uav_radius_m:.3} m)", map.name);
    let rows = |r: &FlightReport| -> Vec<(&'static str, String)> {
        let mut rows = vec![
            ("total path (m, climb included)", format!("{:.2}", r.total_path_m)),
            ("mean tracking error, Eq. 52 (m)", format!("{:.3}", r.mean_error_m)),
            ("RMS tracking error (m)", format!("{:.3}", r.rmse_m)),
            ("max tracking error (m)", format!("{:.3}", r.max_error_m)),
            ("mission time (s)", format!("{:.2}", r.mission_time_s)),
            ("energy (kJ)", format!("{:.2}", r.energy_j / 1000.0)),
            (
                "energy efficiency, Eq. 53 (%)",
                format!("{:.2}", r.energy_efficiency_pct),
            ),
            ("motor-saturated steps", r.saturated_steps.to_string()),
            ("min clearance (m)", format!("{:.3}", r.min_clearance_m)),
            (
                if map.ground.is_some() {
                    "min height above terrain (m)"
                } else {
                    "min altitude (m)"
                },
                format!("{:.3}", r.min_altitude_m),
            ),
            (
                "collided",
                match &r.collision_cause {
                    Some(c) => format!("yes ({c})"),
                    None => "no".into(),
                },
            ),
            (
                "diverged",
                match &r.diverged {
                    Some(d) => format!("at {:.2} s: {}", d.t_s, d.cause),
                    None => "no".into(),
                },
            ),
            ("payload held at (s)", format!("{:.2}", r.hold_time_s)),
            ("payload released at (s)", format!("{:.2}", r.release_time_s)),
            (
                "wind speed mean / max (m/s)",
                format!("{:.2} / {:.2}", r.wind_mean_m_s, r.wind_max_m_s),
            ),
        ];
        if let Some(shape) = &r.closest_shape {
            rows.insert(9, ("closest shape", shape.to_string()));
        }
        if let Some(c) = r.terrain_clearance_m {
            rows.insert(11, ("terrain clearance aloft (m)", format!("{c:.3}")));
        }
        rows
    };
    match beside {
        Some(b) => {
            outln!("  {:<34} {:>12} {:>12}", "", "mission", "spline");
            for ((k, v), (_, w)) in rows(r).into_iter().zip(rows(b)) {
                outln!("  {k:<34} {v:>12} {w:>12}");
            }
        }
        None => {
            for (k, v) in rows(r) {
                outln!("  {k:<34} {v:>10}");
            }
        }
    }
    Ok(())
}
