use quadplan::model::VehicleParams;
use quadplan::optim::{Algorithm, Objective, OptimizerConfig, SearchSpace};
use quadplan::planning::{Map, ObjectiveWeights, PlanningProblem, planner};
use rayon::prelude::*;

fn env(name: &str, d: f64) -> f64 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(d)
}

struct Unit<'a> {
    p: &'a PlanningProblem,
    s: SearchSpace,
    evals: std::cell::Cell<usize>,
}
impl Unit<'_> {
    fn f(&self, u: &[f64]) -> f64 {
        self.evals.set(self.evals.get() + 1);
        let n = u.len();
        let mut x = vec![0.0; n];
        let mut ex = 0.0;
        for j in 0..n {
            let c = u[j].clamp(0.0, 1.0);
            ex += (u[j] - c).powi(2);
            x[j] = self.s.lower()[j] + c * (self.s.upper()[j] - self.s.lower()[j]);
        }
        let f = self.p.evaluate(&x);
        f + 10.0 * (1.0 + f.abs()) * ex
    }
}

fn bfgs(o: &Unit, mut u: Vec<f64>, budget: usize) -> (Vec<f64>, f64) {
    let n = u.len();
    let h = env("H", 1e-7);
    let mut f = o.f(&u);
    let grad = |u: &[f64], f: f64| -> Vec<f64> {
        (0..n)
            .map(|j| {
                let mut v = u.to_vec();
                v[j] += h;
                (o.f(&v) - f) / h
            })
            .collect()
    };
    let mut g = grad(&u, f);
    let mut hm = vec![vec![0.0; n]; n];
    let init_scale = env("INIT", 1e-3);
    let gn = g.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
    for i in 0..n {
        hm[i][i] = init_scale / gn;
    }
    let start = o.evals.get();
    let mut fails = 0;
    while o.evals.get() - start + n + 10 < budget {
        let d: Vec<f64> = (0..n).map(|i| -(0..n).map(|j| hm[i][j] * g[j]).sum::<f64>()).collect();
        let slope: f64 = d.iter().zip(&g).map(|(a, b)| a * b).sum();
        if slope >= 0.0 {
            for i in 0..n {
                for j in 0..n {
                    hm[i][j] = if i == j { init_scale / gn } else { 0.0 };
                }
            }
            continue;
        }
        let mut a = 1.0;
        let mut ok = false;
        let mut un = u.clone();
        let mut fnew = f;
        for _ in 0..30 {
            un = u.iter().zip(&d).map(|(x, dd)| x + a * dd).collect();
            fnew = o.f(&un);
            if fnew <= f + 1e-4 * a * slope {
                ok = true;
                break;
            }
            a *= 0.3;
        }
        if !ok {
            fails += 1;
            if fails > 2 {
                break;
            }
            for i in 0..n {
                for j in 0..n {
                    hm[i][j] = if i == j { init_scale / gn } else { 0.0 };
                }
            }
            continue;
        }
        fails = 0;
        let gnew = grad(&un, fnew);
        let s: Vec<f64> = un.iter().zip(&u).map(|(a, b)| a - b).collect();
        let y: Vec<f64> = gnew.iter().zip(&g).map(|(a, b)| a - b).collect();
        let sy: f64 = s.iter().zip(&y).map(|(a, b)| a * b).sum();
        if sy > 1e-12 * s.iter().map(|v| v * v).sum::<f64>().sqrt() * y.iter().map(|v| v * v).sum::<f64>().sqrt() {
            let hy: Vec<f64> = (0..n).map(|i| (0..n).map(|j| hm[i][j] * y[j]).sum()).collect();
            let yhy: f64 = y.iter().zip(&hy).map(|(a, b)| a * b).sum();
            let rho = 1.0 / sy;
            for i in 0..n {
                for j in 0..n {
                    hm[i][j] += (1.0 + rho * yhy) * rho * s[i] * s[j] - rho * (hy[i] * s[j] + s[i] * hy[j]);
                }
            }
        }
        u = un;
        f = fnew;
        g = gnew;
    }
    if std::env::var("DBG").is_ok() {
        eprintln!("bfgs used {} evals, f {f}", o.evals.get() - start);
    }
    (u, f)
}

fn main() {
    let vehicle = VehicleParams::default();
    let seeds = env("SEEDS", 20.0) as u64;
    let first = env("FIRST", 5000.0) as usize;
    for n in 1..=3 {
        let map = Map::builtin(n, vehicle.uav_radius_m()).unwrap();
        let problem = PlanningProblem::new(map, &vehicle, 1.0, ObjectiveWeights::default()).unwrap();
        let space = problem.space();
        let mut res: Vec<(f64, f64)> = (1..=seeds)
            .into_par_iter()
            .map(|seed| {
                let mut c = OptimizerConfig::new(Algorithm::Cmaes)
                    .seed(seed)
                    .iterations(first / 30 - 1);
                c.parallel = false;
                c.cmaes.tol_fun_rel = 1e-13;
                c.cmaes.tol_x = 1e-12;
                let out = planner::plan(&problem, c, None).unwrap();
                let u0: Vec<f64> = out
                    .state
                    .best_position
                    .iter()
                    .enumerate()
                    .map(|(j, x)| (x - space.lower()[j]) / (space.upper()[j] - space.lower()[j]))
                    .collect();
                let o = Unit {
                    p: &problem,
                    s: space.clone(),
                    evals: std::cell::Cell::new(0),
                };
                let (u, _f) = bfgs(&o, u0, 15030 - out.state.evaluations);
                let x: Vec<f64> = u
                    .iter()
                    .enumerate()
                    .map(|(j, v)| space.lower()[j] + v.clamp(0.0, 1.0) * (space.upper()[j] - space.lower()[j]))
                    .collect();
                let s = problem.summarize(&x);
                (out.summary.length_m, if s.collision_free { s.length_m } else { 99.0 })
            })
            .collect();
        res.sort_by(|a, b| a.1.total_cmp(&b.1));
        let l: Vec<f64> = res.iter().map(|r| r.1).collect();
        println!(
            "map{n} after bfgs: best {:.3} median {:.3} worst {:.3}",
            l[0],
            l[l.len() / 2],
            l[l.len() - 1]
        );
        let mut l0: Vec<f64> = res.iter().map(|r| r.0).collect();
        l0.sort_by(f64::total_cmp);
        println!(
            "      cma only : best {:.3} median {:.3} worst {:.3}",
            l0[0],
            l0[l0.len() / 2],
            l0[l0.len() - 1]
        );
    }
}
