//! The report's 3D pictures, off-screen: each map with every algorithm's best
//! path (like the paper's Figures 7, 9 and 11) and the swarm mid-run.

use anyhow::Result;
use glam::DVec3;

use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, OptimizerConfig};
use quadplan::planning::{PlanningProblem, planner};
use quadplan::render::context::GpuContext;
use quadplan::render::offscreen::{OFFSCREEN_FORMAT, OffscreenTarget, save_png};
use quadplan::render::renderer::SceneRenderer;
use quadplan::scene::compose::{add_swarm, scene_frame};
use quadplan::scene::{OrbitCamera, map_extent, palette};

use super::{ReportData, best, group};

const SIZE: (u32, u32) = (1280, 720);

/// Renders every picture; returns (file, caption) pairs.
pub fn render_all(
    out_dir: &std::path::Path,
    data: &ReportData,
    maps: &[(String, PlanningProblem)],
    vehicle: &VehicleParams,
) -> Result<Vec<(String, String)>> {
    let ctx = GpuContext::headless()?;
    let target = OffscreenTarget::new(&ctx, SIZE.0, SIZE.1)?;
    let mut renderer = SceneRenderer::new(&ctx.device, OFFSCREEN_FORMAT, target.samples());
    let mut out = Vec::new();
    let legend: Vec<(&str, [u8; 3])> = Algorithm::ALL
        .iter()
        .map(|a| (a.name(), palette::algorithm_rgb(*a)))
        .collect();
    for (label, problem) in maps {
        let mut b = scene_frame(problem.map(), vehicle.uav_radius_m(), 1.0);
        for a in Algorithm::ALL {
            if let Some(r) = best(&group(&data.results, label, a.name())) {
                let wps: [DVec3; 9] = std::array::from_fn(|i| DVec3::from_array(r.waypoints_m[i]));
                let x = PlanningProblem::decision_vector(&wps);
                let s = problem.summarize(&x);
                b.polyline(&s.reference_m, 3.5, palette::algorithm(a));
            }
        }
        let (lo, hi) = map_extent(problem.map());
        let file = format!("render_{label}_paths.png");
        let (mut img, _) = target.render(&ctx, &mut renderer, &b.finish(), &OrbitCamera::framing(lo, hi))?;
        super::plots::legend_onto(&mut img, &legend)?;
        save_png(&img, &out_dir.join(&file))?;
        out.push((
            file,
            format!("{label}: best path of each algorithm (legend: algorithm and colour)"),
        ));
    }
    // The hybrid's swarm on the first map at a quarter of its budget, seed 1.
    let (label, problem) = &maps[0];
    let config = OptimizerConfig::new(Algorithm::HhoGwo)
        .agents(data.agents)
        .iterations(data.iterations)
        .seed(1);
    let mut run = planner::start(problem, config, None)?;
    let budget = run.state().budget;
    while run.state().evaluations < budget / 4 && run.step() {}
    let mut b = scene_frame(problem.map(), vehicle.uav_radius_m(), 1.0);
    add_swarm(&mut b, problem, run.state());
    let (lo, hi) = map_extent(problem.map());
    let (img, _) = target.render(&ctx, &mut renderer, &b.finish(), &OrbitCamera::framing(lo, hi))?;
    let file = format!("render_{label}_swarm.png");
    save_png(&img, &out_dir.join(&file))?;
    out.push((
        file,
        format!(
            "{label}: the hybrid's swarm (seed 1) after {} of {budget} evaluations, leaders highlighted",
            run.state().evaluations
        ),
    ));
    Ok(out)
}
