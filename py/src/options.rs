//! The optimisers' keyword options from Python, checked by name: each
//! algorithm's own, and for cma-es the two presets named apart: the
//! black-box CMA-ES (`minimize`'s default, pycma's option names) and the
//! planner's CMA-ES (`plan`'s, and `preset="planner"`).

use pyo3::prelude::*;
use pyo3::types::PyDict;

use quadplan::optim::{
    Algorithm, BlackBoxParams, CmaesParams, GwoLeaderRule, HhoSchedule, OptimizerConfig, PsoParams, Restarts, Sigma0,
};

use crate::errors::{IntoPy, invalid};

/// The options each algorithm takes beyond agents, iterations and seed.
pub const OPTIONS: &str = "hho_share (hho-gwo); gwo_leaders = 'authors' | 'best-distinct' (gwo, hho-gwo); \
hho_paper_iterations (hho); w_start, w_end, c1, c2, v_max_fraction (pso); for cma-es, preset = 'black-box' \
(minimize's default) with sigma0, sigma0_fraction, popsize, restarts = 'bipop' | 'ipop' | 'none', max_restarts, \
incpopsize, active, ftarget, tolfun, tolfunhist, tolx, tolstagnation, tolconditioncov, tolflatfitness, tolfacupx, \
tolupsigma, noeffectaxis, noeffectcoord, maxiter; or preset = 'planner' (plan's) with sigma0_fraction, lambda0, \
lambda_growth, tol_fun_rel, tol_x, active, cooperative, restart_sigma_fraction, refine_share";

const BLACK_BOX: &[&str] = &[
    "sigma0",
    "sigma0_fraction",
    "popsize",
    "restarts",
    "max_restarts",
    "incpopsize",
    "active",
    "ftarget",
    "tolfun",
    "tolfunhist",
    "tolx",
    "tolstagnation",
    "tolconditioncov",
    "tolflatfitness",
    "tolfacupx",
    "tolupsigma",
    "noeffectaxis",
    "noeffectcoord",
    "maxiter",
];

const PLANNER: &[&str] = &[
    "sigma0_fraction",
    "lambda0",
    "lambda_growth",
    "tol_fun_rel",
    "tol_x",
    "active",
    "cooperative",
    "restart_sigma_fraction",
    "refine_share",
];

/// The optimiser configuration of the Python arguments. `black_box` says
/// whether cma-es is the black-box CMA-ES unless `preset="planner"` is given
/// (true for `minimize`, false for `plan`, which refuses `preset`). An option
/// the algorithm does not take, or an unknown one, raises `InvalidInput` naming it.
pub fn config(
    algorithm: &str,
    agents: usize,
    iterations: usize,
    seed: u64,
    maxfevals: Option<usize>,
    options: Option<&Bound<'_, PyDict>>,
    black_box: bool,
) -> PyResult<OptimizerConfig> {
    let algo: Algorithm = algorithm.parse().py_err()?;
    let mut c = OptimizerConfig::new(algo)
        .agents(agents)
        .iterations(iterations)
        .seed(seed);
    if let Some(n) = maxfevals {
        c = c.max_evaluations(n);
    }
    let mut black_box = black_box && algo == Algorithm::Cmaes;
    if let Some(preset) = options.map(|o| o.get_item("preset")).transpose()?.flatten() {
        if algo != Algorithm::Cmaes || !black_box {
            let why = if algo != Algorithm::Cmaes {
                "applies to cma-es only"
            } else {
                "plan() always plans with the planner's CMA-ES"
            };
            return Err(invalid("preset", why));
        }
        let name: String = preset.extract().map_err(|_| invalid("preset", "must be a string"))?;
        black_box = match name.as_str() {
            "black-box" => true,
            "planner" => false,
            _ => return Err(invalid("preset", format!("use 'black-box' or 'planner', got {name:?}"))),
        };
    }
    let mut pso = PsoParams::default();
    let mut cmaes = CmaesParams::default();
    let mut bb = BlackBoxParams::default();
    let mut pso_set = false;
    if let Some(options) = options {
        for (key, value) in options.iter() {
            let key: String = key.extract()?;
            if key == "preset" {
                continue;
            }
            check_taker(&key, algo, black_box)?;
            let v = Value {
                key: &key,
                value: &value,
            };
            match key.as_str() {
                "hho_share" => c = c.hho_share(v.number()?).py_err()?,
                "gwo_leaders" => {
                    let rule: String = value.extract().map_err(|_| invalid(&key, "must be a string"))?;
                    c = c.gwo_leaders(match rule.as_str() {
                        "authors" => GwoLeaderRule::default(),
                        "best-distinct" => GwoLeaderRule::BestDistinct,
                        _ => return Err(invalid(&key, format!("use 'authors' or 'best-distinct', got {rule:?}"))),
                    });
                }
                "hho_paper_iterations" => {
                    if v.flag()? {
                        c = c.hho_schedule(HhoSchedule::Iterations);
                    }
                }
                "w_start" | "w_end" | "c1" | "c2" | "v_max_fraction" => {
                    let x = v.number()?;
                    *match key.as_str() {
                        "w_start" => &mut pso.w_start,
                        "w_end" => &mut pso.w_end,
                        "c1" => &mut pso.c1,
                        "c2" => &mut pso.c2,
                        _ => &mut pso.v_max_fraction,
                    } = x;
                    pso_set = true;
                }
                _ if black_box => black_box_option(&mut bb, &v)?,
                _ => planner_option(&mut cmaes, &v)?,
            }
        }
    }
    if pso_set {
        c = c.pso(pso).py_err()?;
    }
    if algo == Algorithm::Cmaes {
        c = c.cmaes(cmaes).py_err()?;
        if black_box {
            c = c.cmaes_black_box(bb).py_err()?;
        }
    }
    Ok(c)
}

