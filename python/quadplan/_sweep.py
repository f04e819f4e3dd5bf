"""Sweeps: every map x algorithm x seed of a ``Spec``, planned (and flown)
in parallel into a records file, sharded and resumable as on the command
line (``quadplan reproduce --spec FILE --shard K/N --json FILE``), and
records files read back as pandas tables.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Iterator

from . import _quadplan
from ._errors import integer, invalid

if TYPE_CHECKING:
    import pandas


@dataclass
class Spec:
    """What a sweep runs: every map x algorithm x seed ``1..seeds`` at a
    budget of ``agents * (iterations + 1)`` evaluations, and what to do with
    each plan. The fields are those of a spec file (TOML, see the README).

    ``maps`` are map file paths (``maps/map1.toml`` .. ``map3`` fall back to
    the embedded maps); ``fly`` flies each plan once in ``wind`` (a preset;
    None: calm); ``convergence`` keeps each run's best J per iteration;
    ``translations_m`` plans every map again moved by each offset;
    ``robustness``, e.g. ``{"wind": "moderate", "flights": 100}``, flies
    every plan that many times more; ``output`` is what ``quadplan merge``
    writes (``rows`` or ``report``).
    """

    maps: list[str]
    algorithms: list[str] = field(default_factory=lambda: ["cma-es", "pso", "gwo", "hho", "hho-gwo"])
    seeds: int = 10
    agents: int = 30
    iterations: int = 500
    fly: bool = True
    wind: str | None = None
    convergence: bool = False
    translations_m: list[list[float]] = field(default_factory=list)
    output: str = "rows"
    robustness: dict[str, Any] | None = None

    def _json(self) -> str:
        d = asdict(self)
        d["maps"] = [os.fspath(m) for m in d["maps"]]
        if d["wind"] is None:
            del d["wind"]
        if d["robustness"] is None:
            del d["robustness"]
        return json.dumps(d)

    def check(self) -> Spec:
        """Raises ``InvalidInput`` naming the field (``spec.seeds`` ...) unless
        every field is acceptable; returns the spec."""
        _quadplan.spec_check(self._json())
        return self

    @property
    def hash(self) -> str:
        """The spec's hash, shared by all its shards' records files."""
        return _quadplan.spec_check(self._json())[1]

    @property
    def jobs(self) -> int:
        """The number of jobs (runs) the spec expands to."""
        return _quadplan.spec_check(self._json())[2]

    def to_toml(self) -> str:
        """The spec file's text (what ``quadplan reproduce --spec`` reads)."""
        return _quadplan.spec_to_toml(self._json())

    @classmethod
    def from_toml(cls, text: str) -> Spec:
        """A spec from a spec file's text, checked."""
        return cls._from_dict(_quadplan.spec_from_toml(text))

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Spec:
        """Reads a spec file."""
        with open(path, encoding="utf-8") as f:
            return cls.from_toml(f.read())

    def save(self, path: str | os.PathLike[str]) -> None:
        """Writes the spec file, atomically."""
        _quadplan.write_text(os.fspath(path), self.to_toml())

    @classmethod
    def _from_dict(cls, d: dict[str, Any]) -> Spec:
        return cls(**d)


def _shard(shard: str | tuple[int, int] | None) -> tuple[int, int]:
    if shard is None:
        return 0, 1
    if isinstance(shard, str):
        k, sep, n = shard.partition("/")
        if not sep or not k.strip().isdigit() or not n.strip().isdigit():
            raise invalid("shard", f"need 'K/N' (K counted from 0), got {shard!r}")
        return int(k), int(n)
    if isinstance(shard, tuple) and len(shard) == 2:
        return integer("shard[0]", shard[0]), integer("shard[1]", shard[1])
    raise invalid("shard", f"need 'K/N' or (K, N), got {shard!r}")


def run_sweep(
    spec: Spec,
    records: str | os.PathLike[str],
    shard: str | tuple[int, int] | None = None,
    resume: bool = False,
    progress: Callable[[int, int], Any] | None = None,
) -> Records:
    """Runs the spec (or shard ``K/N`` of it: job j runs in shard j mod N)
    into the records file ``records``, the jobs in parallel with the GIL
    released, and returns the records read back.

    Each record is appended as its job completes; Ctrl-C stops between jobs
    and the records written so far stay valid: ``resume=True`` keeps them
    and runs only the rest. ``progress(done, total)`` is called about every
    50 ms. The file is what the command line writes: ``quadplan merge``
    joins the shards of either.
    """
    k, n = _shard(shard)
    _quadplan.run_sweep(spec._json(), os.fspath(records), k, n, resume, progress)
    return read_records(records)


