"""Map: the built-in maps, files, edits that validate, generated maps."""

from __future__ import annotations

import re

import numpy as np
import pytest

import quadplan


def test_builtin_maps_and_their_arrays(root):
    for n in (1, 2, 3):
        m = quadplan.Map.builtin(n)
        assert m == quadplan.Map.load(root / "maps" / f"map{n}.toml")
        assert m.obstacles.shape[1] == 4 and m.obstacles.dtype == np.float64
        assert m.bounds_m.shape == (2, 3) and np.all(m.bounds_m[0] < m.bounds_m[1])
        for p in (m.start_m, m.hold_m, m.release_m):
            assert p.shape == (3,)
        assert m.best_known["waypoints_m"].shape == (9, 3)
        assert m.best_known_m() == m.best_known["length_m"]
        assert m.paper["hho-gwo"]["waypoints_m"].shape == (9, 3)
    with pytest.raises(quadplan.InvalidInput) as e:
        quadplan.Map.builtin(4)
    assert e.value.field == "map"


def test_toml_round_trip_and_atomic_save(tmp_path):
    m = quadplan.Map.builtin(3)
    assert quadplan.Map.from_toml(m.to_toml()) == m
    path = tmp_path / "m.toml"
    path.write_text("old")
    m.save(path)
    assert quadplan.Map.load(path) == m
    assert [p.name for p in tmp_path.iterdir()] == ["m.toml"], "no temporary file left behind"
    with pytest.raises(OSError):
        m.save(tmp_path)  # a folder


def test_edits_return_new_validated_maps():
    m = quadplan.Map.builtin(1)
    moved = m.with_obstacle(0, [4.0, 4.0, 5.0], 1.5)
    assert np.array_equal(moved.obstacles[0], [4.0, 4.0, 5.0, 1.5])
    assert np.array_equal(m.obstacles, quadplan.Map.builtin(1).obstacles), "the original is unchanged"
    assert moved.best_known is None, "the best-known path belongs to the map as it was"
    assert len(m.add_obstacle([1.0, 12.0, 3.0], 0.5).obstacles) == len(m.obstacles) + 1
    assert len(m.without_obstacle(-1).obstacles) == len(m.obstacles) - 1
    assert np.array_equal(m.with_obstacles(m.obstacles[:2]).obstacles, m.obstacles[:2])
    assert np.array_equal(m.with_mission(release=[8.0, 12.0, 14.0]).release_m, [8.0, 12.0, 14.0])
    shifted = m.translated([100.0, 0.0, 0.0])
    assert np.array_equal(shifted.start_m, m.start_m + [100.0, 0.0, 0.0])
    assert shifted.best_known is not None, "a translation moves the stored path with the map"
    assert m.with_name("mine").name == "mine"


@pytest.mark.parametrize(
    "edit, field",
    [
        (lambda m: m.with_obstacle(2, [4.0, 4.0, 5.0], -1.0), "obstacles[2].radius_m"),
        (lambda m: m.with_obstacle(0, [np.nan, 4.0, 5.0], 1.0), "obstacles[0].center_m"),
        (lambda m: m.with_obstacle(99, [4.0, 4.0, 5.0], 1.0), "obstacles[99]"),
        (lambda m: m.with_mission(hold=m.obstacles[0, :3]), "mission.hold_m"),
        (lambda m: m.with_bounds([20, 0, 0], [10, 10, 10]), "bounds"),
        (lambda m: m.with_obstacles(np.zeros((2, 3))), "obstacles"),
    ],
)
def test_a_bad_edit_is_refused_naming_the_field(edit, field):
    with pytest.raises(quadplan.InvalidInput) as e:
        edit(quadplan.Map.builtin(1))
    assert e.value.field.startswith(field), (e.value.field, str(e.value))


def test_bad_files_are_refused_by_name(tmp_path):
    good = quadplan.Map.builtin(1).to_toml()
    text = re.sub(r"radius_m = [0-9.]+", "radius_m = -1.5", good, count=1)
    assert text != good
    with pytest.raises(quadplan.InvalidInput) as e:
        quadplan.Map.from_toml(text)
    assert e.value.field == "obstacles[0].radius_m"
    assert "obstacles[0].radius_m" in str(e.value)
    path = tmp_path / "broken.toml"
    path.write_text("name = 'x'\n[mission\n")
    with pytest.raises(quadplan.InvalidInput, match="broken.toml"):
        quadplan.Map.load(path)
    with pytest.raises(OSError, match="missing.toml"):
        quadplan.Map.load(tmp_path / "missing.toml")


