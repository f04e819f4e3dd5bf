#![cfg(feature = "render")]
//! Rendering on the software adapter (lavapipe here and in CI): shader
//! validation, pixels checked where the geometry projects, one golden image.

use glam::Vec3;
use image::{Rgba, RgbaImage};
use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::{Map, ObjectiveWeights, PlanningProblem, plan};
use quadplan::render::offscreen::OFFSCREEN_FORMAT;
use quadplan::render::{GpuContext, OffscreenTarget, SceneRenderer};
use quadplan::scene::compose::{path_frame, scene_frame};
use quadplan::scene::{DrawData, OrbitCamera, map_extent};

#[test]
fn composed_shaders_validate_with_naga_and_share_one_prelude() {
    use quadplan::render::meshes::MESH_WGSL;
    use quadplan::render::renderer::{LINE_WGSL, PRELUDE_WGSL, SPHERE_WGSL};
    for (name, src) in [("sphere", SPHERE_WGSL), ("line", LINE_WGSL), ("mesh", MESH_WGSL)] {
        assert!(src.starts_with(PRELUDE_WGSL), "{name}: the prelude comes first");
        let module = naga::front::wgsl::parse_str(src).unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
            .validate(&module)
            .unwrap_or_else(|e| panic!("{name}: {e:?}"));
        for entry in ["vs_main", "fs_main"] {
            assert!(
                module.entry_points.iter().any(|e| e.name == entry),
                "{name}: no {entry}"
            );
        }
        // The camera block and the sRGB encode exist once, in the prelude.
        assert_eq!(src.matches("struct Camera").count(), 1, "{name}");
        assert_eq!(src.matches("fn to_target").count(), 1, "{name}");
    }
    // Every .wgsl file in shaders/ is the prelude or one of the composed pipelines.
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/shaders");
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".wgsl"))
        .collect();
    files.sort();
    assert_eq!(
        files,
        ["compose.wgsl", "line.wgsl", "mesh.wgsl", "prelude.wgsl", "sphere.wgsl"]
    );
    // The app's compositing shader stands alone (no camera, no prelude).
    let src = include_str!("../shaders/compose.wgsl");
    let module = naga::front::wgsl::parse_str(src).unwrap_or_else(|e| panic!("compose: {}", e.emit_to_string(src)));
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
        .validate(&module)
        .unwrap_or_else(|e| panic!("compose: {e:?}"));
    for entry in ["vs_main", "fs_copy", "fs_copy_decode", "fs_fill"] {
        assert!(
            module.entry_points.iter().any(|e| e.name == entry),
            "compose: no {entry}"
        );
    }
    assert!(!src.contains("struct Camera"), "compose needs no camera");
}

fn render(draw: &DrawData, camera: &OrbitCamera, w: u32, h: u32) -> RgbaImage {
    let ctx = GpuContext::headless().expect("a software adapter (mesa-vulkan-drivers) must be installed");
    let target = OffscreenTarget::new(&ctx, w, h).unwrap();
    let mut renderer = SceneRenderer::new(&ctx.device, OFFSCREEN_FORMAT, target.samples());
    target.render(&ctx, &mut renderer, draw, camera).unwrap().0
}

fn map1() -> (Map, f64) {
    let v = VehicleParams::default();
    (Map::builtin(1, v.uav_radius_m()).unwrap(), v.uav_radius_m())
}

fn near(img: &RgbaImage, x: f32, y: f32, r: i32, pred: impl Fn(&Rgba<u8>) -> bool) -> bool {
    let (cx, cy) = (x.round() as i32, y.round() as i32);
    (-r..=r).any(|dx| {
        (-r..=r).any(|dy| {
            let (px, py) = (cx + dx, cy + dy);
            px >= 0
                && py >= 0
                && (px as u32) < img.width()
                && (py as u32) < img.height()
                && pred(img.get_pixel(px as u32, py as u32))
        })
    })
}

fn reddish(p: &Rgba<u8>) -> bool {
    i32::from(p[0]) - i32::from(p[1]) > 25 && i32::from(p[0]) - i32::from(p[2]) > 25
}

fn bluish(p: &Rgba<u8>) -> bool {
    i32::from(p[2]) - i32::from(p[0]) > 40
}

