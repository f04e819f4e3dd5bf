#![cfg(feature = "render")]
//! `quadplan screenshot` end to end on the software adapter.

use std::process::Command;

fn quadplan(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_quadplan"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("binary runs")
}

fn dir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("quadplan-shot-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn screenshot_writes_a_png_of_the_requested_size() {
    let out = dir().join("flight.png");
    let o = quadplan(&[
        "screenshot",
        "--map",
        "maps/map3.toml",
        "--stage",
        "flight",
        "--size",
        "320x200",
        "--time",
        "30",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (320, 200));
}

fn fails_without_file(args: &[&str], out: &std::path::Path, needle: &str) {
    let mut all: Vec<&str> = args.to_vec();
    let out_s = out.to_str().unwrap().to_string();
    all.extend(["--out", &out_s]);
    let o = quadplan(&all);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{all:?} should fail");
    assert!(err.contains(needle), "{all:?}: {err:?} lacks {needle:?}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.exists(), "{} must not be left behind", out.display());
    let leftovers: Vec<_> = std::fs::read_dir(out.parent().unwrap())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

#[test]
fn bad_screenshot_input_is_a_named_error_and_leaves_no_file() {
    let d = dir();
    let out = d.join("bad.png");
    fails_without_file(&["screenshot", "--stage", "sideways"], &out, "unknown stage");
    fails_without_file(&["screenshot", "--size", "0x100"], &out, "16..=8192");
    fails_without_file(&["screenshot", "--size", "100000x100"], &out, "16..=8192");
    fails_without_file(&["screenshot", "--size", "wide"], &out, "WIDTHxHEIGHT");
    fails_without_file(&["screenshot", "--camera", "1,2"], &out, "three numbers");
    fails_without_file(&["screenshot", "--map", "maps/none.toml"], &out, "maps/none.toml");
    let missing_dir = d.join("no/such/dir/shot.png");
    let o = quadplan(&[
        "screenshot",
        "--stage",
        "scene",
        "--size",
        "64x64",
        "--out",
        missing_dir.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot write"));
    assert!(!missing_dir.exists());
}
