//! The session's flights: the flight configuration from the settings (wind
//! included), flying and re-flying plans on background jobs, and the
//! robustness study of the shown plan.

use super::live::LiveFlight;
use super::robust_job::RobustJob;
use super::session::Session;
use super::worker::FlightJob;
use crate::model::{VehicleParams, WindConfig};
use crate::optim::Algorithm;
use crate::planning::{Map, PlanningProblem};
use crate::sim::replan::live::LiveScenario;
use crate::sim::{FlightConfig, ReferenceParams};
use glam::DVec3;

impl Session {
    /// The loaded airframe, or None with the status saying why it cannot fly.
    fn vehicle_to_fly(&mut self) -> Option<VehicleParams> {
        self.loaded_vehicle()
            .map_err(|e| self.status = format!("Cannot fly: {e}"))
            .ok()
    }

    /// The wind of the panel's preset.
    pub fn wind(&self) -> WindConfig {
        WindConfig::preset(&self.settings.wind).unwrap_or_default()
    }
    /// How the app flies: the settings' noise seed, cruise speed and wind.
    pub fn flight_config(&self) -> FlightConfig {
        FlightConfig {
            seed: self.settings.seed,
            reference: ReferenceParams {
                cruise_speed_m_s: self.settings.cruise_speed_m_s,
                ..ReferenceParams::default()
            },
            wind: self.wind(),
            wind_seed: self.settings.wind_seed,
            ..FlightConfig::default()
        }
    }
    /// True while a robustness study runs; with the flights done so far.
    pub fn robustness_progress(&self) -> Option<usize> {
        self.robust_job.as_ref().map(RobustJob::done)
    }
    /// Flies the shown plan [`super::robust_job::FLIGHTS`] times under the
    /// panel's wind, on a background job.
    pub fn start_robustness(&mut self) {
        let algo = self.shown;
        let Some(plan) = self.results.get(&algo).and_then(|r| r.summary.clone()) else {
            self.status = "Plan first: the robustness study flies the shown plan.".into();
            return;
        };
        let Some(vehicle) = self.vehicle_to_fly() else {
            return;
        };
        let repaint = self.repaint.clone();
        self.robustness = None;
        self.robust_job = Some(RobustJob::spawn(
            algo,
            vehicle,
            self.map.clone(),
            plan,
            self.flight_config(),
            move || repaint(),
        ));
    }
    /// Re-simulates every finished plan's flight (after payload or speed changed).
    pub fn refly_all(&mut self) {
        self.flight_jobs.clear();
        let algos: Vec<Algorithm> = self
            .results
            .iter()
            .filter(|(_, r)| r.summary.is_some())
            .map(|(a, _)| *a)
            .collect();
        for a in algos {
            self.fly(a);
        }
    }
    /// Simulates the flight through `algo`'s plan.
    pub fn fly(&mut self, algo: Algorithm) {
        let Some(plan) = self.results.get(&algo).and_then(|r| r.summary.clone()) else {
            return;
        };
        let Some(vehicle) = self.vehicle_to_fly() else {
            return;
        };
        let config = self.flight_config();
        self.flight_jobs.retain(|j| j.algo != algo);
        let repaint = self.repaint.clone();
        self.flight_jobs.push(FlightJob::spawn(
            algo,
            vehicle,
            self.map.clone(),
            plan,
            config,
            move || repaint(),
        ));
    }

    /// Takes a finished robustness study's result.
    pub(super) fn poll_robustness(&mut self) {
        if let Some(job) = self.robust_job.as_mut()
            && let Some(result) = job.poll()
        {
            let algo = job.algo;
            self.robust_job = None;
            self.status = match (&result.summary, &result.error) {
                (_, Some(e)) => format!("Robustness study failed: {e}"),
                (Some(r), None) => format!(
                    "{algo} under {} wind: P(collision) {:.2} (95 % {:.2}-{:.2}), margin needed {:.2} m",
                    self.settings.wind,
                    r.collision.estimate,
                    r.collision.ci95_lo,
                    r.collision.ci95_hi,
                    r.margin_needed_m
                ),
                (None, None) => String::new(),
            };
            self.robustness = Some((algo, result));
        }
    }

    /// Takes the finished flights; returns their algorithms.
    pub(super) fn poll_flights(&mut self) -> Vec<Algorithm> {
        let mut flown = Vec::new();
        self.flight_jobs.retain_mut(|job| match job.poll() {
            Some(result) => {
                let r = self.results.entry(job.algo).or_default();
                match result {
                    Ok((f, trace)) => {
                        r.flight = Some(f);
                        r.replan = trace;
                        r.flight_vehicle = Some(job.vehicle.clone());
                        r.error = None;
                    }
                    Err(e) => r.error = Some(e),
                }
                flown.push(job.algo);
                false
            }
            None => true,
        });
        flown
    }
}

