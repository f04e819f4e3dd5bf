"""Real outputs of the command line validate against the committed JSON
Schemas (docs/schemas) with an independent validator (jsonschema), nulls
included: a map without obstacles, a payload never released."""

from __future__ import annotations

import json
import subprocess
import tomllib

import jsonschema
import pytest

import quadplan


@pytest.fixture(scope="module")
def schemas(root):
    out = {}
    for p in (root / "docs" / "schemas").glob("*.schema.json"):
        schema = json.loads(p.read_text())
        jsonschema.Draft202012Validator.check_schema(schema)
        out[p.name.removesuffix(".schema.json")] = jsonschema.Draft202012Validator(schema)
    assert set(out) == {"plan", "plan-spso", "fly", "robust", "export", "records-header", "record", "spec"}
    return out


def run(cli, root, *args):
    return subprocess.run([str(cli), *args], cwd=root, check=True, capture_output=True, text=True).stdout


def test_plan_fly_robust_and_export_outputs_validate(cli, root, schemas, tmp_path):
    plan = json.loads(run(cli, root, "plan", "--map", "maps/map2.toml", "--iters", "100", "--json", "-"))
    schemas["plan"].validate(plan)
    fly = json.loads(run(cli, root, "fly", "--map", "maps/map1.toml", "--algo", "hho-gwo", "--iters", "60",
                         "--wind", "light", "--json", "-"))
    schemas["fly"].validate(fly)
    robust = json.loads(run(cli, root, "robust", "--map", "maps/map3.toml", "--flights", "3", "--wind", "moderate",
                            "--json", "-"))
    schemas["robust"].validate(robust)
    mission = tmp_path / "m.plan"
    report = json.loads(run(cli, root, "export", "--map", "maps/map1.toml", "--format", "qgc-plan",
                            "--origin=47.4,8.5,488", "--out", str(mission), "--json", "-"))
    schemas["export"].validate(report)
    both = json.loads(run(cli, root, "fly", "--map", "maps/map1.toml", "--mission", str(mission), "--algo",
                          "--json", "-"))
    schemas["fly"].validate(both)
    assert "spline_flight" in both and "mission" in both


def test_the_spso_plan_validates_with_an_infinite_cost_as_null(cli, root, schemas):
    site = "maps/sites/spso-christmas-island.toml"
    found = json.loads(run(cli, root, "plan", "--objective", "spso", "--map", site, "--algo", "pso",
                           "--agents", "500", "--iters", "200", "--json", "-"))
    schemas["plan-spso"].validate(found)
    assert found["objective"] == "spso" and len(found["vector"]) == 30 and len(found["nodes"]) == 10
    # Too small a swarm to miss every threat: the cost is +inf, written as null.
    none = json.loads(run(cli, root, "plan", "--objective", "spso", "--map", site, "--algo", "pso",
                          "--agents", "5", "--iters", "5", "--json", "-"))
    schemas["plan-spso"].validate(none)
    assert none["cost"] is None and None in none["terms"]


def test_nulls_are_where_the_schema_allows_them(cli, root, schemas, tmp_path):
    empty = tmp_path / "empty.toml"
    quadplan.Map.builtin(1).with_obstacles([]).save(empty)
    plan = json.loads(run(cli, root, "plan", "--map", str(empty), "--iters", "50", "--json", "-"))
    assert plan["min_clearance_m"] is None and plan["best_known_m"] is None
    schemas["plan"].validate(plan)
    robust = json.loads(run(cli, root, "robust", "--map", str(empty), "--flights", "2", "--json", "-"))
    assert robust["robustness"]["min_clearance_m"]["min"] is None
    schemas["robust"].validate(robust)
    # A number where the schema allows only a number is refused by the validator.
    plan["path_length_m"] = "long"
    with pytest.raises(jsonschema.ValidationError):
        schemas["plan"].validate(plan)


def test_records_files_and_specs_validate(cli, root, schemas, tmp_path):
    spec_text = ('maps = ["maps/map1.toml"]\nalgorithms = ["pso", "cma-es"]\nseeds = 2\nagents = 10\n'
                 'iterations = 30\nconvergence = true\n[robustness]\nwind = "light"\nflights = 2\n')
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text(spec_text)
    schemas["spec"].validate(tomllib.loads(spec_text))
    records = tmp_path / "r.jsonl"
    run(cli, root, "reproduce", "--spec", str(spec_path), "--shard", "0/1", "--json", str(records))
    lines = records.read_text().splitlines()
    header = json.loads(lines[0])
    schemas["records-header"].validate(header)
    schemas["spec"].validate(header["spec"])
    assert len(lines) == 5
    for line in lines[1:]:
        schemas["record"].validate(json.loads(line))
