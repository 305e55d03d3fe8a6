"""Moving AI 3D benchmark: .3dmap / .3dscen formats and the listed optima.

The real maps are read from the ``shared`` folder beside the repository (never copied into
it); those tests skip when it is absent.
"""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from antpath import AStar, CostModel, MapFormatError, Problem, VoxelGrid
from antpath.io import Scenario, load_map, load_scenarios, save_map
from antpath.io.movingai import read_3dmap, write_3dmap

BENCH = Path(__file__).resolve().parents[1].parent / "shared" / "benchmarks" / "movingai3d"
needs_bench = pytest.mark.skipif(not (BENCH / "Simple.3dmap").is_file(),
                                 reason="Moving AI benchmark data not found beside the repo")


# ------------------------------------------------------------------ .3dmap
def test_read_small_map(tmp_path):
    f = tmp_path / "tiny.3dmap"
    f.write_text("voxel 3 2 2\n0 0 0\n2 1 1\n\n2 1 1\n")
    g = read_3dmap(f)
    assert g.name == "tiny" and g.shape == (3, 2, 2) and g.cell_size == 1.0
    assert sorted(map(tuple, np.argwhere(g.occupancy).tolist())) == [(0, 0, 0), (2, 1, 1)]


def test_read_header_only_map(tmp_path):
    f = tmp_path / "empty.3dmap"
    f.write_text("voxel 4 5 6\n")
    g = load_map(f)
    assert g.shape == (4, 5, 6) and g.n_occupied == 0


@settings(max_examples=40, deadline=None)
@given(st.tuples(st.integers(1, 6), st.integers(1, 6), st.integers(1, 6)).flatmap(
    lambda s: arrays(bool, s)))
def test_write_then_read(tmp_path_factory, occ):
    f = tmp_path_factory.mktemp("m") / "room.3dmap"
    write_3dmap(VoxelGrid(occ), f)
    back = read_3dmap(f)
    assert back.occupancy.tolist() == occ.tolist()
    assert f.read_text().splitlines()[0] == "voxel {} {} {}".format(*occ.shape)


def test_save_map_by_suffix_drops_placement(tmp_path):
    g = VoxelGrid(np.eye(3, dtype=bool)[:, :, None].repeat(2, axis=2), cell_size=0.5,
                  origin=(1, 1, 1))
    back = load_map(save_map(g, tmp_path / "a.3dmap"))
    assert back.occupancy.tolist() == g.occupancy.tolist()
    assert back.cell_size == 1.0           # the format has no cell size


@pytest.mark.parametrize("text, line, message", [
    ("", 1, "empty file"),
    ("voxels 2 2 2\n", 1, "expected a 'voxel X Y Z' header"),
    ("voxel 2 2\n", 1, "expected a 'voxel X Y Z' header"),
    ("voxel 2 x 2\n", 1, "expected three grid sizes"),
    ("voxel 2 0 2\n", 1, "grid sizes must be positive"),
    ("voxel 2 2 2\n0 0 0\n1 1\n", 3, "expected 'x y z', got '1 1'"),
    ("voxel 2 2 2\n0 0 0\n1 1 1 1\n", 3, "expected 'x y z'"),
    ("voxel 2 2 2\n0 0 0\n\n1 a 1\n", 4, "expected three integers"),
    ("voxel 2 2 2\n0 0 0.5\n", 2, "expected three integers"),
    ("voxel 2 2 2\n0 0 0\n\n2 0 0\n", 4, r"voxel \(2, 0, 0\) is outside the 2x2x2 grid"),
    ("voxel 2 2 2\n-1 0 0\n", 2, r"voxel \(-1, 0, 0\) is outside"),
])
def test_3dmap_errors_name_the_line(tmp_path, text, line, message):
    f = tmp_path / "bad.3dmap"
    f.write_text(text)
    with pytest.raises(MapFormatError, match=message) as err:
        read_3dmap(f)
    assert err.value.line == line and err.value.path == str(f)
    assert "\n" not in str(err.value)


