"""Hostile input through the Python API: each class the hostile-input
issue found is fixed (the examples below), and hypothesis then looks for
more. The invariant: refused with ``TypeError`` or ``InvalidInput`` naming
the argument or field, or accepted with finite figures; never an
``OverflowError`` from the bindings, never a panic (``RuntimeError``)."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import quadplan
from quadplan import InvalidInput

# QUADPLAN_FUZZ_CASES=2000 for a longer run (CONTRIBUTING.md), as for the Rust fuzz suite.
CASES = int(os.environ.get("QUADPLAN_FUZZ_CASES", "40"))
FAST = settings(max_examples=CASES, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@pytest.fixture(scope="module")
def plan1():
    return quadplan.plan(1)


def test_a_short_replan_period_on_a_static_map_does_not_crash(plan1):
    f = quadplan.fly(1, plan1, replan={"period_s": 0.5})
    assert not f.collided
    assert f.min_altitude_m > -0.4
    assert math.isfinite(f.hold_time_s)


def test_a_finite_row_with_1e308_scores_inf_not_nan():
    p = quadplan.PlanningProblem(quadplan.Map.builtin(1))
    x = np.full((2, p.dim), 5.0)
    x[0, 3] = 1e308
    x[1, :] = -1e308
    assert np.all(p.evaluate(x) == np.inf)


@pytest.mark.parametrize("replan", ["yes", 1, 0.5, [1]])
def test_replan_must_be_a_bool_none_or_a_dict(replan):
    with pytest.raises(TypeError, match="replan"):
        quadplan.fly(1, replan=replan)


@pytest.mark.parametrize(
    ("call", "field"),
    [
        (lambda: quadplan.PlanningProblem(quadplan.Map.builtin(1), margin_m=1e308), "safety_margin_m"),
        (lambda: quadplan.minimize(lambda x: float(x @ x), [(-1, 1)] * 2, seed=-1), "seed"),
        (lambda: quadplan.minimize(lambda x: float(x @ x), [(-1, 1)] * 2, agents=-1), "agents"),
        (lambda: quadplan.minimize(lambda x: float(x @ x), [(-1, 1)] * 2, iterations=2**70), "iterations"),
        (lambda: quadplan.plan(1, seed=2**64), "seed"),
        (lambda: quadplan.fly(1, wind_seed=-1), "wind_seed"),
        (lambda: quadplan.robust(1, flights=-1), "flights"),
        (lambda: quadplan.generate_maps(count=-1), "count"),
        (lambda: quadplan.Map.builtin(-1), "map"),
        (lambda: quadplan.Map.builtin(2**70), "number"),
        (lambda: quadplan.Map.builtin(1).with_obstacle(2**70, [1, 1, 1], 1.0), "index"),
        (lambda: quadplan.Map.builtin(1).with_obstacle(-8, [1, 1, 1], 1.0), "obstacles[-8]"),
    ],
)
def test_out_of_range_arguments_raise_invalid_input_naming_them(call, field):
    with pytest.raises(InvalidInput) as e:
        call()
    assert e.value.field == field, str(e.value)


def test_negative_obstacle_indices_count_from_the_end_as_documented():
    m = quadplan.Map.builtin(1)
    moved = m.with_obstacle(-1, [1.0, 1.0, 12.0], 0.5)
    assert np.array_equal(moved.obstacles[-1], [1.0, 1.0, 12.0, 0.5])


@pytest.mark.parametrize("bad", [1.5, "3", True, None])
def test_a_non_int_seed_is_a_type_error_naming_it(bad):
    with pytest.raises(TypeError, match="seed"):
        quadplan.plan(1, seed=bad)


ints = st.one_of(st.integers(), st.integers(min_value=-(2**70), max_value=2**70), st.booleans(), st.floats())
floats = st.floats(allow_nan=True, allow_infinity=True)


def _refused_or_finite(call):
    try:
        out = call()
    except (TypeError, InvalidInput) as e:
        assert str(e)
        return None
    except OverflowError as e:  # pragma: no cover - the failure this test exists for
        pytest.fail(f"OverflowError from the bindings: {e}")
    return out


@FAST
@given(seed=ints, agents=ints, iterations=ints)
def test_minimize_takes_any_ints_or_names_them(seed, agents, iterations):
    if isinstance(iterations, int) and not isinstance(iterations, bool) and iterations > 20:
        iterations = 20
    if isinstance(agents, int) and not isinstance(agents, bool) and agents > 50:
        agents = 50
    r = _refused_or_finite(
        lambda: quadplan.minimize(lambda x: float(x @ x), [(-1, 1)] * 3, agents=agents, iterations=iterations, seed=seed)
    )
    if r is not None:
        assert math.isfinite(r.fun)


@FAST
@given(rows=st.lists(st.lists(st.floats(allow_nan=False, allow_infinity=False), min_size=18, max_size=18), min_size=1, max_size=4))
def test_evaluate_on_finite_rows_is_never_nan(rows):
    p = quadplan.PlanningProblem(quadplan.Map.builtin(1))
    j = p.evaluate(np.array(rows))
    assert not np.isnan(j).any(), (rows, j)


@settings(max_examples=max(CASES // 2, 1), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    # Mostly values a user would pass, so that many calls are flown, and hostile ones.
    payload=st.one_of(st.floats(0.0, 2.0), floats),
    wind_seed=st.one_of(st.integers(0, 100), ints),
    replan=st.one_of(
        st.none(),
        st.booleans(),
        st.integers(),
        st.text(max_size=3),
        st.dictionaries(
            st.sampled_from(["period_s", "budget", "sensing_range_m", "latency_s", "overtime_s"]),
            st.one_of(st.floats(0.05, 10.0), floats),
            max_size=2,
        ),
    ),
)
def test_fly_is_refused_by_name_or_gives_finite_figures(plan1, payload, wind_seed, replan):
    if isinstance(replan, dict) and "budget" in replan:
        replan["budget"] = replan["budget"] if not math.isfinite(replan["budget"]) else 150
    f = _refused_or_finite(lambda: quadplan.fly(1, plan1, payload_kg=payload, wind_seed=wind_seed, replan=replan))
    if f is not None:
        assert math.isfinite(f.mission_time_s) and math.isfinite(f.energy_j)
        assert not math.isnan(f.min_clearance_m)


@FAST
@given(index=ints, center=st.lists(floats, min_size=3, max_size=3), radius=floats)
def test_with_obstacle_is_refused_by_name_or_gives_a_valid_map(index, center, radius):
    m = _refused_or_finite(lambda: quadplan.Map.builtin(1).with_obstacle(index, center, radius))
    if m is not None:
        assert np.isfinite(m.obstacles).all()
