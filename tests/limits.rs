//! Every limit the file formats' reference states is the one the parser
//! enforces: for each, a value on the limit is accepted and one just past
//! it is refused, with the field named: maps, wind, live scenarios, the
//! replan period, vehicle and spec files (docs/reference/file-formats.md,
//! docs/how-to/missions-and-logs.md, docs/how-to/replanning.md).

use quadplan::model::wind::WindConfig;
use quadplan::planning::Map;
use quadplan::sim::replan::ReplanConfig;
use quadplan::sim::replan::live::LiveScenario;

const UAV_RADIUS_M: f64 = 0.377;

fn read(path: &str) -> String {
    std::fs::read_to_string(format!("{}/{path}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// `accept` with `{}` replaced by the value on the limit reads, and by
/// the value past it is refused naming `field`.
fn both_sides(
    what: &str,
    template: &str,
    on: &str,
    past: &str,
    field: &str,
    parse: &dyn Fn(&str) -> quadplan::Result<()>,
) {
    let ok = template.replace("{}", on);
    if let Err(e) = parse(&ok) {
        panic!("{what} = {on} is within the documented limit but refused: {e}");
    }
    let bad = template.replace("{}", past);
    match parse(&bad) {
        Ok(()) => panic!("{what} = {past} is past the documented limit but accepted"),
        Err(e) => assert!(
            e.to_string().contains(field),
            "{what} = {past}: {e} does not name {field}"
        ),
    }
}

fn map(text: &str) -> quadplan::Result<()> {
    Map::from_toml(text, UAV_RADIUS_M).map(|_| ())
}

#[test]
fn map_limits() {
    let base = read("maps/map1.toml");
    let with = |extra: &str| format!("{base}\n{extra}\n");
    let bounds = base.replace("max_m = [16.0, 16.0, 20.0]", "max_m = [{}, 16.0, 20.0]");
    assert_ne!(bounds, base);
    let cases: Vec<(&str, String, &str, &str, &str)> = vec![
        ("a side of the bounds", bounds, "4998.0", "4998.01", "bounds"),
        (
            "an obstacle's coordinate",
            with("[[obstacles]]\ncenter_m = [{}, 0.0, 0.0]\nradius_m = 1.0"),
            "1e6",
            "1.000001e6",
            "obstacles[7].center_m",
        ),
        (
            "an obstacle's radius",
            with("[[obstacles]]\ncenter_m = [900.0, 0.0, 0.0]\nradius_m = {}"),
            "1e-9",
            "0.0",
            "obstacles[7].radius_m",
        ),
        (
            "geo.alt_m",
            with("[geo]\nlat_deg = 47.0\nlon_deg = 8.0\nalt_m = {}"),
            "9000.0",
            "9000.1",
            "geo.alt_m",
        ),
        (
            "geo.lat_deg",
            with("[geo]\nlat_deg = {}\nlon_deg = 8.0\nalt_m = 400.0"),
            "89.9",
            "90.1",
            "geo.lat_deg",
        ),
        (
            "geo.lon_deg",
            with("[geo]\nlat_deg = 47.0\nlon_deg = {}\nalt_m = 400.0"),
            "180.0",
            "180.1",
            "geo.lon_deg",
        ),
    ];
    let moving = |body: &str| {
        with(&format!(
            "[[moving_obstacles]]\ncenter_m = [-500.0, -500.0, 5.0]\n{body}"
        ))
    };
    let moving_cases: Vec<(&str, String, &str, &str, &str)> = vec![
        (
            "a moving obstacle's radius",
            moving("radius_m = {}"),
            "1e6",
            "1.0001e6",
            "moving_obstacles[0].radius_m",
        ),
        (
            "appear_s",
            moving("radius_m = 1.0\nappear_s = {}"),
            "3600.0",
            "3600.001",
            "moving_obstacles[0].appear_s",
        ),
        (
            "a velocity",
            moving("radius_m = 1.0\nmotion = { kind = \"velocity\", velocity_m_s = [{}, 0.0, 0.0] }"),
            "50.0",
            "50.01",
            "moving_obstacles[0].motion.velocity_m_s",
        ),
        (
            "a keyframe's time",
            moving(
                "radius_m = 1.0\nmotion = { kind = \"keyframes\", keyframes = [{ t_s = {}, center_m = [-500.0, -500.0, 5.0] }] }",
            ),
            "0.0",
            "-0.001",
            "moving_obstacles[0].motion.keyframes[0].t_s",
        ),
        (
            "a keyframe's centre",
            moving(
                "radius_m = 1.0\nmotion = { kind = \"keyframes\", keyframes = [{ t_s = 1.0, center_m = [{}, -500.0, 5.0] }] }",
            ),
            "-1e6",
            "-1.000001e6",
            "moving_obstacles[0].motion.keyframes[0].center_m",
        ),
        (
            "a circle's radius",
            moving(
                "radius_m = 1.0\nmotion = { kind = \"circle\", center_m = [-500.0, -500.0, 5.0], radius_m = {}, period_s = 1e6, phase_rad = 0.0 }",
            ),
            "1e6",
            "1.0001e6",
            "moving_obstacles[0].motion.radius_m",
        ),
        (
            "a circle's speed",
            moving(
                "radius_m = 1.0\nmotion = { kind = \"circle\", center_m = [-500.0, -500.0, 5.0], radius_m = 1.0, period_s = {}, phase_rad = 0.0 }",
            ),
            "0.12567",
            "0.1256",
            "moving_obstacles[0].motion.period_s",
        ),
    ];
    for (what, template, on, past, field) in cases.iter().chain(&moving_cases) {
        both_sides(what, template, on, past, field, &map);
    }
    // Counts: 256 obstacles and 256 keyframes, not one more.
    let obstacles = |n: usize| {
        (0..n).fold(base.clone(), |t, i| {
            format!(
                "{t}\n[[obstacles]]\ncenter_m = [{}.0, 900.0, 0.0]\nradius_m = 0.1\n",
                3 * i
            )
        })
    };
    assert!(map(&obstacles(256 - 7)).is_ok());
    assert!(map(&obstacles(257 - 7)).unwrap_err().to_string().contains("obstacles"));
    let keyframes = |n: usize| {
        let k: Vec<String> = (0..n)
            .map(|i| format!("{{ t_s = {i}.0, center_m = [-500.0, -500.0, 5.0] }}"))
            .collect();
        moving(&format!(
            "radius_m = 1.0\nmotion = {{ kind = \"keyframes\", keyframes = [{}] }}",
            k.join(", ")
        ))
    };
    assert!(map(&keyframes(256)).is_ok());
    assert!(map(&keyframes(257)).unwrap_err().to_string().contains("keyframes"));
}

#[test]
fn wind_limits() {
    let wind = |t: &str| WindConfig::from_toml(t).map(|_| ());
    for (what, template, on, past, field) in [
        (
            "the steady wind",
            "steady_m_s = [{}, 0.0, 0.0]",
            "100.0",
            "100.1",
            "wind.steady_m_s",
        ),
        (
            "W20",
            "turbulence = { wind_at_6m_m_s = {} }",
            "100.0",
            "100.1",
            "wind.turbulence.wind_at_6m_m_s",
        ),
        (
            "a gust's peak",
            "[[gusts]]\npeak_m_s = [{}, 0.0, 0.0]\nstart_s = 1.0\nduration_s = 1.0",
            "100.0",
            "100.1",
            "wind.gusts[0].peak_m_s",
        ),
        (
            "a gust's start",
            "[[gusts]]\npeak_m_s = [1.0, 0.0, 0.0]\nstart_s = {}\nduration_s = 1.0",
            "0.0",
            "-0.001",
            "wind.gusts[0].start_s",
        ),
        (
            "a gust's duration",
            "[[gusts]]\npeak_m_s = [1.0, 0.0, 0.0]\nstart_s = 1.0\nduration_s = {}",
            "1e-9",
            "0.0",
            "wind.gusts[0].duration_s",
        ),
    ] {
        both_sides(what, template, on, past, field, &wind);
    }
}

#[test]
fn live_scenario_limits() {
    let base = read("maps/live/map1-drag.toml");
    let scenario = |t: &str| LiveScenario::parse(t).map(|_| ());
    let cruise = base.replace("cruise_speed_m_s = 1.0", "cruise_speed_m_s = {}");
    both_sides(
        "the cruise speed",
        &cruise,
        "0.1",
        "0.0999",
        "flight.cruise_speed_m_s",
        &scenario,
    );
    both_sides(
        "the cruise speed",
        &cruise,
        "20.0",
        "20.01",
        "flight.cruise_speed_m_s",
        &scenario,
    );
    let prediction = base.replace("prediction = \"turn_rate\"", "prediction = \"{}\"");
    both_sides(
        "the prediction",
        &prediction,
        "constant_velocity",
        "oracle",
        "replan.prediction",
        &scenario,
    );
    let steady = base.replace("steady_m_s = [0.0, 0.0, 0.0]", "steady_m_s = [{}, 0.0, 0.0]");
    both_sides("the wind", &steady, "100.0", "nan", "flight.wind.steady_m_s", &scenario);
}

#[test]
fn replan_period_limits() {
    let period = |p: f64| {
        ReplanConfig {
            period_s: Some(p),
            ..ReplanConfig::default()
        }
        .validate()
    };
    assert!(period(0.05).is_ok() && period(3600.0).is_ok());
    for p in [0.0499, 3600.1, f64::NAN] {
        assert!(period(p).unwrap_err().to_string().contains("replan.period_s"), "{p}");
    }
}

#[test]
fn vehicle_limits() {
    let base = read("assets/quadcopter.toml");
    let vehicle = |t: &str| quadplan::model::VehicleParams::from_toml(t).map(|_| ());
    let field = |line: &str, key: &str| base.replacen(line, &format!("{key} = {{}}"), 1);
    for (what, line, key, on, past, name) in [
        (
            "the motor lag",
            "motor_time_constant_s = 0.02",
            "motor_time_constant_s",
            "0.005",
            "0.0049",
            "motor_time_constant_s",
        ),
        (
            "the motor lag",
            "motor_time_constant_s = 0.02",
            "motor_time_constant_s",
            "0.1",
            "0.1001",
            "motor_time_constant_s",
        ),
        (
            "the figure of merit",
            "figure_of_merit = 0.65",
            "figure_of_merit",
            "1.0",
            "1.0001",
            "figure_of_merit",
        ),
        (
            "the figure of merit",
            "figure_of_merit = 0.65",
            "figure_of_merit",
            "0.01",
            "0.0099",
            "figure_of_merit",
        ),
        (
            "the motor efficiency",
            "motor_efficiency = 0.80",
            "motor_efficiency",
            "1.0",
            "1.0001",
            "motor_efficiency",
        ),
        (
            "the rotor inertia",
            "rotor_inertia_kg_m2 = 6.0e-5",
            "rotor_inertia_kg_m2",
            "0.0",
            "-1e-9",
            "rotor_inertia_kg_m2",
        ),
        (
            "the payload",
            "payload_kg = 1.0",
            "payload_kg",
            "0.0",
            "-0.001",
            "payload_kg",
        ),
        (
            "the payload",
            "payload_kg = 1.0",
            "payload_kg",
            "2.0",
            "2.001",
            "payload_kg",
        ),
        (
            "the air density",
            "air_density_kg_m3 = 1.225",
            "air_density_kg_m3",
            "0.01",
            "0.0099",
            "air_density_kg_m3",
        ),
        (
            "the battery",
            "battery_energy_j = 399600.0",
            "battery_energy_j",
            "1.0",
            "0.99",
            "battery_energy_j",
        ),
        (
            "the motor efficiency",
            "motor_efficiency = 0.80",
            "motor_efficiency",
            "0.01",
            "0.0099",
            "motor_efficiency",
        ),
        (
            "the propeller",
            "propeller_radius_m = 0.127",
            "propeller_radius_m",
            "0.01",
            "0.0099",
            "propeller_radius_m",
        ),
    ] {
        let template = field(line, key);
        assert_ne!(template, base, "{line}");
        both_sides(what, &template, on, past, name, &vehicle);
    }
    let drag = base.replacen(
        "linear_n_s_per_m = [0.25, 0.25, 0.35]",
        "linear_n_s_per_m = [{}, 0.25, 0.35]",
        1,
    );
    both_sides("the drag", &drag, "0.0", "-0.001", "linear_n_s_per_m", &vehicle);
}

#[test]
fn spec_limits() {
    let spec = |t: &str| quadplan::experiment::Spec::from_toml(t).map(|_| ());
    let base = "maps = [\"maps/map1.toml\"]\nalgorithms = [\"pso\"]\nseeds = 1\nagents = 30\niterations = 10\n";
    let with = |line: &str, key: &str| base.replacen(line, &format!("{key} = {{}}"), 1);
    both_sides("seeds", &with("seeds = 1", "seeds"), "100000", "100001", "seeds", &spec);
    both_sides("seeds", &with("seeds = 1", "seeds"), "1", "0", "seeds", &spec);
    both_sides("agents", &with("agents = 30", "agents"), "2", "1", "agents", &spec);
    both_sides(
        "agents",
        &with("agents = 30", "agents"),
        "100000",
        "100001",
        "agents",
        &spec,
    );
    both_sides(
        "iterations",
        &with("iterations = 10", "iterations"),
        "1000000",
        "1000001",
        "iterations",
        &spec,
    );
    let flights = format!("{base}[robustness]\nwind = \"moderate\"\nflights = {{}}\n");
    both_sides("robustness.flights", &flights, "1000", "1001", "flights", &spec);
    let offsets = |n: usize| vec!["[1.0, 0.0, 0.0]"; n].join(", ");
    let translations = format!("{base}translations_m = [{{}}]\n");
    both_sides(
        "translations_m",
        &translations,
        &offsets(16),
        &offsets(17),
        "translations_m",
        &spec,
    );
    let far = format!("{base}translations_m = [[{{}}, 0.0, 0.0]]\n");
    both_sides("a translation", &far, "1e6", "1.000001e6", "translations_m", &spec);
}
