//! CMA-ES's settings: step sizes of the first run, of restarts and of the
//! last local phase, population sizes and their growth, and the
//! convergence test's tolerances.

/// CMA-ES settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CmaesParams {
    /// Initial step size of the first run, as a fraction of each dimension's range.
    pub sigma0_fraction: f64,
    /// Population size of the first run; `None` = 4 + floor(3 ln n), the
    /// tutorial's default (n: the group's dimension).
    pub lambda0: Option<usize>,
    /// Factor by which each restart grows the population (1: BIPOP's small
    /// regime, the default; 2: IPOP-CMA-ES).
    pub lambda_growth: f64,
    /// A run has converged when its best values over the last generations
    /// differ by less than this, relative to their magnitude.
    pub tol_fun_rel: f64,
    /// ... or when sigma times the largest standard deviation falls below this
    /// (in units of the box's range).
    pub tol_x: f64,
    /// Active covariance update: the worst half of each generation shrinks
    /// the covariance along its directions (the tutorial's default weights).
    pub active: bool,
    /// One run per group of the search space, taking turns (cooperative
    /// coevolution); without groups, or when false, one run over all coordinates.
    pub cooperative: bool,
    /// Initial step size of each restart, as a fraction of the range.
    pub restart_sigma_fraction: f64,
    /// Restart with every point of the group at one random point of the box
    /// (only when the space is a list of points); otherwise, and when false,
    /// at a uniform random point of the box.
    pub collapsed_restarts: bool,
    /// A run is given up after this many generations if its best value
    /// is still `stall_gap_rel` (relative) above the best point; 0: never.
    pub stall_generations: usize,
    /// See [`CmaesParams::stall_generations`].
    pub stall_gap_rel: f64,
    /// Share of the budget, at the end, spent by one local run per group
    /// from the best point (0: none).
    pub refine_share: f64,
    /// Initial step size of the local runs, as a fraction of the range.
    pub refine_sigma_fraction: f64,
    /// Restarts take the space's starts ([`SearchSpace::with_starts`](super::SearchSpace::with_starts))
    /// before random points.
    pub space_starts: bool,
    /// Initial step size of a restart from one of the space's starts, as a
    /// fraction of the range.
    pub start_sigma_fraction: f64,
}

impl Default for CmaesParams {
    /// First step 0.3 of the range, restarts at 0.15 with the tutorial's
    /// population, the last 30 % of the budget local at 0.02; a run is over
    /// once its best values stall within 1 % (relative to their magnitude)
    /// or its steps fall below 1e-9 of the range; a run 2 % above the
    /// best after 80 generations is given up (the local runs excepted). Measured on the three maps
    /// (bench quality, 100 seeds) against other settings in `docs/explanation/paper-notes.md`.
    fn default() -> Self {
        Self {
            sigma0_fraction: 0.3,
            lambda0: None,
            lambda_growth: 1.0,
            tol_fun_rel: 1e-2,
            tol_x: 1e-9,
            active: true,
            cooperative: true,
            restart_sigma_fraction: 0.15,
            collapsed_restarts: true,
            stall_generations: 80,
            stall_gap_rel: 0.02,
            refine_share: 0.3,
            refine_sigma_fraction: 0.02,
            space_starts: true,
            start_sigma_fraction: 0.02,
        }
    }
}

impl CmaesParams {
    /// The first run's population size in `dim` dimensions.
    pub fn first_lambda(&self, dim: usize) -> usize {
        self.lambda0
            .unwrap_or_else(|| 4 + (3.0 * (dim as f64).ln()).floor() as usize)
    }
}
