//! The session's flights: the flight configuration from the settings (wind
//! included), flying and re-flying plans on background jobs, and the
//! robustness study of the shown plan.

use super::robust_job::RobustJob;
use super::session::Session;
use super::worker::FlightJob;
use crate::model::WindConfig;
use crate::optim::Algorithm;
use crate::sim::{FlightConfig, ReferenceParams};

impl Session {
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
