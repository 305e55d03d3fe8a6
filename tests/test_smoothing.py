"""Smoothing: endpoints kept, never longer, never touching an occupied (inflated) cube.

Collision is judged here by an independent exact test: a segment meets a closed cube iff the
slab intervals of the segment parameter intersect, computed in exact rational arithmetic
(``fractions.Fraction``) for every occupied cell near the segment -- no voxel traversal
(:mod:`segment_oracle`).
"""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from antpath import AStar, InvalidParameterError, Problem, VoxelGrid
from antpath.inflate import inflate
from antpath.smoothing import (
    segment_cells,
    segment_is_free,
    shortcut,
    smooth,
    spline,
)
from segment_oracle import cells_touched, polyline_is_free


def to_index(grid: VoxelGrid, pts_m):
    """World metres -> index units with cell centres at integers (exact for cell 1, origin 0)."""
    assert grid.cell_size == 1.0 and not grid.origin.any()
    return [tuple(float(v) - 0.5 for v in p) for p in np.asarray(pts_m)]


# ------------------------------------------------------------------ traversal
small = st.integers(-4, 4)
cells3 = st.tuples(small, small, small)


@settings(max_examples=200, deadline=None)
@given(a=cells3, b=cells3)
def test_traversal_is_exactly_the_set_of_touched_cubes(a, b):
    got = segment_cells(a, b)
    assert len(got) == len(set(got))
    assert set(got) == cells_touched(a, b)
    assert got[0] == tuple(a) and got[-1] == tuple(b)


def test_traversal_worked_examples():
    assert segment_cells((0, 0, 0), (2, 0, 0)) == [(0, 0, 0), (1, 0, 0), (2, 0, 0)]
    # through an edge: both side cells are touched
    assert set(segment_cells((0, 0, 0), (1, 1, 0))) == {(0, 0, 0), (1, 0, 0), (0, 1, 0),
                                                        (1, 1, 0)}
    # through a corner: all 8 cells of the box
    assert len(segment_cells((0, 0, 0), (1, 1, 1))) == 8
    # two corners on the main diagonal: the start cell plus 7 new cells at each corner
    assert len(segment_cells((0, 0, 0), (2, 2, 2))) == 15
    occ = np.zeros((3, 3, 1), bool)
    occ[1, 0, 0] = True
    assert not segment_is_free(occ, (0, 0, 0), (1, 1, 0))  # grazes the occupied edge
    assert segment_is_free(occ, (0, 1, 0), (2, 1, 0))
    assert not segment_is_free(occ, (0, 0, 0), (0, 3, 0))  # leaves the grid


# ------------------------------------------------------------------ shortcut
def corridor():
    """An L-shaped room: a wall along x = 2 with a door at y = 4."""
    occ = np.zeros((5, 6, 1), bool)
    occ[2, :4, 0] = True
    return VoxelGrid(occ, name="L")


def test_shortcut_worked_example():
    g = corridor()
    r = AStar().solve(Problem(g, (0, 0, 0), (4, 0, 0)))
    s = shortcut(r)
    cells = [tuple(int(v) for v in c) for c in g.world_to_cell(s.waypoints_m)]
    # the corners of the wall's end: cells (1,4) and (3,4) are where the line of sight breaks
    assert cells[0] == (0, 0, 0) and cells[-1] == (4, 0, 0)
    assert cells == [(0, 0, 0), (1, 4, 0), (3, 4, 0), (4, 0, 0)]
    assert s.length == pytest.approx(2 * math.sqrt(17) + 2)
    assert s.length < s.length_before and s.climb == 0.0
    assert r.path.shape[0] == s.stats["waypoints_before"]  # the result is untouched


