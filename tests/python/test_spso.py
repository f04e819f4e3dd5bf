"""SPSO's benchmark from Python: the reference's costs (the authors' MATLAB
code run in Octave, tests/fixtures/spso_reference.csv) to the bit where
the arithmetic allows, batches equal single calls, quadplan's and scipy's
optimisers run on it, bad names and input are refused by field."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest
import quadplan

FIXTURE = pathlib.Path(__file__).resolve().parents[1] / "fixtures" / "spso_reference.csv"


def reference():
    rows = np.loadtxt(FIXTURE, delimiter=",", skiprows=1)
    return rows[:, 0], rows[:, 1:31], rows[:, 31:].reshape(-1, 10, 3)


def test_costs_and_nodes_equal_the_authors_code():
    p = quadplan.benchmark("spso")
    assert p.dim == 30 and p.bounds.shape == (30, 2)
    costs, vectors, nodes = reference()
    got = p.evaluate(vectors)
    assert got.shape == (200,)
    assert np.array_equal(np.isinf(got), np.isinf(costs))
    finite = np.isfinite(costs)
    assert finite.sum() >= 10
    assert np.allclose(got[finite], costs[finite], rtol=1e-15, atol=0.0)
    for k in range(0, 200, 37):
        assert np.array_equal(p.nodes(vectors[k]), nodes[k])
        assert p(vectors[k]) == got[k] or (math.isinf(got[k]) and math.isinf(p(vectors[k])))
    t = p.terms(vectors[np.argmax(finite)])
    assert t["cost"] == pytest.approx(5 * t["j1"] + t["j2"] + 10 * t["j3"] + t["j4"], rel=1e-15)


def test_the_bounds_are_the_references():
    b = quadplan.benchmark("spso").bounds
    r_max = 2 * math.hypot(600.0, 700.0) / 10
    assert b[0].tolist() == [0.0, r_max]
    assert b[1].tolist() == [-math.pi / 4, math.pi / 4]
    phi0 = math.atan2(700.0, 600.0)
    assert b[2] == pytest.approx([phi0 - math.pi / 4, phi0 + math.pi / 4], abs=1e-15)
    assert np.array_equal(b[3:6], b[0:3])


def test_optimisers_run_on_it():
    p = quadplan.benchmark("spso")
    # At SPSO_MAIN.m's budget, 500 x (200 + 1): a path that misses every threat.
    res = quadplan.minimize(p.evaluate, p.bounds, algorithm="cma-es", agents=500, iterations=200, seed=1, vectorized=True)
    assert res.nfev == 500 * 201 and math.isfinite(res.fun), res.fun
    assert res.fun == p.evaluate(res.x)
    from scipy.optimize import differential_evolution

    out = differential_evolution(p, p.bounds, maxiter=5, popsize=20, seed=1, polish=False)
    assert out.fun == p(out.x)


def test_bad_names_and_input_are_refused_by_field():
    with pytest.raises(quadplan.InvalidInput) as e:
        quadplan.benchmark("bbob")
    assert e.value.field == "name"
    p = quadplan.benchmark("spso")
    with pytest.raises(quadplan.InvalidInput):
        p.evaluate(np.full(30, np.nan))
    with pytest.raises(quadplan.InvalidInput):
        p.evaluate(np.zeros(29))
