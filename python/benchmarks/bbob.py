#!/usr/bin/env python3
"""quadplan.minimize on COCO's BBOB suite, beside pycma and CyberAgent's
cmaes on the same budget.

Each optimiser runs every problem of ``bbob`` (through ``cocoex``) with an
observer, so COCO's standard output folder is written for ``cocopp``
(``OUT/exdata/<name>``), and the script prints and writes a summary
(``OUT/summary.md``, ``OUT/summary.json``): the share of the 51 targets
f - f_opt in 10^[2, 1.8, ..., -8] reached, per dimension and per function
group, and the average running time (aRT: evaluations of all runs over
the runs that reached it) to 1e-8 per function.

  python3 python/benchmarks/bbob.py --dims 2 3 5 --instances 1-15 \\
      --budget 1e4 --algorithms quadplan pycma --out out/bbob

Runs made apart (one process per optimiser or dimension, on several cores)
are put together from their ``summary.json`` files:

  python3 python/benchmarks/bbob.py --merge out/bbob-* --out out/bbob

Every optimiser gets the same budget of BUDGET x D evaluations per
problem, starts at a uniform random point of BBOB's box [-5, 5]^D with a
first step of 2 (0.2 of the range) and restarts until the budget is spent
or f_opt + 1e-8 is reached:
- ``quadplan``: ``quadplan.minimize(algorithm="cma-es")``, the black-box
  CMA-ES with its defaults (BIPOP restarts), one point to start from;
- ``pycma``: ``cma.fmin2`` with ``bipop=True`` and pycma's bound transform
  on the same box (needs ``cma``);
- ``cmaes``: CyberAgent's ``cmaes.CMA`` in an IPOP restart loop, as its
  README shows (needs ``cmaes``);
- ``quadplan-planner``: quadplan's planner CMA-ES on the same problems, for
  comparison.

Needs ``coco-experiment`` (``cocoex``); ``cocopp`` post-processes the folders.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np

#: BBOB's five function groups.
GROUPS = {
    "separable": range(1, 6),
    "moderate": range(6, 10),
    "ill-conditioned": range(10, 15),
    "multimodal": range(15, 20),
    "weakly structured": range(20, 25),
}
#: The targets f - f_opt: 10^2 down to 10^-8 in steps of 0.2 (COCO's 51).
TARGETS = 10.0 ** np.linspace(2, -8, 51)


class Recorder:
    """The objective each optimiser sees: counts evaluations and records when
    each target is first reached."""

    def __init__(self, problem, fopt, budget):
        self.problem = problem
        self.budget = budget
        self.fopt = fopt
        #: COCO's final target.
        self.ftarget = fopt + 1e-8
        self.evaluations = 0
        self.hit_at = np.full(len(TARGETS), -1, dtype=np.int64)
        self.best = math.inf

    def __call__(self, x):
        f = float(self.problem(np.asarray(x, dtype=float)))
        self.evaluations += 1
        if f < self.best:
            self.best = f
            reached = (f - self.fopt <= TARGETS) & (self.hit_at < 0)
            self.hit_at[reached] = self.evaluations
        return f

    def rows(self, X):
        return np.array([self(x) for x in X])

    @property
    def solved(self):
        return self.hit_at[-1] >= 0

    @property
    def left(self):
        return self.budget - self.evaluations


def optimum(reference, problem_id):
    """f_opt of a problem: its value at the optimum that cocoex prints (on a
    copy of the problem, so the observed one counts no evaluation)."""
    import tempfile

    q = reference.get_problem(problem_id)
    here = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        try:
            q._best_parameter("print")
            x = np.loadtxt("._bbob_problem_best_parameter.txt", ndmin=1)
        finally:
            os.chdir(here)
    fopt = float(q(x))
    q.free()
    return fopt


def run_quadplan(rec, dim, rng, seed, preset="black-box"):
    import quadplan

    x0 = rng.uniform(-5, 5, dim)
    bounds = [(-5.0, 5.0)] * dim
    if preset == "planner":
        quadplan.minimize(rec.rows, bounds, algorithm="cma-es", agents=2, seed=seed, vectorized=True,
                          maxfevals=rec.budget, x0=x0, preset="planner",
                          callback=lambda s: rec.solved)
        return
    quadplan.minimize(rec.rows, bounds, algorithm="cma-es", agents=1, seed=seed, vectorized=True,
                      maxfevals=rec.budget, x0=x0, ftarget=rec.ftarget)


def run_pycma(rec, dim, rng, seed):
    import cma

    opts = {"bounds": [-5.0, 5.0], "maxfevals": rec.budget, "ftarget": rec.ftarget,
            "verbose": -9, "seed": seed, "verb_log": 0, "verb_disp": 0}
    cma.fmin2(rec, lambda: rng.uniform(-5, 5, dim), 2.0, opts, restarts=10_000, bipop=True)


def run_cmaes(rec, dim, rng, seed):
    import cmaes

    bounds = np.array([[-5.0, 5.0]] * dim)
    popsize = None
    while rec.left > 0 and not rec.solved:
        opt = cmaes.CMA(mean=rng.uniform(-5, 5, dim), sigma=2.0, bounds=bounds, seed=seed,
                        population_size=popsize)
        popsize = opt.population_size
        while not opt.should_stop() and rec.left >= popsize and not rec.solved:
            xs = [opt.ask() for _ in range(popsize)]
            opt.tell([(x, rec(x)) for x in xs])
        if rec.left < popsize:
            break
        popsize *= 2
        seed += 1


RUNNERS = {
    "quadplan": run_quadplan,
    "pycma": run_pycma,
    "cmaes": run_cmaes,
    "quadplan-planner": lambda rec, dim, rng, seed: run_quadplan(rec, dim, rng, seed, "planner"),
}


def available(name):
    module = {"pycma": "cma", "cmaes": "cmaes"}.get(name, "quadplan")
    try:
        __import__(module)
        return True
    except ImportError:
        return False


def benchmark(name, dims, instances, functions, budget_factor, out):
    """Runs one optimiser over the suite; returns one record per problem."""
    import cocoex

    chosen = (f"instances: {instances}", f"dimensions: {','.join(map(str, dims))} function_indices: {functions}")
    suite = cocoex.Suite("bbob", *chosen)
    # cocoex writes under ./exdata/ of the working folder when it writes: run from OUT.
    here = os.getcwd()
    os.chdir(out)
    try:
        observer = cocoex.Observer("bbob", f"result_folder: {name} algorithm_name: {name}")
        reference = cocoex.Suite("bbob", *chosen)
        records = []
        for k, problem in enumerate(suite):
            fopt = optimum(reference, problem.id)
            problem.observe_with(observer)
            dim = problem.dimension
            rec = Recorder(problem, fopt, int(budget_factor * dim))
            seed = 1 + k
            t0 = time.perf_counter()
            RUNNERS[name](rec, dim, np.random.default_rng(seed), seed)
            records.append({
                "function": int(problem.id_function), "instance": int(problem.id_instance), "dim": dim,
                "evaluations": rec.evaluations, "hit_at": rec.hit_at.tolist(), "best_delta": rec.best - rec.fopt,
                "seconds": time.perf_counter() - t0,
            })
            problem.free()
    finally:
        os.chdir(here)
    return records


def summary(results, budget_factor):
    """Shares of targets reached and aRT to 1e-8, per optimiser and dimension."""
    table = {}
    for name, records in results.items():
        for r in records:
            d = table.setdefault(name, {}).setdefault(str(r["dim"]), {"runs": []})
            d["runs"].append(r)
    out = {}
    for name, per_dim in table.items():
        out[name] = {}
        for dim, d in per_dim.items():
            runs = d["runs"]
            share = lambda rs: float(np.mean([np.mean(np.array(r["hit_at"]) >= 0) for r in rs])) if rs else math.nan
            groups = {g: share([r for r in runs if r["function"] in fs]) for g, fs in GROUPS.items()}
            art = {}
            for f in sorted({r["function"] for r in runs}):
                rs = [r for r in runs if r["function"] == f]
                hits = [r["hit_at"][-1] for r in rs]
                spent = sum(h if h >= 0 else r["evaluations"] for h, r in zip(hits, rs))
                successes = sum(h >= 0 for h in hits)
                art[str(f)] = spent / successes if successes else math.inf
            out[name][dim] = {"targets": share(runs), "groups": groups, "aRT_1e-8": art,
                              "runs": len(runs), "seconds": sum(r["seconds"] for r in runs)}
    return out


def markdown(s, budget_factor):
    names = list(s)
    dims = sorted({int(d) for n in names for d in s[n]})
    lines = [f"Budget {budget_factor:g} x D evaluations per problem; share of the 51 targets "
             "10^2 .. 10^-8 reached (higher is better).", "",
             "| D | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for d in dims:
        cells = [f"{s[n][str(d)]['targets']:.3f}" if str(d) in s[n] else "–" for n in names]
        lines.append(f"| {d} | " + " | ".join(cells) + " |")
    lines += ["", "Per function group:", "", "| D | group | " + " | ".join(names) + " |",
              "|---|---|" + "---|" * len(names)]
    for d in dims:
        for g in GROUPS:
            cells = [f"{s[n][str(d)]['groups'][g]:.3f}" if str(d) in s[n] else "–" for n in names]
            lines.append(f"| {d} | {g} | " + " | ".join(cells) + " |")
    lines += ["", "aRT to 1e-8 (evaluations; inf: never reached):", "",
              "| D | f | " + " | ".join(names) + " |", "|---|---|" + "---|" * len(names)]
    for d in dims:
        fs = sorted({int(f) for n in names if str(d) in s[n] for f in s[n][str(d)]["aRT_1e-8"]})
        for f in fs:
            cells = []
            for n in names:
                v = s[n].get(str(d), {}).get("aRT_1e-8", {}).get(str(f))
                cells.append("–" if v is None else ("inf" if math.isinf(v) else f"{v:.0f}"))
            lines.append(f"| {d} | f{f} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def merged(folders):
    """The records of earlier runs, by optimiser; refuses runs of different budgets
    or a problem met twice."""
    results, settings, seen = {}, None, set()
    for folder in folders:
        with open(os.path.join(folder, "summary.json")) as f:
            data = json.load(f)
        these = (data["budget_per_dim"], data["instances"], data["functions"])
        if settings is not None and these[0] != settings[0]:
            raise SystemExit(f"{folder}: budget {these[0]} x D, not {settings[0]} x D as the others")
        settings = these if settings is None else settings
        for name, records in data["records"].items():
            for r in records:
                key = (name, r["dim"], r["function"], r["instance"])
                if key in seen:
                    raise SystemExit(f"{folder}: {name} f{r['function']} i{r['instance']} D={r['dim']} is in two runs")
                seen.add(key)
            results.setdefault(name, []).extend(records)
    if settings is None:
        raise SystemExit("--merge: no folder given")
    return results, *settings


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dims", type=int, nargs="+", default=[2, 3, 5])
    ap.add_argument("--instances", default="1-15", help="COCO's instance list, e.g. 1-15 or 1")
    ap.add_argument("--functions", default="1-24")
    ap.add_argument("--budget", type=float, default=1e4, help="evaluations per dimension")
    ap.add_argument("--algorithms", nargs="+", default=["quadplan", "pycma", "cmaes"], choices=list(RUNNERS))
    ap.add_argument("--out", default="out/bbob")
    ap.add_argument("--merge", nargs="+", metavar="DIR",
                    help="put together the summary.json of earlier runs (same budget) and run nothing")
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    args.out = os.path.abspath(args.out)
    results = {}
    if args.merge:
        results, args.budget, args.instances, args.functions = merged(args.merge)
    for name in [] if args.merge else args.algorithms:
        if not available(name):
            print(f"{name}: not installed, skipped", file=sys.stderr)
            continue
        t0 = time.perf_counter()
        results[name] = benchmark(name, args.dims, args.instances, args.functions, args.budget, args.out)
        print(f"{name}: {len(results[name])} problems in {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    s = summary(results, args.budget)
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump({"budget_per_dim": args.budget, "instances": args.instances, "functions": args.functions,
                   "summary": s, "records": results}, f, indent=1)
    md = markdown(s, args.budget)
    with open(os.path.join(args.out, "summary.md"), "w") as f:
        f.write(md)
    print(md)
    return s


if __name__ == "__main__":
    main()