/// Refuses an option the algorithm (or cma-es's preset) does not take.
fn check_taker(key: &str, algo: Algorithm, black_box: bool) -> PyResult<()> {
    let takers: &[Algorithm] = match key {
        "hho_share" => &[Algorithm::HhoGwo],
        "gwo_leaders" => &[Algorithm::Gwo, Algorithm::HhoGwo],
        "hho_paper_iterations" => &[Algorithm::Hho],
        "w_start" | "w_end" | "c1" | "c2" | "v_max_fraction" => &[Algorithm::Pso],
        k if BLACK_BOX.contains(&k) || PLANNER.contains(&k) => &[Algorithm::Cmaes],
        _ => return Err(invalid(key, format!("unknown option; the options are {OPTIONS}"))),
    };
    if !takers.contains(&algo) {
        let names: Vec<&str> = takers.iter().map(|a| a.name()).collect();
        return Err(invalid(
            key,
            format!("applies to {} only, not to {algo}", names.join(" and ")),
        ));
    }
    if algo == Algorithm::Cmaes {
        let (list, preset, other) = if black_box {
            (BLACK_BOX, "black-box", "planner")
        } else {
            (PLANNER, "planner", "black-box")
        };
        if !list.contains(&key) {
            return Err(invalid(
                key,
                format!("is an option of cma-es's {other} preset, not of the {preset} one in use"),
            ));
        }
    }
    Ok(())
}

/// One option's value, read as the type it needs.
struct Value<'a, 'py> {
    key: &'a str,
    value: &'a Bound<'py, PyAny>,
}

impl Value<'_, '_> {
    fn number(&self) -> PyResult<f64> {
        self.value
            .extract::<f64>()
            .map_err(|_| invalid(self.key, format!("must be a number, got {}", self.value)))
    }

    fn flag(&self) -> PyResult<bool> {
        self.value
            .extract::<bool>()
            .map_err(|_| invalid(self.key, format!("must be True or False, got {}", self.value)))
    }

    fn whole(&self) -> PyResult<usize> {
        if self.value.extract::<bool>().is_ok() {
            return Err(invalid(self.key, format!("must be a whole number, got {}", self.value)));
        }
        self.value
            .extract::<usize>()
            .map_err(|_| invalid(self.key, format!("must be a whole number, got {}", self.value)))
    }
}

fn black_box_option(p: &mut BlackBoxParams, v: &Value<'_, '_>) -> PyResult<()> {
    match v.key {
        "sigma0" => p.sigma0 = Sigma0::Absolute(v.number()?),
        "sigma0_fraction" => p.sigma0 = Sigma0::Fraction(v.number()?),
        "popsize" => p.popsize = Some(v.whole()?),
        "restarts" => {
            let rule: String = v.value.extract().map_err(|_| invalid(v.key, "must be a string"))?;
            p.restarts = match rule.as_str() {
                "bipop" => Restarts::Bipop,
                "ipop" => Restarts::Ipop,
                "none" => Restarts::None,
                _ => return Err(invalid(v.key, format!("use 'bipop', 'ipop' or 'none', got {rule:?}"))),
            };
        }
        "max_restarts" => p.max_restarts = Some(v.whole()?),
        "incpopsize" => p.incpopsize = v.number()?,
        "active" => p.active = v.flag()?,
        "ftarget" => p.ftarget = v.number()?,
        "tolfun" => p.tolfun = v.number()?,
        "tolfunhist" => p.tolfunhist = v.number()?,
        "tolx" => p.tolx = v.number()?,
        "tolstagnation" => p.tolstagnation = Some(v.whole()?),
        "tolconditioncov" => p.tolconditioncov = v.number()?,
        "tolflatfitness" => p.tolflatfitness = v.whole()?,
        "tolfacupx" => p.tolfacupx = v.number()?,
        "tolupsigma" => p.tolupsigma = v.number()?,
        "noeffectaxis" => p.noeffectaxis = v.flag()?,
        "noeffectcoord" => p.noeffectcoord = v.flag()?,
        _ => p.maxiter = Some(v.whole()?),
    }
    Ok(())
}

fn planner_option(c: &mut CmaesParams, v: &Value<'_, '_>) -> PyResult<()> {
    match v.key {
        "sigma0_fraction" => c.sigma0_fraction = v.number()?,
        "lambda0" => c.lambda0 = Some(v.whole()?),
        "lambda_growth" => c.lambda_growth = v.number()?,
        "tol_fun_rel" => c.tol_fun_rel = v.number()?,
        "tol_x" => c.tol_x = v.number()?,
        "active" => c.active = v.flag()?,
        "cooperative" => c.cooperative = v.flag()?,
        "restart_sigma_fraction" => c.restart_sigma_fraction = v.number()?,
        _ => c.refine_share = v.number()?,
    }
    Ok(())
}
