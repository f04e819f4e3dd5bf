//! The remainders a replan tries: the committed one, the straight lines,
//! roadmap routes around the obstacles where they are predicted, and the
//! optimiser's search from them within the evaluation budget and the
//! wall-clock watchdog; and the reference a chosen remainder makes.

use super::remainder::{Remainder, snapshot_map};
use super::replanner::Replanner;
use crate::error::Result;
use crate::optim::problem::ObjectiveRef;
use crate::optim::{Algorithm, OptimizerConfig, Run};
use crate::planning::path::SampledLeg;
use crate::planning::roadmap::{RoadmapParams, roadmap_starts};
use crate::sim::reference::{JoinState, MissionReference, PayloadStage, Stage};

/// The roadmaps of a replan's warm starts: smaller than the planner's, to
/// fit the replan's time.
const REPLAN_ROADMAP: RoadmapParams = RoadmapParams {
    roadmaps: 2,
    uniform_nodes: 60,
    bridge_nodes: 40,
    neighbours: 10,
    bridge_spread_fraction: 0.05,
    crease_nodes: 8,
    crease_offset_m: 0.05,
};

/// What a replan's optimisation found.
pub(super) struct Optimised {
    /// The best point.
    pub best: Vec<f64>,
    /// The committed remainder's point (for the hysteresis).
    pub committed: Vec<f64>,
    /// Evaluations spent.
    pub evaluations: usize,
    /// The watchdog stopped it.
    pub watchdog: bool,
}

impl Replanner<'_> {
    /// Runs the optimiser on the remainder: the best point, the committed
    /// remainder's point (for the hysteresis) and the evaluations spent.
    pub(super) fn optimise(
        &self,
        rem: &Remainder<'_>,
        committed: &MissionReference,
        join: &JoinState,
        _trigger: &str,
    ) -> Result<Optimised> {
        let mut space = rem.space()?;
        let committed_x = committed_points(rem, committed, join);
        let straight = straight_points(rem);
        // Roadmap routes around the obstacles where they will be in a while.
        if rem.legs.len() == 2 {
            let mut snap = snapshot_map(self.problem.map(), &rem.moving, join.t_s + 2.0);
            snap.mission.start_m = *rem.legs[0].fixed.last().unwrap_or(&join.pos_m);
            let routes = roadmap_starts(&snap, self.problem.inflate_m(), &REPLAN_ROADMAP, self.cfg.seed);
            let skip = 3 * (3 - rem.legs[0].free());
            let starts: Vec<Vec<f64>> = routes
                .into_iter()
                .map(|r| r[skip..].to_vec())
                .map(|mut x| {
                    space.clamp(&mut x);
                    x
                })
                .collect();
            space = space.with_starts(starts)?;
        }
        let agents = 10;
        let config = OptimizerConfig::new(Algorithm::Cmaes)
            .agents(agents)
            .iterations(self.cfg.budget / agents - 1)
            .seed(
                self.cfg
                    .seed
                    .wrapping_mul(1_000_003)
                    .wrapping_add(self.events.len() as u64),
            )
            .parallel(false);
        let initial = vec![committed_x.clone(), straight];
        let mut run = Run::with_ref(ObjectiveRef::Borrowed(rem), space, config, Some(&initial))?;
        // The watchdog: simulated time decides everything else, so a replan
        // that it does not stop is the same on any machine.
        let t0_ms = (self.clock_ms)();
        let mut watchdog = false;
        while run.step() {
            if (self.clock_ms)() - t0_ms > self.cfg.replan_watchdog_ms {
                watchdog = true;
                break;
            }
        }
        let state = run.state();
        Ok(Optimised {
            best: state.best_position.clone(),
            committed: committed_x,
            evaluations: state.evaluations,
            watchdog,
        })
    }

    /// The committed reference continued at the join with the remainder of `x`.
    pub(super) fn remainder_reference(
        &self,
        rem: &Remainder<'_>,
        committed: &MissionReference,
        join: &JoinState,
        x: &[f64],
    ) -> Result<MissionReference> {
        let p = &self.flight.reference;
        let mut stages = Vec::new();
        for (k, (leg, points)) in rem.legs.iter().zip(rem.points(x)).enumerate() {
            if k > 0 {
                stages.push(Stage::Pause(leg.pause_before_s));
            }
            stages.push(Stage::Leg {
                leg: SampledLeg::through(&points),
                cruise_speed_m_s: p.cruise_speed_m_s,
            });
            stages.push(Stage::Payload(if leg.loaded {
                PayloadStage::Released
            } else {
                PayloadStage::Held
            }));
        }
        stages.push(Stage::Pause(p.release_pause_s));
        committed.joined(join, stages, p)
    }
}

impl Remainder<'_> {
    /// J at `x`, NaN as +inf.
    pub(super) fn evaluate_checked(&self, x: &[f64]) -> f64 {
        let j = crate::optim::Objective::evaluate(self, x);
        if j.is_nan() { f64::INFINITY } else { j }
    }
}

/// The committed reference's positions where the remainder's free points
/// would sit: evenly in time between the join (or the leg's start) and the
/// leg's stop; a leg the committed reference does not reach gets its straight line.
fn committed_points(rem: &Remainder<'_>, committed: &MissionReference, join: &JoinState) -> Vec<f64> {
    let straight = straight_points(rem);
    let ends = [committed.hold_time_s(), committed.release_time_s()];
    let mut out = Vec::with_capacity(rem.dim());
    let mut k = 0;
    let first_leg_loaded = rem.legs.first().is_some_and(|l| l.loaded);
    for (i, leg) in rem.legs.iter().enumerate() {
        let end = ends[usize::from(first_leg_loaded) + i];
        let start = if i == 0 {
            join.t_s
        } else {
            ends[0] + rem.legs[i].pause_before_s
        };
        let n = leg.free();
        for j in 1..=n {
            if end.is_finite() && end > start {
                let t = start + (end - start) * j as f64 / (n + 1) as f64;
                out.extend(committed.sample(t).pos_world_m.to_array());
            } else {
                out.extend_from_slice(&straight[3 * k..3 * k + 3]);
            }
            k += 1;
        }
    }
    out
}

/// Each leg's free points on the straight line from its last fixed point to its stop.
fn straight_points(rem: &Remainder<'_>) -> Vec<f64> {
    let mut out = Vec::with_capacity(rem.dim());
    for leg in &rem.legs {
        let a = *leg.fixed.last().unwrap_or(&leg.stop);
        let n = leg.free();
        for j in 1..=n {
            out.extend(a.lerp(leg.stop, j as f64 / (n + 1) as f64).to_array());
        }
    }
    out
}
