//! The app's model, free of widgets: the map being edited, the settings, the
//! planning and flight jobs and their results per algorithm. The panels read
//! it and call its methods; the background jobs report through channels that
//! [`Session::poll`] drains once per frame, so the UI never waits.

use std::collections::BTreeMap;
use std::sync::Arc;

use super::edit::EditHistory;
use super::robust_job::{RobustJob, RobustnessResult};
use super::worker::{FlightJob, PlanJob, PlanMsg};
use crate::model::{VehicleParams, WindConfig};
use crate::optim::{Algorithm, OptimizerConfig, State};
use crate::planning::{Map, ObjectiveWeights, PlanSummary, PlanningProblem};
use crate::sim::{FlightConfig, FlightReport, ReferenceParams};

/// One algorithm or all four side by side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AlgoChoice {
    /// A single optimiser.
    One(Algorithm),
    /// All five (the recommended planner and the paper's four), run together on the same seed.
    All,
}

impl AlgoChoice {
    /// The algorithms this choice runs.
    pub fn algorithms(self) -> Vec<Algorithm> {
        match self {
            AlgoChoice::One(a) => vec![a],
            AlgoChoice::All => Algorithm::ALL.to_vec(),
        }
    }
}

/// What the user set in the panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Which optimisers Plan runs.
    pub algo: AlgoChoice,
    /// Population size.
    pub agents: usize,
    /// Iterations (budget agents x (iterations + 1) evaluations for each).
    pub iterations: usize,
    /// Optimiser seed (also the sensor-noise seed of the flight).
    pub seed: u64,
    /// Payload picked up at the hold point (kg).
    pub payload_kg: f64,
    /// Cruise speed of the reference (m/s).
    pub cruise_speed_m_s: f64,
    /// Pause after each iteration so the swarm can be watched (ms); 0 = full speed.
    pub pace_ms: u64,
    /// Wind preset of the flights (one of [`crate::model::wind::PRESETS`]).
    pub wind: String,
    /// Seed of the turbulence.
    pub wind_seed: u64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            algo: AlgoChoice::One(Algorithm::RECOMMENDED),
            agents: 30,
            iterations: 500,
            seed: 1,
            payload_kg: 1.0,
            cruise_speed_m_s: ReferenceParams::default().cruise_speed_m_s,
            pace_ms: 4,
            wind: "calm".into(),
            wind_seed: 1,
        }
    }
}

/// Everything known about one algorithm's latest run on this map.
#[derive(Clone, Debug, Default)]
pub struct AlgoResult {
    /// The latest population (live while planning).
    pub state: Option<State>,
    /// The checked plan, once the run finished.
    pub summary: Option<PlanSummary>,
    /// Wall time of the run (ms), pauses and the watching pace ([`Settings::pace_ms`]) left out.
    pub plan_ms: Option<f64>,
    /// The flight through the plan.
    pub flight: Option<FlightReport>,
    /// The loaded airframe that flew it (payload applied).
    pub flight_vehicle: Option<VehicleParams>,
    /// Why planning or flying failed.
    pub error: Option<String>,
}

/// The app's model.
pub struct Session {
    /// Empty airframe (the payload is applied from the settings).
    pub vehicle: VehicleParams,
    /// The map being edited.
    pub map: Map,
    /// Where the map came from (for the title and the save field).
    pub map_label: String,
    /// Why the current map cannot be planned on (after an invalid edit).
    pub map_problem: Option<String>,
    /// Undo and redo of map edits.
    pub history: EditHistory,
    /// Panel settings.
    pub settings: Settings,
    /// Results per algorithm on the current map.
    pub results: BTreeMap<Algorithm, AlgoResult>,
    /// The algorithm whose plan is drawn, flown and played back.
    pub shown: Algorithm,
    /// A short line for the status bar.
    pub status: String,
    /// The latest robustness study: whose plan, and its flights and figures.
    pub robustness: Option<(Algorithm, RobustnessResult)>,
    planned: Option<PlanningProblem>,
    plan_jobs: Vec<PlanJob>,
    flight_jobs: Vec<FlightJob>,
    robust_job: Option<RobustJob>,
    repaint: Arc<dyn Fn() + Send + Sync>,
}

