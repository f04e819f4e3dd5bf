"""quadplan's optimisers on any objective: ``minimize`` and the steppable
``Optimizer`` (with pycma's ask and tell).

Every algorithm spends the same budget, ``agents * (iterations + 1)``
evaluations, the start population included; the same seed gives the same
run on every machine and thread count.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _quadplan
from ._errors import integer, invalid

FloatArray = NDArray[np.float64]

#: The algorithms: the recommended cooperative CMA-ES with restarts, then
#: the paper's PSO, GWO, HHO and hybrid HHO -> GWO.
ALGORITHMS = ("cma-es", "pso", "gwo", "hho", "hho-gwo")


def _box(bounds: Any) -> tuple[FloatArray, FloatArray]:
    """Lower and upper bounds from scipy's forms: an object with ``lb`` and
    ``ub`` (``scipy.optimize.Bounds``), a tuple ``(lb, ub)`` of two sequences,
    or a sequence of ``(low, high)`` pairs (``[(lo, hi)] * d``, an (d, 2)
    array such as ``PlanningProblem.bounds``)."""
    if hasattr(bounds, "lb") and hasattr(bounds, "ub"):
        lb = np.asarray(bounds.lb, dtype=np.float64)
        ub = np.asarray(bounds.ub, dtype=np.float64)
        if lb.ndim != 1 or ub.shape != lb.shape:
            raise invalid("bounds", "a Bounds object needs arrays lb and ub of one length (not scalars)")
        return lb, ub
    if isinstance(bounds, tuple) and len(bounds) == 2 and all(np.ndim(b) == 1 for b in bounds):
        lb = np.asarray(bounds[0], dtype=np.float64)
        ub = np.asarray(bounds[1], dtype=np.float64)
        if ub.shape != lb.shape:
            raise invalid("bounds", f"lb has {lb.size} values and ub {ub.size}")
        return lb, ub
    try:
        pairs = np.asarray(bounds, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise invalid("bounds", f"need [(low, high), ...], (lb, ub) or scipy's Bounds ({e})") from None
    if pairs.ndim != 2 or pairs.shape[1] != 2:
        raise invalid("bounds", f"need [(low, high), ...] of shape (d, 2), got shape {pairs.shape}")
    return np.ascontiguousarray(pairs[:, 0]), np.ascontiguousarray(pairs[:, 1])


@dataclass(frozen=True)
class OptimizerState:
    """What a run exposes after an iteration.

    ``population`` is the current population, one row per agent (for CMA-ES:
    its current generation, whose size grows at restarts); ``leaders`` the
    agents that steer the others (PSO: the global best; GWO: alpha, beta,
    delta; HHO: the rabbit; CMA-ES: the mean), named by ``leaders_kind``.
    ``history[k]`` is the best value after iteration k (0: the start
    population), reached after ``history_nfev[k]`` evaluations. ``stop``
    says why the search is over once it is (``"maxfevals"``,
    ``"ftarget"``, ``"restarts"``, ``"iterations"``); ``runs`` lists the
    black-box CMA-ES's runs (``regime``, ``popsize``, ``sigma0_fraction``,
    ``nfev``, ``generations``, ``fun`` and the ``stop`` criteria each met,
    by pycma's names), the current one last.
    """

    iteration: int
    evaluations: int
    budget: int
    phase: str
    population: FloatArray
    population_fun: FloatArray
    leaders: FloatArray
    leaders_kind: str
    x: FloatArray
    fun: float
    history: FloatArray
    history_nfev: NDArray[np.int64]
    stop: str | None = None
    runs: tuple[dict[str, Any], ...] = ()

    @property
    def progress(self) -> float:
        """Share of the evaluation budget spent, in [0, 1]."""
        return self.evaluations / self.budget if self.budget else 1.0


class OptimizeResult(dict[str, Any]):
    """The end of a run, as scipy's ``OptimizeResult``: a dict whose keys are
    also attributes. ``x`` and ``fun`` are the best point and value, ``nfev``
    the evaluations spent, ``nit`` the iterations, ``history`` (nit + 1,) the
    best value after each iteration (``history_nfev`` the evaluations then),
    ``population`` and ``population_fun`` the final population, ``success``
    whether the search ended as planned (not cut short by the callback),
    ``message`` why it ended and ``stop`` the same as a code; for the
    black-box CMA-ES, ``restarts`` the number of restarts and ``runs`` each
    run's record (see ``OptimizerState``)."""

    def __getattr__(self, name: str) -> Any:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None

    def __repr__(self) -> str:
        keys = ", ".join(f"{k}={self[k]!r}" for k in ("fun", "nfev", "nit", "success", "message") if k in self)
        return f"OptimizeResult({keys})"


