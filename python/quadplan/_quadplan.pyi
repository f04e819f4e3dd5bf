"""Type stubs of quadplan's native module (checked against it by mypy.stubtest)."""

import os
from typing import Any, Callable, final

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "InvalidInput",
    "Map",
    "NativeOptimizer",
    "PlanningProblem",
    "__version__",
    "fly",
    "fly_replan",
    "generate_maps",
    "merge_records",
    "parse_records",
    "plan",
    "replay",
    "robust",
    "run_sweep",
    "spec_check",
    "spec_from_toml",
    "spec_to_toml",
    "write_text",
]

__version__: str

_Path = str | os.PathLike[str]
_F64 = NDArray[np.float64]

class InvalidInput(ValueError):
    """Input quadplan refuses; ``field`` names the offending field."""

    field: str

@final
class Map:
    """A validated planning map (immutable; edits return a new map)."""

    def __eq__(self, value: object, /) -> bool: ...
    @staticmethod
    def builtin(number: int) -> Map: ...
    @staticmethod
    def load(path: _Path) -> Map: ...
    @staticmethod
    def from_toml(text: str) -> Map: ...
    def to_toml(self) -> str: ...
    def save(self, path: _Path) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def obstacles(self) -> _F64: ...
    @property
    def moving_obstacles(self) -> list[dict[str, Any]]: ...
    @property
    def cylinders(self) -> list[dict[str, Any]]: ...
    @property
    def boxes(self) -> list[dict[str, Any]]: ...
    @property
    def start_m(self) -> _F64: ...
    @property
    def hold_m(self) -> _F64: ...
    @property
    def release_m(self) -> _F64: ...
    @property
    def bounds_m(self) -> _F64: ...
    @property
    def best_known(self) -> dict[str, Any] | None: ...
    def best_known_m(self, margin_m: float = 0.2) -> float | None: ...
    @property
    def paper(self) -> dict[str, dict[str, Any]]: ...
    def with_obstacle(self, index: int, center: ArrayLike, radius_m: float) -> Map: ...
    def add_obstacle(self, center: ArrayLike, radius_m: float) -> Map: ...
    def without_obstacle(self, index: int) -> Map: ...
    def with_obstacles(self, obstacles: ArrayLike) -> Map: ...
    def with_mission(
        self, start: ArrayLike | None = None, hold: ArrayLike | None = None, release: ArrayLike | None = None
    ) -> Map: ...
    def with_bounds(self, lower: ArrayLike, upper: ArrayLike) -> Map: ...
    def with_name(self, name: str) -> Map: ...
    @property
    def geo(self) -> tuple[float, float, float] | None: ...
    def with_geo(
        self, lat_deg: float | None = None, lon_deg: float | None = None, alt_m: float | None = None
    ) -> Map: ...
    def translated(self, offset_m: ArrayLike) -> Map: ...

@final
class PlanningProblem:
    """The planning objective J of one map over the 18 free coordinates."""

    def __new__(
        cls, map: Map, margin_m: float = 0.2, payload_kg: float | None = None, vehicle: _Path | None = None
    ) -> PlanningProblem: ...
    @property
    def map(self) -> Map: ...
    @property
    def dim(self) -> int: ...
    @property
    def bounds(self) -> _F64: ...
    @property
    def margin_m(self) -> float: ...
    @property
    def uav_radius_m(self) -> float: ...
    @property
    def best_known_m(self) -> float | None: ...
    @property
    def constants(self) -> dict[str, Any]: ...
    def evaluate(self, x: ArrayLike) -> Any: ...
    def __call__(self, x: ArrayLike) -> Any: ...
    def summary(self, x: ArrayLike) -> dict[str, Any]: ...
    def waypoints(self, x: ArrayLike) -> _F64: ...
    def decision_vector(self, waypoints: ArrayLike) -> _F64: ...

@final
class NativeOptimizer:
    """The native run behind ``quadplan.Optimizer``."""

    def __new__(
        cls,
        fun: Callable[..., Any] | PlanningProblem | None,
        lower: ArrayLike,
        upper: ArrayLike,
        algorithm: str,
        agents: int,
        iterations: int,
        seed: int,
        vectorized: bool,
        initial: ArrayLike | None = None,
        options: dict[str, Any] | None = None,
    ) -> NativeOptimizer: ...
    def step(self) -> bool: ...
    def is_done(self) -> bool: ...
    def ask(self) -> _F64: ...
    def tell(self, x: ArrayLike, values: ArrayLike) -> None: ...
    def state(self) -> dict[str, Any]: ...

def generate_maps(seed: int = 1, count: int = 10, obstacles: int = 8, difficulty: str = "medium") -> list[Map]: ...
def plan(
    map: Map,
    algorithm: str = "cma-es",
    seed: int = 1,
    agents: int = 30,
    iterations: int = 500,
    margin_m: float = 0.2,
    payload_kg: float | None = None,
    vehicle: _Path | None = None,
    x0: ArrayLike | None = None,
    parallel: bool = False,
    **options: Any,
) -> dict[str, Any]: ...
def fly(
    map: Map,
    waypoints: ArrayLike,
    payload_kg: float = 1.0,
    wind: Any = None,
    wind_seed: int = 1,
    noise_seed: int = 1,
    noise: bool = True,
    vehicle: _Path | None = None,
) -> dict[str, Any]: ...
def fly_replan(
    map: Map,
    waypoints: ArrayLike,
    replan: dict[str, Any] | None = None,
    payload_kg: float = 1.0,
    wind: Any = None,
    wind_seed: int = 1,
    noise_seed: int = 1,
    noise: bool = True,
    vehicle: _Path | None = None,
) -> dict[str, Any]: ...
def replay(path: _Path) -> dict[str, Any]: ...
def robust(
    map: Map,
    waypoints: ArrayLike,
    payload_kg: float = 1.0,
    wind: Any = None,
    flights: int = 500,
    first_seed: int = 1,
    vehicle: _Path | None = None,
) -> dict[str, Any]: ...
def spec_check(spec_json: str) -> tuple[dict[str, Any], str, int]: ...
def spec_to_toml(spec_json: str) -> str: ...
def spec_from_toml(text: str) -> dict[str, Any]: ...
def run_sweep(
    spec_json: str,
    path: _Path,
    k: int = 0,
    n: int = 1,
    resume: bool = False,
    progress: Callable[[int, int], Any] | None = None,
) -> int: ...
def parse_records(path: _Path) -> tuple[dict[str, Any], list[dict[str, Any]]]: ...
def merge_records(paths: list[_Path]) -> tuple[dict[str, Any], list[dict[str, Any]]]: ...
def write_text(path: _Path, text: str) -> None: ...
