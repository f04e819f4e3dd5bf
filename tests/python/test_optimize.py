"""minimize and Optimizer on Python objectives: the crate's known values,
bounds in scipy's forms, vectorized and ask-and-tell runs equal to plain
ones, exceptions, callbacks and refused settings."""

from __future__ import annotations

import traceback

import numpy as np
import pytest

import quadplan


def sphere(x):
    return float(np.dot(x, x))


def rosenbrock(x):
    return float(np.sum(100.0 * (x[1:] - x[:-1] ** 2) ** 2 + (x[:-1] - 1.0) ** 2))


def rosenbrock_rows(X):
    return np.sum(100.0 * (X[:, 1:] - X[:, :-1] ** 2) ** 2 + (X[:, :-1] - 1.0) ** 2, axis=1)


# The crate's bounds on the median of three seeds at 30 agents x 500
# iterations in 30 dimensions (tests/optim.rs, from the algorithms' papers).
KNOWN = [
    ("sphere", sphere, 100.0, {"pso": 0.1, "gwo": 1e-25, "hho": 1e-60, "hho-gwo": 1e-40, "cma-es": 1e-10}),
    ("rosenbrock", rosenbrock, 30.0, {"pso": 200.0, "gwo": 29.0, "hho": 0.5, "hho-gwo": 1.0, "cma-es": 30.0}),
]


@pytest.mark.parametrize("name, f, half, bounds", KNOWN, ids=[k[0] for k in KNOWN])
@pytest.mark.parametrize("algo", quadplan.ALGORITHMS)
def test_minimize_reaches_the_crates_known_values(name, f, half, bounds, algo):
    results = [quadplan.minimize(f, [(-half, half)] * 30, algorithm=algo, seed=s) for s in (1, 2, 3)]
    for r in results:
        assert r.nfev == 30 * 501 and r.success
        assert r.history.shape == (r.nit + 1,) and r.history[-1] == r.fun
        assert np.all(np.diff(r.history) <= 0), "the best value never rises"
        assert r.fun == f(r.x)
    median = sorted(r.fun for r in results)[1]
    assert median < bounds[algo], f"{name} {algo}: median {median:.3e}"


def test_bounds_in_scipys_forms_give_the_same_run():
    from scipy.optimize import Bounds

    lb, ub = np.full(5, -3.0), np.full(5, 4.0)
    forms = [[(-3.0, 4.0)] * 5, (lb, ub), Bounds(lb, ub), np.column_stack([lb, ub])]
    runs = [quadplan.minimize(rosenbrock, b, algorithm="gwo", iterations=50, seed=9) for b in forms]
    for r in runs[1:]:
        assert np.array_equal(r.x, runs[0].x) and r.fun == runs[0].fun
    for bad, why in [([(1.0, 0.0)] * 3, "bounds[0]"), ([1.0, 2.0, 3.0], "bounds"), ([], "bounds")]:
        with pytest.raises(quadplan.InvalidInput) as e:
            quadplan.minimize(sphere, bad)
        assert e.value.field == why


@pytest.mark.parametrize("algo", quadplan.ALGORITHMS)
def test_vectorized_and_ask_tell_runs_equal_the_plain_run(algo):
    b = [(-5.0, 5.0)] * 8
    plain = quadplan.minimize(rosenbrock, b, algorithm=algo, agents=12, iterations=40, seed=3)
    rows = quadplan.minimize(rosenbrock_rows, b, algorithm=algo, agents=12, iterations=40, seed=3, vectorized=True)
    opt = quadplan.Optimizer(None, b, algorithm=algo, agents=12, iterations=40, seed=3)
    asks = 0
    while not opt.stop():
        X = opt.ask()
        opt.tell(X, rosenbrock_rows(X))
        asks += 1
    told = opt.result
    for r in (rows, told):
        assert np.array_equal(r.x, plain.x)
        assert np.array_equal(r.history, plain.history)
        assert np.array_equal(r.population, plain.population)
        assert r.nfev == plain.nfev == 12 * 41
    assert asks >= plain.nit + 1


def test_a_planning_problem_as_fun_equals_its_python_wrapper():
    problem = quadplan.PlanningProblem(quadplan.Map.builtin(1))
    native = quadplan.minimize(problem, problem.bounds, algorithm="hho-gwo", iterations=60, seed=2)
    wrapped = quadplan.minimize(lambda x: problem.evaluate(x), problem.bounds, algorithm="hho-gwo",
                                iterations=60, seed=2)
    assert np.array_equal(native.x, wrapped.x) and native.fun == wrapped.fun


def test_an_exception_in_fun_propagates_with_its_traceback():
    calls = []

    def broken(x):
        calls.append(1)
        if len(calls) == 100:
            raise ZeroDivisionError("the hundredth call")
        return sphere(x)

    with pytest.raises(ZeroDivisionError, match="hundredth") as e:
        quadplan.minimize(broken, [(-1.0, 1.0)] * 4, algorithm="pso")
    assert len(calls) == 100, "the run stops at the exception"
    assert "broken" in "".join(traceback.format_tb(e.value.__traceback__))
    # Raised while scoring the start population, too.
    with pytest.raises(KeyError):
        quadplan.Optimizer(lambda x: {}["nope"], [(-1.0, 1.0)] * 4)
    # A step after the exception says the run is over.
    opt = quadplan.Optimizer(broken, [(-1.0, 1.0)] * 4, algorithm="pso")
    calls.clear()
    calls.extend([1] * 10)
    with pytest.raises(ZeroDivisionError):
        while opt.step():
            pass
    with pytest.raises(RuntimeError, match="over"):
        opt.step()


