"""Plan and fly a mission: ``plan`` and ``fly`` (and ``replay``), with
results as numpy arrays (``Plan``, ``Flight``); ``robust`` is in
``_robust``.

Units are SI and in the names (``_m``, ``_s``, ``_j``, ``_kg``); the world
frame is Z up. The calls run with the GIL released and stop on Ctrl-C.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _quadplan
from ._errors import integer, invalid
from ._quadplan import Map

if TYPE_CHECKING:
    import pandas

FloatArray = NDArray[np.float64]

#: A map: a ``Map``, the number of one of the paper's maps (1-3), or a map file's path.
MapLike = Union[Map, int, str, "os.PathLike[str]"]


def as_map(map: MapLike) -> Map:
    """A ``Map`` from a ``Map``, a built-in map number or a file path."""
    if isinstance(map, Map):
        return map
    if isinstance(map, bool):
        raise invalid("map", "need a Map, a built-in map number (1-3) or a path")
    if isinstance(map, int):
        return Map.builtin(map)
    if isinstance(map, (str, os.PathLike)):
        return Map.load(map)
    raise invalid("map", f"need a Map, a built-in map number (1-3) or a path, got {type(map).__name__}")


def _pandas() -> Any:
    try:
        import pandas
    except ImportError:
        raise ImportError("to_pandas() needs pandas: pip install 'quadplan[pandas]'") from None
    return pandas


@dataclass(frozen=True)
class Plan:
    """A planned mission: the best of one optimiser run, checked exactly.

    ``waypoints`` (9, 3) are the mission's nine waypoints (rows 0, 4, 8: the
    map's start, hold and release), ``x`` (18,) the decision vector,
    ``reference`` (k, 3) the dense curve that is flown. ``length_m`` is the
    reference's length, ``cost`` the objective J, ``min_clearance_m`` its
    exact clearance with the UAV radius (inf without obstacles).
    ``convergence`` (nit + 1,) is the best J after each iteration, reached
    after ``convergence_evaluations`` evaluations.
    """

    map: str
    algorithm: str
    seed: int
    agents: int
    iterations: int
    evaluations: int
    waypoints: FloatArray
    reference: FloatArray
    x: FloatArray
    length_m: float
    energy_j: float
    violation: float
    cost: float
    min_clearance_m: float
    min_altitude_m: float
    collision_free: bool
    convergence: FloatArray
    convergence_evaluations: NDArray[np.int64]
    population: FloatArray
    population_fun: FloatArray
    best_known_m: float | None
    uav_radius_m: float
    margin_m: float
    wall_ms: float

    @property
    def gap_to_best_known_pct(self) -> float | None:
        """How much longer than the map's best-known path (%), if it has one."""
        if self.best_known_m is None:
            return None
        return (self.length_m / self.best_known_m - 1.0) * 100.0


def plan(
    map: MapLike,
    algorithm: str = "cma-es",
    seed: int = 1,
    agents: int = 30,
    iterations: int = 500,
    margin_m: float = 0.2,
    payload_kg: float | None = None,
    vehicle: str | os.PathLike[str] | None = None,
    x0: ArrayLike | None = None,
    parallel: bool = False,
    **options: Any,
) -> Plan:
    """Plans the mission on ``map`` with one optimiser, as ``quadplan plan``
    does: the same seed gives the same waypoints, bit for bit.

    ``algorithm``: ``cma-es`` (recommended) or the paper's ``pso``, ``gwo``,
    ``hho``, ``hho-gwo``; the budget is ``agents * (iterations + 1)``
    evaluations. ``margin_m`` is the clearance demanded beyond the UAV radius
    (m); ``payload_kg`` the payload after the hold point (None: 1 kg, the
    airframe's); ``vehicle`` a vehicle file. ``x0`` (k, 18) warm-starts the
    population. ``parallel`` scores each population on all cores (the
    result is the same; one plan per thread scales better). ``options`` are
    the algorithm's own, as for ``minimize``.
    """
    m = as_map(map)
    seed, agents, iterations = (integer(n, v) for n, v in (("seed", seed), ("agents", agents), ("iterations", iterations)))
    d = _quadplan.plan(
        m, algorithm, seed, agents, iterations, margin_m, payload_kg,
        None if vehicle is None else os.fspath(vehicle), x0, parallel, **options,
    )
    return Plan(
        map=d["map"],
        algorithm=d["algorithm"],
        seed=d["seed"],
        agents=d["agents"],
        iterations=d["iteration"],
        evaluations=d["evaluations"],
        waypoints=d["waypoints"],
        reference=d["reference"],
        x=d["x"],
        length_m=d["length_m"],
        energy_j=d["energy_j"],
        violation=d["violation"],
        cost=d["cost"],
        min_clearance_m=d["min_clearance_m"],
        min_altitude_m=d["min_altitude_m"],
        collision_free=d["collision_free"],
        convergence=d["history"],
        convergence_evaluations=d["history_nfev"],
        population=d["population"],
        population_fun=d["population_fun"],
        best_known_m=d["best_known_m"],
        uav_radius_m=d["uav_radius_m"],
        margin_m=d["margin_m"],
        wall_ms=d["wall_ms"],
    )