def random_problem(data, shape=(7, 7, 3), density=0.3, corner="strict", radius=0.0):
    occ = data.draw(st.lists(st.booleans(), min_size=int(np.prod(shape)),
                             max_size=int(np.prod(shape))).map(
        lambda v: np.array(v).reshape(shape)), label="occ")
    rng = np.random.default_rng(data.draw(st.integers(0, 2**16), label="seed"))
    occ = occ & (rng.random(shape) < density / 0.5)
    grid = inflate(VoxelGrid(occ), radius) if radius else VoxelGrid(occ)
    free = np.argwhere(~grid.occupancy)
    assume(len(free) >= 2)
    i, j = data.draw(st.tuples(st.integers(0, len(free) - 1), st.integers(0, len(free) - 1)))
    assume(i != j)
    r = AStar().solve(Problem(grid, free[i], free[j], corner=corner))
    assume(r.solved)
    return grid, r


@settings(max_examples=40, deadline=None)
@given(data=st.data(), radius=st.sampled_from([0.0, 0.0, 0.6]))
def test_shortcut_properties(data, radius):
    grid, r = random_problem(data, radius=radius)
    s = shortcut(r)
    pts = s.waypoints_m
    assert np.array_equal(pts[0], r.path_m[0]) and np.array_equal(pts[-1], r.path_m[-1])
    assert s.length <= s.length_before + 1e-9
    assert s.climb <= s.climb_before + 1e-9 and s.cost <= s.cost_before + 1e-9
    assert s.length_before == pytest.approx(r.length)
    assert polyline_is_free(grid.occupancy, to_index(grid, pts))


@settings(max_examples=25, deadline=None)
@given(data=st.data(), radius=st.sampled_from([0.0, 0.6]))
def test_spline_properties(data, radius):
    grid, r = random_problem(data, radius=radius)
    s = spline(r)
    pts = s.waypoints_m
    assert np.array_equal(pts[0], r.path_m[0]) and np.array_equal(pts[-1], r.path_m[-1])
    assert polyline_is_free(grid.occupancy, to_index(grid, pts))
    chords = np.sqrt((np.diff(pts, axis=0) ** 2).sum(axis=1))
    assert chords.max() <= grid.cell_size  # the fine step
    assert s.length_before == pytest.approx(r.length)
    assert s.length <= s.length_before + 1e-9  # never longer than the planner's cell path


def test_spline_around_a_single_corner_is_tightened_to_the_cell_path():
    # the diagonal through the blocked corner is refused, so the shortcut is the cell path
    # itself (2 m); any curve through its turning point is longer, so it is straightened
    occ = np.zeros((4, 4, 1), bool)
    occ[1, 2, 0] = True
    r = AStar().solve(Problem(VoxelGrid(occ), (1, 1, 0), (2, 2, 0)))
    s = spline(r)
    assert s.length_before == pytest.approx(2.0) and s.length == pytest.approx(2.0)
    assert s.stats["tightened_intervals"] == 2
    assert polyline_is_free(occ, to_index(VoxelGrid(occ), s.waypoints_m))


def test_spline_never_lengthens_the_cell_path():
    occ = np.zeros((4, 4, 1), bool)
    occ[1, 2, 0] = True
    r = AStar().solve(Problem(VoxelGrid(occ), (1, 1, 0), (2, 2, 0)))
    assert r.length == pytest.approx(2.0)
    s = spline(r)
    assert s.length <= s.length_before + 1e-9


def test_spline_is_curvature_continuous_where_no_fallback():
    g = corridor()
    r = AStar().solve(Problem(g, (0, 0, 0), (4, 0, 0)))
    s = spline(r, step=0.05)
    assert s.stats["fallback_intervals"] == 0
    # second differences of evenly-timed samples change smoothly: no kinks
    p = s.waypoints_m
    turn = np.linalg.norm(np.diff(p, 2, axis=0), axis=1)
    assert turn.max() < 0.01
    assert polyline_is_free(g.occupancy, to_index(g, p))


def test_spline_falls_back_to_the_shortcut_where_it_would_collide():
    # around a wall's end: the curve through the corner cell swings into the wall
    occ = np.zeros((9, 5, 1), bool)
    occ[3, :4, 0] = True
    occ[3:, 3, 0] = True
    g = VoxelGrid(occ)
    r = AStar().solve(Problem(g, (0, 0, 0), (8, 4, 0)))
    s = spline(r, max_rounds=0)
    assert polyline_is_free(g.occupancy, to_index(g, s.waypoints_m))
    assert s.stats["fallback_intervals"] > 0
    s2 = spline(r)
    assert polyline_is_free(g.occupancy, to_index(g, s2.waypoints_m))


