"""The space: per-map state built once and shared by every query; a map that changes in
place, with every planner answering on the new map as if it had been built fresh."""

from __future__ import annotations

import numpy as np
import pytest

from antpath import (
    AStar,
    CostModel,
    InvalidParameterError,
    InvalidProblemError,
    Problem,
    Space,
    VoxelGrid,
    preset,
    validate_path,
)
from antpath.colony.guidance import coarse_blocked
from antpath.colony.visibility import space_visibility


def random_grid(rng, shape=(9, 8, 4), density=0.25) -> VoxelGrid:
    return VoxelGrid(rng.random(shape) < density)


def free_cell(rng, grid: VoxelGrid):
    free = np.argwhere(~grid.occupancy)
    return tuple(int(v) for v in free[rng.integers(len(free))])


def test_queries_share_the_space_and_its_derived_state():
    g = VoxelGrid(np.zeros((6, 6, 3), bool))
    space = Space(g, cost=CostModel(climb_weight=2.0), corner="loose")
    a, b = Problem(space, (0, 0, 0), (5, 5, 2)), Problem(space, (1, 0, 0), (5, 0, 0))
    assert a.space is b.space and a.blocked is b.blocked and a.cost is space.cost
    assert a.corner == "loose" and a.tables.start != b.tables.start
    calls = []
    first = space.derived("x", lambda: calls.append(1) or object())
    assert space.derived("x", lambda: calls.append(1) or object()) is first and calls == [1]
    assert a.to_dict()["climb_weight"] == 2.0 and a.to_dict()["start"] == [0, 0, 0]
    # a colony's runs on two queries of one space share one legal-move cache
    preset("paper", iterations=3).solve(a, seed=0)
    mask = space.move_mask
    assert mask.any()
    preset("paper", iterations=3).solve(b, seed=0)
    assert space.move_mask is mask


def test_a_space_takes_its_rules_once():
    g = VoxelGrid(np.zeros((3, 3, 1), bool))
    with pytest.raises(InvalidParameterError, match="corner rule"):
        Space(g, corner="diagonal")
    with pytest.raises(InvalidParameterError, match="cost must be a CostModel"):
        Space(g, cost=1.0)
    with pytest.raises(InvalidParameterError, match="give cost and corner to Space"):
        Problem(Space(g), (0, 0, 0), (2, 2, 0), corner="loose")
    with pytest.raises(InvalidParameterError, match="grid must be a VoxelGrid"):
        Space(np.zeros((3, 3, 1), bool))


def test_update_reports_the_cells_that_changed_and_leaves_the_grid_alone():
    occ = np.zeros((5, 4, 2), bool)
    occ[2, 2, 0] = True
    g = VoxelGrid(occ)
    space = Space(g)
    changed = space.update(occupied=[(1, 1, 0), (2, 2, 0)], free=[(3, 3, 1)])
    assert changed.tolist() == [[1, 1, 0]] and space.version == 1   # the rest was so already
    assert space.update(occupied=[(1, 1, 0)]).shape == (0, 3) and space.version == 1
    assert not g.occupancy[1, 1, 0] and space.grid.occupancy[1, 1, 0]  # the grid is not touched
    assert space.grid is space.grid and space.grid.cell_size == g.cell_size
    assert not space.is_free((1, 1, 0)) and space.is_free((0, 0, 0))
    assert not space.is_free((5, 0, 0)) and not space.is_free((0, 0))
    assert space.blocked[space.to_flat((1, 1, 0))] == 1
    assert not g.padded_blocked()[space.to_flat((1, 1, 0))]
    assert space.update(free=[(2, 2, 0), (1, 1, 0)]).tolist() == [[1, 1, 0], [2, 2, 0]]
    both = space.update(occupied=[(4, 0, 0), (4, 1, 0)], free=[(4, 0, 0)])  # free wins
    assert both.tolist() == [[4, 1, 0]] and space.is_free((4, 0, 0))
    with pytest.raises(InvalidProblemError, match="occupied cell 5,0,0 is outside the 5x4x2"):
        space.update(occupied=[(5, 0, 0)])
    # a query made before the change sees the new map
    p = Problem(space, (0, 0, 0), (4, 3, 1))
    space.update(occupied=[(0, 1, 0)])
    assert p.tables.blocked[space.to_flat((0, 1, 0))] == 1


@pytest.mark.parametrize("corner", ["strict", "loose"])
def test_after_every_update_planners_answer_as_on_a_fresh_map(corner):
    """A* and the colonies on an updated space agree with a space built fresh from the same
    occupancy: same optimum, valid paths, never through a cell that became occupied (the
    legal-move cache is repaired around the change, derived fields rebuilt)."""
    rng = np.random.default_rng(7)
    cost = CostModel(climb_weight=1.5)
    g = random_grid(rng)
    space = Space(g, cost=cost, corner=corner)
    s, t = free_cell(rng, g), free_cell(rng, g)
    colonies = [preset("paper", iterations=4, ants=8), preset("guided", iterations=4, ants=8)]
    for step in range(12):
        live = Problem(space, s, t)
        fresh = Problem(Space(space.grid, cost=cost, corner=corner), s, t)
        want = AStar().solve(fresh)
        got = AStar().solve(live)
        assert got.status == want.status
        if want.solved:
            assert got.cost == pytest.approx(want.cost, abs=1e-9)
            validate_path(fresh, got.path, got.cost)
        for colony in colonies:
            r = colony.solve(live, seed=step)
            if r.solved:  # valid on the new map, never below the new optimum
                validate_path(fresh, r.path, r.cost)
                assert r.cost >= want.cost - 1e-9
        # change a few cells, never the endpoints
        cells = [free_cell(rng, space.grid) for _ in range(3)]
        cells = [c for c in cells if c not in (s, t)]
        opened = np.argwhere(space.grid.occupancy)[:2]
        space.update(occupied=cells, free=opened)


def test_derived_fields_follow_the_map():
    g = VoxelGrid(np.zeros((8, 8, 2), bool))
    space = Space(g)
    before = coarse_blocked(space, 2)
    assert not before.any()
    space.update(occupied=[(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0),
                           (0, 0, 1), (1, 0, 1), (0, 1, 1), (1, 1, 1)])
    after = coarse_blocked(space, 2)
    assert after[0, 0, 0] and after.sum() == 1
    # visibility depends on the shape only and is kept per (alpha, beta)
    v1 = space_visibility(space, 1.0, 2.0)
    assert space_visibility(space, 1.0, 2.0) is v1
    assert space_visibility(space, 1.0, 3.0) is not v1
