"""Speed of the Python package, measured from Python, as ratios taken in one
run (this host's speed drifts between sessions; the ratios hold). Prints
medians:

1. ``PlanningProblem.evaluate`` on a (30, 18) batch, per candidate, the call
   included, against the same J written in numpy (``numpy_port.py``), both
   called one point at a time (as mealpy or scipy call an objective) and on
   the whole batch at once;
2. ``quadplan.plan`` from Python against ``quadplan bench plan`` (the same
   seeds, one thread), in alternating rounds;
3. ``minimize``'s own cost per evaluation of a trivial Python function
   against pycma's ``cma.fmin2`` at the same budget.

    python tests/python/bench.py [--rounds 3] [--cli target/release/quadplan]
"""

from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import quadplan

sys.path.insert(0, str(Path(__file__).parent))
from numpy_port import NumpyObjective  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def median_time(fn, repeat: int) -> float:
    """Median seconds of `fn()` over `repeat` calls (after one warm-up)."""
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def bench_objective() -> None:
    problem = quadplan.PlanningProblem(quadplan.Map.builtin(1))
    port = NumpyObjective(problem)
    b = problem.bounds
    X = np.random.default_rng(1).uniform(b[:, 0], b[:, 1], size=(30, 18))
    assert np.allclose(port.j_batch(X), problem.evaluate(X), rtol=1e-9)
    native = median_time(lambda: problem.evaluate(X), 2001) / 30
    native_one = median_time(lambda: [problem.evaluate(x) for x in X], 201) / 30
    numpy_one = median_time(lambda: [port.j(x) for x in X], 41) / 30
    numpy_batch = median_time(lambda: port.j_batch(X), 201) / 30
    print("1. the objective on map 1, a (30, 18) batch, per candidate, the call included (median)")
    print(f"   PlanningProblem.evaluate(X), one call per batch  {native * 1e6:8.2f} us")
    print(f"   PlanningProblem.evaluate(x), one call per point  {native_one * 1e6:8.2f} us")
    print(f"   numpy port, one call per point                   {numpy_one * 1e6:8.2f} us"
          f"   {numpy_one / native:6.1f} x the batch call")
    print(f"   numpy port, one call per batch                   {numpy_batch * 1e6:8.2f} us"
          f"   {numpy_batch / native:6.1f} x the batch call")


def cli_plan_median_ms(cli: Path, algo: str, runs: int) -> float:
    out = subprocess.run([str(cli), "bench", "plan", "--algos", algo, "--runs", str(runs)], capture_output=True,
                         text=True, check=True, cwd=ROOT).stdout
    return float(re.search(r"runs \d+: median ([0-9.]+) ms", out).group(1))


def python_plan_median_ms(algo: str, runs: int) -> float:
    m = quadplan.Map.builtin(1)
    times = []
    for seed in range(runs + 1):  # seed 0 warms up, as in bench plan
        t0 = time.perf_counter()
        quadplan.plan(m, algorithm=algo, seed=seed)
        if seed > 0:
            times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


def bench_plan(cli: Path, rounds: int, runs: int) -> None:
    print(f"2. one plan on map 1, 30 x (500 + 1) evaluations, one thread, median of seeds 1-{runs}; "
          f"{rounds} alternating rounds")
    for algo in ("cma-es", "hho-gwo"):
        cli_ms, py_ms = [], []
        for _ in range(rounds):
            cli_ms.append(cli_plan_median_ms(cli, algo, runs))
            py_ms.append(python_plan_median_ms(algo, runs))
        ratios = [p / c for p, c in zip(py_ms, cli_ms)]
        print(f"   {algo:<8} bench plan {' '.join(f'{v:6.1f}' for v in cli_ms)} ms;"
              f" quadplan.plan {' '.join(f'{v:6.1f}' for v in py_ms)} ms;"
              f" Python / CLI {' '.join(f'{r:.3f}' for r in ratios)} (median {statistics.median(ratios):.3f})")


def bench_minimize(rounds: int) -> None:
    import cma

    dim, agents, iterations = 10, 30, 500
    budget = agents * (iterations + 1)

    def trivial(x):
        return float(x[0])

    x = np.zeros(dim)
    fun_alone = median_time(lambda: [trivial(x) for _ in range(budget)], 5) / budget
    ours, planner, theirs = [], [], []
    for _ in range(rounds):
        t0 = time.perf_counter()
        r = quadplan.minimize(trivial, [(-1.0, 1.0)] * dim, algorithm="cma-es", maxfevals=budget, seed=1)
        ours.append((time.perf_counter() - t0) / r.nfev - fun_alone)
        t0 = time.perf_counter()
        r = quadplan.minimize(trivial, [(-1.0, 1.0)] * dim, algorithm="cma-es", agents=agents,
                              iterations=iterations, preset="planner")
        planner.append((time.perf_counter() - t0) / r.nfev - fun_alone)
        t0 = time.perf_counter()
        _, es = cma.fmin2(trivial, np.zeros(dim), 0.5, {"bounds": [-1.0, 1.0], "maxfevals": budget,
                                                         "verbose": -9, "seed": 1, "tolfun": 0, "tolx": 0,
                                                         "tolflatfitness": 10**9, "tolstagnation": 10**9})
        theirs.append((time.perf_counter() - t0) / es.result.evaluations - fun_alone)
    a, b, p = statistics.median(ours), statistics.median(theirs), statistics.median(planner)
    print(f"3. cost per evaluation beyond the function itself ({fun_alone * 1e6:.2f} us), {dim}-D, budget {budget}")
    print(f"   quadplan.minimize(algorithm='cma-es')  {a * 1e6:8.2f} us   (black-box preset, maxfevals={budget})")
    print(f"   ... preset='planner'                   {p * 1e6:8.2f} us   ({agents} x {iterations} iterations)")
    print(f"   cma.fmin2 (pycma {cma.__version__})            {b * 1e6:8.2f} us   {b / a:6.1f} x quadplan's")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--runs", type=int, default=21, help="seeds per plan median, as bench plan's --runs")
    ap.add_argument("--cli", type=Path, default=ROOT / "target" / "release" / "quadplan")
    args = ap.parse_args()
    print(f"quadplan {quadplan.__version__}, numpy {np.__version__}, Python {sys.version.split()[0]}")
    bench_objective()
    bench_plan(args.cli, args.rounds, args.runs)
    bench_minimize(args.rounds)


if __name__ == "__main__":
    main()
