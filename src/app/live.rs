//! A live flight: the flight with replanning simulated on its own thread at
//! the pace of the playback clock, so what the view shows is what is being
//! flown now. Obstacles dragged meanwhile are handed to the flight's world
//! (the vehicle senses them at their new place and replans), and the moves
//! are kept so the flight can be saved as a scenario file and replayed bit
//! for bit (`fly --replan --scenario FILE`).
//!
//! The UI and the flight share one [`LiveShared`] behind a mutex: the UI
//! writes the clock and the drags, the flight the telemetry, the replans and
//! its result. Live flights need a thread: the browser build has none.

use std::sync::{Arc, Mutex, MutexGuard};

use glam::DVec3;

use crate::model::VehicleParams;
use crate::optim::Algorithm;
use crate::planning::{Map, ObjectiveWeights, PlanSummary, PlanningProblem};
use crate::sim::replan::live::{LiveScenario, SCENARIO_FORMAT, ScenarioFlight};
use crate::sim::replan::world::{FlightFeed, FlightProgress, ObstacleMove};
use crate::sim::replan::{ReplanConfig, ReplanFlight, ReplanTrace, fly_replanning_fed, sample_reference};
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
}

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
            },
            applied: Vec::new(),
            done: None,
            abandoned: false,
        }));
        let mut scripted = scenario.moves.clone();
        scripted.reverse();
        let job = Self {
            algo,
            vehicle: scenario.vehicle.clone(),
            scenario: LiveScenario {
                moves: Vec::new(),
                ..scenario
            },
            shared: shared.clone(),
            synced: 0,
        };
        let s = job.scenario.clone();
        run_on_thread(move || {
            let started = web_time::Instant::now();
            let clock_ms = || started.elapsed().as_secs_f64() * 1e3;
            let mut feed = LiveFeed {
                shared: shared.clone(),
                scripted,
                published_rows: 0,
                published_changes: usize::MAX,
                repaint: &repaint,
            };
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
            repaint();
        })?;
        Ok(job)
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

#[cfg(not(target_arch = "wasm32"))]
fn run_on_thread(f: impl FnOnce() + Send + 'static) -> Result<(), String> {
    std::thread::Builder::new()
        .name("live-flight".into())
        .spawn(f)
        .map(|_| ())
        .map_err(|e| format!("cannot start the live flight: {e}"))
}

#[cfg(target_arch = "wasm32")]
fn run_on_thread(_f: impl FnOnce() + Send + 'static) -> Result<(), String> {
    Err("live flights run in the desktop app only (the browser build has no threads)".into())
}

/// The flight's side of the sharing.
struct LiveFeed<'a> {
    shared: Arc<Mutex<LiveShared>>,
    /// A replay's moves still to make, the next last.
    scripted: Vec<ObstacleMove>,
    published_rows: usize,
    published_changes: usize,
    repaint: &'a (dyn Fn() + Send),
}

impl FlightFeed for LiveFeed<'_> {
    fn moves_at(&mut self, t_s: f64, out: &mut Vec<ObstacleMove>) {
        loop {
            let mut s = lock(&self.shared);
            if s.abandoned || t_s <= s.clock_t_s {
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
