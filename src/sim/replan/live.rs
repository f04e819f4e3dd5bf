//! A live flight saved as a scenario file, to replay bit for bit: the map
//! as it was at take-off, the loaded airframe, the flight and replanning
//! settings, the plan flown, and the obstacles dragged while it flew as
//! timed moves (`fly --replan --scenario FILE`).
//!
//! The moves carry the simulated time of the step they were made at, and a
//! replay makes each at the first step at or after its time: the same
//! steps, so the same flight.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::tracker::Prediction;
use super::world::{ObstacleMove, Replay, validate_moves};
use super::{ReplanConfig, ReplanFlight, fly_replanning_fed};
use crate::error::{Error, Result};
use crate::model::VehicleParams;
use crate::model::wind::WindConfig;
use crate::planning::{Map, ObjectiveWeights, PlanningProblem};
use crate::sim::{FlightConfig, ReferenceParams};

/// The `format` line of a scenario file.
pub const SCENARIO_FORMAT: &str = "quadplan-live-flight-1";

/// The flight settings a scenario keeps (the rest are the defaults).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFlight {
    /// Sensor-noise seed.
    pub seed: u64,
    /// Cruise speed of the reference (m/s).
    pub cruise_speed_m_s: f64,
    /// Turbulence seed.
    pub wind_seed: u64,
    /// The wind.
    pub wind: WindConfig,
}

/// A live flight, saved.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LiveScenario {
    /// [`SCENARIO_FORMAT`].
    pub format: String,
    /// The nine waypoints flown (m).
    pub waypoints_m: Vec<DVec3>,
    /// The obstacles dragged while flying, in time order.
    #[serde(default)]
    pub moves: Vec<ObstacleMove>,
    /// The flight settings.
    pub flight: ScenarioFlight,
    /// The replanner's settings.
    pub replan: ReplanConfig,
    /// The airframe with its payload.
    pub vehicle: VehicleParams,
    /// The map at take-off.
    pub map: Map,
}

impl LiveScenario {
    /// The flight configuration it describes.
    pub fn flight_config(&self) -> FlightConfig {
        FlightConfig {
            seed: self.flight.seed,
            reference: ReferenceParams {
                cruise_speed_m_s: self.flight.cruise_speed_m_s,
                ..ReferenceParams::default()
            },
            wind: self.flight.wind.clone(),
            wind_seed: self.flight.wind_seed,
            ..FlightConfig::default()
        }
    }

    /// Checks every part, naming the field at fault.
    pub fn validate(&self) -> Result<()> {
        if self.format != SCENARIO_FORMAT {
            return Err(Error::invalid(
                "format",
                format!("expected \"{SCENARIO_FORMAT}\", got \"{}\"", self.format),
            ));
        }
        self.vehicle.validate().map_err(|e| e.under("vehicle"))?;
        self.map
            .validate(self.vehicle.uav_radius_m())
            .map_err(|e| e.under("map"))?;
        self.replan.validate()?;
        if self.waypoints_m.len() != 9 {
            return Err(Error::invalid(
                "waypoints_m",
                format!("need 9 waypoints, got {}", self.waypoints_m.len()),
            ));
        }
        for (i, w) in self.waypoints_m.iter().enumerate() {
            self.map.check_waypoint(&format!("waypoints_m[{i}]"), *w)?;
        }
        if self.replan.prediction == Prediction::Oracle {
            // A saved flight was flown; an oracle would know the drags before they were made.
            return Err(Error::invalid(
                "replan.prediction",
                "\"oracle\" is for benchmarks only (it reads the obstacles' script); use \"turn_rate\" or \"constant_velocity\"",
            ));
        }
        let flight = self.flight_config();
        flight.reference.validate().map_err(|e| e.under("flight"))?;
        self.flight.wind.validate().map_err(|e| e.under("flight"))?;
        validate_moves(&self.map, &self.moves)?;
        // As a vehicle file is: an airframe the controller cannot fly is refused.
        if self.vehicle != VehicleParams::default().with_payload_kg(self.vehicle.mass.payload_kg)? {
            crate::sim::check_closed_loop(&self.vehicle)?;
        }
        Ok(())
    }

    /// Reads and checks a scenario (TOML).
    pub fn parse(text: &str) -> Result<Self> {
        let s: Self = toml::from_str(text).map_err(|e| Error::Parse {
            what: "live-flight scenario".into(),
            message: e.to_string(),
        })?;
        s.validate()?;
        Ok(s)
    }

    /// The scenario as TOML.
    pub fn to_toml(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| Error::Parse {
            what: "live-flight scenario".into(),
            message: e.to_string(),
        })
    }

    /// Flies it again with its moves read back; `clock_ms` times the replans.
    pub fn replay(&self, clock_ms: &dyn Fn() -> f64) -> Result<ReplanFlight> {
        self.validate()?;
        let flight = self.flight_config();
        let problem = PlanningProblem::new(
            self.map.clone(),
            &self.vehicle,
            self.flight.cruise_speed_m_s,
            ObjectiveWeights::default(),
        )?;
        fly_replanning_fed(
            &self.vehicle,
            &problem,
            &self.waypoints_m,
            &flight,
            &self.replan,
            clock_ms,
            &mut Replay::new(&self.moves),
        )
    }
}
