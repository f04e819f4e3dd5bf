//! The interactive app (eframe + egui on wgpu): a side panel with the map,
//! algorithm and flight settings, the 3D view drawn by the scene renderer into
//! a texture, and a bottom panel with convergence, tracking and metrics.
//!
//! A thin shell: [`session::Session`] owns the model and the background jobs;
//! this module turns input into session calls and session state into draw
//! data and widgets.

pub mod bench;
mod compose;
pub mod edit;
mod export;
mod files;
mod flights;
pub mod frame;
pub mod live;
#[cfg(not(target_arch = "wasm32"))]
mod native;
mod panel;
mod panel_cache;
pub mod plan_msg;
mod results;
pub mod robust_job;
mod robust_view;
pub mod session;
pub mod settings;
mod shape_edit;
pub mod sites;
mod status;
mod tabs;
mod view;
pub mod view3d;
#[cfg(target_arch = "wasm32")]
pub mod web;
#[cfg(not(target_arch = "wasm32"))]
pub mod worker;
#[cfg(target_arch = "wasm32")]
#[path = "worker_web.rs"]
pub mod worker;

use std::sync::Arc;

use eframe::egui;

use edit::{EditHistory, Selection};
use frame::ViewOptions;
#[cfg(not(target_arch = "wasm32"))]
pub use native::{WindowOptions, run_native};
pub use panel_cache::PanelCacheCounts;
use session::Session;
pub use tabs::BottomTab;
use view::DragEdit;
use view3d::Viewport3d;

use crate::planning::Map;
use crate::scene::{OrbitCamera, map_extent};

/// How far the playback clock may run ahead of a live flight (s).
const LIVE_LEAD_S: f64 = 0.25;

/// Flight playback.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Playback {
    /// Time shown (s).
    pub t_s: f64,
    /// Advancing with the clock.
    pub playing: bool,
    /// Simulated seconds per real second.
    pub speed: f64,
}

/// The app.
pub struct QuadplanApp {
    /// Model and jobs.
    pub session: Session,
    /// The 3D view's camera.
    pub camera: OrbitCamera,
    /// Keep the quadcopter in the middle of the view.
    pub follow: bool,
    /// Selected obstacle or mission point.
    pub selection: Option<Selection>,
    /// Flight playback.
    pub playback: Playback,
    /// View toggles.
    pub view_options: ViewOptions,
    /// Open bottom tab.
    pub bottom_tab: BottomTab,
    /// The 3D view's rectangle last frame (points), for tests and picking.
    pub view_rect: Option<egui::Rect>,
    view: Option<Viewport3d>,
    /// On a software adapter, the side and bottom panels' pixels between changes.
    panel_cache: Option<panel_cache::PanelCaches>,
    /// Side-panel widgets that change every frame (the playback time), this
    /// frame: the cache leaves them to egui.
    panel_live: Vec<egui::Rect>,
    render_error: Option<String>,
    drag: Option<DragEdit>,
    /// The panel's file field (the path Open and Save use).
    #[cfg(not(target_arch = "wasm32"))]
    pub file_path: String,
    /// The last file operation's message, shown under the file row.
    pub file_message: Option<String>,
    /// The origin field of the exports (LAT,LON,ALT; empty: the map's `[geo]`).
    pub origin_text: String,
    /// The last export's message, shown under the export row.
    pub export_message: Option<String>,
    #[cfg(not(target_arch = "wasm32"))]
    overwrite_pending: Option<std::path::PathBuf>,
    pending_panel_edit: Option<Map>,
    bench: Option<bench::FrameBench>,
    adapter: String,
    /// Press Plan on the first frame (`app --autoplan`, or `?autoplan` on the web).
    pub autoplan: bool,
    #[cfg(target_arch = "wasm32")]
    published: String,
    #[cfg(target_arch = "wasm32")]
    picked: web::PickedFile,
}

impl QuadplanApp {
    /// Builds the app on eframe's wgpu device, showing map 1. On the web, the
    /// page's query may hold `autoplan` (press Plan at once), `pace=MS`,
    /// `tab=NAME` (the bottom panel's tab, as `app --tab`), `speed=X` (the
    /// playback speed), `site=NAME` (open an embedded site map, see
    /// [`sites::SITES`]) and `live-demo` (fly `maps/live/map1-drag.toml` live).
    pub fn new(cc: &eframe::CreationContext<'_>) -> Self {
        #[allow(unused_mut)]
        let mut app = Self::build(cc);
        #[cfg(target_arch = "wasm32")]
        web::apply_page_query(&mut app);
        app
    }