_MESSAGES = {
    "maxfevals": "the evaluation budget is spent",
    "ftarget": "ftarget is reached",
    "iterations": "the paper's HHO iterations are done",
}


def _message(state: OptimizerState) -> str:
    """Why the search ended, in words (scipy's ``message``)."""
    if state.stop is None:
        return "the run is not finished"
    if state.stop == "restarts":
        last = state.runs[-1]["stop"] if state.runs else []
        return f"no restart is left: the last run stopped on {', '.join(last) or 'its criteria'}"
    return _MESSAGES.get(state.stop, state.stop)


def _result(state: OptimizerState, algorithm: str, message: str, success: bool) -> OptimizeResult:
    return OptimizeResult(
        x=state.x,
        fun=state.fun,
        nfev=state.evaluations,
        nit=state.iteration,
        history=state.history,
        history_nfev=state.history_nfev,
        population=state.population,
        population_fun=state.population_fun,
        algorithm=algorithm,
        budget=state.budget,
        success=success,
        message=message,
        stop=state.stop,
        restarts=max(len(state.runs) - 1, 0),
        runs=list(state.runs),
    )


class Optimizer:
    """A steppable run of one of quadplan's optimisers, as the crate's ``Run``.

    ``fun`` is a Python function of a (d,) array returning a number (with
    ``vectorized=True``: of an (n, d) array returning n numbers), a
    ``PlanningProblem`` (scored natively with the GIL released), or None
    for pycma's ask-and-tell loop::

        opt = Optimizer(None, bounds, algorithm="cma-es")
        while not opt.stop():
            X = opt.ask()
            opt.tell(X, [f(x) for x in X])

    ``bounds`` accepts ``[(lo, hi)] * d``, ``(lb, ub)`` or scipy's
    ``Bounds``; ``x0`` warm-starts the population with up to ``agents``
    points (the rest random). The budget is ``maxfevals`` evaluations when
    given, else ``agents * (iterations + 1)``, the start population included.

    ``algorithm="cma-es"`` is, by default, CMA-ES as a black-box optimiser
    (``preset="black-box"``), as pycma runs it: its first run starts at the
    best point of the start population (with ``agents=1``: at ``x0``, or a
    uniform random point), then IPOP or BIPOP restarts at uniform random
    points until ``maxfevals`` or ``ftarget``. Its options are pycma's, with
    pycma 4.6's defaults: ``sigma0`` (in the objective's units) or
    ``sigma0_fraction`` (of each range; default 0.2), ``popsize`` (4 + 3 ln
    d), ``restarts='bipop'|'ipop'|'none'``, ``max_restarts`` (unlimited),
    ``incpopsize`` (2), ``active`` (True), ``ftarget`` (-inf), ``tolfun``
    (1e-11), ``tolfunhist`` (1e-12), ``tolx`` (1e-11), ``tolstagnation``
    (100 + 100 d^1.5 / popsize), ``tolconditioncov`` (1e14),
    ``tolflatfitness`` (1), ``tolfacupx`` (1e3), ``tolupsigma`` (1e20),
    ``noeffectaxis`` and ``noeffectcoord`` (True), ``maxiter`` (100 + 150 (d
    + 3)^2 / sqrt(popsize)). The box is handled by pycma's
    ``BoundTransform``: every point scored lies in the box, with no penalty.
    ``preset="planner"`` is the planner's CMA-ES (``plan``'s), with its own
    options ``sigma0_fraction``, ``lambda0``, ``lambda_growth``,
    ``tol_fun_rel``, ``tol_x``, ``active``, ``cooperative``,
    ``restart_sigma_fraction``, ``refine_share``.

    The paper's four keep their authors' rules, each new point clamped into
    the box; their options: ``hho_share`` (hho-gwo),
    ``gwo_leaders='authors'|'best-distinct'`` (gwo, hho-gwo),
    ``hho_paper_iterations`` (hho), ``w_start``, ``w_end``, ``c1``, ``c2``,
    ``v_max_fraction`` (pso). The start population is scored when the
    optimizer is made (for ask and tell: by the first ask and tell). NaN
    counts as +inf.
    """

    def __init__(
        self,
        fun: Callable[..., Any] | _quadplan.PlanningProblem | None,
        bounds: Any,
        algorithm: str = "cma-es",
        agents: int = 30,
        iterations: int = 500,
        seed: int = 1,
        vectorized: bool = False,
        x0: ArrayLike | None = None,
        maxfevals: int | None = None,
        **options: Any,
    ) -> None:
        lb, ub = _box(bounds)
        self.algorithm = algorithm
        self._native = _quadplan.NativeOptimizer(
            fun, lb, ub, algorithm, integer("agents", agents), integer("iterations", iterations),
            integer("seed", seed), vectorized, x0, None if maxfevals is None else integer("maxfevals", maxfevals),
            options or None
        )

    def step(self) -> bool:
        """Runs one iteration; False (and nothing done) once the search is over.
        An exception raised by ``fun`` propagates, and the run is over."""
        return self._native.step()

    @property
    def done(self) -> bool:
        """True once the search is over (``state.stop`` says why)."""
        return self._native.is_done()

    @property
    def state(self) -> OptimizerState:
        """The state after the last iteration (a new object each time)."""
        d = self._native.state()
        d["runs"] = tuple(d["runs"])
        return OptimizerState(**d)

    def ask(self) -> FloatArray:
        """The (n, d) points to score next (an optimizer made with fun=None)."""
        return self._native.ask()

    def tell(self, X: ArrayLike, values: ArrayLike) -> None:
        """The values of the points of the last ``ask``, in order."""
        self._native.tell(np.asarray(X, dtype=np.float64), np.asarray(values, dtype=np.float64).ravel())

    def stop(self) -> bool:
        """True once the search is over (pycma's ``stop``; ``state.stop`` says why)."""
        return self._native.is_done()

    def run(self, callback: Callable[[OptimizerState], Any] | None = None) -> OptimizeResult:
        """Steps to the end of the budget. ``callback(state)`` is called after
        every iteration; returning True or raising StopIteration ends the run
        early, as in scipy."""
        while self.step():
            if callback is not None:
                try:
                    stop = callback(self.state)
                except StopIteration:
                    stop = True
                if stop is True:
                    return _result(self.state, self.algorithm, "stopped by the callback", False)
        return self.result

    @property
    def result(self) -> OptimizeResult:
        """The run so far as an ``OptimizeResult``."""
        state = self.state
        return _result(state, self.algorithm, _message(state), self.done)


