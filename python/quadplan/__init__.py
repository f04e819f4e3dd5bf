"""quadplan: plan and fly a quadcopter's payload hold-and-release mission
through spherical obstacles, from Python, at native speed.

The planning objective for any optimiser::

    import quadplan
    problem = quadplan.PlanningProblem(quadplan.Map.builtin(1))
    J = problem.evaluate(X)            # X: (n, 18) -> (n,), GIL released

quadplan's optimisers for any objective::

    res = quadplan.minimize(f, [(-5, 5)] * 10, algorithm="cma-es", seed=1)
    res.x, res.fun, res.history

The field's benchmark, SPSO's cost as its authors' MyCost.m computes it,
over their own vector layout (r, psi, phi per node)::

    spso = quadplan.benchmark("spso")
    cost = spso.evaluate(X)            # X: (n, 30) -> (n,)
    sk = quadplan.benchmark("shehadeh-kudela", instance=1, cylinders=30)   # its suite, as metaevobox computes it

Plan, fly and study a mission::

    plan = quadplan.plan(1, algorithm="cma-es", seed=1)
    flight = quadplan.fly(1, plan, payload_kg=1.0, wind="light")
    study = quadplan.robust(1, plan, wind="moderate", flights=200)

Units are SI and in the names (``_m``, ``_s``, ``_j``, ``_kg``); the world
frame is Z up. Invalid input raises ``InvalidInput`` (a ``ValueError``)
whose ``field`` names the offending field; file errors raise ``OSError``.
Long calls release the GIL and stop on Ctrl-C.
"""

from ._mission import TELEMETRY, Flight, Plan, as_map, fly, generate_maps, plan, replay
from ._optimize import ALGORITHMS, OptimizeResult, Optimizer, OptimizerState, minimize
from ._quadplan import InvalidInput, Map, PlanningProblem, SpsoProblem, __version__, benchmark
from ._robust import Robustness, robust
from ._sweep import Records, Spec, merge_records, read_records, run_sweep

__all__ = [
    "ALGORITHMS",
    "TELEMETRY",
    "Flight",
    "InvalidInput",
    "Map",
    "OptimizeResult",
    "Optimizer",
    "OptimizerState",
    "Plan",
    "PlanningProblem",
    "Records",
    "Robustness",
    "Spec",
    "SpsoProblem",
    "__version__",
    "as_map",
    "benchmark",
    "fly",
    "generate_maps",
    "merge_records",
    "minimize",
    "plan",
    "read_records",
    "replay",
    "robust",
    "run_sweep",
]
