//! `quadplan report`: the files it writes, at least 8 real PNGs, statistics
//! that match a recomputation from results.json, and the same report for the
//! same seeds.
#![cfg(feature = "report")]

use std::path::Path;
use std::process::Command;

use serde_json::Value;

/// The small report every test here runs: 3 seeds, a 10 x 20 budget, 2 robustness flights per plan.
const SMALL_REPORT: [&str; 9] = [
    "report",
    "--runs",
    "3",
    "--agents",
    "10",
    "--iters",
    "20",
    "--robust-flights",
    "2",
];

fn report(out: &Path) {
    let status = Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(SMALL_REPORT)
        .arg("--out")
        .arg(out)
        .output()
        .expect("run quadplan");
    assert!(
        status.status.success(),
        "report failed: {}",
        String::from_utf8_lossy(&status.stderr)
    );
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("quadplan-report-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn report_writes_tables_plots_and_consistent_statistics() {
    let out = tmp("a");
    report(&out);
    for f in ["index.md", "index.html", "results.json", "results.csv"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let pngs: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "png"))
        .collect();
    assert!(pngs.len() >= 8, "{} PNGs", pngs.len());
    for p in &pngs {
        let img = image::open(p.path()).expect("a readable PNG");
        assert!(img.width() >= 800 && img.height() >= 600, "{:?}", p.path());
        // Not blank: a plot or render has many colours.
        let rgb = img.to_rgb8();
        let mut colours: Vec<[u8; 3]> = rgb.pixels().map(|p| p.0).collect();
        colours.sort();
        colours.dedup();
        assert!(colours.len() > 50, "{:?} has {} colours", p.path(), colours.len());
    }
    let md = std::fs::read_to_string(out.join("index.md")).unwrap();
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    for png in &pngs {
        let name = png.file_name().into_string().unwrap();
        assert!(md.contains(&name) && html.contains(&name), "{name} not embedded");
    }
    assert!(md.contains("Wilcoxon") && md.contains("Best waypoints on map3"));

    let data: Value = serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let results = data["results"].as_array().unwrap();
    assert_eq!(results.len(), 3 * 5 * 3, "maps x algorithms x seeds");
    // The findings, the gap to the stored best-known paths and the translation test.
    assert!(md.contains("## Findings") && md.contains("median vs best known"));
    let translation = data["translation"].as_array().unwrap();
    assert_eq!(translation.len(), 3 * 5 * 2, "maps x algorithms x offsets");
    for t in translation {
        assert!(t["median_moved_m"].as_f64().unwrap() > 29.0, "{t}");
        let label = format!("| {} | {} |", t["map"].as_str().unwrap(), t["algo"].as_str().unwrap());
        assert!(md.contains(&label), "{label} in the translation table");
    }
    // The robustness section: every map x algorithm, 3 plans x 2 flights each, a CDF per map.
    let robust = data["robustness"].as_array().unwrap();
    assert_eq!(robust.len(), 3 * 5);
    for r in robust {
        assert_eq!(r["robustness"]["flights"], 6, "{r}");
        assert_eq!(r["min_clearances_m"].as_array().unwrap().len(), 6);
        let p = &r["robustness"]["collision"];
        let cell = format!(
            "{:.3} [{:.3}, {:.3}]",
            p["estimate"].as_f64().unwrap(),
            p["ci95_lo"].as_f64().unwrap(),
            p["ci95_hi"].as_f64().unwrap()
        );
        assert!(md.contains(&cell), "{cell} in the tables");
    }
    assert!(md.contains("## Robustness under the moderate wind preset"));
    for m in ["map1", "map2", "map3"] {
        assert!(md.contains(&format!("robust_clearance_cdf_{m}.png")));
    }
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + results.len());
    // Recompute every test from the per-run figures.
    let column = |map: &str, algo: &str, metric: &str| -> Vec<f64> {
        let mut rows: Vec<&Value> = results
            .iter()
            .filter(|r| r["map"] == map && r["algo"] == algo)
            .collect();
        rows.sort_by_key(|r| r["seed"].as_u64());
        // Flight figures sit in each record's "flight" object.
        rows.iter()
            .map(|r| r[metric].as_f64().or_else(|| r["flight"][metric].as_f64()).unwrap())
            .collect()
    };
    let comparisons = data["comparisons"].as_array().unwrap();
    assert_eq!(
        comparisons.len(),
        3 * 4 * 2,
        "maps x (algorithms but the hybrid) x metrics"
    );
    for c in comparisons {
        let (map, algo, metric) = (
            c["map"].as_str().unwrap(),
            c["algo"].as_str().unwrap(),
            c["metric"].as_str().unwrap(),
        );
        // The p-value's arithmetic is checked against SciPy in stats.rs; here,
        // that the report paired the right columns: W+ by a rank sum written
        // in this test, and the p-value shown is the one stored.
        let (w_plus, n) = signed_rank_sum(&column(map, algo, metric), &column(map, "hho-gwo", metric));
        let t = &c["test"];
        assert_eq!(t["w_plus"].as_f64().unwrap(), w_plus, "{map} {algo} {metric}");
        assert_eq!(t["n"].as_u64().unwrap() as usize, n);
        let w_minus = t["w_minus"].as_f64().unwrap();
        assert_eq!(w_plus + w_minus, (n * (n + 1)) as f64 / 2.0);
        let p = t["p_value"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&p), "{p}");
        assert!(md.contains(&format!("{:.4}", p)));
    }
    // The tracking summary in the table is the mean over seeds of results.json.
    let errs = column("map1", "hho-gwo", "mean_error_m");
    let mean = errs.iter().sum::<f64>() / errs.len() as f64;
    assert!(md.contains(&format!("{mean:.3}")), "mean error {mean:.3} in index.md");
    let _ = std::fs::remove_dir_all(&out);
}

