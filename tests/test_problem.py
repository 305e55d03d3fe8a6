"""Problem: endpoint validation, the corner rules and the kernel tables it precomputes."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from antpath import CostModel, InvalidParameterError, InvalidProblemError, Problem, VoxelGrid
from antpath.problem import MOVES
from graph_oracle import legal
from helpers import grid


# ------------------------------------------------------------------ validation
def test_stores_the_query():
    g = grid()
    c = CostModel(0.5, "abs")
    p = Problem(g, (0, 0, 0), np.array([3, 3, 2]), cost=c, corner="loose")
    assert p.grid is g and p.cost is c and p.corner == "loose"
    assert p.start == (0, 0, 0) and p.goal == (3, 3, 2)
    assert all(type(v) is int for v in p.start + p.goal)
    assert Problem(g, (0, 0, 0), (1, 1, 1)).cost == CostModel()
    assert Problem(g, (0, 0, 0), (1, 1, 1)).corner == "strict"


def test_to_dict_and_repr():
    g = VoxelGrid(np.zeros((4, 4, 3)), cell_size=0.5, name="room")
    p = Problem(g, (0, 0, 0), (3, 3, 2), cost=CostModel(2.0, "abs"), corner="loose")
    assert p.to_dict() == {"map": "room", "shape": [4, 4, 3], "cell_size": 0.5,
                           "origin": [0.0, 0.0, 0.0],
                           "start": [0, 0, 0], "goal": [3, 3, 2], "corner": "loose",
                           "climb_weight": 2.0, "climb": "abs"}
    assert "start=(0, 0, 0)" in repr(p) and "loose" in repr(p)


@pytest.mark.parametrize("which", ["start", "goal"])
@pytest.mark.parametrize("cell, message", [
    ((4, 0, 0), "outside the 4x4x3 grid"),
    ((0, -1, 0), "outside the 4x4x3 grid"),
    ((0, 0, 3), r"valid x 0..3, y 0..3, z 0..2"),
    ((1, 1, 1), r"cell number 22\) is inside an obstacle"),
    ((0, 0), "three integers"),
    ((0, 0, 0, 0), "three integers"),
    ((0.5, 0, 0), "three integers"),
    ((float("nan"), 0, 0), "three integers"),
    (None, "three integers"),
    (5, "three integers"),
    (("a", 0, 0), "three integers"),
])
def test_rejects_bad_endpoints(which, cell, message):
    g = grid(blocked=[(1, 1, 1)])
    ends = {"start": (0, 0, 0), "goal": (3, 3, 2)}
    ends[which] = cell
    with pytest.raises(InvalidProblemError, match=message) as err:
        Problem(g, ends["start"], ends["goal"])
    assert which in str(err.value)
    assert "\n" not in str(err.value)


def test_integral_floats_are_accepted_as_indices():
    p = Problem(grid(), (1.0, 2.0, 0.0), np.array([3, 3, 2], dtype=np.int32))
    assert p.start == (1, 2, 0) and p.goal == (3, 3, 2)


def test_a_string_is_not_a_cell():
    with pytest.raises(InvalidProblemError):
        Problem(grid(), "120", (0, 0, 0))


def test_rejects_bad_corner_rule_and_grid():
    with pytest.raises(InvalidParameterError, match="strict, loose"):
        Problem(grid(), (0, 0, 0), (1, 1, 1), corner="diagonal")
    with pytest.raises(InvalidParameterError, match="VoxelGrid"):
        Problem(np.zeros((4, 4, 3), bool), (0, 0, 0), (1, 1, 1))


def test_rejects_a_cost_that_is_not_a_cost_model():
    with pytest.raises(InvalidParameterError):
        Problem(grid(), (0, 0, 0), (1, 1, 1), cost={"climb_weight": 1.0})


def test_start_may_equal_goal():
    p = Problem(grid(), (2, 2, 2), (2, 2, 2))
    assert p.start == p.goal and p.start_flat == p.goal_flat


def test_does_not_modify_the_grid():
    g = grid(blocked=[(1, 1, 1)])
    before = g.occupancy.copy()
    Problem(g, (0, 0, 0), (3, 3, 2))
    np.testing.assert_array_equal(g.occupancy, before)
    assert not g.occupancy.flags.writeable


# ------------------------------------------------------------------ moves and corner rules
def test_the_26_moves():
    assert MOVES.shape == (26, 3)
    assert len({tuple(m) for m in MOVES}) == 26
    assert np.abs(MOVES).max() == 1 and not np.any(np.all(MOVES == 0, axis=1))


def test_corner_rule_by_hand_2d():
    # a block at (1, 0, 0) sits on the corner between (0, 0, 0) and (1, 1, 0)
    g = grid((2, 2, 1), blocked=[(1, 0, 0)])
    strict = Problem(g, (0, 0, 0), (1, 1, 0))
    loose = Problem(g, (0, 0, 0), (1, 1, 0), corner="loose")
    assert not strict.is_legal_move((0, 0, 0), (1, 1, 0))
    assert loose.is_legal_move((0, 0, 0), (1, 1, 0))
    for p in (strict, loose):
        assert p.is_legal_move((0, 0, 0), (0, 1, 0))
        assert not p.is_legal_move((0, 0, 0), (1, 0, 0))    # into the block
        assert not p.is_legal_move((0, 0, 0), (0, 0, 0))    # not a move
        assert not p.is_legal_move((0, 0, 0), (0, 2, 0))    # not a neighbour
        assert not p.is_legal_move((0, 1, 0), (-1, 1, 0))   # leaves the grid


def test_corner_rule_by_hand_3d_needs_all_eight_cells():
    corner_cells = [c for c in itertools.product((0, 1), repeat=3)
                    if c not in ((0, 0, 0), (1, 1, 1))]
    for blocked in corner_cells:
        g = grid((2, 2, 2), blocked=[blocked])
        assert not Problem(g, (0, 0, 0), (1, 1, 1)).is_legal_move((0, 0, 0), (1, 1, 1))
        assert Problem(g, (0, 0, 0), (1, 1, 1), corner="loose").is_legal_move(
            (0, 0, 0), (1, 1, 1))
    g = grid((2, 2, 2))
    assert Problem(g, (0, 0, 0), (1, 1, 1)).is_legal_move((0, 0, 0), (1, 1, 1))


@pytest.mark.parametrize("corner", ["strict", "loose"])
def test_no_legal_move_starts_inside_an_obstacle(corner):
    g = grid((3, 3, 3), blocked=[(0, 0, 0)])
    p = Problem(g, (1, 1, 1), (2, 2, 2), corner=corner)
    assert not p.is_legal_move((0, 0, 0), (1, 0, 0))


occupancy_small = st.tuples(st.integers(1, 4), st.integers(1, 4), st.integers(1, 3)).flatmap(
    lambda s: arrays(bool, s, elements=st.booleans()))


def _kernel_legal(p, a, d_index):
    """Legality of move ``d_index`` from ``a`` as the kernels see it, from the tables."""
    src = p.to_flat(a)
    if p.blocked[src + p.move_offsets[d_index]]:
        return False
    return all(not p.blocked[src + p.check_offsets[d_index, c]]
               for c in range(p.check_counts[d_index]))


@settings(max_examples=60, deadline=None)
@given(occupancy_small, st.sampled_from(["strict", "loose"]))
def test_tables_python_rule_and_oracle_agree(occ, corner):
    """The kernel tables, ``is_legal_move`` and the oracle's definition give one rule."""
    occ = occ.copy()
    occ[0, 0, 0] = False
    g = VoxelGrid(occ)
    p = Problem(g, (0, 0, 0), (0, 0, 0), corner=corner)
    for a in np.ndindex(occ.shape):
        if occ[a]:
            continue
        for i, d in enumerate(MOVES):
            b = tuple(int(v) for v in np.add(a, d))
            expected = legal(occ, a, b, corner)
            assert p.is_legal_move(a, b) == expected, (a, b)
            assert _kernel_legal(p, a, i) == expected, (a, b)
            if g.is_free(b):     # the box of a move is the box of its reverse
                assert p.is_legal_move(b, a) == expected


