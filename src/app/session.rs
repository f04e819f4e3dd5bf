//! The app's model, free of widgets: the map being edited, the settings, the
//! planning and flight jobs and their results per algorithm. The panels read
//! it and call its methods; the background jobs report through channels that
//! [`Session::poll`] drains once per frame, so the UI never waits.

use std::collections::BTreeMap;
use std::sync::Arc;

use super::edit::EditHistory;
use super::live::LiveFlight;
use super::robust_job::{RobustJob, RobustnessResult};
pub use super::settings::{AlgoChoice, Settings};
use super::worker::{FlightJob, PlanJob, PlanMsg};
use crate::model::VehicleParams;
use crate::optim::{Algorithm, OptimizerConfig, State};
use crate::planning::{Map, ObjectiveWeights, PlanSummary, PlanningProblem};
use crate::sim::FlightReport;
use crate::sim::replan::ReplanTrace;
use crate::sim::replan::live::LiveScenario;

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
    /// What replanning did in that flight (a map with moving obstacles, or a live flight).
    pub replan: Option<ReplanTrace>,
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
    pub(super) planned: Option<PlanningProblem>,
    pub(super) plan_jobs: Vec<PlanJob>,
    pub(super) flight_jobs: Vec<FlightJob>,
    /// The live flight in progress.
    pub live: Option<LiveFlight>,
    /// The last live flight, finished: a scenario to save and replay.
    pub last_live: Option<LiveScenario>,
    pub(super) robust_job: Option<RobustJob>,
    pub(super) repaint: Arc<dyn Fn() + Send + Sync>,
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
            live: None,
            last_live: None,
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
        self.live = None;
        self.robust_job = None;
        self.robustness = None;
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
        // The map changed under it (an edit, undo or redo): a live flight's
        // world is no longer the map shown.
        self.live = None;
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
        self.poll_robustness();
        let flown = self.poll_flights();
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