    fn build(cc: &eframe::CreationContext<'_>) -> Self {
        let ctx = cc.egui_ctx.clone();
        let repaint: Arc<dyn Fn() + Send + Sync> = Arc::new(move || ctx.request_repaint());
        let vehicle = crate::model::VehicleParams::default();
        // The built-in maps are embedded and checked by the tests.
        let map = Map::builtin(1, vehicle.uav_radius_m()).expect("built-in map 1 is valid");
        let (view, panel_cache, render_error) = match cc.wgpu_render_state.as_ref() {
            Some(rs) => {
                let software = rs.adapter.get_info().device_type == eframe::egui_wgpu::wgpu::DeviceType::Cpu;
                if software {
                    compose::square_corners(&cc.egui_ctx);
                }
                let view = Viewport3d::new(rs);
                (Some(view), software.then(|| panel_cache::PanelCaches::new(rs)), None)
            }
            None => (
                None,
                None,
                Some("no wgpu render state: the 3D view is unavailable".to_string()),
            ),
        };
        let camera = default_camera(&map);
        Self {
            session: Session::new(map, "map1 (built-in)", repaint),
            camera,
            follow: false,
            selection: None,
            playback: Playback {
                t_s: 0.0,
                playing: false,
                speed: 4.0,
            },
            view_options: ViewOptions::default(),
            bottom_tab: BottomTab::Convergence,
            view_rect: None,
            view,
            panel_cache,
            panel_live: Vec::new(),
            render_error,
            drag: None,
            #[cfg(not(target_arch = "wasm32"))]
            file_path: "maps/my_map.toml".into(),
            file_message: None,
            origin_text: String::new(),
            export_message: None,
            #[cfg(not(target_arch = "wasm32"))]
            overwrite_pending: None,
            pending_panel_edit: None,
            bench: None,
            adapter: cc.wgpu_render_state.as_ref().map_or("none".into(), |rs| {
                let i = rs.adapter.get_info();
                format!("{} ({:?})", i.name, i.backend)
            }),
            #[cfg(target_arch = "wasm32")]
            autoplan: web::query_has("autoplan"),
            #[cfg(not(target_arch = "wasm32"))]
            autoplan: false,
            #[cfg(target_arch = "wasm32")]
            published: String::new(),
            #[cfg(target_arch = "wasm32")]
            picked: Default::default(),
        }
    }

    /// Starts planning (a cold start) with the current settings.
    pub fn plan(&mut self) {
        self.session.plan(false);
        self.playback.t_s = 0.0;
        self.playback.playing = false;
    }

    /// Replaces the map (chosen or loaded) and reframes the camera.
    pub fn set_map(&mut self, map: Map, label: impl Into<String>) {
        self.camera = default_camera(&map);
        self.session.set_map(map, label);
        self.selection = None;
        self.drag = None;
        self.playback.t_s = 0.0;
        self.playback.playing = false;
    }

    /// Physical size of the 3D view's texture (rect x pixels per point), once drawn.
    pub fn view_texture_size(&self) -> Option<[u32; 2]> {
        self.view.as_ref().and_then(Viewport3d::texture_size)
    }

    /// True when nothing is running (no planning, no flight simulation).
    pub fn is_idle(&self) -> bool {
        !self.session.is_planning() && !self.session.is_flying() && self.session.robustness_progress().is_none()
    }

    /// Undo and redo stacks (for the panel).
    fn history(&self) -> &EditHistory {
        &self.session.history
    }

    fn flight_duration_s(&self) -> f64 {
        if let Some(live) = self.session.live.as_ref().filter(|l| l.algo == self.session.shown) {
            // The playback clock may lead what is flown by a little: the flight catches up.
            return live.shared().sim_t_s + LIVE_LEAD_S;
        }
        self.session
            .results
            .get(&self.session.shown)
            .and_then(|r| r.flight.as_ref())
            .and_then(|f| f.telemetry.last())
            .map_or(0.0, |r| r.t_s)
    }

    /// Writes the status JSON into the page when it changed (browser only).
    #[cfg(target_arch = "wasm32")]
    fn publish_status(&mut self) {
        let s = self.status_json();
        if s != self.published {
            web::set_status(&s);
            log::info!("quadplan status: {s}");
            self.published = s;
        }
    }

