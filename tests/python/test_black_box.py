"""minimize's black-box CMA-ES: pycma's termination and restarts, the
result's restarts, runs and message, no dependence on an added constant,
ask and tell and the planner preset named apart."""

from __future__ import annotations

import numpy as np
import pytest

import quadplan


def shifted_sphere(x):
    return float(np.sum((np.asarray(x) - 1.0) ** 2))


def test_ftarget_ends_the_search_and_the_message_says_so():
    r = quadplan.minimize(shifted_sphere, [(-5.0, 5.0)] * 5, agents=1, maxfevals=50_000, ftarget=1e-8, seed=2)
    assert r.fun <= 1e-8 and r.stop == "ftarget" and r.success
    assert r.message == "ftarget is reached"
    assert r.nfev < 10_000, r.nfev


def test_restarts_use_the_budget_and_are_reported():
    def rastrigin(x):
        x = np.asarray(x)
        return float(10 * x.size + np.sum(x * x - 10 * np.cos(2 * np.pi * x)))

    r = quadplan.minimize(rastrigin, [(-5.0, 5.0)] * 4, agents=1, maxfevals=30_000, seed=1)
    assert r.nfev == 30_000 and r.stop == "maxfevals"
    assert r.restarts == len(r.runs) - 1 >= 3
    assert [run["regime"] for run in r.runs[:2]] == ["first", "large"]
    assert r.runs[1]["popsize"] == 2 * r.runs[0]["popsize"]
    assert all(run["stop"] for run in r.runs[:-1]), "every finished run names its criteria"
    assert {c for run in r.runs for c in run["stop"]} <= {
        "tolfun", "tolfunhist", "tolx", "tolstagnation", "tolconditioncov", "tolflatfitness", "noeffectaxis",
        "noeffectcoord", "maxiter", "tolfacupx", "tolupsigma"}
    no_restart = quadplan.minimize(rastrigin, [(-5.0, 5.0)] * 4, agents=1, maxfevals=30_000, restarts="none")
    assert no_restart.stop == "restarts" and no_restart.restarts == 0 and no_restart.nfev < 30_000
    assert no_restart.message.startswith("no restart is left: the last run stopped on ")


@pytest.mark.parametrize("offset", [1e6, -1e6])
def test_an_added_constant_gives_the_same_search(offset):
    # Integer values keep f + c exact: the search is the same to the bit.
    def stepped(x):
        return float(np.floor(1e3 * shifted_sphere(x)))

    a = quadplan.minimize(stepped, [(-5.0, 5.0)] * 3, agents=1, maxfevals=5_000, seed=4)
    b = quadplan.minimize(lambda x: stepped(x) + offset, [(-5.0, 5.0)] * 3, agents=1, maxfevals=5_000, seed=4)
    assert np.array_equal(a.x, b.x) and a.fun + offset == b.fun
    assert [(r["popsize"], r["generations"], r["stop"]) for r in a.runs] == \
        [(r["popsize"], r["generations"], r["stop"]) for r in b.runs]
    assert len(a.runs) > 2


def test_ask_and_tell_and_vectorized_give_the_same_run():
    kw = dict(agents=1, maxfevals=2_000, seed=7, ftarget=1e-6)
    plain = quadplan.minimize(shifted_sphere, [(-3.0, 3.0)] * 4, **kw)
    rows = quadplan.minimize(lambda X: np.sum((X - 1.0) ** 2, axis=1), [(-3.0, 3.0)] * 4, vectorized=True, **kw)
    opt = quadplan.Optimizer(None, [(-3.0, 3.0)] * 4, **kw)
    while not opt.stop():
        X = opt.ask()
        opt.tell(X, [shifted_sphere(x) for x in X])
    told = opt.result
    for r in (rows, told):
        assert np.array_equal(r.x, plain.x) and r.nfev == plain.nfev and r.stop == plain.stop == "ftarget"


def test_x0_and_sigma0_start_the_first_run():
    x0 = np.array([0.9, 1.1, 1.0])
    r = quadplan.minimize(shifted_sphere, [(-100.0, 100.0)] * 3, agents=1, x0=x0, sigma0=0.1, maxfevals=300,
                          restarts="none")
    assert r.runs[0]["sigma0_fraction"] == pytest.approx(0.1 / 200.0)
    assert r.fun < 1e-6, "a small step from near the optimum converges fast"


def test_the_planner_preset_is_the_old_cma_es():
    bounds = [(-2.0, 2.0)] * 6
    planner = quadplan.minimize(shifted_sphere, bounds, preset="planner", agents=10, iterations=30, seed=3)
    assert planner.runs == [] and planner.restarts == 0
    assert planner.nfev == 10 * 31
    black_box = quadplan.minimize(shifted_sphere, bounds, agents=10, iterations=30, seed=3)
    assert black_box.runs and not np.array_equal(planner.x, black_box.x)
