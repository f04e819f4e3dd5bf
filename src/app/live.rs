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
    /// Obstacles moved so far.
    pub moves: usize,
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
        let replan = ReplanConfig::default();
        let problem = PlanningProblem::new(
            map.clone(),
            &vehicle,
            flight.reference.cruise_speed_m_s,
            ObjectiveWeights::default(),
        )
        .map_err(|e| e.to_string())?;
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
            replan: replan.clone(),
            vehicle: vehicle.clone(),
            map,
        };
        scenario.validate().map_err(|e| e.to_string())?;
        let shared = Arc::new(Mutex::new(LiveShared {
            clock_t_s: 0.0,
            drags: Vec::new(),
            sim_t_s: 0.0,
            report: FlightReport::empty(),
            trace: ReplanTrace {
                replans: Vec::new(),
                reference_m: Vec::new(),
                sensing_range_m: replan.sensing_range_m,
                stops: 0,
            },
            moves: 0,
            done: None,
            abandoned: false,
        }));
        let job = Self {
            algo,
            vehicle,
            scenario,
            shared: shared.clone(),
        };
        let (vehicle, waypoints) = (job.vehicle.clone(), job.scenario.waypoints_m.clone());
        run_on_thread(move || {
            let started = web_time::Instant::now();
            let clock_ms = || started.elapsed().as_secs_f64() * 1e3;
            let mut feed = LiveFeed {
                shared: shared.clone(),
                published_rows: 0,
                published_replans: usize::MAX,
                repaint: &repaint,
            };
            let r = fly_replanning_fed(&vehicle, &problem, &waypoints, &flight, &replan, &clock_ms, &mut feed)
                .map_err(|e| e.to_string());
            lock(&shared).done = Some(r);
            repaint();
        })?;
        Ok(job)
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
    published_rows: usize,
    published_replans: usize,
    repaint: &'a (dyn Fn() + Send),
}

impl FlightFeed for LiveFeed<'_> {
    fn moves_at(&mut self, t_s: f64, out: &mut Vec<ObstacleMove>) {
        loop {
            let mut s = lock(&self.shared);
            if s.abandoned || t_s <= s.clock_t_s {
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
        let replans = p.replans.len() + p.stops + p.moves.len();
        if rows == self.published_rows && replans == self.published_replans {
            return;
        }
        let mut s = lock(&self.shared);
        s.sim_t_s = p.t_s;
        s.report
            .telemetry
            .extend_from_slice(&p.report.telemetry[self.published_rows..]);
        self.published_rows = rows;
        if replans != self.published_replans {
            self.published_replans = replans;
            s.trace.replans = p.replans.to_vec();
            s.trace.stops = p.stops;
            s.moves = p.moves.len();
            s.trace.reference_m = sample_reference(p.committed);
        }
        drop(s);
        (self.repaint)();
    }
}
