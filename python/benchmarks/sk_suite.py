#!/usr/bin/env python3
"""The Shehadeh-Kudela UAV suite drawn by its reference code, as quadplan maps,
and the reference's costs for quadplan's tests.

Shehadeh and Kudela (arXiv 2501.14503, 2025) turned SPSO's UAV problem into a
suite: generated terrains with 15 or 30 cylindrical threats, a terrain term J5
and a finite penalty J_pen = 1e4. Their Python reference is metaevobox 2.0.2
(`metaevobox.environment.problem.SOO.UAV`): `utils.createmodel` draws an
instance, `uav_numpy.Terrain.func` is its cost. This script:

1. installs metaevobox==2.0.2 (pinned, with numpy, scipy and pycma as they
   were, and tifffile and imagecodecs to write the terrains) into a venv of
   its own, and runs itself there. The package
   pulls in torch with the CUDA libraries: about 7 GB and 5 minutes. Not for
   CI: run it once, by hand;
2. draws terrain k (1..=--terrains) with numpy's RandomState(--seed + k): r and
   rr as metaevobox's `get_datasets` draws them (r in [-200, 400], rr in
   [100, 900]), then `createmodel(900, r, rr, n, rng)` for n = 15 and for
   n = 30 from the same generator state, so the two instances share the
   terrain and the 30 threats hold the 15 (their starts and goals differ: the
   generator draws them after the threats). A draw where either instance's
   goal lies in a threat's danger zone (the generator checks the start only)
   is skipped, the next seed taken; the seed used is in the map;
3. rounds the heights to 1/256 m (so that a compressed float64 GeoTIFF of
   about 1.2 MB holds them exactly) and writes `maps/suite-sk/sk-KK-N.toml`
   with `terrain/sk-KK.tif`. The instance is that rounded terrain: the
   reference's costs below are computed on it;
4. for the instances of terrain 1 (--fixture-terrain), evaluates with
   `Terrain.func`, one vector at a time, --vectors vectors per instance of
   five kinds (random in the box, infeasible, on the bounds, out of the box,
   and good ones from a CMA-ES search of the reference cost) and writes
   `tests/fixtures/sk_reference.npz`, which tests/python/test_sk_suite.py
   checks quadplan's `evaluate` against without metaevobox.

The paper's own 56 instances (`Model56.pkl`) are not in the package: this set
is drawn the same way; it is not the same instances.

  python3 python/benchmarks/sk_suite.py [--venv DIR] [--terrains 4]
      [--seed 3849] [--vectors 1050] [--maps maps/suite-sk]
      [--fixture tests/fixtures/sk_reference.npz]
"""

import argparse
import os
import subprocess
import sys

# The reference and what it ran with when the shipped files were made: numpy's
# linspace and scipy's interpolator shape the costs to the last bit, and pycma
# finds the "good" vectors.
PINS = [
    "metaevobox==2.0.2",
    "numpy==1.26.4",
    "scipy==1.17.1",
    "cma==4.6.0",
    "tifffile==2025.10.16",
    "imagecodecs==2025.8.2",
]
ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
QUANTUM = 1.0 / 256.0
MAP_SIZE = 900
NODES = 10
J_PEN = 1e4


def ensure_venv(venv):
    """Re-runs this script inside `venv` with the pinned reference installed."""
    python = os.path.join(venv, "bin", "python")
    if os.path.realpath(sys.prefix) == os.path.realpath(venv):
        return
    if not os.path.exists(python):
        subprocess.check_call([sys.executable, "-m", "venv", venv])
        subprocess.check_call([python, "-m", "pip", "install", "--quiet", *PINS])
    os.execv(python, [python, *sys.argv])


def draw(seed):
    """(r, rr, model with 15 threats, model with 30) drawn from RandomState(seed)."""
    import numpy as np
    from metaevobox.environment.problem.SOO.UAV.utils import createmodel

    rng = np.random.RandomState(seed)
    r = rng.rand() * 600 - 200
    rr = rng.rand() * 800 + 100
    state = rng.get_state()
    models = []
    for n in (15, 30):
        rng.set_state(state)
        models.append(createmodel(map_size=MAP_SIZE, r=r, rr=rr, num_threats=n, rng=rng))
    assert np.array_equal(models[0]["H"], models[1]["H"])
    assert np.array_equal(models[0]["threats"], models[1]["threats"][:15])
    return r, rr, models[0], models[1]


