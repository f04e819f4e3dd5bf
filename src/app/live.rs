//! A live flight: the flight with replanning simulated on its own thread at
//! the pace of the playback clock, so what the view shows is what is being
//! flown now. Obstacles dragged meanwhile are handed to the flight's world
//! (the vehicle senses them at their new place and replans), and the moves
//! are kept so the flight can be saved as a scenario file and replayed bit
//! for bit (`fly --replan --scenario FILE`).
//!
//! The UI and the flight share one [`LiveShared`] behind a mutex: the UI
//! writes the clock and the drags, the flight the telemetry, the replans and
//! its result. On the desktop the flight runs on its own thread and waits
//! for the clock; the browser has no threads, so there the frames step it
//! ([`LiveFlight::pump`]) up to the clock, a few milliseconds a frame. The
//! steps are the same either way, and so is the flight.

use std::sync::{Arc, Mutex, MutexGuard};

use glam::DVec3;

use crate::model::VehicleParams;
use crate::optim::Algorithm;
use crate::planning::{Map, ObjectiveWeights, PlanSummary, PlanningProblem};
#[cfg(not(target_arch = "wasm32"))]
use crate::sim::replan::fly_replanning_fed;
use crate::sim::replan::live::{LiveScenario, SCENARIO_FORMAT, ScenarioFlight};
#[cfg(target_arch = "wasm32")]
use crate::sim::replan::stepped::ReplanSim;
use crate::sim::replan::world::{FlightFeed, FlightProgress, ObstacleMove};
use crate::sim::replan::{ReplanConfig, ReplanFlight, ReplanTrace, sample_reference};
use crate::sim::{FlightConfig, FlightReport};

/// What the UI and a live flight share.
pub struct LiveShared {
    /// The playback clock (s): the flight does not step past it.
    pub clock_t_s: f64,
    /// Drags to hand over at the next step: obstacle and new centre (m).
    pub drags: Vec<(usize, DVec3)>,
    /// The time of the step flown last (s).
    pub sim_t_s: f64,
    /// The flight so far (its telemetry as recorded).
    pub report: FlightReport,
    /// Its replans, the reference it flies now, its sensing range and stops.
    pub trace: ReplanTrace,
    /// The moves made so far (drags and a replay's), stamped with their steps.
    pub applied: Vec<ObstacleMove>,
    /// The result, when it is over.
    pub done: Option<Result<ReplanFlight, String>>,
    /// The UI let it go: fly to the end without waiting.
    pub abandoned: bool,
}

/// A live flight on its own thread.
pub struct LiveFlight {
    /// Which plan it flies.
    pub algo: Algorithm,
    /// The loaded airframe it flies with.
    pub vehicle: VehicleParams,
    /// Everything needed to replay it, but the moves (added at the end).
    pub scenario: LiveScenario,
    shared: Arc<Mutex<LiveShared>>,
    /// Moves the UI has seen (see [`Self::new_moves`]).
    synced: usize,
    /// In the browser, the flight itself, stepped from the frames.
    #[cfg(target_arch = "wasm32")]
    stepper: Option<(ReplanSim<'static>, LiveFeed)>,
}

/// How long a browser frame may spend stepping a live flight (ms).
pub const PUMP_BUDGET_MS: f64 = 12.0;

impl LiveFlight {
    /// Starts flying `plan` on `map` live; `repaint` wakes the UI.
    pub fn spawn(
        algo: Algorithm,
        vehicle: VehicleParams,
        map: Map,
        plan: &PlanSummary,
        flight: FlightConfig,
        repaint: impl Fn() + Send + 'static,
    ) -> Result<Self, String> {
        let scenario = LiveScenario {
            format: SCENARIO_FORMAT.into(),
            waypoints_m: plan.waypoints_m.to_vec(),
            moves: Vec::new(),
            flight: ScenarioFlight {
                seed: flight.seed,
                cruise_speed_m_s: flight.reference.cruise_speed_m_s,
                wind_seed: flight.wind_seed,
                wind: flight.wind.clone(),
            },
            replan: ReplanConfig::default(),
            vehicle,
            map,
        };
        Self::replay(algo, scenario, repaint)
    }