def test_generated_maps_are_the_files_of_the_cli(cli, tmp_path):
    import subprocess

    maps = quadplan.generate_maps(seed=5, count=2, obstacles=4, difficulty="easy")
    subprocess.run([str(cli), "maps", "generate", "--seed", "5", "--count", "2", "--obstacles", "4",
                    "--difficulty", "easy", "--out", str(tmp_path)], check=True, capture_output=True)
    for i, m in enumerate(maps):
        assert m == quadplan.Map.load(tmp_path / f"easy-{i + 1:02}.toml")
    with pytest.raises(quadplan.InvalidInput) as e:
        quadplan.generate_maps(count=0)
    assert e.value.field == "count"
    with pytest.raises(quadplan.InvalidInput):
        quadplan.generate_maps(difficulty="impossible")


def test_a_map_can_be_placed_on_earth(tmp_path):
    m = quadplan.Map.builtin(1)
    assert m.geo is None
    placed = m.with_geo(47.4, 8.5, 488.0)
    assert placed.geo == (47.4, 8.5, 488.0)
    placed.save(tmp_path / "placed.toml")
    assert quadplan.Map.load(tmp_path / "placed.toml").geo == (47.4, 8.5, 488.0)
    assert placed.with_geo().geo is None
    with pytest.raises(quadplan.InvalidInput) as e:
        m.with_geo(95.0, 8.5, 488.0)
    assert e.value.field == "geo.lat_deg"
    with pytest.raises(quadplan.InvalidInput) as e:
        m.with_geo(47.0)
    assert e.value.field == "geo"


SHAPES = """
name = "a mast and a building"
[mission]
start_m = [0.0, 5.0, 6.0]
hold_m = [16.0, 5.0, 0.0]
release_m = [8.0, 11.0, 8.0]
[bounds]
min_m = [-2.0, -2.0, 0.0]
max_m = [18.0, 13.0, 12.0]
[[cylinders]]
center_xy_m = [8.0, 5.0]
radius_m = 1.5
[[boxes]]
center_m = [13.0, 9.0, 2.0]
half_extents_m = [1.0, 1.0, 2.0]
yaw_deg = 15.0
"""


def test_cylinders_and_boxes_are_read_and_scored():
    m = quadplan.Map.from_toml(SHAPES)
    assert m.cylinders == [{"center_xy_m": [8.0, 5.0], "radius_m": 1.5}]
    assert m.boxes == [{"center_m": [13.0, 9.0, 2.0], "half_extents_m": [1.0, 1.0, 2.0], "yaw_deg": 15.0}]
    assert quadplan.Map.from_toml(m.to_toml()) == m
    # The straight line from the start to the hold runs through the mast: penalised.
    line = np.concatenate([np.linspace(m.start_m, m.hold_m, 5)[1:4], np.linspace(m.hold_m, m.release_m, 5)[1:4]])
    free = quadplan.Map.from_toml(SHAPES.split("[[cylinders]]")[0])
    x = line.reshape(-1)
    assert quadplan.PlanningProblem(m).evaluate(x) > 5 * quadplan.PlanningProblem(free).evaluate(x)
    # A flight names the shape it came closest to; a sphere-only map's names none.
    f = quadplan.fly(m, quadplan.plan(m, seed=1))
    assert not f.collided and f.closest_shape in ("cylinder 0", "box 0"), f
    assert quadplan.fly(1).closest_shape is None and quadplan.fly(1).shape_clearances is None
    with pytest.raises(quadplan.InvalidInput) as e:
        quadplan.Map.from_toml(SHAPES.replace("radius_m = 1.5", "radius_m = -1.5"))
    assert e.value.field == "cylinders[0].radius_m"


