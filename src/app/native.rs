//! Opening the native window (`cargo run --release`, `quadplan app`); the
//! browser's start is in `web.rs`.

use eframe::egui;

use super::QuadplanApp;

/// How to open the window.
#[derive(Clone, Debug, PartialEq)]
pub struct WindowOptions {
    /// Inner size (points).
    pub size: [f32; 2],
    /// Press Plan on the first frame.
    pub autoplan: bool,
    /// Run the frame-time benchmark for this many playback frames, print, and close.
    pub bench_frames: Option<usize>,
    /// The bottom panel's tab at start.
    pub tab: super::BottomTab,
    /// Replay this saved live flight live at start (and its label).
    pub live_scenario: Option<(crate::sim::replan::live::LiveScenario, String)>,
    /// Open on this map (and its label) instead of map 1.
    pub map: Option<(crate::planning::Map, String)>,
}

impl Default for WindowOptions {
    fn default() -> Self {
        Self {
            size: [1400.0, 900.0],
            autoplan: false,
            bench_frames: None,
            tab: super::BottomTab::Convergence,
            live_scenario: None,
            map: None,
        }
    }
}

/// Opens the window on map 1 (`cargo run --release`).
pub fn run_native(opts: WindowOptions) -> eframe::Result {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("quadplan")
            .with_inner_size(opts.size)
            .with_min_inner_size([640.0, 480.0]),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    eframe::run_native(
        "quadplan",
        options,
        Box::new(move |cc| {
            let mut app = QuadplanApp::new(cc);
            app.autoplan = opts.autoplan;
            app.bottom_tab = opts.tab;
            if let Some((map, label)) = opts.map {
                app.set_map(map, label);
            }
            if let Some((scenario, label)) = opts.live_scenario {
                app.replay_live(scenario, &label);
            }
            Ok(Box::new(match opts.bench_frames {
                Some(n) => app.with_frame_bench(n),
                None => app,
            }))
        }),
    )
}
