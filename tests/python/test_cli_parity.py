"""The package and the command line give the same plans, flights and
studies, to the bit, for the same arguments."""

from __future__ import annotations

import json

import numpy as np
import pytest

import quadplan

CASES = [
    ("maps/map1.toml", 1, "cma-es", 1, 30, 500),
    ("maps/map2.toml", 2, "hho-gwo", 3, 20, 100),
    ("maps/map3.toml", 3, "pso", 2, 20, 60),
]


@pytest.mark.parametrize("path, number, algo, seed, agents, iters", CASES)
def test_plan_gives_the_waypoints_and_figures_of_the_cli(run_cli, path, number, algo, seed, agents, iters):
    cli = run_cli("plan", "--map", path, "--algo", algo, "--seed", str(seed), "--agents", str(agents),
                  "--iters", str(iters))
    p = quadplan.plan(number, algorithm=algo, seed=seed, agents=agents, iterations=iters)
    assert np.array_equal(p.waypoints, np.array(cli["waypoints"]))
    assert np.array_equal(p.reference, np.array(cli["reference"]))
    assert np.array_equal(p.convergence, np.array(cli["convergence"]))
    assert np.array_equal(p.convergence_evaluations, np.array(cli["convergence_evaluations"]))
    for ours, theirs in [("length_m", "path_length_m"), ("energy_j", "energy_j"), ("violation", "violation"),
                         ("cost", "cost"), ("min_clearance_m", "min_clearance_m"),
                         ("min_altitude_m", "min_altitude_m"), ("collision_free", "collision_free"),
                         ("evaluations", "evaluations"), ("iterations", "iterations"),
                         ("best_known_m", "best_known_m"), ("uav_radius_m", "uav_radius_m"),
                         ("margin_m", "safety_margin_m")]:
        assert getattr(p, ours) == cli[theirs], ours


def test_the_objective_at_a_plan_equals_its_reported_cost(run_cli):
    p = quadplan.plan(1, seed=4)
    problem = quadplan.PlanningProblem(quadplan.Map.builtin(1))
    assert problem.evaluate(p.x) == p.cost
    assert problem.evaluate(np.vstack([p.x, p.x]))[1] == p.cost
    assert np.array_equal(problem.decision_vector(p.waypoints), p.x)
    assert np.array_equal(problem.waypoints(p.x), p.waypoints)
    cli = run_cli("plan", "--map", "maps/map1.toml", "--seed", "4")
    assert cli["cost"] == p.cost


FLIGHT_FIGURES = ["total_path_m", "mean_error_m", "rmse_m", "max_error_m", "mission_time_s", "energy_j",
                  "energy_efficiency_pct", "saturated_steps", "min_clearance_m", "min_altitude_m", "collided",
                  "collision_cause", "diverged", "hold_time_s", "release_time_s", "wind_mean_m_s", "wind_max_m_s"]


@pytest.mark.parametrize("wind, payload, noise_seed", [(None, 1.0, 1), ("light", 0.5, 7)])
def test_fly_gives_the_figures_of_the_cli(run_cli, tmp_path, wind, payload, noise_seed):
    p = quadplan.plan(1, seed=2)
    wps = tmp_path / "wps.json"
    wps.write_text(json.dumps(p.waypoints.tolist()))
    args = ["fly", "--map", "maps/map1.toml", "--waypoints", str(wps), "--payload-kg", str(payload),
            "--noise-seed", str(noise_seed), "--wind-seed", "3"]
    if wind:
        args += ["--wind", wind]
    cli = run_cli(*args)
    f = quadplan.fly(1, p, payload_kg=payload, wind=wind, wind_seed=3, noise_seed=noise_seed)
    for name in FLIGHT_FIGURES:
        assert getattr(f, name) == cli["flight"][name], name
    assert f.payload_kg == cli["payload_kg"]
    assert f.wind == cli["wind"]["config"]
    # The CLI's trajectory is the telemetry downsampled (stride 4 for this flight).
    traj = np.array(cli["flight"]["trajectory"])
    stride = -(-len(f.telemetry["t_s"]) // 2000)
    assert np.array_equal(traj[:, 0], f.telemetry["t_s"][::stride])
    assert np.array_equal(traj[:, 1:4], f.telemetry["position_m"][::stride])


def test_fly_without_waypoints_flies_the_papers_hybrid_like_the_cli(run_cli):
    cli = run_cli("fly", "--map", "maps/map3.toml")
    f = quadplan.fly(3)
    assert f.energy_j == cli["flight"]["energy_j"]
    assert np.array_equal(f.waypoints, np.array(cli["waypoints"]))


def test_robust_gives_the_figures_of_the_cli(run_cli, tmp_path):
    p = quadplan.plan(2, seed=1, agents=20, iterations=100)
    wps = tmp_path / "wps.json"
    wps.write_text(json.dumps(p.waypoints.tolist()))
    cli = run_cli("robust", "--map", "maps/map2.toml", "--waypoints", str(wps), "--wind", "moderate",
                  "--flights", "12", "--first-seed", "5")
    r = quadplan.robust(2, p, wind="moderate", flights=12, first_seed=5)
    expected = cli["robustness"]
    assert r.summary == quadplan._robust._none_as_nan(expected)
    assert r.planned_clearance_m == expected["planned_clearance_m"]
    assert len(r.flights["min_clearance_m"]) == 12
    assert r.flights["noise_seed"].tolist() == list(range(5, 17))
    assert r.collision_probability == expected["collision"]["estimate"]
