//! What a planning job reports to the session, the same for the native
//! threads (`worker.rs`) and the browser's per-frame stepping (`worker_web.rs`).

use crate::optim::{Snapshot, State};
use crate::planning::PlanSummary;

/// A planning job's report.
pub enum PlanMsg {
    /// The population after an iteration, with the history entries added since the last message.
    Progress(Box<Snapshot>),
    /// The run finished.
    Done {
        /// Best plan, checked.
        summary: Box<PlanSummary>,
        /// Final state.
        state: Box<State>,
        /// Planning time (ms): wall time without pauses and the watching pace
        /// natively, time spent stepping in the browser.
        elapsed_ms: f64,
    },
    /// The run could not start.
    Failed(String),
}