def minimize(
    fun: Callable[..., Any] | _quadplan.PlanningProblem,
    bounds: Any,
    algorithm: str = "cma-es",
    agents: int = 30,
    iterations: int = 500,
    seed: int = 1,
    vectorized: bool = False,
    callback: Callable[[OptimizerState], Any] | None = None,
    x0: ArrayLike | None = None,
    maxfevals: int | None = None,
    **options: Any,
) -> OptimizeResult:
    """Minimises ``fun`` over the box ``bounds`` with one of quadplan's
    optimisers and returns an ``OptimizeResult`` (``x``, ``fun``, ``nfev``,
    ``nit``, ``history`` (nit + 1,), ``population`` (agents, d),
    ``population_fun``).

    ``algorithm`` is one of ``ALGORITHMS``; the budget is ``maxfevals``
    evaluations, or ``agents * (iterations + 1)``, for every algorithm; the
    black-box CMA-ES (cma-es's default) may end sooner, at ``ftarget`` or
    when no restart is left (``message`` says why). ``fun`` takes a
    (d,) array and returns a number, or with ``vectorized=True`` takes an
    (n, d) array and returns n numbers; a ``PlanningProblem`` is scored
    natively. An exception raised inside ``fun`` stops the run and is
    re-raised with its traceback. See ``Optimizer`` for ``bounds``, ``x0``,
    ``callback`` and the algorithms' ``options``.
    """
    opt = Optimizer(fun, bounds, algorithm, agents, iterations, seed, vectorized, x0, maxfevals, **options)
    return opt.run(callback)