def test_loose_corner_moves_are_kept_when_no_line_of_sight():
    occ = np.zeros((2, 2, 1), bool)
    occ[1, 0, 0] = occ[0, 1, 0] = True
    g = VoxelGrid(occ)
    r = AStar().solve(Problem(g, (0, 0, 0), (1, 1, 0), corner="loose"))
    s = shortcut(r)
    assert s.waypoints_m.tolist() == r.path_m.tolist()


def test_shortcut_refuses_a_diagonal_gap_under_the_strict_rule():
    # two cubes meeting at an edge: the straight line through their shared edge is blocked
    occ = np.zeros((3, 3, 1), bool)
    occ[1, 0, 0] = occ[0, 1, 0] = True
    occ[2, 1, 0] = True
    g = VoxelGrid(occ)
    r = AStar().solve(Problem(g, (1, 1, 0), (2, 2, 0)))
    s = shortcut(r)
    idx = [tuple(v) for v in (s.waypoints_m - 0.5).tolist()]
    assert polyline_is_free(occ, idx)


def test_smoothing_with_cell_size_and_origin_never_touches_an_obstacle():
    rng = np.random.default_rng(4505)
    cs, origin = 0.1, np.array([-0.35, 1.7, 0.05])
    checked = 0
    for _ in range(12):
        occ = rng.random((7, 6, 3)) < 0.22
        occ[0, 0, 0] = occ[6, 5, 2] = False
        g = VoxelGrid(occ, cell_size=cs, origin=origin)
        r = AStar().solve(Problem(g, (0, 0, 0), (6, 5, 2)))
        if not r.solved:
            continue
        checked += 1
        for s in (shortcut(r), spline(r)):
            pts = s.waypoints_m
            assert np.array_equal(pts[0], r.path_m[0])
            assert np.array_equal(pts[-1], r.path_m[-1])
            idx = [tuple(v) for v in ((pts - origin) / cs - 0.5).tolist()]
            assert polyline_is_free(occ, idx)
        assert shortcut(r).length <= r.length + 1e-12
    assert checked >= 3


def test_smooth_dispatch_and_errors():
    g = corridor()
    r = AStar().solve(Problem(g, (0, 0, 0), (4, 0, 0)))
    assert smooth(r, "none").waypoints_m.tolist() == r.path_m.tolist()
    assert smooth(r, "shortcut").method == "shortcut"
    with pytest.raises(InvalidParameterError):
        smooth(r, "bezier")
    with pytest.raises(InvalidParameterError):
        spline(r, step=2.0)
    blocked = np.zeros((5, 6, 1), bool)
    blocked[2, :, 0] = True
    nopath = AStar().solve(Problem(VoxelGrid(blocked), (0, 0, 0), (4, 0, 0)))
    assert not nopath.solved
    with pytest.raises(InvalidParameterError, match="solved"):
        shortcut(nopath)
    d = shortcut(r).to_dict()
    assert set(d) >= {"waypoints_m", "length", "climb", "length_before", "climb_before"}


def test_cli_spline(tmp_path):
    import json

    from antpath.cli import main

    out = tmp_path / "r.json"
    rc = main(["plan", "lab", "--pair", "case2", "--planner", "astar", "--smooth", "spline",
               "--export", str(tmp_path / "w.npy"), "--out", str(out), "-q"])
    assert rc == 0
    data = json.loads(out.read_text())
    sm = data["stats"]["smoothing"]
    assert sm["method"] == "spline" and sm["length_before"] == pytest.approx(data["length"])
    w = np.load(tmp_path / "w.npy")
    assert np.allclose(w, sm["waypoints_m"])
    from antpath.io import scenes
    lab = scenes.get("lab").grid
    assert polyline_is_free(lab.occupancy, to_index(lab, w))
