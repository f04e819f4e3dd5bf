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


# An independent port of SPSO's SphericalToCart.m, MyCost.m and DistP2S.m,
# written from the MATLAB files in double precision over the DEM's float32
# heights: quadplan's cost (single-precision sums of height and z, as MATLAB
# takes them) equals it to 1e-6 relative.
THREATS = [(400, 500, 80), (600, 200, 70), (500, 350, 80), (350, 200, 70), (700, 550, 70), (650, 750, 80)]


def dem():
    import sys

    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "python" / "benchmarks"))
    from spso_reference import DEM, tiff_float32_rows

    width, height, raw = tiff_float32_rows(DEM)
    H = np.frombuffer(raw, dtype="<f4").reshape(height, width).astype(np.float64)
    return np.where(H < 0, 0.0, H)


def matlab_round(a):
    return math.floor(a + 0.5) if a >= 0 else -math.floor(-a + 0.5)


def dist_p2s(x, a, b):
    d_ab, d_ax, d_bx = math.dist(a, b), math.dist(a, x), math.dist(b, x)
    if d_ab == 0:
        return d_ax
    dot1 = (a[0] - b[0]) * (x[0] - b[0]) + (a[1] - b[1]) * (x[1] - b[1])
    dot2 = (b[0] - a[0]) * (x[0] - a[0]) + (b[1] - a[1]) * (x[1] - a[1])
    if dot1 * dot2 >= 0:
        det = (b[0] - a[0]) * (x[1] - a[1]) - (b[1] - a[1]) * (x[0] - a[0])
        return abs(det) / d_ab
    return min(d_ax, d_bx)


def my_cost(v, H):
    rows, cols = H.shape
    box = [(1, cols), (1, rows), (100, 200)]
    p = [200.0, 100.0, 150.0]
    nodes = []
    for i in range(10):
        r, psi, phi = v[3 * i : 3 * i + 3]
        step = [r * math.cos(psi) * math.sin(phi), r * math.cos(psi) * math.cos(phi), r * math.sin(psi)]
        for k in range(3):
            p[k] = p[k] + step[k]
            p[k] = box[k][1] if p[k] > box[k][1] else p[k]
            p[k] = box[k][0] if p[k] < box[k][0] else p[k]
        nodes.append(list(p))
    pts = [[200.0, 100.0, 150.0]] + nodes + [[800.0, 800.0, 150.0]]
    z_abs = [q[2] + H[matlab_round(q[1]) - 1, matlab_round(q[0]) - 1] for q in pts]
    n = len(pts)
    j1 = sum(math.dist((pts[i][0], pts[i][1], z_abs[i]), (pts[i + 1][0], pts[i + 1][1], z_abs[i + 1])) for i in range(n - 1))
    j2 = 0.0
    for tx, ty, radius in THREATS:
        for j in range(n - 1):
            d = dist_p2s((tx, ty), pts[j][:2], pts[j + 1][:2])
            if d > radius + 11:
                continue
            if d < radius + 1:
                return math.inf
            j2 += radius + 11 - d
    j3 = sum(abs(q[2] - 150.0) if q[2] >= 0 else math.inf for q in nodes)
    j4 = 0.0
    proj = lambda j: (pts[j + 1][0] - pts[j][0], pts[j + 1][1] - pts[j][1])  # noqa: E731
    for i in range(n - 2):
        for j in range(i, -1, -1):
            s1 = proj(j)
            if s1 != (0.0, 0.0):
                break
        for j in range(i, n - 2):
            s2 = proj(j + 1)
            if s2 != (0.0, 0.0):
                break
        climb1 = math.degrees(math.atan2(z_abs[i + 1] - z_abs[i], math.hypot(*s1)))
        climb2 = math.degrees(math.atan2(z_abs[i + 2] - z_abs[i + 1], math.hypot(*s2)))
        turning = math.degrees(math.atan2(abs(s1[0] * s2[1] - s1[1] * s2[0]), s1[0] * s2[0] + s1[1] * s2[1]))
        j4 += abs(turning) if abs(turning) > 45 else 0.0
        j4 += abs(climb2 - climb1) if abs(climb2 - climb1) > 45 else 0.0
    return 5 * j1 + j2 + 10 * j3 + j4


def test_costs_equal_an_independent_port_of_mycost_to_1e6():
    p = quadplan.benchmark("spso")
    H = dem()
    lo, hi = p.bounds[:, 0], p.bounds[:, 1]
    rng = np.random.default_rng(7)
    # Anywhere in the box, and steady level headings that miss the threats now and then.
    wide = lo + rng.random((150, 30)) * (hi - lo)
    steady = np.tile([0.0, 0.0, 0.0], (150, 10))
    steady[:, 0::3] = hi[0] * (0.45 + 0.1 * rng.random((150, 10)))
    steady[:, 1::3] = 0.05 * (2 * rng.random((150, 10)) - 1)
    steady[:, 2::3] = rng.uniform(lo[2], hi[2], (150, 1)) + 0.05 * (2 * rng.random((150, 10)) - 1)
    x = np.vstack([wide, steady, reference()[1]])
    got = p.evaluate(x)
    want = np.array([my_cost(v, H) for v in x])
    assert np.array_equal(np.isinf(got), np.isinf(want))
    finite = np.isfinite(want)
    assert finite.sum() >= 30, finite.sum()
    assert np.max(np.abs(got[finite] - want[finite]) / want[finite]) <= 1e-6