def goal_clear(model):
    import numpy as np

    t = model["threats"]
    xe, ye = model["end"][0, 0], model["end"][1, 0]
    dist = np.hypot(t[:, 0] - xe, t[:, 1] - ye)
    return bool(np.all(dist > t[:, 3] + model["drone_size"] + model["danger_dist"]))


def hold_point(model):
    """quadplan's pick-up: on a 5-unit lattice about the start-goal midpoint,
    the point nearest it that stands 15 m clear of every threat's danger zone."""
    import numpy as np

    t = model["threats"]
    s, e = model["start"][:2, 0], model["end"][:2, 0]
    mid = np.round((s + e) / 2)
    best = None
    for dx in range(-300, 301, 5):
        for dy in range(-300, 301, 5):
            p = mid + [dx, dy]
            if not (20 <= p[0] <= MAP_SIZE - 20 and 20 <= p[1] <= MAP_SIZE - 20):
                continue
            clear = np.hypot(t[:, 0] - p[0], t[:, 1] - p[1]) - t[:, 3] - 11.0
            if np.all(clear > 15.0) and (best is None or np.hypot(dx, dy) < best[0]):
                best = (np.hypot(dx, dy), p)
    assert best is not None, "no clear pick-up"
    return best[1]


def write_map(path, k, n, seed, r, rr, model, tif_name):
    import numpy as np

    H = model["H"]
    xs, ys, zs = model["start"][:, 0]
    xe, ye, ze = model["end"][:, 0]
    hx, hy = hold_point(model)
    ground = lambda x, y: H[int(y) - 1, int(x) - 1]  # noqa: E731 (H(y, x), 1-based)
    lines = [
        f"# Shehadeh-Kudela suite, terrain {k} with {n} threats, drawn by metaevobox 2.0.2's",
        "# createmodel (python/benchmarks/sk_suite.py); heights rounded to 1/256 m.",
        "# As in SPSO, x and y are the grid's indices (one unit a cell, read as 1 m), H(y, x)",
        "# the height at (x, y), the image's top row y = 1. The threats have no top.",
        "# [benchmark] is the instance as the suite's cost reads it (--objective spso);",
        "# [mission] is quadplan's own: the start and goal 150 m above the ground and",
        "# a pick-up on the ground near the middle, clear of the threats.",
        f'name = "Shehadeh-Kudela terrain {k}, {n} threats"',
        "",
        "[mission]",
        f"start_m = [{xs:.1f}, {ys:.1f}, {zs + ground(xs, ys)!r}]",
        f"hold_m = [{hx:.1f}, {hy:.1f}, {ground(hx, hy)!r}]",
        f"release_m = [{xe:.1f}, {ye:.1f}, {ze + ground(xe, ye)!r}]",
        "",
        "[bounds]",
        f"min_m = [1.0, 1.0, {np.floor(H.min()) - 1.0:.1f}]",
        f"max_m = [{MAP_SIZE:.1f}, {MAP_SIZE:.1f}, {np.ceil(H.max()) + model['zmax'] + 10.0:.1f}]",
        "",
        "[terrain]",
        "cell_m = 1.0",
        "origin_xy_m = [1.0, 1.0]",
        f'geotiff = "terrain/{tif_name}"',
        'image_top = "south"',
        "",
        "[benchmark]",
        'suite = "shehadeh-kudela"',
        f"seed = {seed}",
        f"roughness = [{r!r}, {rr!r}]",
        f"start = [{xs:.1f}, {ys:.1f}, {zs:.1f}]",
        f"goal = [{xe:.1f}, {ye:.1f}, {ze:.1f}]",
        f"z_band_m = [{model['zmin']:.1f}, {model['zmax']:.1f}]",
        f"penalty = {J_PEN:.1f}",
    ]
    for x, y, _, radius in model["threats"]:
        lines += ["", "[[cylinders]]", f"center_xy_m = [{x:.1f}, {y:.1f}]", f"radius_m = {radius:.1f}"]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def vectors(problem, count, rng):
    """(kinds, vectors): random, infeasible, on the bounds, out of the box, good."""
    import cma
    import numpy as np

    lb, ub = problem.lb, problem.ub
    span = ub - lb
    cost = lambda v: float(problem.func(v[None, :])[0])  # noqa: E731
    share = count // 5
    out = []
    out += [("random", lb + rng.rand(30) * span) for _ in range(share)]
    infeasible = []
    while len(infeasible) < share:
        v = lb + rng.rand(30) * span
        v[0::3] = ub[0::3] * (0.6 + 0.4 * rng.rand(10))  # long steps: threats and hills
        if cost(v) >= J_PEN:
            infeasible.append(("infeasible", v))
    out += infeasible
    for i in range(share):
        pick = rng.rand(30) < (1.0 if i % 2 == 0 else 0.5)
        v = np.where(rng.rand(30) < 0.5, lb, ub)
        out.append(("bounds", np.where(pick, v, lb + rng.rand(30) * span)))
    out += [("outside", lb + (rng.rand(30) * 2.0 - 0.5) * span) for _ in range(share)]
    seen = []
    es = cma.CMAEvolutionStrategy((lb + ub) / 2, 0.3, {"bounds": [lb, ub], "seed": int(rng.randint(1, 2**31)),
                                                        "verbose": -9, "maxfevals": 20000, "CMA_stds": span})
    while not es.stop():
        xs = es.ask()
        fs = [cost(np.asarray(x)) for x in xs]
        es.tell(xs, fs)
        seen += [(f, np.asarray(x)) for f, x in zip(fs, xs)]
    seen.sort(key=lambda p: p[0])
    good = [("good", x) for _, x in seen[: count - len(out)]]
    return out + good