# ------------------------------------------------------------------ kernel tables
def test_flat_layout_round_trip_and_blocked_border():
    g = grid((3, 4, 2), blocked=[(2, 3, 1)])
    p = Problem(g, (0, 0, 0), (1, 1, 1))
    assert p.padded_shape == (5, 6, 4)
    assert p.blocked.dtype == np.uint8 and p.blocked.size == 5 * 6 * 4
    cells = np.array(list(np.ndindex(g.shape)))
    flats = np.array([p.to_flat(c) for c in cells])
    assert len(set(flats.tolist())) == len(cells)
    np.testing.assert_array_equal(p.from_flat(flats), cells)
    np.testing.assert_array_equal(p.blocked[flats], g.occupancy[tuple(cells.T)])
    # every padded cell that is not a grid cell is blocked
    border = np.setdiff1d(np.arange(p.blocked.size), flats)
    assert np.all(p.blocked[border] == 1)
    assert p.from_flat(p.start_flat).tolist() == [0, 0, 0]
    assert p.from_flat(p.goal_flat).tolist() == [1, 1, 1]


def test_check_counts_follow_the_corner_rule():
    g = grid()
    strict = Problem(g, (0, 0, 0), (1, 1, 1))
    loose = Problem(g, (0, 0, 0), (1, 1, 1), corner="loose")
    axes = np.abs(MOVES).sum(axis=1)
    np.testing.assert_array_equal(strict.check_counts, 2 ** axes - 1)   # 1, 3 or 7 cells
    np.testing.assert_array_equal(loose.check_counts, np.ones(26))
    np.testing.assert_array_equal(strict.move_offsets, MOVES @ strict.strides)


@pytest.mark.parametrize("k, mode, cs", [(1.0, "ascent", 1.0), (0.0, "abs", 2.0),
                                         (3.0, "abs", 0.5)])
def test_move_costs_match_the_cost_model(k, mode, cs):
    g = VoxelGrid(np.zeros((3, 3, 3)), cell_size=cs)
    p = Problem(g, (0, 0, 0), (1, 1, 1), cost=CostModel(k, mode))
    np.testing.assert_allclose(p.move_costs, p.cost.edge_costs(MOVES, cs), rtol=1e-15)
    for d, length, climb in zip(MOVES, p.move_lengths, p.move_climbs, strict=True):
        assert length == pytest.approx(math.sqrt((d * d).sum()) * cs)
        assert climb == pytest.approx((max(d[2], 0) if mode == "ascent" else abs(d[2])) * cs)
