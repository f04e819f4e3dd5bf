//! The app's state in one line of JSON, for the browser test (the web build
//! writes it into the page) and for native tests.

impl super::QuadplanApp {
    /// One line describing the shown plan as JSON (the web build writes it to
    /// `#quadplan_status`, where the browser test reads it).
    pub fn status_json(&self) -> String {
        let r = self.session.results.get(&self.session.shown);
        let plan = r.and_then(|r| r.summary.as_ref());
        serde_json::json!({
            "status": self.session.status,
            "map": self.session.map.name,
            "algo": self.session.shown.name(),
            "seed": self.session.settings.seed,
            "planning": self.session.is_planning(),
            "collision_free": plan.map(|p| p.collision_free),
            "length_m": plan.map(|p| p.length_m),
            "min_clearance_m": plan.map(|p| p.min_clearance_m),
            "waypoints_m": plan.map(|p| p.waypoints_m.to_vec()),
            "flown": r.is_some_and(|r| r.flight.is_some()),
            "flight_path_m": r.and_then(|r| r.flight.as_ref()).map(|f| f.total_path_m),
            "flight_collided": r.and_then(|r| r.flight.as_ref()).map(|f| f.collided),
            "replans": r.and_then(|r| r.replan.as_ref()).map(|t| t.replans.len()),
            "live_t_s": self.session.live.as_ref().map(|l| l.shared().sim_t_s),
            "live_moves": self.session.last_live.as_ref().map(|s| s.moves.len()),
        })
        .to_string()
    }
}
