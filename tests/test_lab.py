"""The built-in ``lab`` scene: every number docs/lab.md states about it."""

import math

import numpy as np
import pytest

from antpath import AStar, CostModel, Dijkstra, Problem, validate_path
from antpath.io import load_scene, scenes

R2 = math.sqrt(2)

#: docs/lab.md's obstacle table, inclusive cell ranges (x, y, z)
OBSTACLES = {
    "bench row with instrument racks": ((1, 9), (4, 5), (0, 1)),
    "tall cabinet": ((8, 9), (8, 9), (0, 4)),
    "desk north": ((4, 5), (7, 8), (0, 0)),
    "desk south": ((1, 2), (1, 2), (0, 0)),
    "pillar": ((7, 7), (7, 7), (0, 4)),
    "ceiling duct": ((0, 6), (2, 2), (4, 4)),
}


@pytest.fixture(scope="module")
def lab():
    return load_scene("lab")


def solve(lab, pair, k, grid=None):
    p = Problem(grid or lab.grid, *lab.pairs[pair], cost=CostModel(k))
    r = AStar().solve(p)
    assert r.status == "solved"
    validate_path(p, r.path, r.cost)
    assert Dijkstra().solve(p).cost == pytest.approx(r.cost, rel=1e-12)
    return r


def test_builtin_scene_listing():
    assert "lab" in scenes.names()
    assert scenes.describe("lab").startswith("Reconstruction of the paper's 10x10x5")


def test_shape_and_obstacles_match_the_table(lab):
    g = lab.grid
    assert g.name == "lab" and g.shape == (10, 10, 5) and g.cell_size == 1.0
    np.testing.assert_array_equal(g.origin, [0, 0, 0])
    expected = np.zeros(g.shape, bool)
    for (x0, x1), (y0, y1), (z0, z1) in OBSTACLES.values():
        expected[x0:x1 + 1, y0:y1 + 1, z0:z1 + 1] = True
    np.testing.assert_array_equal(g.occupancy, expected)
    assert g.n_occupied == 76


def test_pairs_are_the_papers_cells(lab):
    g = lab.grid
    assert {k: (g.cell_to_number(s), g.cell_to_number(t)) for k, (s, t) in lab.pairs.items()} \
        == {"case1": (18, 163), "case2": (7, 92)}
    for s, t in lab.pairs.values():
        assert g.is_free(s) and g.is_free(t)


def test_the_bench_row_leaves_one_floor_aisle_by_the_west_wall(lab):
    occ = lab.grid.occupancy
    for z in (0, 1):
        assert not occ[0, 4:6, z].any()
        assert occ[1:, 4:6, z].all()


def test_case2_with_climb_weight_keeps_to_the_floor(lab):
    r = solve(lab, "case2", 1.0)
    assert r.cost == pytest.approx(13.657, abs=5e-4)
    assert r.cost == pytest.approx(8 + 4 * R2, rel=1e-12)        # L, with h = 0
    assert r.climb == 0.0 and r.length == r.cost
    assert set(r.path[:, 2].tolist()) == {0}
    # it goes through the aisle at x = 0
    assert any(x == 0 and 4 <= y <= 5 for x, y, _ in r.path.tolist())


def test_case2_over_the_racks_is_shorter_but_costs_more_with_k_1(lab):
    # forbid the aisle: the best remaining route must fly over the racks
    occ = lab.grid.occupancy.copy()
    occ[0, 4:6, 0:2] = True
    over = solve(lab, "case2", 1.0, grid=lab.grid.with_occupancy(occ))
    assert over.length == pytest.approx(12.342, abs=5e-4)
    assert over.climb == pytest.approx(2.0)
    assert over.cost == pytest.approx(14.342, abs=5e-4)
    assert over.cost > solve(lab, "case2", 1.0).cost


def test_case2_without_climb_weight_flies_over(lab):
    r = solve(lab, "case2", 0.0)
    assert r.cost == r.length == pytest.approx(12.342, abs=5e-4)
    assert r.path[:, 2].max() >= 2
    assert r.length < solve(lab, "case2", 1.0).length


def test_case1_must_change_height(lab):
    r = solve(lab, "case1", 1.0)
    assert r.cost == pytest.approx(10.707, abs=5e-4)
    assert r.length == pytest.approx(8.707, abs=5e-4)
    assert r.climb == pytest.approx(2.0)
    assert r.path[-1, 2] == 1 and r.path[:, 2].max() == 2      # over the racks, then down
