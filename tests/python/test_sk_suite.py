"""The Shehadeh-Kudela suite from Python: on the instances of terrain 1 (15
and 30 threats), quadplan's cost equals metaevobox 2.0.2's Terrain.func on
every stored vector (random, infeasible, on the bounds, out of the box, and
good ones from a search; python/benchmarks/sk_suite.py made
tests/fixtures/sk_reference.npz) to 1e-9 relative, without metaevobox; the
decoded nodes are the reference's; the shipped instances load; bad use is
refused by field."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest
import quadplan

ROOT = pathlib.Path(__file__).resolve().parents[2]
FIXTURE = ROOT / "tests" / "fixtures" / "sk_reference.npz"
SUITE = ROOT / "maps" / "suite-sk"
PENALTY = 1e4


def instance(name):
    """A shipped instance, as the installed package embeds it (sk-01-30: instance 1, 30 cylinders)."""
    k, n = name.split("-")[1:]
    return quadplan.benchmark("shehadeh-kudela", instance=int(k), cylinders=int(n))


@pytest.mark.parametrize("name", ["sk-01-15", "sk-01-30"])
def test_costs_equal_the_reference_to_1e9(name):
    data = np.load(FIXTURE)
    x, cost, kind = data[f"{name}/x"], data[f"{name}/cost"], data[f"{name}/kind"]
    assert len(x) >= 1000
    assert {str(k) for k in kind} == {"random", "infeasible", "bounds", "outside", "good"}
    # Every kind is there in numbers, with the penalty and without.
    assert min(int(np.sum(kind == k)) for k in set(kind)) >= 100
    assert np.sum(cost >= PENALTY) >= 200 and np.sum(cost < PENALTY) >= 100
    p = instance(name)
    got = p.evaluate(x)
    rel = np.abs(got - cost) / np.abs(cost)
    assert rel.max() <= 1e-9, (rel.max(), int(np.argmax(rel)), kind[np.argmax(rel)])
    nodes = data[f"{name}/nodes"]
    for k in range(len(nodes)):
        assert np.allclose(p.nodes(x[k]), nodes[k], rtol=1e-15, atol=1e-12)


def test_terms_add_up_to_the_cost_with_the_terrain_term():
    p = instance("sk-01-30")
    data = np.load(FIXTURE)
    for v in data["sk-01-30/x"][::97]:
        t = p.terms(v)
        assert set(t) == {"j1", "j2", "j3", "j4", "j5", "cost"}
        assert t["j5"] in (0.0, PENALTY)
        assert t["cost"] == pytest.approx(5 * t["j1"] + t["j2"] + 10 * t["j3"] + t["j4"] + t["j5"], rel=1e-15)
        assert math.isfinite(t["cost"])


def test_every_shipped_instance_loads_with_the_papers_layout():
    maps = sorted(SUITE.glob("sk-*.toml"))
    assert len(maps) >= 8
    x = np.load(FIXTURE)["sk-01-15/x"][:50]
    for path in maps:
        p = quadplan.benchmark("shehadeh-kudela", instance=str(path))
        assert p.dim == 30
        # The map file and the embedded copy are the same instance.
        assert np.array_equal(p.evaluate(x), instance(path.stem).evaluate(x))
        text = path.read_text()
        threats = text.count("[[cylinders]]")
        assert threats == (15 if path.stem.endswith("-15") else 30), path
        b = p.bounds
        assert b[1].tolist() == [-math.pi / 4, math.pi / 4]


def test_bad_use_is_refused_by_field():
    with pytest.raises(quadplan.InvalidInput, match="instance"):
        quadplan.benchmark("shehadeh-kudela")
    with pytest.raises(quadplan.InvalidInput, match="instance"):
        quadplan.benchmark("spso", instance=str(SUITE / "sk-01-15.toml"))
    with pytest.raises(quadplan.InvalidInput, match="instance"):
        quadplan.benchmark("shehadeh-kudela", instance=str(ROOT / "maps" / "map1.toml"))
    with pytest.raises(quadplan.InvalidInput, match="name"):
        quadplan.benchmark("cec2017")
    with pytest.raises(quadplan.InvalidInput, match="no shipped instance 5 with 30"):
        quadplan.benchmark("shehadeh-kudela", instance=5, cylinders=30)
    with pytest.raises(quadplan.InvalidInput, match="cylinders"):
        quadplan.benchmark("shehadeh-kudela", instance=1)
    with pytest.raises(quadplan.InvalidInput, match="cylinders"):
        quadplan.benchmark("spso", cylinders=15)
    with pytest.raises(quadplan.InvalidInput, match="instance"):
        quadplan.benchmark("spso", instance=1)
    with pytest.raises(quadplan.InvalidInput, match="not a bool"):
        quadplan.benchmark("shehadeh-kudela", instance=True, cylinders=15)
    text = (SUITE / "sk-01-15.toml").read_text().replace("penalty = 10000.0", "penalty = -1.0")
    bad = ROOT / "target" / "sk-bad-penalty.toml"
    bad.parent.mkdir(exist_ok=True)
    bad.write_text(text.replace('geotiff = "terrain/', f'geotiff = "{SUITE}/terrain/'))
    with pytest.raises(quadplan.InvalidInput, match="benchmark.penalty"):
        quadplan.benchmark("shehadeh-kudela", instance=str(bad))
