"""Ctrl-C stops every long native call within a second: the call raises
KeyboardInterrupt, and the process then exits at once (no thread left
running). Each call runs in a child process that installs Python's own
SIGINT handler (a process started in the background inherits an ignored
SIGINT), and the parent sends SIGINT once the call is under way."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

CROWD = Path(__file__).resolve().parents[2] / "maps" / "moving" / "crowd.toml"

# (setup, the long call): each runs for well over the second before SIGINT.
CALLS = {
    "robust": ("", "quadplan.robust(1, flights=1_000_000)"),
    "plan": ("", "quadplan.plan(1, agents=1000, iterations=100_000)"),
    "generate_maps": ("", "quadplan.generate_maps(count=1000, difficulty='hard')"),
    "replanning fly": (
        f"m = quadplan.Map.load({str(CROWD)!r})\nw = quadplan.plan(m, agents=20, iterations=50)",
        "quadplan.fly(m, w, replan={'budget': 1_000_000, 'period_s': 0.05})",
    ),
    "evaluate": (
        "P = quadplan.PlanningProblem(quadplan.Map.builtin(1))\n"
        "X = np.random.default_rng(1).uniform(0.0, 14.0, (3_000_000, 18))",
        "P.evaluate(X)",
    ),
    "minimize 10^4 dimensions": ("", "quadplan.minimize(lambda x: float(x @ x), [(-1.0, 1.0)] * 10_000, iterations=50)"),
    # An hour-long mission across a 1 km box: about a second of work, so SIGINT comes early.
    "plain fly": (
        "m = quadplan.Map.builtin(1).with_bounds([-2, -2, 0], [998, 998, 20]).with_mission("
        "start=[0, 0, 15], hold=[900, 0, 0], release=[900, 900, 15])\n"
        "w = np.array([[0, 0, 15], [0, 600, 10], [600, 600, 10], [900, 300, 5], [900, 0, 0], [600, 300, 5],"
        " [500, 700, 10], [600, 900, 10], [900, 900, 15]], float)",
        "quadplan.fly(m, w)",
    ),
}
# How long each call runs before SIGINT (s).
DELAY_S = {"plain fly": 0.3}

CHILD = """
import signal, sys, time
import numpy as np
import quadplan
signal.signal(signal.SIGINT, signal.default_int_handler)
{setup}
print('ready', flush=True)
try:
    {call}
    print('finished', flush=True)
except KeyboardInterrupt:
    print('interrupted', time.time(), flush=True)
"""


@pytest.mark.parametrize("name", list(CALLS))
def test_ctrl_c_stops_the_call_within_a_second(name):
    setup, call = CALLS[name]
    code = CHILD.format(setup=setup, call=call)
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "ready", p.stderr.read()
        time.sleep(DELAY_S.get(name, 1.5))
        sent = time.time()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=20)
    finally:
        p.kill()
    exited_s = time.time() - sent
    assert p.returncode == 0, err
    words = out.split()
    assert words[:1] == ["interrupted"], f"the call was not interrupted: {out!r} {err}"
    raised_s = float(words[1]) - sent
    assert raised_s < 1.0, f"KeyboardInterrupt came {raised_s:.2f} s after SIGINT"
    assert exited_s < 3.0, f"the process took {exited_s:.2f} s to exit after the interrupt"
