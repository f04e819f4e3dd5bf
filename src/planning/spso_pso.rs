//! SPSO's own optimiser as `SPSO_MAIN.m` runs it, for a baseline on its
//! benchmark: a particle swarm over the spherical vector, 500 particles for
//! 200 iterations, inertia w = 1 damped by 0.98 each iteration,
//! c1 = c2 = 1.5, each velocity clamped to half its variable's range, and
//! velocity mirroring (a particle that leaves the box turns back the next
//! time) before the position is clamped into it.
//!
//! As in the reference, the swarm is drawn again until one particle has a
//! finite cost (here at most [`MAX_INIT_SWARMS`] times: the reference would
//! loop without end), particles are updated one after the other with the
//! global best as it stands (a better particle at once leads the ones after
//! it), and each particle's r, then psi, then phi are updated, with their
//! own random factors. The random numbers are a seeded ChaCha8 stream, not
//! MATLAB's: runs match the reference in law, not draw for draw.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};
use crate::optim::{Objective, SearchSpace};

/// How many whole swarms are drawn at most before one has a finite cost.
pub const MAX_INIT_SWARMS: usize = 100;

/// `SPSO_MAIN.m`'s settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpsoPsoSettings {
    /// Swarm size (nPop).
    pub particles: usize,
    /// Iterations (MaxIt).
    pub iterations: usize,
    /// Inertia weight at the start (w).
    pub inertia: f64,
    /// Its damping per iteration (wdamp).
    pub inertia_damping: f64,
    /// Personal and global learning coefficients (c1, c2).
    pub c1: f64,
    /// Global learning coefficient.
    pub c2: f64,
    /// Velocity bound as a share of each variable's range (alpha).
    pub velocity_share: f64,
}

impl Default for SpsoPsoSettings {
    fn default() -> Self {
        Self {
            particles: 500,
            iterations: 200,
            inertia: 1.0,
            inertia_damping: 0.98,
            c1: 1.5,
            c2: 1.5,
            velocity_share: 0.5,
        }
    }
}

/// What a run found.
#[derive(Clone, Debug, PartialEq)]
pub struct SpsoPsoResult {
    /// The global best vector and its cost.
    pub best: Vec<f64>,
    /// Its cost.
    pub best_cost: f64,
    /// The global best's cost at the start of each iteration, as `BestCost` records it.
    pub best_cost_per_iteration: Vec<f64>,
    /// Objective evaluations spent (the initial swarms' included).
    pub evaluations: usize,
    /// Swarms drawn before one had a finite cost.
    pub initial_swarms: usize,
}

