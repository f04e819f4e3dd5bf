//! Sharded sweeps: a spec run unsharded and in 3 shards merged gives the
//! same files, wall-clock fields aside; missing, duplicated, foreign and
//! truncated shards are named errors.

use std::path::{Path, PathBuf};
use std::process::Command;

fn quadplan(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("binary runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("quadplan-shard-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ok(o: std::process::Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn fails(o: std::process::Output, needle: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "should fail with {needle:?}");
    assert!(err.contains(needle), "{err:?} lacks {needle:?}");
    assert!(!err.contains("panicked"), "{err}");
}

/// The file with every wall-clock value (plan_ms, plan_ms_median) removed.
fn without_clock(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    if path.extension().is_some_and(|e| e == "csv") {
        // The clock is the last column of both CSV files.
        text.lines()
            .map(|l| l.rsplit_once(',').map_or(l, |(rest, _)| rest).to_string())
            .collect::<Vec<_>>()
            .join("\n")
    } else {
        text.lines()
            .filter(|l| !l.contains("plan_ms"))
            .collect::<Vec<_>>()
            .join("\n")
    }
}

#[test]
fn three_shards_merged_equal_the_unsharded_run() {
    let d = tmp("equal");
    let spec = d.join("spec.toml");
    std::fs::write(
        &spec,
        "maps = [\"maps/map1.toml\", \"maps/map2.toml\"]\nalgorithms = [\"pso\", \"hho-gwo\", \"cma-es\"]\n\
         seeds = 3\nagents = 10\niterations = 20\n",
    )
    .unwrap();
    let spec_s = spec.to_str().unwrap();
    let full = d.join("full");
    ok(quadplan(&[
        "reproduce",
        "--spec",
        spec_s,
        "--out",
        full.to_str().unwrap(),
    ]));
    let shards: Vec<PathBuf> = (0..3).map(|k| d.join(format!("shard{k}.jsonl"))).collect();
    for (k, path) in shards.iter().enumerate() {
        ok(quadplan(&[
            "reproduce",
            "--spec",
            spec_s,
            "--shard",
            &format!("{k}/3"),
            "--json",
            path.to_str().unwrap(),
        ]));
    }
    let merged = d.join("merged");
    let s: Vec<&str> = shards.iter().map(|p| p.to_str().unwrap()).collect();
    ok(quadplan(&[
        "merge",
        s[2],
        s[0],
        s[1],
        "--out",
        merged.to_str().unwrap(),
    ]));
    for file in ["records.csv", "rows.json", "rows.csv"] {
        let (a, b) = (full.join(file), merged.join(file));
        assert_eq!(without_clock(&a), without_clock(&b), "{file}");
        assert!(without_clock(&a).lines().count() > 2, "{file} has content");
    }
    assert_eq!(
        std::fs::read_to_string(full.join("records.csv"))
            .unwrap()
            .lines()
            .count(),
        1 + 2 * 3 * 3
    );

    // A missing shard, a shard given twice, a shard of another spec, a truncated line.
    let out = d.join("bad");
    let out_s = out.to_str().unwrap();
    fails(quadplan(&["merge", s[0], s[1], "--out", out_s]), "jobs missing");
    fails(
        quadplan(&["merge", s[0], s[1], s[2], s[1], "--out", out_s]),
        "appears twice",
    );
    let other = d.join("other.jsonl");
    ok(quadplan(&[
        "reproduce",
        "--maps",
        "maps/map1.toml",
        "--algos",
        "pso",
        "--runs",
        "1",
        "--agents",
        "10",
        "--iters",
        "20",
        "--shard",
        "0/1",
        "--json",
        other.to_str().unwrap(),
    ]));
    fails(
        quadplan(&["merge", s[0], s[1], s[2], other.to_str().unwrap(), "--out", out_s]),
        "another experiment",
    );
    // An interrupted shard (two complete records and half a line) resumes
    // to the same merged result; resuming another shard's file is refused.
    let text = std::fs::read_to_string(&shards[1]).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let cut = format!(
        "{}\n{}\n{}\n{}",
        lines[0],
        lines[1],
        lines[2],
        &lines[3][..lines[3].len() / 2]
    );
    let resumed = d.join("resumed.jsonl");
    std::fs::write(&resumed, cut).unwrap();
    let resume = |path: &Path, shard: &str| {
        quadplan(&[
            "reproduce",
            "--spec",
            spec_s,
            "--shard",
            shard,
            "--json",
            path.to_str().unwrap(),
            "--resume",
        ])
    };
    let o = resume(&resumed, "1/3");
    ok(o.clone());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("2 records kept"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let again = d.join("merged-resumed");
    ok(quadplan(&[
        "merge",
        s[0],
        resumed.to_str().unwrap(),
        s[2],
        "--out",
        again.to_str().unwrap(),
    ]));
    for file in ["records.csv", "rows.json", "rows.csv"] {
        assert_eq!(
            without_clock(&full.join(file)),
            without_clock(&again.join(file)),
            "{file} after --resume"
        );
    }
    fails(resume(&resumed, "2/3"), "not shard 2/3");
    let truncated = d.join("truncated.jsonl");
    let text = std::fs::read_to_string(&shards[1]).unwrap();
    std::fs::write(&truncated, &text[..text.len() - 40]).unwrap();
    fails(
        quadplan(&["merge", s[0], truncated.to_str().unwrap(), s[2], "--out", out_s]),
        "not a complete record",
    );
    assert!(!out.exists(), "a failed merge writes nothing");
}

#[test]
fn bad_shard_specs_are_named_errors() {
    for bad in ["4/3", "0/0", "x"] {
        fails(
            quadplan(&["reproduce", "--runs", "1", "--shard", bad, "--json", "/dev/null"]),
            "K/N",
        );
    }
    fails(quadplan(&["reproduce", "--runs", "1", "--shard", "0/2"]), "--json FILE");
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_between_jobs_and_leaves_a_file_that_resumes() {
    let d = tmp("sigint");
    let spec = d.join("spec.toml");
    std::fs::write(
        &spec,
        "maps = [\"maps/map1.toml\"]\nalgorithms = [\"pso\"]\nseeds = 60\nagents = 30\niterations = 500\n",
    )
    .unwrap();
    let file = d.join("shard.jsonl");
    let args = [
        "reproduce",
        "--spec",
        spec.to_str().unwrap(),
        "--shard",
        "0/1",
        "--json",
        file.to_str().unwrap(),
    ];
    let child = Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for the first records, then interrupt.
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(&file).map_or(0, |t| t.lines().count()) < 3 {
        assert!(t0.elapsed().as_secs() < 120, "no records appeared");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    let text = std::fs::read_to_string(&file).unwrap();
    let written = text.lines().count() - 1;
    if out.status.success() {
        // The sweep finished before the signal arrived: nothing to check.
        assert_eq!(written, 60);
        return;
    }
    assert!(err.contains("stopped by Ctrl-C"), "{err}");
    assert!(written < 60, "stopped early: {written} records");
    // Every line is a complete record, and --resume finishes the shard.
    let mut resume: Vec<&str> = args.to_vec();
    resume.push("--resume");
    ok(quadplan(&resume));
    let merged = d.join("merged");
    ok(quadplan(&[
        "merge",
        file.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]));
    assert_eq!(
        std::fs::read_to_string(merged.join("records.csv"))
            .unwrap()
            .lines()
            .count(),
        61
    );
}
