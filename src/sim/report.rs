//! A flight's figures: the report [`super::mission`] measures (Table 5 and
//! more), its telemetry rows, and why the watchdog ended a flight.

use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

use crate::world::SolidId;

/// Why the watchdog ended a flight.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Divergence {
    /// Time (s).
    pub t_s: f64,
    /// What was seen.
    pub cause: String,
}

/// One shape's clearance in a flight.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct ShapeClearance {
    /// Which shape: "obstacle 2", "cylinder 0", "box 1", "no-fly 0" or "terrain".
    #[cfg_attr(feature = "schema", schemars(with = "String"))]
    pub shape: SolidId,
    /// Its clearance, UAV radius off (m): negative where the vehicle reached into it.
    pub clearance_m: f64,
}

/// One telemetry row.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TelemetryRow {
    /// Time (s).
    pub t_s: f64,
    /// True position (m).
    pub pos_m: DVec3,
    /// True velocity (m/s, world frame).
    pub vel_m_s: DVec3,
    /// Reference position (m).
    pub ref_m: DVec3,
    /// True mass (kg).
    pub mass_kg: f64,
    /// True attitude, rotating body vectors into the world frame (roll,
    /// pitch, yaw via [`crate::model::dynamics::euler_zyx_rad`]).
    pub world_from_body: DQuat,
    /// Motor speeds (rad/s).
    pub motor_rad_s: [f64; 4],
    /// Energy used so far (J).
    pub energy_j: f64,
    /// The hover-thrust estimate, where the estimator is on (absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hover_thrust: Option<crate::control::HoverThrustReading>,
}

/// The mission figures (Table 5 and more), all measured on the simulated flight.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FlightReport {
    /// Flown path length, climb included (m).
    pub total_path_m: f64,
    /// Mean Euclidean tracking error, Eq. 52 as printed (m).
    pub mean_error_m: f64,
    /// Root-mean-square tracking error (m).
    pub rmse_m: f64,
    /// Largest tracking error (m).
    pub max_error_m: f64,
    /// Mission time, take-off to the end of the release pause (s).
    pub mission_time_s: f64,
    /// Electrical energy used, Eq. 21/23 integrated (J).
    pub energy_j: f64,
    /// Eq. 53 with the airframe's battery energy (%).
    pub energy_efficiency_pct: f64,
    /// Control steps in which something saturated: the mixer gave up
    /// demanded thrust or torque, or the altitude loop sat at its output or
    /// integrator limit (measured on the map-1 mission: none empty or with
    /// 1 kg, 19 196 with 2 kg, the largest payload accepted).
    pub saturated_steps: u64,
    /// Smallest clearance of the flown trajectory: centre distance - radius -
    /// UAV radius (m); +inf (`null` in JSON) on a map without obstacles.
    pub min_clearance_m: f64,
    /// Which static shape the flight came closest to (`obstacle 2`,
    /// `cylinder 0`, `box 1`, `no-fly 0`, or `terrain` by
    /// `terrain_clearance_m`), on a map with cylinders, boxes, no-fly zones
    /// or a terrain; left out on a map of spheres above a flat ground.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub closest_shape: Option<SolidId>,
    /// Each static shape's clearance, where `closest_shape` is given: the
    /// spheres, cylinders, boxes and no-fly zones in the map's order, then
    /// the terrain's (`terrain_clearance_m`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub shape_clearances: Vec<ShapeClearance>,
    /// On a map with a terrain: the flight's lowest height above it less
    /// the UAV radius (m), aloft: away from the stops on the ground, where
    /// the vehicle lands by design (`min_altitude_m` is the lowest over the
    /// whole flight); see [`super::mission::terrain_clearance_aloft_m`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain_clearance_m: Option<f64>,
    /// Lowest true height of the flight above the ground below it (m: its
    /// altitude on a flat ground, z = 0, or its height above the terrain).
    pub min_altitude_m: f64,
    /// True when the flight hit an obstacle or the ground.
    pub collided: bool,
    /// What it hit: `"obstacle"` or `"ground"` (the flight ends at a ground crash).
    pub collision_cause: Option<String>,
    /// Set when the watchdog ended the flight.
    pub diverged: Option<Divergence>,
    /// Time the payload was picked up (s).
    pub hold_time_s: f64,
    /// Time the payload was released (s).
    pub release_time_s: f64,
    /// Mean wind speed met along the flight (m/s; 0 in still air).
    pub wind_mean_m_s: f64,
    /// Highest wind speed met (m/s).
    pub wind_max_m_s: f64,
    /// Telemetry every `record_every` steps.
    #[serde(skip)]
    pub telemetry: Vec<TelemetryRow>,
}

impl FlightReport {
    /// Records the flown trajectory's exact clearance (m); a negative one is
    /// a collision with an obstacle (unless it had already ended on one).
    pub fn set_clearance(&mut self, min_clearance_m: f64) {
        self.min_clearance_m = min_clearance_m;
        if min_clearance_m < 0.0 && !self.collided {
            self.collided = true;
            self.collision_cause = Some("obstacle".into());
        }
    }

    /// Keeps each static shape's clearance, `by_shape` from
    /// [`crate::planning::Map::clearance_by_shape`], with the terrain's
    /// after them, and names the nearest of all; nothing where there is
    /// neither (a map of spheres above a flat ground).
    pub fn set_shape_clearances(&mut self, by_shape: Vec<(SolidId, f64)>) {
        let terrain = self.terrain_clearance_m.map(|c| (SolidId::Terrain, c));
        self.shape_clearances = by_shape
            .into_iter()
            .chain(terrain)
            .map(|(shape, clearance_m)| ShapeClearance { shape, clearance_m })
            .collect();
        if let Some(nearest) = self
            .shape_clearances
            .iter()
            .min_by(|a, b| a.clearance_m.total_cmp(&b.clearance_m))
        {
            self.closest_shape = Some(nearest.shape);
        }
    }

    /// The shape `min_clearance_m` was measured to: `closest_shape`, or
    /// where that is the terrain, the nearest of the others.
    pub fn nearest_solid(&self) -> Option<SolidId> {
        match self.closest_shape {
            Some(SolidId::Terrain) => self
                .shape_clearances
                .iter()
                .filter(|s| s.shape != SolidId::Terrain)
                .min_by(|a, b| a.clearance_m.total_cmp(&b.clearance_m))
                .map(|s| s.shape),
            other => other,
        }
    }

    /// A flight not flown yet: nothing measured, no payload event, no telemetry.
    pub fn empty() -> Self {
        Self {
            total_path_m: 0.0,
            mean_error_m: 0.0,
            rmse_m: 0.0,
            max_error_m: 0.0,
            mission_time_s: 0.0,
            energy_j: 0.0,
            energy_efficiency_pct: 100.0,
            saturated_steps: 0,
            min_clearance_m: f64::INFINITY,
            closest_shape: None,
            shape_clearances: Vec::new(),
            terrain_clearance_m: None,
            min_altitude_m: f64::INFINITY,
            collided: false,
            collision_cause: None,
            diverged: None,
            hold_time_s: f64::NAN,
            release_time_s: f64::NAN,
            wind_mean_m_s: 0.0,
            wind_max_m_s: 0.0,
            telemetry: Vec::new(),
        }
    }
}