def fixture(instances, count, seed, path):
    import numpy as np
    from metaevobox.environment.problem.SOO.UAV.uav_numpy import Terrain

    data = {}
    for name, model in instances:
        model = dict(model, n=NODES, J_pen=J_PEN)
        problem = Terrain(model, name)
        rng = np.random.RandomState(seed)
        rows = vectors(problem, count, rng)
        x = np.array([v for _, v in rows])
        costs = np.array([problem.func(v[None, :])[0] for v in x])
        nx, ny, nz = problem.spherical_to_cart_vec(x)
        data[f"{name}/x"] = x
        data[f"{name}/cost"] = costs
        data[f"{name}/kind"] = np.array([k for k, _ in rows])
        data[f"{name}/nodes"] = np.stack([nx, ny, nz], axis=-1)[:100]
        kinds = {k: int(sum(1 for kk, _ in rows if kk == k)) for k, _ in rows}
        print(f"{name}: {len(x)} vectors {kinds}, {int(np.sum(costs >= J_PEN))} with a penalty, "
              f"best {costs.min():.3f}", flush=True)
    np.savez_compressed(path, **data)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--venv", default=os.path.expanduser("~/.cache/quadplan/metaevobox-2.0.2"))
    ap.add_argument("--terrains", type=int, default=4)
    ap.add_argument("--seed", type=int, default=3849)
    ap.add_argument("--vectors", type=int, default=1050)
    ap.add_argument("--fixture-terrain", type=int, default=1)
    ap.add_argument("--maps", default=os.path.join(ROOT, "maps", "suite-sk"))
    ap.add_argument("--fixture", default=os.path.join(ROOT, "tests", "fixtures", "sk_reference.npz"))
    args = ap.parse_args()
    if not 1 <= args.fixture_terrain <= args.terrains:
        sys.exit(f"--fixture-terrain {args.fixture_terrain} is not among terrains 1..={args.terrains}")
    ensure_venv(args.venv)

    import numpy as np
    import tifffile

    os.makedirs(os.path.join(args.maps, "terrain"), exist_ok=True)
    seed = args.seed
    fixture_instances = []
    for k in range(1, args.terrains + 1):
        while True:
            seed += 1
            r, rr, m15, m30 = draw(seed)
            if goal_clear(m15) and goal_clear(m30):
                break
            print(f"terrain {k}: seed {seed} skipped, its goal lies in a threat's danger zone", flush=True)
        H = np.round(m15["H"] / QUANTUM) * QUANTUM
        tif = f"sk-{k:02}.tif"
        tifffile.imwrite(os.path.join(args.maps, "terrain", tif), H, compression="zlib", predictor=3,
                         compressionargs={"level": 9})
        for n, model in ((15, m15), (30, m30)):
            model["H"] = H
            write_map(os.path.join(args.maps, f"sk-{k:02}-{n}.toml"), k, n, seed, r, rr, model, tif)
            if k == args.fixture_terrain:
                fixture_instances.append((f"sk-{k:02}-{n}", model))
        print(f"terrain {k}: seed {seed}, r {r:.1f}, rr {rr:.1f}, heights {H.min():.1f}..{H.max():.1f} m", flush=True)
    fixture(fixture_instances, args.vectors, args.seed, args.fixture)


if __name__ == "__main__":
    main()