def _waypoints(map: Map, plan_or_waypoints: Plan | ArrayLike | None) -> Any:
    if isinstance(plan_or_waypoints, Plan):
        return plan_or_waypoints.waypoints
    if plan_or_waypoints is None:
        paper = map.paper.get("hho-gwo")
        if paper is None:
            raise invalid("waypoints", "none given and the map has no paper waypoints to fly")
        return paper["waypoints_m"]
    return plan_or_waypoints


#: The names of the telemetry arrays, with their shapes for N rows (100 Hz).
TELEMETRY = {
    "t_s": "(N,)",
    "position_m": "(N, 3)",
    "reference_m": "(N, 3)",
    "velocity_m_s": "(N, 3)",
    "quat_xyzw": "(N, 4)",
    "motor_rad_s": "(N, 4)",
    "mass_kg": "(N,)",
    "energy_j": "(N,)",
}


@dataclass(frozen=True)
class Flight:
    """A simulated mission flight: every figure of ``quadplan fly`` and the
    telemetry at 100 Hz.

    ``telemetry`` holds float64 arrays (see ``TELEMETRY``): ``t_s``,
    ``position_m`` and ``reference_m`` (world frame, m), ``velocity_m_s``,
    ``quat_xyzw`` (world-from-body attitude, scalar last as in scipy and
    RotorPy), ``motor_rad_s``, ``mass_kg`` and the cumulative ``energy_j``.
    ``min_clearance_m`` is inf on a map without obstacles;
    ``closest_shape`` names the static shape the flight came closest to
    (``"cylinder 0"``, ``"box 1"``, ``"obstacle 2"``, ``"no-fly 0"``, or
    ``"terrain"`` by ``terrain_clearance_m``) on a map with cylinders,
    boxes, no-fly zones or a terrain, and is None on a map of spheres above
    a flat ground; ``shape_clearances`` then maps each shape's name to its
    clearance (m, UAV radius off), else is None. ``terrain_clearance_m``
    is, on a map with a terrain, the lowest height above it less the UAV
    radius away from the touch-downs (where the reference is at least
    0.5 m above the ground), else None; ``diverged`` is
    None or a dict ``{"t_s", "cause"}``; ``hold_time_s`` and
    ``release_time_s`` are NaN when the event did not happen. ``replan``
    is None for a map without moving obstacles flown without replanning,
    else the ``replan`` object of ``quadplan fly --json``: ``enabled``,
    ``config``, ``events`` (every replan: ``t_s``, ``trigger``,
    ``evaluations``, ``wall_ms``, ``join_t_s``, ``join_m``, ``late``,
    ``outcome``, ...), ``adopted``, ``late``, ``stops``, ``max_join_jump``,
    ``moving_clearance_m``, ``static_clearance_m``, ``completed``,
    ``stopped_by`` (``"timeout"`` or ``"replan_limit"`` when the flight's
    bound cut it short, else None) and ``moves`` (a replayed live flight's
    obstacles moved while flying).
    """

    total_path_m: float
    mean_error_m: float
    rmse_m: float
    max_error_m: float
    mission_time_s: float
    energy_j: float
    energy_efficiency_pct: float
    saturated_steps: int
    min_clearance_m: float
    closest_shape: str | None
    shape_clearances: dict[str, float] | None
    terrain_clearance_m: float | None
    min_altitude_m: float
    collided: bool
    collision_cause: str | None
    diverged: dict[str, Any] | None
    hold_time_s: float
    release_time_s: float
    wind_mean_m_s: float
    wind_max_m_s: float
    telemetry: dict[str, FloatArray] = field(repr=False)
    waypoints: FloatArray = field(repr=False)
    wind: dict[str, Any] = field(repr=False)
    wind_seed: int = 1
    noise_seed: int = 1
    payload_kg: float = 1.0
    uav_radius_m: float = 0.0
    replan: dict[str, Any] | None = field(default=None, repr=False)

    @property
    def tracking_error_m(self) -> FloatArray:
        """Distance from the reference at each telemetry row (m)."""
        t = self.telemetry
        return np.linalg.norm(t["position_m"] - t["reference_m"], axis=1)

    def to_pandas(self) -> pandas.DataFrame:
        """The telemetry as a DataFrame, one row per sample: ``t_s``, ``x_m``,
        ``y_m``, ``z_m``, ``ref_x_m`` .., ``vx_m_s`` .., ``qx`` .. ``qw``,
        ``motor1_rad_s`` .. ``motor4_rad_s``, ``mass_kg``, ``energy_j``,
        ``error_m`` (needs pandas)."""
        pd = _pandas()
        t = self.telemetry
        cols: dict[str, Any] = {"t_s": t["t_s"]}
        for i, a in enumerate("xyz"):
            cols[f"{a}_m"] = t["position_m"][:, i]
        for i, a in enumerate("xyz"):
            cols[f"ref_{a}_m"] = t["reference_m"][:, i]
        for i, a in enumerate("xyz"):
            cols[f"v{a}_m_s"] = t["velocity_m_s"][:, i]
        for i, a in enumerate("xyzw"):
            cols[f"q{a}"] = t["quat_xyzw"][:, i]
        for i in range(4):
            cols[f"motor{i + 1}_rad_s"] = t["motor_rad_s"][:, i]
        cols["mass_kg"] = t["mass_kg"]
        cols["energy_j"] = t["energy_j"]
        cols["error_m"] = self.tracking_error_m
        return pd.DataFrame(cols)