def _pandas() -> Any:
    try:
        import pandas
    except ImportError:
        raise ImportError("records tables need pandas: pip install 'quadplan[pandas]'") from None
    return pandas


class Records:
    """The records of a sweep. Unpacks as ``spec, frame = records``.

    ``frame`` has one row per run: ``job``, ``map``, ``translation_m``
    (None for the map as it is), ``algo``, ``seed``, ``evaluations``,
    ``path_length_m``, ``cost``, ``min_clearance_m`` (+inf on a map without
    obstacles), ``plan_collision_free``, ``waypoints_m`` (a (9, 3) array per
    row), ``plan_ms``, and the flight's figures as ``flight_*`` columns when
    the spec flies. ``convergence`` is a long table (``job``, ``map``,
    ``algo``, ``seed``, ``evaluations``, ``best_cost``) and
    ``robust_flights`` another (``job``, ``map``, ``algo``, ``seed`` and each
    flight's figures).
    """

    def __init__(self, spec: Spec, records: list[dict[str, Any]], spec_hash: str, shard: tuple[int, int]):
        self.spec = spec
        self.spec_hash = spec_hash
        self.shard = shard
        self._records = records
        self._frame: pandas.DataFrame | None = None

    def __iter__(self) -> Iterator[Any]:
        return iter((self.spec, self.frame))

    def __len__(self) -> int:
        return len(self._records)

    @property
    def raw(self) -> list[dict[str, Any]]:
        """The records as dicts, as stored (clearances without obstacles are None)."""
        return self._records

    @property
    def frame(self) -> pandas.DataFrame:
        """One row per run (see the class)."""
        if self._frame is None:
            import numpy as np

            pd = _pandas()
            rows = []
            for r in self._records:
                row = {k: v for k, v in r.items() if k not in ("flight", "convergence", "robust_flights")}
                if row.get("min_clearance_m") is None:
                    row["min_clearance_m"] = math.inf
                row["waypoints_m"] = np.asarray(row["waypoints_m"], dtype=np.float64)
                for k, v in (r.get("flight") or {}).items():
                    row[f"flight_{k}"] = v
                rows.append(row)
            self._frame = pd.DataFrame(rows)
        return self._frame

    @property
    def convergence(self) -> pandas.DataFrame:
        """Best J after each iteration of every run, one row per iteration."""
        pd = _pandas()
        rows = [
            {"job": r["job"], "map": r["map"], "algo": r["algo"], "seed": r["seed"], "evaluations": e, "best_cost": c}
            for r in self._records
            for e, c in r.get("convergence", [])
        ]
        return pd.DataFrame(rows, columns=["job", "map", "algo", "seed", "evaluations", "best_cost"])

    @property
    def robust_flights(self) -> pandas.DataFrame:
        """Every robustness flight of every plan, one row per flight."""
        pd = _pandas()
        rows = []
        for r in self._records:
            for f in r.get("robust_flights", []):
                row = {"job": r["job"], "map": r["map"], "algo": r["algo"], "seed": r["seed"], **f}
                if row.get("min_clearance_m") is None:
                    row["min_clearance_m"] = math.inf
                rows.append(row)
        return pd.DataFrame(rows)

    def __repr__(self) -> str:
        k, n = self.shard
        return f"Records({len(self)} runs, spec {self.spec_hash}, shard {k}/{n})"


def read_records(path: str | os.PathLike[str]) -> Records:
    """Reads a records file (``reproduce --json``, ``run_sweep``): the header
    line with its spec, then one record per line. A line cut short raises
    ``InvalidInput`` naming its number. Unpacks as ``spec, frame``."""
    header, records = _quadplan.parse_records(os.fspath(path))
    shard = header["shard"]
    return Records(Spec._from_dict(header["spec"]), records, header["spec_hash"], (shard["k"], shard["n"]))


def merge_records(paths: list[str | os.PathLike[str]]) -> Records:
    """Merges the records files of a sharded sweep: one spec, every job
    exactly once (else ``InvalidInput`` says which)."""
    spec, records = _quadplan.merge_records([os.fspath(p) for p in paths])
    s = Spec._from_dict(spec)
    return Records(s, records, s.hash, (0, 1))
