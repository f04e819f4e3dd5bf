//! `plan --objective spso` and `bench spso` from the command line: the JSON's
//! cost is the library's cost of its vector, its nodes the vector decoded;
//! the path found flies over the terrain without a collision; the bench
//! prints both objectives' tables with SPSO's own PSO; bad uses are refused.

use std::process::Command;

use quadplan::optim::Objective;
use quadplan::planning::spso::SpsoModel;

const SITE: &str = "maps/sites/spso-christmas-island.toml";

fn quadplan(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(args)
        .arg("--quiet")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    (out.status.success(), text)
}

#[test]
fn the_json_is_the_librarys_cost_of_its_vector_and_the_path_flies() {
    let spso = [
        "plan",
        "--objective",
        "spso",
        "--map",
        SITE,
        "--algo",
        "pso",
        "--agents",
        "500",
        "--iters",
        "200",
    ];
    let (ok, text) = quadplan(&[&spso[..], &["--json", "-"]].concat());
    assert!(ok, "{text}");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let vector: Vec<f64> = serde_json::from_value(v["vector"].clone()).unwrap();
    let bytes = std::fs::read("maps/sites/terrain/ChrismasTerrain.tif").unwrap();
    let model = SpsoModel::christmas_island_tiff(&bytes).unwrap();
    let cost = v["cost"].as_f64().unwrap();
    assert_eq!(cost, model.evaluate(&vector));
    assert!(cost.is_finite() && v["evaluations"] == 500 * 201, "{v}");
    let nodes: Vec<[f64; 3]> = serde_json::from_value(v["nodes"].clone()).unwrap();
    assert_eq!(nodes, model.decode(&vector).to_vec());
    let history: Vec<f64> = serde_json::from_value(v["convergence"].clone()).unwrap();
    assert!(history.windows(2).all(|w| w[1] <= w[0]) && *history.last().unwrap() == cost);
    // Flown at 5 m/s over the terrain: no collision, the clearances reported.
    let (ok, text) = quadplan(&[&spso[..], &["--fly-speed", "5"]].concat());
    assert!(ok, "{text}");
    assert!(text.contains("straight lines through its 12 points"), "{text}");
    let row = |name: &str| {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(name))
            .unwrap_or_else(|| panic!("{name}: {text}"));
        line.split_whitespace().last().unwrap().to_string()
    };
    assert_eq!(row("collided"), "no");
    assert!(row("min clearance (m)").parse::<f64>().unwrap() > 0.0);
    assert!(
        row("terrain clearance aloft (m)").parse::<f64>().unwrap() > 50.0,
        "SPSO flies 100-200 above the ground"
    );
}

#[test]
fn the_bench_prints_both_objectives_with_spsos_pso() {
    let (ok, text) = quadplan(&["bench", "spso", "--seeds", "1", "--algos", "pso"]);
    assert!(ok, "{text}");
    assert!(text.contains("SPSO's objective (5 J1 + J2 + 10 J3 + J4)") && text.contains("quadplan's objective J"));
    assert_eq!(
        text.lines()
            .filter(|l| l.trim_start().starts_with("SPSO's PSO"))
            .count(),
        2,
        "{text}"
    );
}

#[test]
fn bad_uses_are_refused_with_the_cause() {
    let (ok, text) = quadplan(&["plan", "--objective", "spso", "--map", "maps/map1.toml"]);
    assert!(
        !ok && text.contains("terrain") && text.contains("spso-christmas-island"),
        "{text}"
    );
    let (ok, text) = quadplan(&["plan", "--fly-speed", "5"]);
    assert!(
        !ok && text.contains("--fly-speed applies to --objective spso only"),
        "{text}"
    );
    let (ok, text) = quadplan(&[
        "plan",
        "--objective",
        "spso",
        "--map",
        SITE,
        "--algo",
        "pso",
        "--iters",
        "5",
        "--fly-speed",
        "500",
    ]);
    assert!(!ok && text.contains("cruise_speed_m_s"), "{text}");
}
