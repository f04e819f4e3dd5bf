//! A flight with replanning, a step at a time: the closed loop
//! ([`crate::sim::stepper::FlightSim`]) with the replanner watching each
//! step and the world's moves handed in before it. [`super::fly_replanning`]
//! flies one to the end at once; a live flight in the browser steps one a
//! frame's worth at a time. The steps are the same, so is the flight.

use std::cell::RefCell;
use std::rc::Rc;

use glam::DVec3;

use super::bound::{FlightBound, FlightStop};
use super::replanner::{Committed, Replanner};
use super::tracker::Tracker;
use super::world::{FlightFeed, FlightProgress, World};
use super::{ReplanConfig, ReplanEvent, ReplanFlight};
use crate::error::{Error, Result};
use crate::model::VehicleParams;
use crate::planning::PlanningProblem;
use crate::planning::moving::min_clearance_moving_m;
use crate::planning::path::SampledLeg;
use crate::sim::mission::{FlightConfig, MAX_MISSION_S, check_waypoints, terrain_clearance_aloft_m};
use crate::sim::reference::{MissionReference, Stage};
use crate::sim::stepper::FlightSim;

/// A flight with replanning in progress.
pub struct ReplanSim<'a> {
    sim: FlightSim,
    committed: Rc<Committed>,
    planner: Replanner<'a>,
    world: World,
    made: Vec<super::world::ObstacleMove>,
    uav_radius_m: f64,
    bound: FlightBound,
    replans_counted: usize,
    stopped_by: Option<FlightStop>,
}

impl<'a> ReplanSim<'a> {
    /// A flight through `waypoints_m` on `problem`'s map with replanning
    /// (see [`super::fly_replanning`]); `clock_ms` reads the wall clock (ms)
    /// for the replans' timing only.
    pub fn new(
        vehicle: &VehicleParams,
        problem: &PlanningProblem,
        waypoints_m: &[DVec3],
        flight: &FlightConfig,
        cfg: &ReplanConfig,
        clock_ms: Box<dyn Fn() -> f64 + 'a>,
    ) -> Result<Self> {
        cfg.validate()?;
        let map = problem.map();
        let wps = check_waypoints(map, waypoints_m)?;
        let initial = MissionReference::new(map.takeoff_m(), &wps, &flight.reference)?;
        let planned_s = initial.duration_s();
        if planned_s.is_nan() || planned_s > MAX_MISSION_S {
            return Err(Error::invalid(
                "waypoints",
                format!(
                    "the mission would last {planned_s:.0} s, more than the simulator's limit of {MAX_MISSION_S} s"
                ),
            ));
        }
        // The climb ends at the start waypoint, at rest: replans join no earlier.
        let climb = SampledLeg::through(&[map.takeoff_m(), map.mission.start_m]);
        let climb_end_s = MissionReference::from_stages(
            vec![Stage::Leg {
                leg: climb,
                cruise_speed_m_s: flight.reference.cruise_speed_m_s,
            }],
            &flight.reference,
        )?
        .duration_s();
        let committed = Rc::new(Committed(RefCell::new(initial)));
        let planner = Replanner {
            cfg: cfg.clone(),
            flight: flight.clone(),
            problem: problem.clone(),
            tracker: Tracker::new(&map.moving_obstacles, cfg.sensing_range_m, cfg.prediction),
            committed: committed.clone(),
            pending: None,
            next_sensor_s: 0.0,
            next_check_s: 0.0,
            next_period_s: cfg.period_s.unwrap_or(f64::INFINITY),
            seen_new: false,
            stopped: false,
            next_retry_s: 0.0,
            climb_end_s,
            events: Vec::new(),
            stops: 0,
            clock_ms,
        };
        Ok(Self {
            sim: FlightSim::new(vehicle, &*committed, flight).with_ground(map.ground.clone()),
            committed,
            planner,
            world: World::new(map),
            made: Vec::new(),
            uav_radius_m: vehicle.uav_radius_m(),
            bound: FlightBound::new(cfg, planned_s),
            replans_counted: 0,
            stopped_by: None,
        })
    }

    /// The time of the next step (s).
    pub fn t_s(&self) -> f64 {
        self.sim.t_s()
    }

    /// The flight is over.
    pub fn is_done(&self) -> bool {
        self.sim.is_done()
    }

    /// The replans so far.
    pub fn replans(&self) -> &[ReplanEvent] {
        &self.planner.events
    }

    /// Why the flight was cut short by its bound, once it was.
    pub fn stopped_by(&self) -> Option<FlightStop> {
        self.stopped_by
    }

    /// Flies one step: `feed` hands in the moves made at it, then the
    /// replanner sees the step, then `feed` sees the flight so far. False
    /// once the flight is over (its reference's end, a crash, or its
    /// bound: see [`Self::stopped_by`]).
    pub fn step(&mut self, feed: &mut dyn FlightFeed) -> bool {
        let more = self.step_unbounded(feed);
        let t = self.sim.t_s();
        for e in &self.planner.events[self.replans_counted..] {
            self.bound.replanned(e.t_s);
        }
        self.replans_counted = self.planner.events.len();
        if more && let Some(stop) = self.bound.check(t) {
            self.stopped_by = Some(stop);
            self.sim.end_early();
            return false;
        }
        more
    }

    fn step_unbounded(&mut self, feed: &mut dyn FlightFeed) -> bool {
        let committed = &*self.committed;
        let payload = |t: f64| committed.0.borrow().payload_at(t);
        let (planner, world, made) = (&mut self.planner, &mut self.world, &mut self.made);
        self.sim.step(committed, payload, |t, s, so_far| {
            feed.moves_at(t, made);
            for m in made.drain(..) {
                world.apply(m, t, &mut planner.tracker);
            }
            planner.on_step(t, s.pos_world_m);
            let tubes = || planner.tubes(t);
            feed.progress(&FlightProgress {
                t_s: t,
                report: so_far,
                replans: &planner.events,
                stops: planner.stops,
                committed: &committed.0.borrow(),
                moves: &world.moves,
                tubes: &tubes,
            });
        })
    }

    /// The flight and what it measured, exactly, against the obstacles
    /// where they really were, when.
    pub fn finish(self) -> ReplanFlight {
        let Self {
            sim,
            committed,
            planner,
            world,
            uav_radius_m,
            stopped_by,
            ..
        } = self;
        let mut report = sim.finish();
        let times: Vec<f64> = report.telemetry.iter().map(|r| r.t_s).collect();
        let path: Vec<DVec3> = report.telemetry.iter().map(|r| r.pos_m).collect();
        report.terrain_clearance_m = terrain_clearance_aloft_m(planner.problem.map(), &path, uav_radius_m);
        let (static_clearance_m, by_shape) =
            world.clearance_by_shape(&path, uav_radius_m, report.terrain_clearance_m.is_some());
        let moving_clearance_m =
            min_clearance_moving_m(&times, &path, &world.moving_truth(&planner.tracker), uav_radius_m);
        report.set_clearance(static_clearance_m.min(moving_clearance_m));
        report.set_shape_clearances(by_shape);
        let completed = stopped_by.is_none()
            && !report.collided
            && report.diverged.is_none()
            && report.hold_time_s.is_finite()
            && report.release_time_s.is_finite();
        let Replanner { events, stops, .. } = planner;
        let final_reference = committed.0.borrow().clone();
        ReplanFlight {
            report,
            replans: events,
            stops,
            moving_clearance_m,
            static_clearance_m,
            completed,
            final_reference,
            moves: world.moves,
            stopped_by,
        }
    }
}
