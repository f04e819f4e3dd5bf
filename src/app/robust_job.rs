//! The app's robustness study: the shown plan flown [`FLIGHTS`] times under
//! the panel's wind, on a background thread natively and a few flights per
//! frame in the browser (no threads there), so the UI never waits. Same
//! seeds and figures as `quadplan robust`.

use crate::model::VehicleParams;
use crate::optim::Algorithm;
use crate::planning::{Map, PlanSummary};
use crate::sim::robust::fly_one;
use crate::sim::{FlightConfig, FlightOutcome, Robustness};

/// Flights of one study in the app.
pub const FLIGHTS: usize = 100;

/// What the job is flying, shared by both back ends.
struct Study {
    vehicle: VehicleParams,
    map: Map,
    plan: PlanSummary,
    config: FlightConfig,
}

impl Study {
    fn flight(&self, i: usize) -> Result<FlightOutcome, String> {
        fly_one(&self.vehicle, &self.map, &self.plan.waypoints_m, &self.config, i, 1).map_err(|e| e.to_string())
    }

    fn summary(&self, outcomes: &[FlightOutcome]) -> Robustness {
        Robustness::of(outcomes, self.plan.min_clearance_m)
    }
}

/// A finished or running study.
#[derive(Clone, Debug, Default)]
pub struct RobustnessResult {
    /// The flights so far.
    pub outcomes: Vec<FlightOutcome>,
    /// Their figures, once all flights are in.
    pub summary: Option<Robustness>,
    /// Why it failed.
    pub error: Option<String>,
}

#[cfg(not(target_arch = "wasm32"))]
mod backend {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    use std::sync::mpsc::{Receiver, channel};

    use rayon::prelude::*;

    use super::{FLIGHTS, RobustnessResult, Study};

    /// Runs the study on its own thread (the flights in parallel).
    pub struct Job {
        rx: Receiver<RobustnessResult>,
        done: Arc<AtomicUsize>,
        cancel: Arc<AtomicBool>,
    }

    impl Job {
        pub(super) fn spawn(study: Study, repaint: impl Fn() + Send + Sync + 'static) -> Self {
            let (tx, rx) = channel();
            let done = Arc::new(AtomicUsize::new(0));
            let cancel = Arc::new(AtomicBool::new(false));
            let (d, c) = (done.clone(), cancel.clone());
            std::thread::spawn(move || {
                let flown: Result<Vec<_>, String> = (0..FLIGHTS)
                    .into_par_iter()
                    .map(|i| {
                        if c.load(Ordering::Relaxed) {
                            return Err("cancelled".to_string());
                        }
                        let r = study.flight(i);
                        d.fetch_add(1, Ordering::Relaxed);
                        repaint();
                        r
                    })
                    .collect();
                let result = match flown {
                    Ok(outcomes) => RobustnessResult {
                        summary: Some(study.summary(&outcomes)),
                        outcomes,
                        error: None,
                    },
                    Err(e) => RobustnessResult {
                        error: Some(e),
                        ..Default::default()
                    },
                };
                let _ = tx.send(result);
                repaint();
            });
            Self { rx, done, cancel }
        }

        /// Flights done so far.
        pub fn done(&self) -> usize {
            self.done.load(Ordering::Relaxed)
        }

        /// The result, once every flight is in.
        pub fn poll(&mut self) -> Option<RobustnessResult> {
            self.rx.try_recv().ok()
        }
    }

    impl Drop for Job {
        fn drop(&mut self) {
            self.cancel.store(true, Ordering::Relaxed);
        }
    }
}

#[cfg(target_arch = "wasm32")]
mod backend {
    use web_time::Instant;

    use super::{FLIGHTS, RobustnessResult, Study};

    /// Time one frame may spend flying (ms).
    const FRAME_BUDGET_MS: f64 = 12.0;

    /// Flies the study a few flights per frame.
    pub struct Job {
        study: Study,
        result: RobustnessResult,
    }

    impl Job {
        pub(super) fn spawn(study: Study, _repaint: impl Fn() + Send + Sync + 'static) -> Self {
            Self {
                study,
                result: RobustnessResult::default(),
            }
        }

        /// Flights done so far.
        pub fn done(&self) -> usize {
            self.result.outcomes.len()
        }

        /// Flies within this frame's budget; the result once every flight is in.
        pub fn poll(&mut self) -> Option<RobustnessResult> {
            let t0 = Instant::now();
            while self.result.outcomes.len() < FLIGHTS && t0.elapsed().as_secs_f64() * 1e3 < FRAME_BUDGET_MS {
                match self.study.flight(self.result.outcomes.len()) {
                    Ok(o) => self.result.outcomes.push(o),
                    Err(e) => {
                        self.result.error = Some(e);
                        return Some(std::mem::take(&mut self.result));
                    }
                }
            }
            if self.result.outcomes.len() < FLIGHTS {
                return None;
            }
            self.result.summary = Some(self.study.summary(&self.result.outcomes));
            Some(std::mem::take(&mut self.result))
        }
    }
}

/// A running robustness study of one algorithm's plan.
pub struct RobustJob {
    /// Whose plan.
    pub algo: Algorithm,
    job: backend::Job,
}

impl RobustJob {
    /// Starts flying `plan` [`FLIGHTS`] times with `config` (wind included).
    pub fn spawn(
        algo: Algorithm,
        vehicle: VehicleParams,
        map: Map,
        plan: PlanSummary,
        config: FlightConfig,
        repaint: impl Fn() + Send + Sync + 'static,
    ) -> Self {
        let study = Study {
            vehicle,
            map,
            plan,
            config,
        };
        Self {
            algo,
            job: backend::Job::spawn(study, repaint),
        }
    }

    /// Flights done so far.
    pub fn done(&self) -> usize {
        self.job.done()
    }

    /// The result, once every flight is in (or the study failed).
    pub fn poll(&mut self) -> Option<RobustnessResult> {
        self.job.poll()
    }
}