def fly(
    map: MapLike,
    plan_or_waypoints: Plan | ArrayLike | None = None,
    payload_kg: float = 1.0,
    wind: str | os.PathLike[str] | dict[str, Any] | None = None,
    wind_seed: int = 1,
    noise_seed: int = 1,
    noise: bool = True,
    vehicle: str | os.PathLike[str] | None = None,
    replan: bool | dict[str, Any] | None = None,
) -> Flight:
    """Flies the mission through a plan's (or nine given (9, 3)) waypoints,
    as ``quadplan fly`` does, with the same figures for the same arguments.

    Without waypoints, the paper's hybrid waypoints stored in the map are
    flown. ``payload_kg`` is picked up at the hold point and released at
    the end. ``wind``: None for the map's own wind (calm without one), a
    preset (``calm``, ``light``, ``moderate``, ``severe``), a wind file's
    path, or a dict of its fields (``steady_m_s``, ``turbulence``,
    ``gusts``). ``wind_seed`` seeds the turbulence, ``noise_seed`` the sensor
    noise (``noise=False`` turns it off). ``vehicle`` is a vehicle file
    (checked in closed loop once).

    ``replan=True`` replans while flying around the map's moving obstacles,
    as ``quadplan fly --replan``; a dict sets the replanner's fields over
    the defaults (``sensing_range_m`` 8, ``budget`` 1500, ``latency_s``
    0.05, ``period_s``, ...; a bad or unknown one raises ``InvalidInput``).
    Without it, a map with moving obstacles is flown blind and measured
    against them, as ``quadplan fly`` does.
    """
    m = as_map(map)
    wps = _waypoints(m, plan_or_waypoints)
    wind_seed, noise_seed = integer("wind_seed", wind_seed), integer("noise_seed", noise_seed)
    path = None if vehicle is None else os.fspath(vehicle)
    settings: dict[str, Any] | None = None
    if isinstance(replan, dict):
        settings = dict(replan)
    elif replan is True:
        settings = {}
    elif replan is not None and replan is not False:
        raise TypeError(f"replan must be True, False, None or a dict of replanner settings, got {type(replan).__name__} {replan!r}")
    if settings is None and not m.moving_obstacles:
        d = _quadplan.fly(m, wps, payload_kg, wind, wind_seed, noise_seed, noise, path)
    else:
        d = _quadplan.fly_replan(m, wps, settings, payload_kg, wind, wind_seed, noise_seed, noise, path)
    return _flight(d)


def replay(path: str | os.PathLike[str]) -> Flight:
    """Replays a live flight saved from the app (**Save live flight**: its
    map, airframe, settings, plan and the obstacles dragged while it flew),
    as ``quadplan fly --replan --scenario FILE`` does: the same flight to
    the bit. ``Flight.replan["moves"]`` lists the drags.
    """
    return _flight(_quadplan.replay(os.fspath(path)))


def _flight(d: dict[str, Any]) -> Flight:
    """The ``Flight`` of the native module's dict."""
    return Flight(
        **d["figures"],
        telemetry=d["telemetry"],
        waypoints=d["waypoints"],
        wind=d["wind"],
        wind_seed=d["wind_seed"],
        noise_seed=d["noise_seed"],
        payload_kg=d["payload_kg"],
        uav_radius_m=d["uav_radius_m"],
        replan=d.get("replan"),
    )


def generate_maps(seed: int = 1, count: int = 10, obstacles: int = 8, difficulty: str = "medium") -> list[Map]:
    """Seeded benchmark maps whose mission points are feasible by
    construction, each with its measured difficulty and best path found:
    map ``i`` of the series is the file ``quadplan maps generate --seed SEED
    --count COUNT --obstacles OBSTACLES --difficulty DIFFICULTY`` writes as
    ``DIFFICULTY-{i+1:02}.toml``. ``difficulty`` is ``easy``, ``medium`` or
    ``hard``. Runs in parallel with the GIL released; Ctrl-C stops it.
    """
    return _quadplan.generate_maps(
        integer("seed", seed), integer("count", count), integer("obstacles", obstacles), difficulty
    )
