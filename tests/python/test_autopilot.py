"""Exported missions and flight logs read by the drone community's own
tools: pymavlink's mission loader and PX4's pyulog."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ORIGIN = "--origin=-35.363262,149.165237,584"


def export(cli, tmp_path, n, fmt, ext):
    out = tmp_path / f"map{n}.{ext}"
    subprocess.run([str(cli), "export", "--map", f"maps/map{n}.toml", "--format", fmt, ORIGIN, "--out", str(out)],
                   check=True, capture_output=True, cwd=cli.parents[2])
    return out


@pytest.mark.parametrize("n", [1, 2, 3])
def test_pymavlink_loads_the_waypoint_file_as_the_plan_holds_it(cli, tmp_path, n):
    from pymavlink import mavwp

    wpl = export(cli, tmp_path, n, "wpl", "waypoints")
    plan = json.loads(export(cli, tmp_path, n, "qgc-plan", "plan").read_text())
    loader = mavwp.MAVWPLoader()
    count = loader.load(str(wpl))
    items = plan["mission"]["items"]
    assert count == len(items) + 1, "the home line, then every item"
    home = loader.wp(0)
    assert home.x == pytest.approx(plan["mission"]["plannedHomePosition"][0], abs=1e-7)
    assert home.y == pytest.approx(plan["mission"]["plannedHomePosition"][1], abs=1e-7)
    assert home.z == pytest.approx(plan["mission"]["plannedHomePosition"][2], abs=0.01)
    for k, it in enumerate(items, start=1):
        w = loader.wp(k)
        assert w.seq == k and w.command == it["command"] and w.frame == it["frame"]
        p = [np.nan if v is None else v for v in it["params"]]
        assert abs(w.x - p[4]) <= 1e-7 and abs(w.y - p[5]) <= 1e-7, (k, w.x, w.y, p)
        assert abs(w.z - p[6]) <= 0.01, (k, w.z, p[6])
        for got, want in zip([w.param1, w.param2, w.param3, w.param4], p[:4]):
            assert (np.isnan(got) and np.isnan(want)) or got == pytest.approx(want, abs=1e-9)
    commands = [it["command"] for it in items]
    assert commands[0] == 22 and 178 in commands and commands.count(211) == 2, commands
    assert 16 in commands and 21 in commands, "waypoints and the landing at the hold point"


@pytest.mark.parametrize("n", [1, 3])
def test_pyulog_reads_the_flight_log_and_its_positions(cli, tmp_path, n):
    from pyulog import ULog

    ulg, csv = tmp_path / "f.ulg", tmp_path / "f.csv"
    subprocess.run([str(cli), "fly", "--map", f"maps/map{n}.toml", "--algo", "--ulog", str(ulg), "--csv", str(csv)],
                   check=True, capture_output=True, cwd=cli.parents[2])
    log = ULog(str(ulg))
    names = {d.name for d in log.data_list}
    assert names == {"vehicle_local_position", "vehicle_attitude", "trajectory_setpoint", "actuator_motors",
                     "battery_status"}
    assert log.msg_info_dict["sys_name"] == "quadplan"
    lp = log.get_dataset("vehicle_local_position").data
    table = np.genfromtxt(csv, delimiter=",", names=True)
    assert len(lp["x"]) == len(table)
    # PX4's frame: north-east-down from the map's east-north-up.
    assert np.max(np.abs(lp["x"] - table["y_m"])) <= 1e-6
    assert np.max(np.abs(lp["y"] - table["x_m"])) <= 1e-6
    assert np.max(np.abs(lp["z"] + table["z_m"])) <= 1e-6
    assert np.array_equal(lp["timestamp"], np.round(table["t_s"] * 1e6).astype(np.uint64))
    q = log.get_dataset("vehicle_attitude").data
    norm = np.sqrt(sum(q[f"q[{i}]"] ** 2 for i in range(4)))
    assert np.allclose(norm, 1.0, atol=1e-6)
    battery = log.get_dataset("battery_status").data["remaining"]
    assert np.all(np.diff(battery) <= 0) and 0.5 < battery[-1] < 1.0
    texts = [m.message for m in log.logged_messages]
    assert texts == ["payload picked up (1.000 kg)", "payload released"]


def test_pyulog_reads_the_hover_thrust_estimate(cli, tmp_path):
    from pyulog import ULog

    ulg, csv = tmp_path / "f.ulg", tmp_path / "f.csv"
    subprocess.run([str(cli), "fly", "--map", "maps/map1.toml", "--hover-thrust-estimator", "--ulog", str(ulg),
                    "--csv", str(csv)], check=True, capture_output=True, cwd=cli.parents[2])
    est = ULog(str(ulg)).get_dataset("hover_thrust_estimate").data
    table = np.genfromtxt(csv, delimiter=",", names=True, dtype=None, encoding="utf-8")
    assert len(est["hover_thrust"]) == len(table)
    assert np.max(np.abs(est["hover_thrust"] - table["hover_thrust"])) <= 1e-6
    assert np.allclose(est["hover_thrust_var"], table["hover_thrust_std"] ** 2, rtol=1e-5, atol=0)
    # Valid by the end, between the empty vehicle's and the loaded one's hover thrust.
    assert est["valid"][-1] == 1 and 0.3 < est["hover_thrust"][-1] < 0.6


def test_ulog_info_prints_the_log(cli, tmp_path):
    ulg = tmp_path / "f.ulg"
    subprocess.run([str(cli), "fly", "--map", "maps/map2.toml", "--ulog", str(ulg)], check=True, capture_output=True,
                   cwd=cli.parents[2])
    # The `ulog_info` command pyulog installs beside the interpreter.
    ulog_info = Path(sys.executable).parent / "ulog_info"
    out = subprocess.run([str(ulog_info), str(ulg)], check=True, capture_output=True, text=True)
    assert "vehicle_local_position" in out.stdout and "battery_status" in out.stdout
    assert "sys_name: quadplan" in out.stdout
