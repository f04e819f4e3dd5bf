"""Study a plan: ``robust``, a Monte-Carlo study as ``quadplan robust``
runs it, with its figures as numpy arrays (``Robustness``).

Units are SI and in the names; it runs with the GIL released and stops on
Ctrl-C.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from numpy.typing import ArrayLike, NDArray

from . import _quadplan
from ._errors import integer
from ._mission import FloatArray, MapLike, Plan, _pandas, _waypoints, as_map

if TYPE_CHECKING:
    import pandas


def _none_as_nan(value: Any) -> Any:
    """JSON's null for a float (a spread of no finite values) as NaN."""
    if isinstance(value, dict):
        return {k: _none_as_nan(v) for k, v in value.items()}
    return math.nan if value is None else value


@dataclass(frozen=True)
class Robustness:
    """A Monte-Carlo study of one plan, as ``quadplan robust``: ``summary``
    is its ``robustness`` object (``min_clearance_m``, ``mean_error_m``,
    ``max_error_m``, ``energy_j``, ``wind_mean_m_s`` as spreads with
    ``min``, ``p1``, ``p5``, ``median``, ``p95``, ``max``, ``mean``,
    ``std``; ``collision`` with its 95 % Wilson interval; ``margin_needed_m``
    and ``suggested_safety_margin_m``; NaN where no value is finite; on a
    map with terrain also ``min_above_terrain_m`` and ``terrain_clearance_m``), and ``flights`` one
    float64 or int array per figure, one entry per flight (on a map with
    terrain also ``min_above_terrain_m`` and ``terrain_clearance_m``).
    """

    summary: dict[str, Any]
    flights: dict[str, NDArray[Any]] = field(repr=False)
    planned_clearance_m: float
    waypoints: FloatArray = field(repr=False)
    wind: dict[str, Any] = field(repr=False)
    first_seed: int
    payload_kg: float

    @property
    def collision_probability(self) -> float:
        """Share of flights that collided or diverged."""
        return float(self.summary["collision"]["estimate"])

    @property
    def collision_ci95(self) -> tuple[float, float]:
        """95 % Wilson interval of the collision probability."""
        c = self.summary["collision"]
        return float(c["ci95_lo"]), float(c["ci95_hi"])

    @property
    def margin_needed_m(self) -> float:
        """The clearance lost at the 99th percentile (m)."""
        return float(self.summary["margin_needed_m"])

    def to_pandas(self) -> pandas.DataFrame:
        """One row per flight: its seeds and figures (needs pandas)."""
        return _pandas().DataFrame(self.flights)


def robust(
    map: MapLike,
    plan_or_waypoints: Plan | ArrayLike | None = None,
    payload_kg: float = 1.0,
    wind: str | os.PathLike[str] | dict[str, Any] | None = None,
    flights: int = 500,
    first_seed: int = 1,
    vehicle: str | os.PathLike[str] | None = None,
) -> Robustness:
    """Flies one plan ``flights`` times, flight i with sensor-noise and
    turbulence seeds ``first_seed + i``, in parallel, as ``quadplan robust``
    does: the clearance spread, P(collision) with its 95 % interval, and the
    safety margin that would keep it at 1 %. ``wind`` as for ``fly`` (None:
    the map's, else calm; ``"moderate"`` is a usual choice for a study).
    """
    m = as_map(map)
    flights, first_seed = integer("flights", flights), integer("first_seed", first_seed)
    d = _quadplan.robust(
        m, _waypoints(m, plan_or_waypoints), payload_kg, wind, flights, first_seed,
        None if vehicle is None else os.fspath(vehicle),
    )
    return Robustness(
        summary=_none_as_nan(d["summary"]),
        flights=d["flights"],
        planned_clearance_m=d["planned_clearance_m"],
        waypoints=d["waypoints"],
        wind=d["wind"],
        first_seed=d["first_seed"],
        payload_kg=d["payload_kg"],
    )
