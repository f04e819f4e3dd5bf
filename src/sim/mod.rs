//! Mission simulation: the timed reference and the closed-loop runner that
//! measures a flight, in still air or in wind, and the Monte-Carlo
//! robustness study of a plan. Pure core: plain data in, plain data out.

pub mod mission;
pub mod reference;
pub mod replan;
pub mod report;
pub mod robust;
pub mod stepper;
pub mod vehicle_check;

pub use mission::{
    Divergence, FlightConfig, FlightReport, PayloadEvent, Reference, ShapeClearance, TelemetryRow, fly_mission,
    fly_mission_reference, fly_mission_until, fly_reference,
};
pub use reference::{JoinState, MissionReference, PayloadStage, ReferenceParams, Stage};
pub use robust::{FlightOutcome, Robustness, fly_many};
pub use vehicle_check::{check_closed_loop, load_vehicle};