impl Session {
    /// Flies `algo`'s plan live: simulated at the playback clock's pace, with
    /// obstacles dragged meanwhile moved in the world it senses.
    pub fn fly_live(&mut self, algo: Algorithm) {
        let Some(plan) = self.results.get(&algo).and_then(|r| r.summary.clone()) else {
            self.status = "Plan first: a live flight flies the shown plan.".into();
            return;
        };
        if let Some(p) = &self.map_problem {
            self.status = format!("Cannot fly: {p}");
            return;
        }
        let Some(vehicle) = self.vehicle_to_fly() else {
            return;
        };
        let repaint = self.repaint.clone();
        match LiveFlight::spawn(
            algo,
            vehicle,
            self.map.clone(),
            &plan,
            self.flight_config(),
            move || repaint(),
        ) {
            Ok(job) => {
                self.live = Some(job);
                self.status = format!("{algo}: flying live; drag an obstacle into its path and it replans");
            }
            Err(e) => self.status = format!("Cannot fly live: {e}"),
        }
    }

    /// Flies a saved live flight live again in the window: its map, plan
    /// and settings, with its moves made at their times (`app --live-scenario`).
    pub fn replay_live(&mut self, scenario: LiveScenario, label: &str) {
        let algo = self.shown;
        self.set_map(scenario.map.clone(), label);
        self.settings.payload_kg = scenario.vehicle.mass.payload_kg;
        self.settings.cruise_speed_m_s = scenario.flight.cruise_speed_m_s;
        self.settings.seed = scenario.flight.seed;
        let summary = match <[DVec3; 9]>::try_from(scenario.waypoints_m.as_slice()) {
            Ok(w) => self
                .problem()
                .map(|p| p.summarize(&PlanningProblem::decision_vector(&w))),
            Err(_) => Err("a scenario flies nine waypoints".into()),
        };
        match summary {
            Ok(s) => self.results.entry(algo).or_default().summary = Some(s),
            Err(e) => {
                self.status = format!("Cannot replay: {e}");
                return;
            }
        }
        let repaint = self.repaint.clone();
        match LiveFlight::replay(algo, scenario, move || repaint()) {
            Ok(job) => {
                self.live = Some(job);
                self.status = format!("{label}: replaying a live flight");
            }
            Err(e) => self.status = format!("Cannot replay: {e}"),
        }
    }

    /// Puts the obstacles a live flight moved (a replay's moves) where they
    /// are now in the map shown.
    pub(super) fn sync_live_moves(&mut self) {
        let Some(live) = self.live.as_mut() else {
            return;
        };
        for m in live.new_moves() {
            if let Some(o) = self.map.obstacles.get_mut(m.obstacle) {
                o.center_m = m.center_m;
            }
        }
    }

    /// A drag during a live flight, finished: obstacle `index` stays where
    /// it was dragged (undoable like any edit), and the flight's world has
    /// it there from now on. The plan is not redone: the vehicle replans.
    pub fn live_drag(&mut self, index: usize, before: Map) {
        let Some(live) = &self.live else {
            return;
        };
        let Some(o) = self.map.obstacles.get(index) else {
            return;
        };
        if before == self.map {
            return;
        }
        live.drag(index, o.center_m);
        self.map.best_known = None;
        self.history.record(before);
    }

    /// Takes a finished live flight: its flight and replans become the
    /// shown result, and it is kept as a scenario to save. True when one ended.
    pub(super) fn poll_live(&mut self) -> bool {
        let Some(result) = self.live.as_ref().and_then(LiveFlight::poll) else {
            return false;
        };
        let Some(job) = self.live.take() else {
            return false;
        };
        let r = self.results.entry(job.algo).or_default();
        match result {
            Ok(f) => {
                self.status = format!(
                    "{}: live flight {}: replans {} ({} adopted), stops {}, obstacles moved {}, clearance {:.2} m",
                    job.algo,
                    if f.completed { "completed" } else { "NOT completed" },
                    f.replans.len(),
                    f.adopted(),
                    f.stops,
                    f.moves.len(),
                    f.moving_clearance_m.min(f.static_clearance_m),
                );
                r.replan = Some(f.trace(&job.scenario.replan));
                r.flight_vehicle = Some(job.vehicle.clone());
                r.error = None;
                let mut scenario = job.scenario.clone();
                scenario.moves = f.moves;
                r.flight = Some(f.report);
                self.last_live = Some(scenario);
            }
            Err(e) => r.error = Some(e),
        }
        true
    }

    /// Writes the last live flight as a scenario file; returns a message.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn save_live(&self, path: &std::path::Path) -> Result<String, String> {
        let s = self.last_live.as_ref().ok_or("no live flight flown yet")?;
        let text = s.to_toml().map_err(|e| e.to_string())?;
        crate::fsio::write_atomic(path, text.as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        Ok(format!(
            "Saved the live flight ({} moves) to {}: replay it with quadplan fly --replan --scenario {}",
            s.moves.len(),
            path.display(),
            path.display()
        ))
    }
}