    fn advance(&mut self, ctx: &egui::Context) {
        if self.autoplan && self.session.results.is_empty() && !self.session.is_planning() {
            self.autoplan = false;
            self.plan();
        }
        #[cfg(target_arch = "wasm32")]
        self.take_picked_file();
        let flown = self.session.poll();
        self.session.sync_live_moves();
        let live_ended = self.session.poll_live();
        // Native jobs wake the UI from their threads; the web's are stepped by repainting.
        if self.session.is_planning() || self.session.is_flying() || self.session.robustness_progress().is_some() {
            ctx.request_repaint();
        }
        if flown.contains(&self.session.shown) {
            self.playback.t_s = 0.0;
            self.playback.playing = true;
        }
        let live = self.session.live.is_some();
        if self.playback.playing {
            let dt = f64::from(ctx.input(|i| i.stable_dt).min(0.1));
            let end = self.flight_duration_s();
            self.playback.t_s = (self.playback.t_s + dt * self.playback.speed).min(end);
            if self.playback.t_s >= end && !live {
                self.playback.playing = false;
            }
            ctx.request_repaint();
        }
        if let Some(l) = self.session.live.as_mut() {
            // The flight steps up to the playback clock (and waits while paused).
            l.shared().clock_t_s = self.playback.t_s;
            l.pump();
            ctx.request_repaint();
        }
        if live_ended {
            // Play on from where the live flight was: the end of its telemetry.
            self.playback.playing = self.playback.t_s < self.flight_duration_s();
        }
        #[cfg(target_arch = "wasm32")]
        self.publish_status();
        if self.follow
            && let Some(p) = self.quad_position()
        {
            self.camera.target_m = p.as_vec3();
        }
    }

    /// Replays a saved live flight live in the window, from the start.
    pub fn replay_live(&mut self, scenario: crate::sim::replan::live::LiveScenario, label: &str) {
        self.camera = default_camera(&scenario.map);
        self.session.replay_live(scenario, label);
        self.selection = None;
        self.drag = None;
        self.playback.t_s = 0.0;
        self.playback.playing = self.session.live.is_some();
    }

    /// Flies the shown plan live, played from the start.
    pub fn fly_live(&mut self) {
        self.session.fly_live(self.session.shown);
        if self.session.live.is_some() {
            self.playback.t_s = 0.0;
            self.playback.playing = true;
        }
    }

    fn quad_position(&self) -> Option<glam::DVec3> {
        if let Some(live) = self.session.live.as_ref().filter(|l| l.algo == self.session.shown) {
            let s = live.shared();
            return s
                .report
                .telemetry
                .iter()
                .take_while(|r| r.t_s <= self.playback.t_s)
                .last()
                .map(|r| r.pos_m);
        }
        let f = self.session.results.get(&self.session.shown)?.flight.as_ref()?;
        f.telemetry
            .iter()
            .take_while(|r| r.t_s <= self.playback.t_s)
            .last()
            .map(|r| r.pos_m)
    }
}

/// The default framing of a map.
pub fn default_camera(map: &Map) -> OrbitCamera {
    let (lo, hi) = map_extent(map);
    OrbitCamera::framing(lo, hi)
}

impl eframe::App for QuadplanApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        let t0 = web_time::Instant::now();
        if self.bench.is_some() {
            self.bench_frame(&ctx, frame.info().cpu_usage);
        }
        self.advance(&ctx);
        self.shortcuts(&ctx);
        self.panel_live.clear();
        // With the 3D view's pipelines at hand, the panels' background is one
        // cheap fill behind transparent panels (see `compose`).
        let panel_frame = egui::Frame::side_top_panel(&ctx.global_style());
        let panel_fill = panel_frame.fill;
        let panel_frame = if self.view.is_some() {
            ui.painter()
                .add(compose::background_fill(ctx.content_rect(), panel_fill));
            panel_frame.fill(egui::Color32::TRANSPARENT)
        } else {
            panel_frame
        };
        let side = egui::Panel::left("controls")
            .frame(panel_frame)
            .resizable(true)
            .default_size(300.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.side_panel(ui));
            })
            .response;
        let bottom = egui::Panel::bottom("results")
            .frame(panel_frame)
            .resizable(true)
            .default_size(260.0)
            .show(ui, |ui| self.results_panel(ui))
            .response;
        egui::CentralPanel::default()
            .frame(egui::Frame::NONE)
            .show(ui, |ui| self.view_ui(ui));
        if let Some(cache) = &mut self.panel_cache {
            cache
                .side
                .apply(&ctx, side.layer_id, side.rect, &self.panel_live, panel_fill);
            cache.bottom.apply(&ctx, bottom.layer_id, bottom.rect, &[], panel_fill);
        }
        self.bench_end_frame(&ctx, t0);
    }
}
