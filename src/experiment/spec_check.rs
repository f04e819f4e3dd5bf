//! [`Spec::validate`]: what a spec may ask, refused by field.

use super::{MAX_ROBUST_FLIGHTS, MAX_SEEDS, MAX_TRANSLATIONS, Output, Spec, SpecObjective};
use crate::error::{Error, Result};
use crate::model::WindConfig;
use crate::optim::OptimizerConfig;

impl Spec {
    /// Rejects empty lists, unknown algorithms and presets, budgets no
    /// algorithm accepts, and counts out of range.
    pub fn validate(&self) -> Result<()> {
        if self.maps.is_empty() {
            return Err(Error::invalid("spec.maps", "name at least one map file"));
        }
        let algos = self.algorithms()?;
        if algos.is_empty() {
            return Err(Error::invalid("spec.algorithms", "name at least one algorithm"));
        }
        if !(1..=MAX_SEEDS).contains(&self.seeds) {
            return Err(Error::invalid(
                "spec.seeds",
                format!("need 1..={MAX_SEEDS}, got {}", self.seeds),
            ));
        }
        for a in algos {
            OptimizerConfig::new(a)
                .agents(self.agents)
                .iterations(self.iterations)
                .validate_for_dim(match self.objective {
                    SpecObjective::Paper => crate::planning::objective::DECISION_DIM,
                    SpecObjective::Spso => crate::planning::spso::DIMENSION,
                })?;
        }
        if self.objective == SpecObjective::Spso {
            let planned_only = [
                ("spec.fly", self.fly),
                ("spec.robustness", self.robustness.is_some()),
                ("spec.translations_m", !self.translations_m.is_empty()),
                ("spec.output", self.output == Output::Report),
            ];
            if let Some((field, _)) = planned_only.iter().find(|(_, set)| *set) {
                return Err(Error::invalid(
                    *field,
                    "the spso objective plans only (fly = false, no robustness or translations) into rows; report --suite DIR --objective spso ranks it",
                ));
            }
        }
        self.flight_wind()?;
        if self.wind.is_some() && !self.fly {
            return Err(Error::invalid("spec.wind", "is the wind of the flight: set fly = true"));
        }
        if self.translations_m.len() > MAX_TRANSLATIONS {
            return Err(Error::invalid(
                "spec.translations_m",
                format!("at most {MAX_TRANSLATIONS} offsets, got {}", self.translations_m.len()),
            ));
        }
        for (i, t) in self.translations_m.iter().enumerate() {
            if !t.iter().all(|v| v.is_finite() && v.abs() <= 1e6) {
                return Err(Error::invalid(
                    format!("spec.translations_m[{i}]"),
                    format!("need three finite numbers within 1e6 m, got {t:?}"),
                ));
            }
        }
        if let Some(r) = &self.robustness {
            WindConfig::preset(&r.wind).map_err(|e| Error::invalid("spec.robustness.wind", e.to_string()))?;
            if !(1..=MAX_ROBUST_FLIGHTS).contains(&r.flights) {
                return Err(Error::invalid(
                    "spec.robustness.flights",
                    format!("need 1..={MAX_ROBUST_FLIGHTS}, got {}", r.flights),
                ));
            }
        }
        Ok(())
    }
}