NO_FLY = SHAPES.split("[[cylinders]]")[0] + """
[geo]
lat_deg = 47.4
lon_deg = 8.5
alt_m = 488.0
[[no_fly]]
name = "school yard"
polygon_xy_m = [[6.0, 2.0], [10.0, 2.0], [10.0, 6.0], [8.0, 6.0], [8.0, 8.0], [6.0, 8.0]]
ceiling_m = 9.0
[[no_fly]]
polygon_lat_lon_deg = [[47.40009, 8.50020], [47.40009, 8.50024], [47.40012, 8.50022]]
"""


def test_no_fly_zones_are_read_scored_and_refused_by_field():
    m = quadplan.Map.from_toml(NO_FLY)
    assert m.no_fly[0] == {
        "name": "school yard",
        "polygon_xy_m": [[6.0, 2.0], [10.0, 2.0], [10.0, 6.0], [8.0, 6.0], [8.0, 8.0], [6.0, 8.0]],
        "floor_m": 0.0,
        "ceiling_m": 9.0,
    }
    assert m.no_fly[1]["polygon_lat_lon_deg"][2] == [47.40012, 8.50022]
    assert quadplan.Map.from_toml(m.to_toml()) == m
    line = np.concatenate([np.linspace(m.start_m, m.hold_m, 5)[1:4], np.linspace(m.hold_m, m.release_m, 5)[1:4]])
    free = quadplan.Map.from_toml(NO_FLY.split("[[no_fly]]")[0])
    x = line.reshape(-1)
    assert quadplan.PlanningProblem(m).evaluate(x) > 5 * quadplan.PlanningProblem(free).evaluate(x)
    f = quadplan.fly(m, quadplan.plan(m, seed=1))
    assert not f.collided and f.closest_shape.startswith("no-fly "), f
    with pytest.raises(quadplan.InvalidInput) as e:
        quadplan.Map.from_toml(NO_FLY.replace("[10.0, 2.0], [10.0, 6.0]", "[10.0, 6.0], [10.0, 2.0]"))
    assert e.value.field == "no_fly[0].polygon_xy_m"
    with pytest.raises(quadplan.InvalidInput) as e:
        quadplan.Map.from_toml(NO_FLY.replace("[geo]\nlat_deg = 47.4\nlon_deg = 8.5\nalt_m = 488.0\n", ""))
    assert e.value.field == "no_fly[1].polygon_lat_lon_deg"


def test_a_terrain_is_a_numpy_grid_and_the_ground(root):
    m = quadplan.Map.load(root / "maps/sites/hillside.toml")
    t = m.terrain
    assert t.shape == (46, 56) and m.terrain_cell_m == 2.0 and m.terrain_origin_xy_m == (-10.0, -10.0)
    # The hold stands on the ground, on grid point (35, 20).
    assert t[20, 35] == m.hold_m[2] == m.ground_height_m(60.0, 30.0)
    assert quadplan.Map.from_toml(SHAPES).terrain is None
    # Planned and flown above it; a path through the hill is penalised.
    f = quadplan.fly(m, quadplan.plan(m, seed=1))
    assert not f.collided and f.min_altitude_m > -0.4, f
    # Each shape's clearance, the terrain's (aloft) last; the nearest named.
    assert list(f.shape_clearances)[-1] == "terrain" and f.shape_clearances["terrain"] == f.terrain_clearance_m
    assert f.closest_shape == min(f.shape_clearances, key=f.shape_clearances.get)
    assert min(v for k, v in f.shape_clearances.items() if k != "terrain") == f.min_clearance_m
    low = np.concatenate([np.linspace(m.start_m, m.hold_m, 5)[1:4], np.linspace(m.hold_m, m.release_m, 5)[1:4]])
    high = low + [0.0, 0.0, 30.0]
    p = quadplan.PlanningProblem(m)
    assert p.evaluate(low.reshape(-1)) > 2 * p.evaluate(high.reshape(-1))
    # A robustness study gives each flight's lowest height above the terrain.
    r = quadplan.robust(m, quadplan.plan(m, seed=1), flights=4)
    h = r.flights["min_above_terrain_m"]
    assert h.shape == (4,) and np.all(h > -0.4) and np.all(h < 0.0), h
    assert r.summary["min_above_terrain_m"]["min"] == h.min()
    aloft = r.flights["terrain_clearance_m"]
    assert aloft.shape == (4,) and r.summary["terrain_clearance_m"]["min"] == aloft.min(), aloft