def test_3dmap_error_line_after_a_comment(tmp_path):
    f = tmp_path / "c.3dmap"
    f.write_text("voxel 3 3 3\n# a comment\n0 0 0\n5 5 5\n")
    with pytest.raises(MapFormatError, match="outside") as err:
        read_3dmap(f)
    assert err.value.line == 4


def test_3dmap_missing_or_binary_file(tmp_path):
    with pytest.raises(MapFormatError, match="no such file"):
        read_3dmap(tmp_path / "nope.3dmap")
    (tmp_path / "b.3dmap").write_bytes(b"\xff\xfe\x00\x01")
    with pytest.raises(MapFormatError, match="not a text file"):
        read_3dmap(tmp_path / "b.3dmap")
    (tmp_path / "d.3dmap").mkdir()
    with pytest.raises(MapFormatError, match="folder"):
        read_3dmap(tmp_path / "d.3dmap")


# ------------------------------------------------------------------ .3dscen
def test_read_scenarios(tmp_path):
    f = tmp_path / "s.3dmap.3dscen"
    f.write_text("version 1\ns.3dmap\n1 2 3 4 5 6 7.5 1.25\n\n0 0 0 1 1 1 1.73205081 1\n")
    sc = load_scenarios(f)
    assert sc == [Scenario((1, 2, 3), (4, 5, 6), 7.5, 1.25),
                  Scenario((0, 0, 0), (1, 1, 1), 1.73205081, 1.0)]
    assert all(type(v) is int for v in sc[0].start + sc[0].goal)
    f.write_text("version 1\ns.3dmap\n")
    assert load_scenarios(f) == []


@pytest.mark.parametrize("text, line, message", [
    ("", 1, "version 1"),
    ("versions 1\nmap\n", 1, "version 1"),
    ("version 1\nmap\n1 2 3 4 5 6 7\n", 3, "expected 'sx sy sz gx gy gz optimal ratio'"),
    ("version 1\nmap\n1 2 3 4 5 6 7 8\n1 2 x 4 5 6 7 8\n", 4, "six integer coordinates"),
    ("version 1\nmap\n1 2 3 4 5 6 seven 8\n", 3, "expected numbers for optimal and ratio"),
])
def test_scenario_errors_name_the_line(tmp_path, text, line, message):
    f = tmp_path / "bad.3dscen"
    f.write_text(text)
    with pytest.raises(MapFormatError, match=message) as err:
        load_scenarios(f)
    assert err.value.line == line


# ------------------------------------------------------------------ the real benchmark
def check_optima(name, every, corner_check=True):
    grid = load_map(BENCH / f"{name}.3dmap")
    scenarios = load_scenarios(BENCH / f"{name}.3dmap.3dscen")
    assert len(scenarios) == 10_000
    for s in scenarios[::every]:
        strict = Problem(grid, s.start, s.goal, cost=CostModel(0.0))
        r = AStar().solve(strict)
        assert r.status == "solved"
        # the listed optima carry 8 decimals
        assert r.cost == pytest.approx(s.optimal, abs=1e-6), s
        assert r.cost / strict.cost.lower_bound(s.start, s.goal) == pytest.approx(
            s.ratio, abs=6e-4)
        if corner_check:
            loose = AStar().solve(Problem(grid, s.start, s.goal, cost=CostModel(0.0),
                                          corner="loose"))
            assert loose.cost <= r.cost + 1e-9


@needs_bench
def test_simple_map_shape():
    g = load_map(BENCH / "Simple.3dmap")
    assert g.name == "Simple" and g.shape == (105, 132, 105) and g.n_occupied == 512


@needs_bench
def test_astar_reproduces_simple_optima():
    """No-corner-cutting A* with k = 0 gives the listed optimum lengths."""
    check_optima("Simple", every=250)


@needs_bench
@pytest.mark.slow
def test_astar_reproduces_complex_optima():
    check_optima("Complex", every=200)


@needs_bench
@pytest.mark.slow
def test_astar_reproduces_da1_optima():
    check_optima("DA1", every=1000, corner_check=False)