impl Session {
    /// A session on `map`; `repaint` wakes the UI when a job reports.
    pub fn new(map: Map, map_label: impl Into<String>, repaint: Arc<dyn Fn() + Send + Sync>) -> Self {
        Self {
            vehicle: VehicleParams::default(),
            map,
            map_label: map_label.into(),
            map_problem: None,
            history: EditHistory::default(),
            settings: Settings::default(),
            results: BTreeMap::new(),
            shown: Algorithm::RECOMMENDED,
            status: "Press Plan to run the optimiser.".into(),
            robustness: None,
            planned: None,
            plan_jobs: Vec::new(),
            flight_jobs: Vec::new(),
            robust_job: None,
            repaint,
        }
    }

    /// The airframe with the settings' payload, or why that payload is refused.
    pub fn loaded_vehicle(&self) -> Result<VehicleParams, String> {
        self.vehicle
            .with_payload_kg(self.settings.payload_kg)
            .map_err(|e| e.to_string())
    }

    /// The planning problem on the current map, or why there is none.
    pub fn problem(&self) -> Result<PlanningProblem, String> {
        let vehicle = self.loaded_vehicle()?;
        PlanningProblem::new(
            self.map.clone(),
            &vehicle,
            self.settings.cruise_speed_m_s,
            ObjectiveWeights::default(),
        )
        .map_err(|e| e.to_string())
    }

    /// The problem of the latest Plan (the map as it was then): the swarm's
    /// decision vectors are decoded on it.
    pub fn planned_problem(&self) -> Option<&PlanningProblem> {
        self.planned.as_ref()
    }

    /// True while any optimiser runs.
    pub fn is_planning(&self) -> bool {
        !self.plan_jobs.is_empty()
    }

    /// True while any flight is being simulated.
    pub fn is_flying(&self) -> bool {
        !self.flight_jobs.is_empty()
    }

    /// True while `algo` is planning.
    pub fn is_planning_algo(&self, algo: Algorithm) -> bool {
        self.plan_jobs.iter().any(|j| j.algo == algo)
    }

    /// True when planning is paused.
    pub fn is_paused(&self) -> bool {
        self.plan_jobs.first().is_some_and(|j| j.is_paused())
    }

    /// Starts the chosen optimisers; `warm` starts each from its last population.
    pub fn plan(&mut self, warm: bool) {
        self.cancel_jobs();
        let problem = match self.problem() {
            Ok(p) => p,
            Err(e) => {
                self.map_problem = Some(e.clone());
                self.status = format!("Cannot plan: {e}");
                return;
            }
        };
        self.map_problem = None;
        let algos = self.settings.algo.algorithms();
        if !algos.contains(&self.shown) {
            self.shown = algos[0];
        }
        for algo in algos {
            let config = OptimizerConfig::new(algo)
                .agents(self.settings.agents)
                .iterations(self.settings.iterations)
                .seed(self.settings.seed)
                .parallel(false);
            if let Err(e) = config.validate() {
                self.status = format!("Cannot plan: {e}");
                self.plan_jobs.clear();
                return;
            }
            let previous = self.results.get(&algo);
            let initial = warm.then(|| previous.and_then(warm_start)).flatten();
            let repaint = self.repaint.clone();
            self.plan_jobs.push(PlanJob::spawn(
                problem.clone(),
                config,
                initial,
                self.settings.pace_ms,
                move || repaint(),
            ));
            self.results.insert(algo, AlgoResult::default());
        }
        self.planned = Some(problem);
        self.status = format!(
            "Planning with {}{}...",
            self.settings
                .algo
                .algorithms()
                .iter()
                .map(|a| a.name())
                .collect::<Vec<_>>()
                .join(", "),
            if warm { " (warm start)" } else { "" }
        );
    }

    /// Pauses or resumes every running optimiser.
    pub fn set_paused(&mut self, paused: bool) {
        for j in &self.plan_jobs {
            j.set_paused(paused);
        }
    }

    /// Pauses (if running) and runs one more iteration of each optimiser.
    pub fn step(&mut self) {
        for j in &self.plan_jobs {
            j.set_paused(true);
            j.step_once();
        }
    }

    /// Stops the jobs and forgets every result on this map.
    pub fn reset(&mut self) {
        self.cancel_jobs();
        self.results.clear();
        self.status = "Reset. Press Plan to run the optimiser.".into();
    }