fn quadplan(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(args)
        .output()
        .expect("run quadplan")
}

/// Every file of a folder, by name, with its bytes.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| (e.file_name().into_string().unwrap(), std::fs::read(e.path()).unwrap()))
        .collect();
    v.sort();
    v
}

#[test]
fn a_report_in_two_shards_merged_is_the_same_report() {
    let (a, b, d) = (tmp("b"), tmp("c"), tmp("shards"));
    report(&a);
    std::fs::create_dir_all(&d).unwrap();
    let shard_files: Vec<String> = (0..2)
        .map(|k| d.join(format!("{k}.jsonl")).display().to_string())
        .collect();
    for (k, file) in shard_files.iter().enumerate() {
        let shard = format!("{k}/2");
        let mut args = SMALL_REPORT.to_vec();
        args.extend(["--shard", &shard, "--json", file]);
        let o = quadplan(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let o = quadplan(&["merge", &shard_files[0], &shard_files[1], "--out", b.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The report holds no clock readings: every file, the PNGs included, is identical.
    let (fa, fb) = (files(&a), files(&b));
    assert_eq!(
        fa.iter().map(|f| &f.0).collect::<Vec<_>>(),
        fb.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    assert!(fa.iter().any(|f| f.0 == "records.jsonl"));
    for ((name, x), (_, y)) in fa.iter().zip(&fb) {
        assert!(
            x == y,
            "{name} differs between the unsharded report and the merged shards"
        );
    }
    // Merging into the existing folder needs --force, like the report itself.
    let again = quadplan(&["merge", &shard_files[0], &shard_files[1], "--out", b.to_str().unwrap()]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    for p in [&a, &b, &d] {
        let _ = std::fs::remove_dir_all(p);
    }
}
#[test]
fn an_existing_report_is_replaced_only_with_force() {
    let out = tmp("e");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(["report", "--runs", "2", "--agents", "10", "--iters", "20", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine",
        "untouched"
    );
    let o = Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args([
            "report", "--runs", "2", "--agents", "10", "--iters", "20", "--force", "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        out.join("index.md").is_file() && !out.join("notes.txt").exists(),
        "replaced whole"
    );
    // Nothing left beside it: no staging or old folder.
    let parent = out.parent().unwrap();
    let stem = out.file_name().unwrap().to_string_lossy().into_owned();
    let leftovers: Vec<_> = std::fs::read_dir(parent)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(&format!("{stem}.old")))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_arguments_are_refused_with_a_message() {
    let out = tmp("d");
    let o = Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(["report", "--runs", "0", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--runs"));
    let o = Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(["report", "--runs", "2", "--agents", "0", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("agents"));
}

/// W+ of the paired differences a - b (zeros dropped, average ranks for ties)
/// and the number of non-zero differences, by direct counting.
fn signed_rank_sum(a: &[f64], b: &[f64]) -> (f64, usize) {
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).filter(|d| *d != 0.0).collect();
    let rank = |v: f64| {
        let below = d.iter().filter(|e| e.abs() < v.abs()).count() as f64;
        let equal = d.iter().filter(|e| e.abs() == v.abs()).count() as f64;
        below + (equal + 1.0) / 2.0
    };
    (
        d.iter().filter(|v| **v > 0.0).map(|v| rank(*v)).sum::<f64>() + 0.0,
        d.len(),
    )
}

#[test]
fn suite_report_ranks_the_algorithms_across_the_generated_maps() {
    let out = tmp("suite");
    let o = Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args([
            "report",
            "--suite",
            "maps/suite",
            "--runs",
            "1",
            "--agents",
            "10",
            "--iters",
            "20",
            "--out",
        ])
        .arg(&out)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let data: Value = serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let maps = data["maps"].as_array().unwrap();
    assert_eq!(maps.len(), 30);
    // Mean ranks, recomputed here from the per-map ranks, and their sum k (k + 1) / 2.
    let k = data["algorithms"].as_array().unwrap().len();
    let mean_ranks: Vec<f64> = data["friedman"]["mean_ranks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    for (a, mean) in mean_ranks.iter().enumerate() {
        let sum: f64 = maps.iter().map(|m| m["rank"][a].as_f64().unwrap()).sum();
        assert!((sum / 30.0 - mean).abs() < 1e-12);
    }
    assert!((mean_ranks.iter().sum::<f64>() - (k * (k + 1)) as f64 / 2.0).abs() < 1e-9);
    // Nemenyi's CD for k = 5, N = 30: 2.728 sqrt(30 / 180) (Demšar 2006, Table 5a).
    let cd = data["critical_difference"].as_f64().unwrap();
    assert!((cd - 2.728 * (30.0f64 / 180.0).sqrt()).abs() < 1e-9, "{cd}");
    let p = data["friedman"]["p_value"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&p));
    let md = std::fs::read_to_string(out.join("index.md")).unwrap();
    assert!(md.contains("Friedman chi-square") && md.contains("cd_diagram.png"));
    let img = image::open(out.join("cd_diagram.png")).unwrap().to_rgb8();
    let mut colours: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    colours.sort();
    colours.dedup();
    assert!(colours.len() > 50, "the diagram is drawn");
    // Fewer than two maps cannot be ranked, and nothing is written.
    let one = tmp("suite-one");
    std::fs::create_dir_all(&one).unwrap();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("maps/map1.toml"),
        one.join("map1.toml"),
    )
    .unwrap();
    let bad_out = tmp("suite-bad");
    let o = Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(["report", "--suite"])
        .arg(&one)
        .arg("--out")
        .arg(&bad_out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("at least 2 map files"));
    assert!(!bad_out.exists());
}