    /// Flies a saved live flight live again: its moves are made at their
    /// times (as if dragged then), and drags made now come on top.
    pub fn replay(
        algo: Algorithm,
        scenario: LiveScenario,
        repaint: impl Fn() + Send + 'static,
    ) -> Result<Self, String> {
        scenario.validate().map_err(|e| e.to_string())?;
        let problem = PlanningProblem::new(
            scenario.map.clone(),
            &scenario.vehicle,
            scenario.flight.cruise_speed_m_s,
            ObjectiveWeights::default(),
        )
        .map_err(|e| e.to_string())?;
        let shared = Arc::new(Mutex::new(LiveShared {
            clock_t_s: 0.0,
            drags: Vec::new(),
            sim_t_s: 0.0,
            report: FlightReport::empty(),
            trace: ReplanTrace {
                replans: Vec::new(),
                reference_m: Vec::new(),
                sensing_range_m: scenario.replan.sensing_range_m,
                stops: 0,
                tubes: Vec::new(),
            },
            applied: Vec::new(),
            done: None,
            abandoned: false,
        }));
        let mut scripted = scenario.moves.clone();
        scripted.reverse();
        let mut job = Self {
            algo,
            vehicle: scenario.vehicle.clone(),
            scenario: LiveScenario {
                moves: Vec::new(),
                ..scenario
            },
            shared: shared.clone(),
            synced: 0,
            #[cfg(target_arch = "wasm32")]
            stepper: None,
        };
        let feed = LiveFeed {
            shared: shared.clone(),
            scripted,
            published_rows: 0,
            published_changes: usize::MAX,
            repaint: Box::new(repaint),
            waits: cfg!(not(target_arch = "wasm32")),
        };
        job.start(problem, feed)?;
        Ok(job)
    }

    /// Flies on a thread, waiting for the playback clock at each step.
    #[cfg(not(target_arch = "wasm32"))]
    fn start(&mut self, problem: PlanningProblem, mut feed: LiveFeed) -> Result<(), String> {
        let s = self.scenario.clone();
        let shared = self.shared.clone();
        std::thread::Builder::new()
            .name("live-flight".into())
            .spawn(move || {
                let started = web_time::Instant::now();
                let clock_ms = || started.elapsed().as_secs_f64() * 1e3;
                let flight = s.flight_config();
                let r = fly_replanning_fed(
                    &s.vehicle,
                    &problem,
                    &s.waypoints_m,
                    &flight,
                    &s.replan,
                    &clock_ms,
                    &mut feed,
                )
                .map_err(|e| e.to_string());
                lock(&shared).done = Some(r);
                (feed.repaint)();
            })
            .map(|_| ())
            .map_err(|e| format!("cannot start the live flight: {e}"))
    }

    /// The browser has no threads: the flight is stepped by [`Self::pump`]
    /// from the frames, up to the playback clock.
    #[cfg(target_arch = "wasm32")]
    fn start(&mut self, problem: PlanningProblem, feed: LiveFeed) -> Result<(), String> {
        let s = &self.scenario;
        let started = web_time::Instant::now();
        let sim = ReplanSim::new(
            &s.vehicle,
            &problem,
            &s.waypoints_m,
            &s.flight_config(),
            &s.replan,
            Box::new(move || started.elapsed().as_secs_f64() * 1e3),
        )
        .map_err(|e| e.to_string())?;
        self.stepper = Some((sim, feed));
        Ok(())
    }

