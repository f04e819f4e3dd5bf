//! Background jobs: planning (stepped on its own thread, snapshots sent to the
//! UI) and flight simulation. The UI thread only polls channels; it never waits.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::Instant;

use crate::model::VehicleParams;
use crate::optim::{Algorithm, OptimizerConfig};
use crate::planning::{Map, PlanSummary, PlanningProblem, planner};
use crate::sim::replan::{ReplanTrace, fly_plan};
use crate::sim::{FlightConfig, FlightReport};

pub use super::plan_msg::PlanMsg;

/// A planning run on its own thread.
pub struct PlanJob {
    /// Which algorithm.
    pub algo: Algorithm,
    rx: Receiver<PlanMsg>,
    cancel: Arc<AtomicBool>,
    paused: Arc<AtomicBool>,
    steps: Arc<AtomicUsize>,
}

impl PlanJob {
    /// Starts planning; `repaint` is called after every message (to wake the UI).
    pub fn spawn(
        problem: PlanningProblem,
        config: OptimizerConfig,
        initial: Option<Vec<Vec<f64>>>,
        pace_ms: u64,
        repaint: impl Fn() + Send + 'static,
    ) -> Self {
        let (tx, rx) = channel();
        let cancel = Arc::new(AtomicBool::new(false));
        let paused = Arc::new(AtomicBool::new(false));
        let steps = Arc::new(AtomicUsize::new(0));
        let algo = config.algorithm;
        let (c, p, s) = (cancel.clone(), paused.clone(), steps.clone());
        std::thread::spawn(move || plan_thread(problem, config, initial, pace_ms, tx, c, p, s, repaint));
        Self {
            algo,
            rx,
            cancel,
            paused,
            steps,
        }
    }

    /// Messages received since the last call.
    pub fn poll(&mut self) -> Vec<PlanMsg> {
        self.rx.try_iter().collect()
    }

    /// Pauses or resumes.
    pub fn set_paused(&self, paused: bool) {
        self.paused.store(paused, Ordering::Relaxed);
    }

    /// True while paused.
    pub fn is_paused(&self) -> bool {
        self.paused.load(Ordering::Relaxed)
    }

    /// While paused, runs one more iteration.
    pub fn step_once(&self) {
        self.steps.fetch_add(1, Ordering::Relaxed);
    }

    /// Stops the thread at its next iteration.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }
}

impl Drop for PlanJob {
    fn drop(&mut self) {
        self.cancel();
    }
}

#[allow(clippy::too_many_arguments)]
fn plan_thread(
    problem: PlanningProblem,
    config: OptimizerConfig,
    initial: Option<Vec<Vec<f64>>>,
    pace_ms: u64,
    tx: Sender<PlanMsg>,
    cancel: Arc<AtomicBool>,
    paused: Arc<AtomicBool>,
    steps: Arc<AtomicUsize>,
    repaint: impl Fn(),
) {
    // One thread per run; several runs share the cores.
    let config = config.parallel(false);
    let t0 = Instant::now();
    let mut run = match planner::start(&problem, config, initial.as_deref()) {
        Ok(r) => r,
        Err(e) => {
            let _ = tx.send(PlanMsg::Failed(e.to_string()));
            repaint();
            return;
        }
    };
    let _ = tx.send(PlanMsg::Progress(Box::new(run.state().snapshot_since(0))));
    let mut sent = run.state().history.len();
    repaint();
    let mut paused_ms = 0.0;
    loop {
        if cancel.load(Ordering::Relaxed) {
            return;
        }
        if paused.load(Ordering::Relaxed) {
            if steps.load(Ordering::Relaxed) == 0 {
                std::thread::sleep(std::time::Duration::from_millis(10));
                paused_ms += 10.0;
                continue;
            }
            steps.fetch_sub(1, Ordering::Relaxed);
        }
        if !run.step() {
            break;
        }
        let snapshot = run.state().snapshot_since(sent);
        sent = run.state().history.len();
        if tx.send(PlanMsg::Progress(Box::new(snapshot))).is_err() {
            return;
        }
        repaint();
        // A visible pace for the swarm (4 ms: at most ~250 iterations a second).
        if pace_ms > 0 {
            std::thread::sleep(std::time::Duration::from_millis(pace_ms));
            paused_ms += pace_ms as f64;
        }
    }
    let state = run.state().clone();
    let summary = problem.summarize(&state.best_position);
    let elapsed_ms = t0.elapsed().as_secs_f64() * 1e3 - paused_ms;
    let _ = tx.send(PlanMsg::Done {
        summary: Box::new(summary),
        state: Box::new(state),
        elapsed_ms,
    });
    repaint();
}

/// A flight simulation on its own thread.
pub struct FlightJob {
    /// Which plan it flies.
    pub algo: Algorithm,
    /// The loaded airframe it flies with (drawn with the flight).
    pub vehicle: VehicleParams,
    rx: Receiver<Result<(FlightReport, Option<ReplanTrace>), String>>,
}

impl FlightJob {
    /// Starts flying `waypoints` on `map` with `vehicle` (payload applied).
    pub fn spawn(
        algo: Algorithm,
        vehicle: VehicleParams,
        map: Map,
        plan: PlanSummary,
        config: FlightConfig,
        repaint: impl Fn() + Send + 'static,
    ) -> Self {
        let (tx, rx) = channel();
        let flown = vehicle.clone();
        std::thread::spawn(move || {
            // A map with moving obstacles is flown with replanning.
            let t0 = Instant::now();
            let clock_ms = || t0.elapsed().as_secs_f64() * 1e3;
            let r = fly_plan(&flown, &map, &plan.waypoints_m, &config, &clock_ms).map_err(|e| e.to_string());
            let _ = tx.send(r);
            repaint();
        });
        Self { algo, vehicle, rx }
    }

    /// The result, once there.
    pub fn poll(&mut self) -> Option<Result<(FlightReport, Option<ReplanTrace>), String>> {
        self.rx.try_recv().ok()
    }
}