/// Runs SPSO's PSO on `objective` over `space`, whose variables come in
/// `blocks` interleaved groups (3 for SPSO's r, psi, phi: variable
/// `blocks * node + block`), updated block by block as the reference does.
pub fn spso_pso(
    objective: &(impl Objective + ?Sized),
    space: &SearchSpace,
    blocks: usize,
    settings: SpsoPsoSettings,
    seed: u64,
) -> Result<SpsoPsoResult> {
    let (lo, hi) = (space.lower(), space.upper());
    let dim = lo.len();
    if blocks == 0 || dim % blocks != 0 || settings.particles == 0 {
        return Err(Error::invalid(
            "spso_pso",
            format!("{dim} variables in {blocks} blocks, {} particles", settings.particles),
        ));
    }
    let v_max: Vec<f64> = (0..dim).map(|k| settings.velocity_share * (hi[k] - lo[k])).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cost_of = |x: &[f64]| {
        let c = objective.evaluate(x);
        if c.is_nan() { f64::INFINITY } else { c }
    };
    let (mut evaluations, mut initial_swarms) = (0, 0);
    let mut global: Option<(Vec<f64>, f64)> = None;
    let mut swarm: Vec<Particle> = Vec::new();
    while global.as_ref().is_none_or(|g| g.1 == f64::INFINITY) {
        if initial_swarms == MAX_INIT_SWARMS {
            return Err(Error::invalid(
                "spso_pso",
                format!(
                    "no finite cost in {MAX_INIT_SWARMS} swarms of {} random particles",
                    settings.particles
                ),
            ));
        }
        initial_swarms += 1;
        swarm.clear();
        for _ in 0..settings.particles {
            let x: Vec<f64> = (0..dim)
                .map(|k| lo[k] + (hi[k] - lo[k]) * rng.random::<f64>())
                .collect();
            let cost = cost_of(&x);
            evaluations += 1;
            if global.as_ref().is_none_or(|g| cost < g.1) {
                global = Some((x.clone(), cost));
            }
            swarm.push(Particle {
                velocity: vec![0.0; dim],
                best: x.clone(),
                best_cost: cost,
                x,
            });
        }
    }
    let Some((mut g_best, mut g_cost)) = global else {
        unreachable!("the loop above ends with a finite global best")
    };
    let nodes = dim / blocks;
    let mut w = settings.inertia;
    let mut history = Vec::with_capacity(settings.iterations);
    for _ in 0..settings.iterations {
        history.push(g_cost);
        for p in &mut swarm {
            for block in 0..blocks {
                let coords: Vec<usize> = (0..nodes).map(|n| blocks * n + block).collect();
                let r1: Vec<f64> = coords.iter().map(|_| rng.random::<f64>()).collect();
                let r2: Vec<f64> = coords.iter().map(|_| rng.random::<f64>()).collect();
                for (m, &k) in coords.iter().enumerate() {
                    let v = w * p.velocity[k]
                        + settings.c1 * r1[m] * (p.best[k] - p.x[k])
                        + settings.c2 * r2[m] * (g_best[k] - p.x[k]);
                    p.velocity[k] = v.max(-v_max[k]).min(v_max[k]);
                    p.x[k] += p.velocity[k];
                    if p.x[k] < lo[k] || p.x[k] > hi[k] {
                        p.velocity[k] = -p.velocity[k];
                    }
                    p.x[k] = p.x[k].max(lo[k]).min(hi[k]);
                }
            }
            let cost = cost_of(&p.x);
            evaluations += 1;
            if cost < p.best_cost {
                p.best.clone_from(&p.x);
                p.best_cost = cost;
                if cost < g_cost {
                    g_best.clone_from(&p.x);
                    g_cost = cost;
                }
            }
        }
        w *= settings.inertia_damping;
    }
    Ok(SpsoPsoResult {
        best: g_best,
        best_cost: g_cost,
        best_cost_per_iteration: history,
        evaluations,
        initial_swarms,
    })
}

/// One particle: where it is, how it moves, and the best it has been.
struct Particle {
    x: Vec<f64>,
    velocity: Vec<f64>,
    best: Vec<f64>,
    best_cost: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_finds_the_bottom_of_a_bowl_and_counts_its_evaluations() {
        let space = SearchSpace::new(vec![-5.0; 6], vec![5.0; 6]).unwrap();
        let bowl = |x: &[f64]| x.iter().map(|v| (v - 1.0) * (v - 1.0)).sum::<f64>();
        let settings = SpsoPsoSettings {
            particles: 40,
            iterations: 150,
            ..SpsoPsoSettings::default()
        };
        let r = spso_pso(&bowl, &space, 3, settings, 7).unwrap();
        assert!(r.best_cost < 1e-6, "{}", r.best_cost);
        assert_eq!(r.evaluations, 40 + 40 * 150);
        assert_eq!(r.initial_swarms, 1);
        assert!(r.best_cost_per_iteration.windows(2).all(|w| w[1] <= w[0]));
        assert_eq!(r, spso_pso(&bowl, &space, 3, settings, 7).unwrap(), "seeded");
    }

    #[test]
    fn an_objective_with_no_finite_cost_stops_after_the_initial_swarms() {
        let space = SearchSpace::new(vec![0.0; 3], vec![1.0; 3]).unwrap();
        let wall = |_: &[f64]| f64::INFINITY;
        let settings = SpsoPsoSettings {
            particles: 5,
            ..SpsoPsoSettings::default()
        };
        let e = spso_pso(&wall, &space, 3, settings, 1).unwrap_err().to_string();
        assert!(e.contains("no finite cost in 100 swarms"), "{e}");
        assert!(
            spso_pso(&wall, &space, 2, settings, 1).is_err(),
            "3 variables in 2 blocks"
        );
    }
}
