//! Background jobs in the browser, where there are no threads: a planning run
//! is stepped a few iterations per frame inside a time budget, so the page
//! never freezes; a flight is simulated in one go when first polled. Same API
//! as the native `worker.rs`.

use std::cell::Cell;
use std::sync::Arc;

use web_time::Instant;

use crate::model::VehicleParams;
use crate::optim::{Algorithm, OptimizerConfig, Run};
use crate::planning::{Map, PlanSummary, PlanningProblem, planner};
use crate::sim::replan::{ReplanTrace, fly_plan};
use crate::sim::{FlightConfig, FlightReport};

/// Time one frame may spend stepping the optimiser (ms).
const FRAME_BUDGET_MS: f64 = 8.0;

pub use super::plan_msg::PlanMsg;

/// A planning run stepped from the UI loop.
pub struct PlanJob {
    /// Which algorithm.
    pub algo: Algorithm,
    problem: Arc<PlanningProblem>,
    run: Option<Run<'static, PlanningProblem>>,
    failed: Option<String>,
    announced: bool,
    /// History entries already sent.
    sent: usize,
    paused: Cell<bool>,
    steps: Cell<usize>,
    pace_ms: u64,
    last_step: Option<Instant>,
    busy_ms: f64,
}

impl PlanJob {
    /// Prepares the run (evaluating the start population); `repaint` is unused
    /// here, the app repaints while a job is active.
    pub fn spawn(
        problem: PlanningProblem,
        config: OptimizerConfig,
        initial: Option<Vec<Vec<f64>>>,
        pace_ms: u64,
        _repaint: impl Fn() + Send + 'static,
    ) -> Self {
        let config = config.parallel(false);
        let algo = config.algorithm;
        let problem = Arc::new(problem);
        let t0 = Instant::now();
        let (run, failed) = match planner::start_shared(problem.clone(), config, initial.as_deref()) {
            Ok(r) => (Some(r), None),
            Err(e) => (None, Some(e.to_string())),
        };
        Self {
            algo,
            problem,
            run,
            failed,
            announced: false,
            sent: 0,
            paused: Cell::new(false),
            steps: Cell::new(0),
            pace_ms,
            last_step: None,
            busy_ms: t0.elapsed().as_secs_f64() * 1e3,
        }
    }

    /// Steps within this frame's budget and returns what happened.
    pub fn poll(&mut self) -> Vec<PlanMsg> {
        if let Some(e) = self.failed.take() {
            return vec![PlanMsg::Failed(e)];
        }
        let Some(run) = self.run.as_mut() else {
            return Vec::new();
        };
        let mut out = Vec::new();
        if !self.announced {
            self.announced = true;
            out.push(PlanMsg::Progress(Box::new(run.state().snapshot_since(0))));
            self.sent = run.state().history.len();
        }
        let t0 = Instant::now();
        let mut progressed = false;
        let mut finished = false;
        loop {
            if self.paused.get() {
                if self.steps.get() == 0 {
                    break;
                }
                self.steps.set(self.steps.get() - 1);
            }
            if self.pace_ms > 0
                && self
                    .last_step
                    .is_some_and(|t| t.elapsed().as_millis() < u128::from(self.pace_ms))
            {
                break;
            }
            if !run.step() {
                finished = true;
                break;
            }
            progressed = true;
            self.last_step = Some(Instant::now());
            if self.pace_ms > 0 || t0.elapsed().as_secs_f64() * 1e3 > FRAME_BUDGET_MS {
                break;
            }
        }
        self.busy_ms += t0.elapsed().as_secs_f64() * 1e3;
        if finished {
            let state = run.state().clone();
            let summary = self.problem.summarize(&state.best_position);
            self.run = None;
            out.push(PlanMsg::Done {
                summary: Box::new(summary),
                state: Box::new(state),
                elapsed_ms: self.busy_ms,
            });
        } else if progressed {
            out.push(PlanMsg::Progress(Box::new(run.state().snapshot_since(0))));
            self.sent = run.state().history.len();
        }
        out
    }

    /// Pauses or resumes.
    pub fn set_paused(&self, paused: bool) {
        self.paused.set(paused);
    }

    /// True while paused.
    pub fn is_paused(&self) -> bool {
        self.paused.get()
    }

    /// While paused, runs one more iteration.
    pub fn step_once(&self) {
        self.steps.set(self.steps.get() + 1);
    }
}

/// A flight simulation, run when first polled.
pub struct FlightJob {
    /// Which plan it flies.
    pub algo: Algorithm,
    /// The loaded airframe it flies with (drawn with the flight).
    pub vehicle: VehicleParams,
    input: Option<(VehicleParams, Map, PlanSummary, FlightConfig)>,
}

impl FlightJob {
    /// Queues flying the plan on `map` with `vehicle` (payload applied).
    pub fn spawn(
        algo: Algorithm,
        vehicle: VehicleParams,
        map: Map,
        plan: PlanSummary,
        config: FlightConfig,
        _repaint: impl Fn() + Send + 'static,
    ) -> Self {
        Self {
            algo,
            vehicle: vehicle.clone(),
            input: Some((vehicle, map, plan, config)),
        }
    }

    /// The result (computed now, on the first call).
    pub fn poll(&mut self) -> Option<Result<(FlightReport, Option<ReplanTrace>), String>> {
        let (vehicle, map, plan, config) = self.input.take()?;
        // A map with moving obstacles is flown with replanning.
        let t0 = web_time::Instant::now();
        let clock_ms = || t0.elapsed().as_secs_f64() * 1e3;
        Some(fly_plan(&vehicle, &map, &plan.waypoints_m, &config, &clock_ms).map_err(|e| e.to_string()))
    }
}