def test_fun_returning_a_non_number_is_an_error():
    with pytest.raises(ValueError, match="number"):
        quadplan.minimize(lambda x: "high", [(-1.0, 1.0)] * 3)
    with pytest.raises(ValueError, match="values for"):
        quadplan.minimize(lambda X: np.zeros(2), [(-1.0, 1.0)] * 3, vectorized=True)


def test_nan_counts_as_infinity():
    r = quadplan.minimize(lambda x: np.nan if x[0] > 0 else sphere(x), [(-1.0, 1.0)] * 3, algorithm="gwo")
    assert r.x[0] <= 0 and np.isfinite(r.fun)


def test_the_steppable_optimizer_exposes_its_state():
    opt = quadplan.Optimizer(sphere, [(-2.0, 2.0)] * 6, algorithm="gwo", agents=10, iterations=20, seed=1)
    s0 = opt.state
    assert s0.iteration == 0 and s0.evaluations == 10 and s0.budget == 210
    assert s0.population.shape == (10, 6) and s0.population_fun.shape == (10,)
    assert s0.leaders.shape == (3, 6) and s0.leaders_kind == "wolves"
    assert s0.history.shape == (1,)
    steps = 0
    while opt.step():
        steps += 1
        assert opt.state.iteration == steps
    assert opt.done and steps == 20
    assert opt.state.progress == 1.0
    assert not opt.step()
    hho = quadplan.Optimizer(sphere, [(-2.0, 2.0)] * 6, algorithm="hho-gwo", agents=10, iterations=20)
    assert hho.state.phase == "hho" and hho.state.leaders_kind == "rabbit"


def test_the_callback_sees_every_iteration_and_can_stop_the_run():
    seen = []
    r = quadplan.minimize(sphere, [(-2.0, 2.0)] * 4, algorithm="pso", iterations=30,
                          callback=lambda s: seen.append(s.iteration))
    assert seen == list(range(1, 31)) and r.success

    def stop_at_five(state):
        if state.iteration == 5:
            raise StopIteration

    r = quadplan.minimize(sphere, [(-2.0, 2.0)] * 4, algorithm="pso", iterations=30, callback=stop_at_five)
    assert r.nit == 5 and not r.success and "callback" in r.message


def test_x0_warm_starts_the_population():
    x0 = np.full((3, 4), 0.5)
    opt = quadplan.Optimizer(sphere, [(-2.0, 2.0)] * 4, algorithm="pso", agents=8, x0=x0)
    assert np.array_equal(opt.state.population[:3], x0)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"agents": 0}, "agents"),
        ({"algorithm": "pso", "agents": 1}, "agents"),
        ({"iterations": 0}, "iterations"),
        ({"maxfevals": 30}, "maxfevals"),
        ({"maxfevals": -5}, "maxfevals"),
        ({"algorithm": "sgd"}, "algorithm"),
        ({"algorithm": "pso", "hho_share": 0.3}, "hho_share"),
        ({"algorithm": "hho-gwo", "hho_share": 1.5}, "hho_share"),
        ({"algorithm": "gwo", "gwo_leaders": "someone"}, "gwo_leaders"),
        ({"algorithm": "pso", "c1": -1.0}, "pso.c1"),
        ({"algorithm": "cma-es", "preset": "planner", "lambda0": 2}, "cmaes.lambda0"),
        ({"algorithm": "cma-es", "lambda0": 10}, "lambda0"),
        ({"algorithm": "cma-es", "preset": "planner", "tolfun": 1e-9}, "tolfun"),
        ({"algorithm": "cma-es", "preset": "sometimes"}, "preset"),
        ({"algorithm": "pso", "preset": "planner"}, "preset"),
        ({"algorithm": "cma-es", "popsize": 1}, "popsize"),
        ({"algorithm": "cma-es", "popsize": True}, "popsize"),
        ({"algorithm": "cma-es", "restarts": "often"}, "restarts"),
        ({"algorithm": "cma-es", "tolfun": -1.0}, "tolfun"),
        ({"algorithm": "cma-es", "ftarget": float("nan")}, "ftarget"),
        ({"algorithm": "cma-es", "sigma0": 0.0}, "sigma0"),
        ({"algorithm": "cma-es", "momentum": 0.9}, "momentum"),
        ({"algorithm": "cma-es", "iterations": 1, "agents": 2}, "iterations"),
        ({"x0": np.zeros((2, 3))}, "x0"),
    ],
)
def test_bad_settings_are_refused_by_name(kwargs, field):
    with pytest.raises(quadplan.InvalidInput) as e:
        quadplan.minimize(sphere, [(-1.0, 1.0)] * 4, **kwargs)
    assert e.value.field == field, str(e.value)


def test_ask_and_tell_refuse_what_does_not_fit():
    opt = quadplan.Optimizer(None, [(-1.0, 1.0)] * 3, agents=6, iterations=5)
    with pytest.raises(RuntimeError, match="ask"):
        opt.tell(np.zeros((6, 3)), np.zeros(6))
    X = opt.ask()
    assert np.array_equal(opt.ask(), X), "asking again gives the same points"
    with pytest.raises(quadplan.InvalidInput):
        opt.tell(X + 1.0, np.zeros(len(X)))
    with pytest.raises(quadplan.InvalidInput):
        opt.tell(X, np.zeros(len(X) + 1))
    opt.tell(X, np.sum(X * X, axis=1))
    with pytest.raises(RuntimeError, match="ask"):
        opt.step()
    plain = quadplan.Optimizer(sphere, [(-1.0, 1.0)] * 3)
    with pytest.raises(RuntimeError, match="without fun"):
        plain.ask()
