"""Long calls release the GIL: two threads planning at once take less than
twice one plan's time (on a machine with at least two cores)."""

from __future__ import annotations

import os
import threading
import time

import pytest

import quadplan


def timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="needs two cores to run two plans at once")
def test_two_threads_plan_at_once():
    m = quadplan.Map.builtin(1)

    def work():
        for seed in (1, 2, 3):
            quadplan.plan(m, seed=seed)

    def both():
        threads = [threading.Thread(target=work) for _ in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()

    work()  # warm up
    one = min(timed(work) for _ in range(3))
    two = min(timed(both) for _ in range(3))
    assert two < 1.6 * one, f"one thread {one:.3f} s, two at once {two:.3f} s"


def test_a_python_callback_objective_from_two_threads_gives_the_same_runs():
    results = {}

    def work(name):
        results[name] = quadplan.minimize(lambda x: float((x * x).sum()), [(-1, 1)] * 5, algorithm="gwo",
                                          iterations=100, seed=4)

    threads = [threading.Thread(target=work, args=(k,)) for k in ("a", "b")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results["a"].fun == results["b"].fun
    assert (results["a"].x == results["b"].x).all()
