//! Responsiveness benchmark of the real window (`quadplan app --bench-frames N`):
//! presses Plan, repaints continuously, and records every frame's interval and
//! eframe's CPU time (UI, 3D view and egui painting, vsync wait excluded)
//! while the optimiser runs and while the flight plays back. Prints medians
//! and 95th percentiles, then closes the window.

use web_time::Instant;

use eframe::egui;

/// Frame samples (ms) by phase.
#[derive(Debug)]
pub struct FrameBench {
    /// Flight-playback frames to record before closing.
    pub frames: usize,
    started: Instant,
    last: Option<Instant>,
    planning_interval: Vec<f64>,
    planning_cpu: Vec<f64>,
    flying_interval: Vec<f64>,
    flying_cpu: Vec<f64>,
    /// Longest `ui()` call seen (ms): the UI thread never waits for a job.
    pub max_ui_ms: f64,
    /// The figures were printed.
    pub reported: bool,
}

/// Median and 95th percentile of `v` (ms), or `None` when empty; both by
/// [`crate::stats::quantile`], the crate's one quantile.
pub fn median_p95(v: &[f64]) -> Option<(f64, f64)> {
    if v.is_empty() {
        return None;
    }
    Some((crate::stats::quantile(v, 0.5), crate::stats::quantile(v, 0.95)))
}

/// What the app is doing this frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// An optimiser runs.
    Planning,
    /// The flight plays back.
    Flying,
    /// Neither (not recorded).
    Other,
}

impl FrameBench {
    /// Records `frames` playback frames (and every planning frame before them).
    pub fn new(frames: usize) -> Self {
        Self {
            frames: frames.max(1),
            started: Instant::now(),
            last: None,
            planning_interval: Vec::new(),
            planning_cpu: Vec::new(),
            flying_interval: Vec::new(),
            flying_cpu: Vec::new(),
            max_ui_ms: 0.0,
            reported: false,
        }
    }

    /// Called at the start of each frame; `cpu_s` is eframe's CPU time of the previous frame.
    pub fn frame(&mut self, phase: Phase, cpu_s: Option<f32>) {
        let now = Instant::now();
        if let Some(last) = self.last {
            let interval = (now - last).as_secs_f64() * 1e3;
            let cpu = cpu_s.map(|c| f64::from(c) * 1e3);
            let (i, c) = match phase {
                Phase::Planning => (&mut self.planning_interval, &mut self.planning_cpu),
                Phase::Flying => (&mut self.flying_interval, &mut self.flying_cpu),
                Phase::Other => {
                    self.last = Some(now);
                    return;
                }
            };
            i.push(interval);
            c.extend(cpu);
        }
        self.last = Some(now);
    }

    /// Notes the duration of one `ui()` call (ms).
    pub fn ui_call(&mut self, ms: f64) {
        self.max_ui_ms = self.max_ui_ms.max(ms);
    }

    /// True when enough playback frames were recorded, or after two minutes.
    pub fn done(&self) -> bool {
        self.flying_interval.len() >= self.frames || self.started.elapsed().as_secs() > 120
    }

    /// The figures, one line per phase.
    pub fn report(&self, size: egui::Vec2, adapter: &str) -> String {
        let mut out = format!("window {:.0}x{:.0} points, adapter {adapter}\n", size.x, size.y);
        for (name, i, c) in [
            ("planning", &self.planning_interval, &self.planning_cpu),
            ("flying", &self.flying_interval, &self.flying_cpu),
        ] {
            match (median_p95(i), median_p95(c)) {
                (Some((im, ip)), Some((cm, cp))) => {
                    out += &format!(
                        "{name:>9}: {} frames, frame interval median {im:.1} ms, p95 {ip:.1} ms; \
                     CPU per frame median {cm:.1} ms, p95 {cp:.1} ms\n",
                        i.len()
                    )
                }
                _ => out += &format!("{name:>9}: no frames recorded\n"),
            }
        }
        out += &format!("longest ui() call: {:.1} ms\n", self.max_ui_ms);
        out
    }
}

impl super::QuadplanApp {
    /// Turns on the frame-time benchmark: Plan is pressed on the first frame
    /// and `frames` playback frames are recorded before the window closes.
    pub fn with_frame_bench(mut self, frames: usize) -> Self {
        self.bench = Some(FrameBench::new(frames));
        self
    }

    pub(super) fn bench_frame(&mut self, ctx: &egui::Context, cpu_s: Option<f32>) {
        let phase = if self.session.is_planning() {
            Phase::Planning
        } else if self.playback.playing {
            Phase::Flying
        } else {
            Phase::Other
        };
        if let Some(b) = &mut self.bench {
            b.frame(phase, cpu_s);
        }
        if self.session.results.is_empty() && !self.session.is_planning() {
            self.plan();
        }
        ctx.request_repaint();
    }

    /// Ends a frame of the benchmark (`t0`: when `ui()` began); prints the
    /// figures and closes the window once enough frames were recorded.
    pub(super) fn bench_end_frame(&mut self, ctx: &egui::Context, t0: Instant) {
        let cache = self.panel_cache_counts();
        if let Some(b) = &mut self.bench {
            b.ui_call(t0.elapsed().as_secs_f64() * 1e3);
            if b.done() && !b.reported {
                b.reported = true;
                let mut text = b.report(ctx.content_rect().size(), &self.adapter);
                if let Some(c) = cache {
                    for (name, (hits, draws)) in [("side", c.side), ("bottom", c.bottom)] {
                        text += &format!("{name} panel: {hits} frames copied from its cache, {draws} drawn into it\n");
                    }
                }
                println!("{text}");
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_and_p95_of_known_samples() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        let (m, p) = median_p95(&v).unwrap();
        // Linear interpolation between order statistics: 50.5 and 95.05.
        assert!((m - 50.5).abs() < 1e-12 && (p - 95.05).abs() < 1e-9, "{m} {p}");
        assert!(median_p95(&[]).is_none());
    }
}
