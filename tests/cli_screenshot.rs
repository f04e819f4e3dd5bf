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

#[test]
fn path_screenshot_shows_the_obstacles_where_they_project_and_a_drawn_path() {
    use quadplan::model::VehicleParams;
    use quadplan::planning::Map;
    use quadplan::scene::{OrbitCamera, map_extent};
    let out = dir().join("path.png");
    let (w, h) = (480u32, 300u32);
    let o = quadplan(&[
        "screenshot",
        "--map",
        "maps/map3.toml",
        "--stage",
        "path",
        "--size",
        "480x300",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = image::open(&out).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (w, h));
    let r_uav = VehicleParams::default().uav_radius_m();
    let map = Map::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("maps/map3.toml"),
        r_uav,
    )
    .unwrap();
    let (lo, hi) = map_extent(&map);
    let cam = OrbitCamera::framing(lo, hi);
    let px = |x: i32, y: i32| *img.get_pixel(x.clamp(0, w as i32 - 1) as u32, y.clamp(0, h as i32 - 1) as u32);
    // The obstacles' colour (translucent red over the light background) at
    // each obstacle's projected centre, within 3 pixels.
    let reddish = |p: image::Rgba<u8>| i32::from(p[0]) - i32::from(p[1]) > 25 && i32::from(p[0]) - i32::from(p[2]) > 25;
    for (i, ob) in map.obstacles.iter().enumerate() {
        let (x, y) = cam
            .project_px(ob.center_m.as_vec3(), w, h)
            .expect("in front of the camera");
        let (x, y) = (x.round() as i32, y.round() as i32);
        let hit = (-3..=3).any(|dx| (-3..=3).any(|dy| reddish(px(x + dx, y + dy))));
        assert!(hit, "obstacle {} at ({x},{y}) is {:?}", i + 1, px(x, y));
    }
    // The background in the corners, and the planned path drawn: a few
    // hundred pixels of the path's blue, which nothing else in the scene uses.
    for (x, y) in [(2, 2), (w as i32 - 3, 2)] {
        let p = px(x, y);
        assert!(p[0] >= 240 && p[1] >= 240 && p[2] >= 240, "corner ({x},{y}) is {p:?}");
    }
    let blue = img.pixels().filter(|p| i32::from(p[2]) - i32::from(p[0]) > 60).count();
    assert!(
        blue >= 250,
        "only {blue} path-blue pixels (the scene without a path has about 70)"
    );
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
    // A folder that does not exist yet is made (as the guides' `--out out/x.png`)...
    let missing_dir = d.join("no/such/dir/shot.png");
    let shot = |out: &std::path::Path| {
        quadplan(&[
            "screenshot",
            "--stage",
            "scene",
            "--size",
            "64x64",
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let o = shot(&missing_dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(missing_dir.is_file());
    // ...but a path through a file cannot be, and is a named error.
    let through_file = d.join("no/such/dir/shot.png/inner.png");
    let o = shot(&through_file);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot write"));
    assert!(!through_file.exists());
}