    /// Steps a browser live flight up to the playback clock, for at most
    /// [`PUMP_BUDGET_MS`] of this frame (a thread does it on the desktop).
    pub fn pump(&mut self) {
        #[cfg(target_arch = "wasm32")]
        {
            let clock_t_s = self.shared().clock_t_s;
            let Some((sim, feed)) = self.stepper.as_mut() else {
                return;
            };
            let t0 = web_time::Instant::now();
            let mut flying = true;
            for k in 0.. {
                if sim.t_s() > clock_t_s {
                    break;
                }
                if k % 64 == 63 && t0.elapsed().as_secs_f64() * 1e3 > PUMP_BUDGET_MS {
                    break;
                }
                if !sim.step(feed) {
                    flying = false;
                    break;
                }
            }
            if !flying && let Some((sim, _)) = self.stepper.take() {
                self.shared().done = Some(Ok(sim.finish()));
            }
        }
    }

    /// The moves the flight made since the last call (the UI puts the
    /// obstacles where they are now).
    pub fn new_moves(&mut self) -> Vec<ObstacleMove> {
        let s = lock(&self.shared);
        let out = s.applied.get(self.synced..).unwrap_or_default().to_vec();
        drop(s);
        self.synced += out.len();
        out
    }

    /// The shared state, locked (to draw from or to steer).
    pub fn shared(&self) -> MutexGuard<'_, LiveShared> {
        lock(&self.shared)
    }

    /// Hands a drag of obstacle `index` to `center_m` to the flight.
    pub fn drag(&self, index: usize, center_m: DVec3) {
        self.shared().drags.push((index, center_m));
    }

    /// The result, once the flight is over (taken once).
    pub fn poll(&self) -> Option<Result<ReplanFlight, String>> {
        self.shared().done.take()
    }
}

impl Drop for LiveFlight {
    fn drop(&mut self) {
        self.shared().abandoned = true;
    }
}

fn lock(m: &Mutex<LiveShared>) -> MutexGuard<'_, LiveShared> {
    // A panic on the flight thread leaves the data as it was: still drawable.
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// The flight's side of the sharing.
struct LiveFeed {
    shared: Arc<Mutex<LiveShared>>,
    /// A replay's moves still to make, the next last.
    scripted: Vec<ObstacleMove>,
    published_rows: usize,
    published_changes: usize,
    repaint: Box<dyn Fn() + Send>,
    /// Wait for the playback clock at each step (on a thread); without a
    /// thread the caller steps only up to the clock.
    waits: bool,
}

impl FlightFeed for LiveFeed {
    fn moves_at(&mut self, t_s: f64, out: &mut Vec<ObstacleMove>) {
        loop {
            let mut s = lock(&self.shared);
            if s.abandoned || t_s <= s.clock_t_s || !self.waits {
                while let Some(m) = self.scripted.pop_if(|m| m.t_s <= t_s) {
                    out.push(m);
                }
                out.extend(s.drags.drain(..).map(|(obstacle, center_m)| ObstacleMove {
                    t_s,
                    obstacle,
                    center_m,
                }));
                return;
            }
            drop(s);
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
    }

    fn progress(&mut self, p: &FlightProgress<'_>) {
        let rows = p.report.telemetry.len();
        let changes = p.replans.len() + p.stops + p.moves.len();
        if rows == self.published_rows && changes == self.published_changes {
            return;
        }
        let mut s = lock(&self.shared);
        s.sim_t_s = p.t_s;
        s.report
            .telemetry
            .extend_from_slice(&p.report.telemetry[self.published_rows..]);
        s.report.hold_time_s = p.report.hold_time_s;
        s.report.release_time_s = p.report.release_time_s;
        s.trace.tubes = (p.tubes)();
        self.published_rows = rows;
        if changes != self.published_changes {
            self.published_changes = changes;
            s.trace.replans = p.replans.to_vec();
            s.trace.stops = p.stops;
            s.applied = p.moves.to_vec();
            s.trace.reference_m = sample_reference(p.committed);
        }
        drop(s);
        (self.repaint)();
    }
}