    fn cancel_jobs(&mut self) {
        self.plan_jobs.clear();
        self.flight_jobs.clear();
        self.robust_job = None;
        self.robustness = None;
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
        let vehicle = match self.loaded_vehicle() {
            Ok(v) => v,
            Err(e) => {
                self.status = format!("Cannot fly: {e}");
                return;
            }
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

    /// Replaces the map (loaded or chosen), dropping results. The switch is
    /// an edit like any other: Undo brings the previous map back, unsaved
    /// changes included.
    pub fn set_map(&mut self, map: Map, label: impl Into<String>) {
        self.reset();
        let before = std::mem::replace(&mut self.map, map);
        if before != self.map {
            self.history.record(before);
        }
        self.planned = None;
        self.map_label = label.into();
        self.map_problem = None;
        self.status = format!(
            "Loaded {}. Press Plan (Undo returns to the previous map).",
            self.map_label
        );
    }

    /// After an edit of the map (`before` is what it was): records it for undo
    /// and, if the map is still valid, replans warm; otherwise says why and stops.
    pub fn commit_edit(&mut self, before: Map) {
        if before == self.map {
            return;
        }
        // The stored best-known path belongs to the map as it was.
        self.map.best_known = None;
        self.history.record(before);
        self.after_change();
    }

    /// Undoes the last edit (a map switch included).
    pub fn undo(&mut self) {
        if let Some(m) = self.history.undo(&self.map) {
            self.restore(m);
        }
    }

    /// Redoes the last undone edit.
    pub fn redo(&mut self) {
        if let Some(m) = self.history.redo(&self.map) {
            self.restore(m);
        }
    }

    fn restore(&mut self, m: Map) {
        if m.name != self.map.name {
            self.map_label = m.name.clone();
        }
        self.map = m;
        self.after_change();
    }

    fn after_change(&mut self) {
        match self.map.validate(self.vehicle.uav_radius_m()) {
            Ok(()) => {
                self.map_problem = None;
                if !self.results.is_empty() {
                    self.plan(true);
                }
            }
            Err(e) => {
                self.cancel_jobs();
                self.map_problem = Some(e.to_string());
                self.status = format!("Planning stopped: {e}");
            }
        }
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
        let vehicle = match self.loaded_vehicle() {
            Ok(v) => v,
            Err(e) => {
                self.status = format!("Cannot fly: {e}");
                return;
            }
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

    /// Drains the jobs' messages; returns the algorithms whose flight just arrived.
    pub fn poll(&mut self) -> Vec<Algorithm> {
        let mut finished_plans = Vec::new();
        let mut failed = Vec::new();
        for job in &mut self.plan_jobs {
            for msg in job.poll() {
                let r = self.results.entry(job.algo).or_default();
                match msg {
                    PlanMsg::Progress(snapshot) => r.state = Some(State::from_snapshot(r.state.take(), *snapshot)),
                    PlanMsg::Done {
                        summary,
                        state,
                        elapsed_ms,
                    } => {
                        r.state = Some(*state);
                        r.summary = Some(*summary);
                        r.plan_ms = Some(elapsed_ms);
                        finished_plans.push(job.algo);
                    }
                    PlanMsg::Failed(e) => {
                        r.error = Some(e);
                        failed.push(job.algo);
                    }
                }
            }
        }
        self.plan_jobs
            .retain(|j| !finished_plans.contains(&j.algo) && !failed.contains(&j.algo));
        for a in &finished_plans {
            self.fly(*a);
        }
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
        let mut flown = Vec::new();
        self.flight_jobs.retain_mut(|job| match job.poll() {
            Some(result) => {
                let r = self.results.entry(job.algo).or_default();
                match result {
                    Ok(f) => {
                        r.flight = Some(f);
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
        if !finished_plans.is_empty() || !failed.is_empty() || !flown.is_empty() {
            self.status = self.summary_line();
        }
        flown
    }

    fn summary_line(&self) -> String {
        if let Some(e) = self.results.values().find_map(|r| r.error.as_ref()) {
            return format!("Failed: {e}");
        }
        let r = self.results.get(&self.shown);
        match r.and_then(|r| r.summary.as_ref()) {
            Some(s) if self.is_planning() => format!("{}: {:.2} m; others still planning...", self.shown, s.length_m),
            Some(s) => format!(
                "{}: {:.2} m, clearance {:.2} m, {}{}",
                self.shown,
                s.length_m,
                s.min_clearance_m,
                if s.collision_free { "collision-free" } else { "COLLIDES" },
                if self.is_flying() { "; flying..." } else { "" }
            ),
            None => "Planning...".into(),
        }
    }
}

/// The previous run's population with its best point first (the warm start).
fn warm_start(r: &AlgoResult) -> Option<Vec<Vec<f64>>> {
    let s = r.state.as_ref()?;
    let mut out = vec![s.best_position.clone()];
    out.extend(s.population.positions.iter().cloned());
    Some(out)
}
