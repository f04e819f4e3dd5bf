"""Flights with replanning from Python: the same flights, replans and
figures as ``quadplan fly --replan`` and ``fly --replan --scenario``."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

import quadplan

CROSSING = "maps/moving/crossing.toml"
ROOT = Path(__file__).resolve().parents[2]
FIGURES = ["total_path_m", "mean_error_m", "max_error_m", "mission_time_s", "energy_j", "min_clearance_m",
           "collided", "hold_time_s", "release_time_s"]


def without_wall(events):
    return [{k: v for k, v in e.items() if k != "wall_ms"} for e in events]


def test_a_moving_map_is_flown_blind_or_with_replanning_as_the_cli_flies_it(run_cli, tmp_path):
    m = quadplan.Map.load(CROSSING)
    assert len(m.moving_obstacles) == 1 and m.moving_obstacles[0]["radius_m"] > 0
    p = quadplan.plan(m, seed=1)
    wps = tmp_path / "wps.json"
    wps.write_text(json.dumps(p.waypoints.tolist()))
    blind = quadplan.fly(m, p)
    cli_blind = run_cli("fly", "--map", CROSSING, "--waypoints", str(wps))
    assert blind.replan is not None and blind.replan["enabled"] is False
    assert blind.collided and blind.replan["moving_clearance_m"] < 0
    flown = quadplan.fly(m, p, replan=True)
    cli = run_cli("fly", "--map", CROSSING, "--waypoints", str(wps), "--replan")
    for ours, theirs in [(blind, cli_blind), (flown, cli)]:
        for k in FIGURES:
            assert getattr(ours, k) == theirs["flight"][k], k
        assert without_wall(ours.replan["events"]) == without_wall(theirs["replan"]["events"])
        assert ours.replan["moving_clearance_m"] == theirs["replan"]["moving_clearance_m"]
    assert flown.replan["completed"] and not flown.collided
    assert flown.replan["adopted"] >= 1 and flown.replan["max_join_jump"] <= 1e-9


def test_replanner_settings_are_applied_and_bad_ones_named():
    m = quadplan.Map.load(CROSSING)
    p = quadplan.plan(m, seed=1)
    short = quadplan.fly(m, p, replan={"sensing_range_m": 3.0, "budget": 400})
    assert short.replan["config"]["sensing_range_m"] == 3.0 and short.replan["config"]["budget"] == 400
    assert all(e["evaluations"] <= 400 for e in short.replan["events"])
    with pytest.raises(quadplan.InvalidInput) as e:
        quadplan.fly(m, p, replan={"sensing_range_m": -1.0})
    assert e.value.field == "replan.sensing_range_m"
    with pytest.raises(quadplan.InvalidInput) as e:
        quadplan.fly(m, p, replan={"sensing_range": 5.0})
    assert e.value.field == "replan"


def test_replay_of_a_saved_live_flight_is_the_cli_s(run_cli, root):
    path = root / "maps" / "live" / "map1-drag.toml"
    f = quadplan.replay(path)
    cli = run_cli("fly", "--replan", "--scenario", str(path))
    for k in FIGURES:
        assert getattr(f, k) == cli["flight"][k], k
    assert f.replan["moves"] == cli["replan"]["moves"] and len(f.replan["moves"]) == 1
    assert without_wall(f.replan["events"]) == without_wall(cli["replan"]["events"])
    assert f.telemetry["position_m"].shape[1] == 3
    with pytest.raises(OSError):
        quadplan.replay(root / "maps" / "live" / "no-such-file.toml")


def test_a_flight_stopped_by_its_bound_is_named_as_the_cli_names_it(cli, tmp_path):
    # A sphere pops up over map 1's hold point at 5 s and stays: no clear
    # way to the pick-up is ever found, and the flight times out.
    blocked = tmp_path / "blocked-hold.toml"
    blocked.write_text((ROOT / "maps" / "map1.toml").read_text()
                       + "\n[[moving_obstacles]]\ncenter_m = [10.0, 7.0, 0.5]\nradius_m = 1.0\nappear_s = 5.0\n")
    m = quadplan.Map.load(blocked)
    p = quadplan.plan(m, seed=1)
    wps = tmp_path / "wps.json"
    wps.write_text(json.dumps(p.waypoints.tolist()))
    f = quadplan.fly(m, p, replan={"overtime_s": 15.0})
    assert f.replan["stopped_by"] == "timeout" and not f.replan["completed"]
    out = subprocess.run(
        [str(cli), "fly", "--map", str(blocked), "--waypoints", str(wps), "--replan", "--overtime", "15", "--json", "-"],
        cwd=ROOT, capture_output=True, text=True)
    assert out.returncode != 0 and "stopped by its bound (timeout)" in out.stderr
    theirs = json.loads(out.stdout)
    assert theirs["replan"]["stopped_by"] == "timeout"
    assert f.mission_time_s == theirs["flight"]["mission_time_s"]
    # Without the obstacle the same mission completes.
    done = quadplan.fly(1, p, replan=True)
    assert done.replan["completed"] and done.replan["stopped_by"] is None
