//! The black-box CMA-ES's settings ([`super::bipop`]): pycma's termination
//! options with pycma's defaults, the restart rule (IPOP or BIPOP, Hansen
//! 2009) and the first step size. These are the defaults of
//! `quadplan.minimize`; the planner's own CMA-ES settings are
//! [`super::CmaesParams`].

/// The first run's step size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sigma0 {
    /// A fraction of each coordinate's range (the box's width).
    Fraction(f64),
    /// The same standard deviation for every coordinate, in the
    /// objective's own units (pycma's `sigma0`).
    Absolute(f64),
}

/// What a run does once its termination criteria fire.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Restarts {
    /// No restart: the search ends with the first run.
    None,
    /// IPOP-CMA-ES (Auger and Hansen 2005): each restart multiplies the
    /// population by `incpopsize`.
    Ipop,
    /// BIPOP-CMA-ES (Hansen 2009): restarts alternate between IPOP's growing
    /// population and small populations with small, random step sizes,
    /// whichever regime has spent fewer evaluations, as pycma's `fmin`
    /// with `bipop=True` does.
    Bipop,
}

/// The black-box CMA-ES's settings; the names are pycma's options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlackBoxParams {
    /// First step size (default 0.2 of each range, Hansen's 2 on BBOB's [-5, 5]).
    pub sigma0: Sigma0,
    /// First population size; `None` = 4 + floor(3 ln n), and the restarts
    /// grow pycma's unrounded 4 + 3 ln n (8.83 in 5-D: 8, then 17, 35, ...).
    pub popsize: Option<usize>,
    /// Restart rule (default BIPOP).
    pub restarts: Restarts,
    /// Largest number of restarts (pycma's `restarts`); `None`: until the
    /// budget or `ftarget` ends the search.
    pub max_restarts: Option<usize>,
    /// Factor by which IPOP (and BIPOP's large regime) grows the population.
    pub incpopsize: f64,
    /// Active covariance update (pycma's `CMA_active`, on by default).
    pub active: bool,
    /// The search ends once a value at or below this is found.
    pub ftarget: f64,
    /// A run ends when the values of its current generation and of its last
    /// 10 + 30 n / lambda best values span less than this (absolute).
    pub tolfun: f64,
    /// ... or when its last best values alone span less than this (absolute).
    pub tolfunhist: f64,
    /// ... or when every coordinate's standard deviation and evolution path
    /// are below this, in the objective's units.
    pub tolx: f64,
    /// ... or after this many generations without improvement of the median
    /// and the best; `None` = 100 + 100 n^1.5 / lambda, pycma's default,
    /// with the first run's unrounded lambda for every run (pycma's `fmin` passes the
    /// first run's evaluated options on to its restarts).
    pub tolstagnation: Option<usize>,
    /// ... or when the covariance's condition number exceeds this.
    pub tolconditioncov: f64,
    /// ... or when more than this many generations in a row are flat (the
    /// best value equal to the 75th percentile).
    pub tolflatfitness: usize,
    /// ... or when a standard deviation has grown this many times over its start.
    pub tolfacupx: f64,
    /// ... or when sigma / sigma0 exceeds this times the largest sqrt eigenvalue.
    pub tolupsigma: f64,
    /// ... or when a step of 0.1 standard deviations along a principal axis
    /// leaves the mean unchanged.
    pub noeffectaxis: bool,
    /// ... or when 0.2 standard deviations along a coordinate leave it unchanged.
    pub noeffectcoord: bool,
    /// Most generations of one run; `None` = 100 + 150 (n + 3)^2 / sqrt(lambda)
    /// with the first run's unrounded lambda (BIPOP's small runs get fewer).
    pub maxiter: Option<usize>,
}

impl Default for BlackBoxParams {
    /// pycma 4.6's defaults, BIPOP restarts until the budget is spent, and
    /// a first step of 0.2 of each range.
    fn default() -> Self {
        Self {
            sigma0: Sigma0::Fraction(0.2),
            popsize: None,
            restarts: Restarts::Bipop,
            max_restarts: None,
            incpopsize: 2.0,
            active: true,
            ftarget: f64::NEG_INFINITY,
            tolfun: 1e-11,
            tolfunhist: 1e-12,
            tolx: 1e-11,
            tolstagnation: None,
            tolconditioncov: 1e14,
            tolflatfitness: 1,
            tolfacupx: 1e3,
            tolupsigma: 1e20,
            noeffectaxis: true,
            noeffectcoord: true,
            maxiter: None,
        }
    }
}

impl BlackBoxParams {
    /// The population size pycma evaluates in `dim` dimensions, before it is
    /// rounded down: `popsize` when given, else 4 + 3 ln(dim). pycma's `fmin`
    /// grows its restarts' populations from this value, and evaluates
    /// `maxiter` and `tolstagnation` with it.
    pub fn popsize_unrounded(&self, dim: usize) -> f64 {
        self.popsize.map_or_else(|| 4.0 + 3.0 * (dim as f64).ln(), |p| p as f64)
    }

    /// The first population size in `dim` dimensions.
    pub fn first_popsize(&self, dim: usize) -> usize {
        self.popsize_unrounded(dim) as usize
    }

    /// `tolstagnation` for runs whose first population is `lambda` (unrounded)
    /// in `dim` dimensions.
    pub fn stagnation(&self, dim: usize, lambda: f64) -> usize {
        self.tolstagnation
            .unwrap_or_else(|| (100.0 + 100.0 * (dim as f64).powf(1.5) / lambda) as usize)
    }

    /// `maxiter` for runs whose first population is `lambda` (unrounded) in
    /// `dim` dimensions.
    pub fn max_generations(&self, dim: usize, lambda: f64) -> f64 {
        match self.maxiter {
            Some(m) => m as f64,
            None => 100.0 + (150.0 * ((dim + 3) as f64).powi(2) / lambda.sqrt()).floor(),
        }
    }

    /// Rejects settings no run can use, naming the field.
    pub fn validate(&self) -> crate::Result<()> {
        use crate::error::Error;
        let s0 = match self.sigma0 {
            Sigma0::Fraction(v) | Sigma0::Absolute(v) => v,
        };
        if !(s0.is_finite() && s0 > 0.0) {
            return Err(Error::invalid("sigma0", format!("must be finite and > 0, got {s0}")));
        }
        if self.popsize.is_some_and(|l| l < 2) {
            return Err(Error::invalid("popsize", "CMA-ES needs a population of at least 2"));
        }
        if !(self.incpopsize.is_finite() && self.incpopsize >= 1.0) {
            return Err(Error::invalid(
                "incpopsize",
                format!("must be finite and >= 1, got {}", self.incpopsize),
            ));
        }
        if self.ftarget.is_nan() {
            return Err(Error::invalid("ftarget", "must be a number (or -inf), not NaN"));
        }
        let named = [
            ("tolfun", self.tolfun),
            ("tolfunhist", self.tolfunhist),
            ("tolx", self.tolx),
            ("tolconditioncov", self.tolconditioncov),
            ("tolfacupx", self.tolfacupx),
            ("tolupsigma", self.tolupsigma),
        ];
        for (name, v) in named {
            if v.is_nan() || v < 0.0 {
                return Err(Error::invalid(name, format!("must be >= 0 (inf: never), got {v}")));
            }
        }
        Ok(())
    }
}
