"""VoxelGrid: read-only occupancy, the paper's cell numbering (eq. 1-2), world placement."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from antpath import InvalidParameterError, InvalidProblemError, VoxelGrid

shapes = st.tuples(st.integers(1, 6), st.integers(1, 6), st.integers(1, 5))


def occupancies(shape_strategy=shapes):
    return shape_strategy.flatmap(lambda s: arrays(bool, s))


# ------------------------------------------------------------------ construction
def test_occupancy_is_copied_and_read_only():
    occ = np.zeros((3, 4, 2), bool)
    g = VoxelGrid(occ)
    occ[0, 0, 0] = True                       # the caller's array is not shared
    assert not g.occupancy[0, 0, 0]
    with pytest.raises(ValueError):
        g.occupancy[1, 1, 1] = True           # and the grid's own array is frozen
    assert g.n_occupied == 0


def test_basic_properties_and_repr():
    occ = np.zeros((3, 4, 2), bool)
    occ[2, 3, 1] = occ[0, 1, 0] = True
    g = VoxelGrid(occ, cell_size=0.5, origin=(1, 2, 3), name="room")
    assert g.shape == (3, 4, 2)
    assert all(type(s) is int for s in g.shape)
    assert g.n_cells == 24
    assert g.n_occupied == 2
    assert g.cell_size == 0.5
    np.testing.assert_array_equal(g.origin, [1.0, 2.0, 3.0])
    assert "room" in repr(g) and "3x4x2" in repr(g) and "2 occupied" in repr(g)


def test_nonzero_numbers_count_as_occupied():
    g = VoxelGrid(np.array([[[0, 2]], [[1, 0]]]))
    assert g.occupancy.dtype == bool
    assert g.occupancy.tolist() == [[[False, True]], [[True, False]]]


@pytest.mark.parametrize("occ", [np.zeros((3, 3), bool), np.zeros((0, 3, 3), bool),
                                 np.zeros((2, 2, 2, 2), bool), True])
def test_rejects_non_3d_or_empty_occupancy(occ):
    with pytest.raises(InvalidParameterError, match="3D"):
        VoxelGrid(occ)


@pytest.mark.parametrize("cell_size", [0, -1.0, float("nan"), float("inf")])
def test_rejects_bad_cell_size(cell_size):
    with pytest.raises(InvalidParameterError, match="cell_size"):
        VoxelGrid(np.zeros((2, 2, 2)), cell_size=cell_size)


@pytest.mark.parametrize("origin", [(0, 0), (0, 0, 0, 0), (0, float("nan"), 0),
                                    (float("inf"), 0, 0)])
def test_rejects_bad_origin(origin):
    with pytest.raises(InvalidParameterError, match="origin"):
        VoxelGrid(np.zeros((2, 2, 2)), origin=origin)


@pytest.mark.parametrize("cell_size", ["wide", None])
def test_non_numeric_cell_size_is_an_antpath_error(cell_size):
    with pytest.raises(InvalidParameterError):
        VoxelGrid(np.zeros((2, 2, 2)), cell_size=cell_size)


def test_equality_compares_content_and_placement():
    occ = np.zeros((2, 3, 4), bool)
    occ[1, 2, 3] = True
    g = VoxelGrid(occ, cell_size=2.0, origin=(1, 1, 1))
    assert g == VoxelGrid(occ.copy(), cell_size=2.0, origin=(1, 1, 1), name="other")
    assert g != VoxelGrid(occ, cell_size=1.0, origin=(1, 1, 1))
    assert g != VoxelGrid(occ, cell_size=2.0, origin=(0, 1, 1))
    assert g != VoxelGrid(~occ, cell_size=2.0, origin=(1, 1, 1))
    assert g != VoxelGrid(np.zeros((3, 2, 4), bool), cell_size=2.0, origin=(1, 1, 1))
    assert g != "not a grid"
    with pytest.raises(TypeError):
        hash(g)


def test_with_occupancy_keeps_placement():
    g = VoxelGrid(np.zeros((2, 2, 2)), cell_size=0.25, origin=(5, 6, 7), name="a")
    h = g.with_occupancy(np.ones((3, 3, 3)))
    assert h.shape == (3, 3, 3) and h.n_occupied == 27
    assert h.cell_size == 0.25 and h.name == "a"
    np.testing.assert_array_equal(h.origin, g.origin)
    assert g.with_occupancy(g.occupancy, name="b").name == "b"
    assert g.n_occupied == 0


# ------------------------------------------------------------------ contains / is_free
def test_contains_and_is_free():
    occ = np.zeros((3, 2, 2), bool)
    occ[1, 1, 1] = True
    g = VoxelGrid(occ)
    assert g.contains((0, 0, 0)) and g.contains((2, 1, 1))
    for outside in [(-1, 0, 0), (3, 0, 0), (0, 2, 0), (0, 0, 2), (0, 0, -1)]:
        assert not g.contains(outside)
        assert not g.is_free(outside)
    assert not g.contains((0, 0)) and not g.contains((0, 0, 0, 0))
    assert g.is_free((0, 0, 0)) and g.is_free(np.array([2, 1, 1]))
    assert not g.is_free((1, 1, 1))


def test_contains_rejects_fractional_negative_index():
    g = VoxelGrid(np.zeros((2, 2, 2)))
    assert not g.contains((-0.5, 0, 0))


# ------------------------------------------------------------------ paper numbering
def test_paper_numbering_of_the_10x10x5_workspace():
    """Paper eq. 1-2: 500 cells numbered 1..500, x fastest, then y, then z."""
    g = VoxelGrid(np.zeros((10, 10, 5), bool))
    assert g.cell_to_number((0, 0, 0)) == 1
    assert g.cell_to_number((9, 0, 0)) == 10
    assert g.cell_to_number((0, 1, 0)) == 11
    assert g.cell_to_number((9, 9, 0)) == 100     # the last of the bottom layer (Fig. 1)
    assert g.cell_to_number((0, 0, 1)) == 101
    assert g.cell_to_number((9, 9, 4)) == 500
    # the paper's case endpoints
    assert g.number_to_cell(18) == (7, 1, 0)
    assert g.number_to_cell(163) == (2, 6, 1)
    assert g.number_to_cell(7) == (6, 0, 0)
    assert g.number_to_cell(92) == (1, 9, 0)
    # centres in cell units follow formula (1): index + 0.5
    assert g.number_to_center(1).tolist() == [0.5, 0.5, 0.5]
    assert g.number_to_center(500).tolist() == [9.5, 9.5, 4.5]
    assert g.number_to_center(163).tolist() == [2.5, 6.5, 1.5]


def test_numbering_follows_the_papers_formulas_verbatim():
    """Paper eq. 1 (number -> centre) and eq. 2 (centre -> number) for all 500 cells."""
    g = VoxelGrid(np.zeros((10, 10, 5), bool))
    for n in range(1, 501):
        x = (n - 1) % 10 + 0.5
        y = math.floor(((n - 0.1) % 100) / 10) + 0.5
        z = math.ceil(n / 100) - 0.5
        assert g.number_to_center(n).tolist() == [x, y, z]
        assert (z - 0.5) * 100 + (y - 0.5) * 10 + x + 0.5 == n
        assert g.cell_to_number((int(x), int(y), int(z))) == n


@given(shapes, st.data())
def test_numbering_round_trip(shape, data):
    g = VoxelGrid(np.zeros(shape, bool))
    n = data.draw(st.integers(1, g.n_cells))
    cell = g.number_to_cell(n)
    assert g.contains(cell)
    assert g.cell_to_number(cell) == n
    assert all(type(v) is int for v in cell)


def test_numbering_is_a_bijection_in_x_fastest_order():
    g = VoxelGrid(np.zeros((4, 3, 2), bool))
    cells = [g.number_to_cell(n) for n in range(1, g.n_cells + 1)]
    expected = [(x, y, z) for z in range(2) for y in range(3) for x in range(4)]
    assert cells == expected


@pytest.mark.parametrize("number", [0, -1, 25, 1.5, 3.0000001])
def test_number_out_of_range_or_fractional_is_rejected(number):
    g = VoxelGrid(np.zeros((4, 3, 2), bool))
    with pytest.raises(InvalidProblemError, match="out of range 1..24"):
        g.number_to_cell(number)


def test_number_accepts_integral_values_of_other_types():
    g = VoxelGrid(np.zeros((4, 3, 2), bool))
    assert g.number_to_cell(np.int64(5)) == g.number_to_cell(5.0) == (0, 1, 0)


@pytest.mark.parametrize("cell", [(4, 0, 0), (0, -1, 0), (0, 0, 2)])
def test_cell_to_number_outside_is_rejected(cell):
    g = VoxelGrid(np.zeros((4, 3, 2), bool))
    with pytest.raises(InvalidProblemError, match="outside the 4x3x2 grid"):
        g.cell_to_number(cell)


@given(occupancies())
def test_occupied_numbers_round_trip(occ):
    g = VoxelGrid(occ, cell_size=0.5, origin=(1, 2, 3))
    nums = g.occupied_numbers()
    assert nums.tolist() == sorted(nums.tolist())
    assert len(nums) == g.n_occupied
    assert all(g.occupancy[g.number_to_cell(int(n))] for n in nums)
    back = VoxelGrid.from_occupied_numbers(occ.shape, nums, cell_size=0.5, origin=(1, 2, 3))
    assert back == g


def test_from_occupied_numbers_by_hand():
    g = VoxelGrid.from_occupied_numbers((10, 10, 5), [1, 100, 101, 500], name="hand")
    assert g.name == "hand"
    assert g.n_occupied == 4
    assert g.occupancy[0, 0, 0] and g.occupancy[9, 9, 0]
    assert g.occupancy[0, 0, 1] and g.occupancy[9, 9, 4]
    assert VoxelGrid.from_occupied_numbers((2, 2, 2), []).n_occupied == 0


@pytest.mark.parametrize("bad", [0, 9, -3])
def test_from_occupied_numbers_rejects_out_of_range(bad):
    with pytest.raises(InvalidProblemError, match=f"cell number {bad} is out of range 1..8"):
        VoxelGrid.from_occupied_numbers((2, 2, 2), [1, bad])


@pytest.mark.parametrize("bad", [2.5, True])
def test_from_occupied_numbers_rejects_non_integers(bad):
    with pytest.raises(InvalidProblemError):
        VoxelGrid.from_occupied_numbers((2, 2, 2), [bad])


# ------------------------------------------------------------------ world metres
def test_cell_to_world_uses_origin_and_cell_size():
    g = VoxelGrid(np.zeros((4, 4, 4)), cell_size=0.5, origin=(10.0, -2.0, 1.0))
    assert g.cell_to_world((0, 0, 0)).tolist() == [10.25, -1.75, 1.25]
    assert g.cell_to_world([(3, 1, 2), (0, 0, 0)]).tolist() == [[11.75, -1.25, 2.25],
                                                                [10.25, -1.75, 1.25]]


def test_world_to_cell_by_hand():
    g = VoxelGrid(np.zeros((4, 4, 4)), cell_size=0.5, origin=(10.0, -2.0, 1.0))
    assert g.world_to_cell((10.0, -2.0, 1.0)).tolist() == [0, 0, 0]     # low corner
    assert g.world_to_cell((10.49, -1.51, 1.99)).tolist() == [0, 0, 1]
    assert g.world_to_cell((9.99, -2.0, 1.0)).tolist() == [-1, 0, 0]    # no bounds check


@settings(max_examples=50)
@given(shapes, st.floats(0.01, 100), st.lists(st.floats(-1e3, 1e3), min_size=3, max_size=3),
       st.data())
def test_world_and_cell_round_trip(shape, cell_size, origin, data):
    g = VoxelGrid(np.zeros(shape, bool), cell_size=cell_size, origin=origin)
    cells = np.array(data.draw(st.lists(
        st.tuples(*(st.integers(0, s - 1) for s in shape)), min_size=1, max_size=5)))
    world = g.cell_to_world(cells)
    assert world.shape == cells.shape
    np.testing.assert_array_equal(g.world_to_cell(world), cells)
