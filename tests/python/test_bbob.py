"""A small subset of COCO's BBOB through python/benchmarks/bbob.py: D = 2,
f1-f24, instance 1, 10^3 x D evaluations, quadplan's black-box CMA-ES beside
pycma with BIPOP restarts on the same budget, with COCO's output folders."""

from __future__ import annotations

import importlib.util
import os

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")


def load_script():
    spec = importlib.util.spec_from_file_location("bbob", os.path.join(ROOT, "python", "benchmarks", "bbob.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_bbob_subset_against_pycma(tmp_path):
    bbob = load_script()
    s = bbob.main(["--dims", "2", "--instances", "1", "--budget", "1e3", "--algorithms", "quadplan", "pycma",
                   "--out", str(tmp_path)])
    ours, peer = s["quadplan"]["2"], s["pycma"]["2"]
    assert ours["runs"] == peer["runs"] == 24
    # Measured: 0.775 against pycma's 0.803; aRT to 1e-8 on f1, f2, f10 267, 477, 486 against 296, 463, 511
    # (one instance and a short budget: a run more or less moves the share by 0.02; the seeds are fixed).
    assert ours["targets"] >= peer["targets"] - 0.05, (ours["targets"], peer["targets"])
    for f in ("1", "2", "10"):
        assert ours["aRT_1e-8"][f] <= 1.5 * peer["aRT_1e-8"][f], (f, ours["aRT_1e-8"][f], peer["aRT_1e-8"][f])
    for name in ("quadplan", "pycma"):
        folder = tmp_path / "exdata" / name
        assert any(folder.rglob("*.info")), f"COCO's output for {name}"
    assert (tmp_path / "summary.md").read_text().startswith("Budget 1000 x D")