#[test]
fn map1_path_pixels_are_where_the_geometry_projects() {
    let (map, r_uav) = map1();
    let v = VehicleParams::default();
    let problem = PlanningProblem::new(map.clone(), &v, 1.0, ObjectiveWeights::default()).unwrap();
    let out = plan(
        &problem,
        OptimizerConfig::new(Algorithm::Pso).seed(1).iterations(150),
        None,
    )
    .unwrap();
    let draw = path_frame(&map, r_uav, &out.summary, 1.0);
    let (lo, hi) = map_extent(&map);
    let cam = OrbitCamera::framing(lo, hi);
    let (w, h) = (640, 360);
    let img = render(&draw, &cam, w, h);

    // Background in the corners.
    for (x, y) in [(2, 2), (w - 3, 2), (2, h - 3), (w - 3, h - 3)] {
        let p = img.get_pixel(x, y);
        assert!(p[0] >= 244 && p[1] >= 244 && p[2] >= 246, "corner ({x},{y}) is {p:?}");
    }
    // Every obstacle shows its colour around its projected centre.
    for (i, o) in map.obstacles.iter().enumerate() {
        let (x, y) = cam.project_px(o.center_m.as_vec3(), w, h).unwrap();
        assert!(
            near(&img, x, y, 3, reddish),
            "obstacle {} at ({x:.0},{y:.0}): {:?}",
            i + 1,
            img.get_pixel(x as u32, y as u32)
        );
    }
    // The path is drawn where its samples project, wherever no obstacle (or
    // its UAV-radius shell, both translucent) lies between the eye and the sample.
    let eye = cam.eye_m();
    let hidden = |p: Vec3| {
        map.obstacles.iter().any(|o| {
            let (c, r) = (o.center_m.as_vec3(), (o.radius_m + r_uav) as f32 + 0.05);
            let d = p - eye;
            let t = ((c - eye).dot(d) / d.length_squared()).clamp(0.0, 1.0);
            (eye + d * t).distance(c) < r
        })
    };
    let samples: Vec<Vec3> = out
        .summary
        .reference_m
        .iter()
        .step_by(8)
        .map(|p| p.as_vec3())
        .filter(|p| !hidden(*p))
        .collect();
    assert!(samples.len() >= 10, "only {} unoccluded samples", samples.len());
    let mut hits = 0;
    for p in &samples {
        let (x, y) = cam.project_px(*p, w, h).unwrap();
        if near(&img, x, y, 2, bluish) {
            hits += 1;
        }
    }
    assert!(
        hits * 10 >= samples.len() * 9,
        "path visible at {hits} of {} unoccluded samples",
        samples.len()
    );
    // And a point far from everything is background.
    let (x, y) = cam
        .project_px(Vec3::new(-30.0, 30.0, 25.0), w, h)
        .unwrap_or((w as f32 - 5.0, 5.0));
    if (0.0..w as f32).contains(&x) && (0.0..h as f32).contains(&y) {
        assert!(!near(&img, x, y, 1, reddish));
    }
}

/// Pixels whose largest channel difference exceeds `threshold`.
fn differing(a: &RgbaImage, b: &RgbaImage, threshold: u8) -> usize {
    a.pixels()
        .zip(b.pixels())
        .filter(|(p, q)| (0..3).any(|c| p[c].abs_diff(q[c]) > threshold))
        .count()
}

#[test]
fn map1_scene_matches_its_golden_image() {
    let (map, r_uav) = map1();
    let draw = scene_frame(&map, r_uav, 1.0).finish();
    let (lo, hi) = map_extent(&map);
    let cam = OrbitCamera::framing(lo, hi);
    let img = render(&draw, &cam, 480, 320);
    let again = render(&draw, &cam, 480, 320);
    assert_eq!(img, again, "same inputs, same picture");
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots/map1_scene.png");
    // The golden image is committed. Updating it takes QUADPLAN_UPDATE_SNAPSHOTS=1
    // and is refused under CI=true; a missing one is a failure, never written here.
    if std::env::var_os("QUADPLAN_UPDATE_SNAPSHOTS").is_some() {
        assert!(
            std::env::var("CI").map_or(true, |v| v.is_empty() || v == "false"),
            "QUADPLAN_UPDATE_SNAPSHOTS is refused under CI=true: update golden images locally and commit them"
        );
        img.save(&path).unwrap();
    }
    let golden = image::open(&path)
        .unwrap_or_else(|e| {
            panic!(
                "golden image {}: {e}; create it with QUADPLAN_UPDATE_SNAPSHOTS=1 (not under CI) and commit it",
                path.display()
            )
        })
        .to_rgba8();
    assert_eq!(golden.dimensions(), img.dimensions());
    let diff = differing(&golden, &img, 24);
    let budget = (img.width() * img.height()) as usize / 200; // 0.5 %
    assert!(
        diff <= budget,
        "{diff} pixels differ by more than 24 levels (budget {budget})"
    );
}

#[test]
fn srgb_and_linear_targets_give_the_same_picture() {
    let (map, r_uav) = map1();
    let draw = scene_frame(&map, r_uav, 1.0).finish();
    let (lo, hi) = map_extent(&map);
    let cam = OrbitCamera::framing(lo, hi);
    let ctx = GpuContext::headless().unwrap();
    let mut images = Vec::new();
    for format in [wgpu::TextureFormat::Rgba8UnormSrgb, wgpu::TextureFormat::Rgba8Unorm] {
        let target = OffscreenTarget::with_format(&ctx, 320, 200, 1, format).unwrap();
        let mut renderer = SceneRenderer::new(&ctx.device, target.format(), target.samples());
        images.push(target.render(&ctx, &mut renderer, &draw, &cam).unwrap().0);
    }
    // Background identical; blending happens in another space on the linear
    // target, so translucent edges may differ a little.
    assert!(images[0].get_pixel(2, 2)[0].abs_diff(images[1].get_pixel(2, 2)[0]) <= 1);
    let diff = differing(&images[0], &images[1], 24);
    assert!(diff < 320 * 200 / 50, "{diff} pixels differ");
}

#[test]
fn obstacles_are_numbered_from_0_as_in_the_map_file() {
    let (map, r_uav) = map1();
    let draw = scene_frame(&map, r_uav, 1.0).finish();
    let texts: Vec<&str> = draw.labels.iter().map(|l| l.text.as_str()).collect();
    assert_eq!(texts, ["0", "1", "2", "3", "4", "5", "6"]);
}
