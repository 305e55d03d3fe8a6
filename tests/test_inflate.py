"""Inflation: after inflating by r every free cell is at least r from every original obstacle.

The distance checked is exactly the one :mod:`antpath.inflate` documents: Euclidean distance
from a free cell's centre (``measure="centre"``) or from any point of its cube
(``measure="cell"``) to the nearest point of an originally occupied closed cube.  The oracle
(inflate_oracle.py) computes it from that definition by brute force over every pair of
cells, with the nearest point of a box found by clamping, sharing no code with the module.
The command line's clearance options are tested in cli/test_plan_options.py.
"""

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from antpath import InvalidParameterError, VoxelGrid
from antpath.inflate import distance_to_obstacles, inflate
from inflate_oracle import oracle_distance, oracle_distance_sq, oracle_inflate

grids = arrays(bool, st.tuples(st.integers(1, 6), st.integers(1, 6), st.integers(1, 4)),
               elements=st.booleans().map(lambda b: b and True) | st.just(False))


@settings(max_examples=60, deadline=None)
@given(occ=grids, r=st.floats(0.0, 3.0), cell=st.sampled_from([0.5, 1.0, 0.3]),
       measure=st.sampled_from(["centre", "cell"]))
def test_inflation_matches_the_definition(occ, r, cell, measure):
    g = VoxelGrid(occ, cell_size=cell)
    inflated = inflate(g, r, measure=measure)
    expected = oracle_inflate(occ, r, cell, measure)
    assert np.array_equal(inflated.occupancy, expected)
    # the guarantee itself: every free cell is >= r from every originally occupied cube
    for c in zip(*np.nonzero(~inflated.occupancy), strict=True):
        for o in zip(*np.nonzero(occ), strict=True):
            assert oracle_distance_sq(c, o, cell, measure) >= Fraction(r) ** 2


@settings(max_examples=40, deadline=None)
@given(occ=grids, measure=st.sampled_from(["centre", "cell"]), data=st.data())
def test_distance_to_obstacles_is_exact(occ, measure, data):
    g = VoxelGrid(occ, cell_size=0.5)
    cell = tuple(data.draw(st.integers(0, n - 1)) for n in occ.shape)
    got = distance_to_obstacles(g, cell, measure=measure)
    occupied = list(zip(*np.nonzero(occ), strict=True))
    if not occupied:
        assert got == math.inf
    else:
        want = min(oracle_distance(cell, o, 0.5, measure) for o in occupied)
        assert got == pytest.approx(want, abs=1e-12)


def test_worked_example_in_one_dimension():
    occ = np.zeros((9, 1, 1), bool)
    occ[4] = True
    g = VoxelGrid(occ, cell_size=2.0)
    row = lambda grid: grid.occupancy[:, 0, 0].astype(int).tolist()  # noqa: E731
    # centre of cell 3 is 1 m from the obstacle's face, cell 2's centre 3 m
    assert row(inflate(g, 1.0)) == [0, 0, 0, 0, 1, 0, 0, 0, 0]
    assert row(inflate(g, 1.01)) == [0, 0, 0, 1, 1, 1, 0, 0, 0]
    assert row(inflate(g, 0.5, margin=2.6)) == [0, 0, 1, 1, 1, 1, 1, 0, 0]
    # whole cells: the neighbour touches the obstacle (0 m), the next is 2 m away
    assert row(inflate(g, 0.1, measure="cell")) == [0, 0, 0, 1, 1, 1, 0, 0, 0]
    assert row(inflate(g, 2.0, measure="cell")) == [0, 0, 0, 1, 1, 1, 0, 0, 0]
    assert row(inflate(g, 2.01, measure="cell")) == [0, 0, 1, 1, 1, 1, 1, 0, 0]


def test_diagonal_uses_the_nearest_point_of_the_cube():
    occ = np.zeros((3, 3, 3), bool)
    occ[1, 1, 1] = True
    g = VoxelGrid(occ)
    # the corner cell's centre is sqrt(3)/2 from the cube's corner, the face neighbour 0.5
    assert distance_to_obstacles(g, (0, 0, 0)) == pytest.approx(math.sqrt(3) / 2)
    assert inflate(g, 0.86).n_occupied == 27 - 8
    assert inflate(g, 0.87).n_occupied == 27


def test_placement_is_kept_and_input_untouched():
    occ = np.zeros((4, 4, 2), bool)
    occ[0, 0, 0] = True
    g = VoxelGrid(occ, cell_size=0.25, origin=(1, 2, 3), name="room")
    out = inflate(g, 0.3)
    assert out.cell_size == 0.25 and np.array_equal(out.origin, g.origin) and out.name == "room"
    assert g.n_occupied == 1 and out.n_occupied > 1
    assert inflate(g, 0.0) is g


def test_ties_are_decided_exactly():
    # cell 0.3 m: the neighbour's centre is 0.15 m from the cube, the diagonal one
    # sqrt(2)·0.15 m; a clearance equal to the float nearest each distance blocks the cell
    # iff the exact distance is below it
    occ = np.zeros((3, 3, 1), bool)
    occ[0, 0, 0] = True
    for cs in (0.3, 1.0, 0.1, 0.7):
        g = VoxelGrid(occ, cell_size=cs)
        for cell in [(1, 0, 0), (1, 1, 0), (2, 1, 0), (2, 2, 0)]:
            exact = oracle_distance_sq(cell, (0, 0, 0), cs, "centre")
            r = math.sqrt(exact)
            for clearance in (r, math.nextafter(r, 0), math.nextafter(r, 9)):
                want = exact < Fraction(clearance) ** 2
                assert bool(inflate(g, clearance).occupancy[cell]) == want, (cs, cell)


def test_inflation_guarantee_holds_exactly_at_a_rounding_tie():
    occ = np.zeros((3, 3, 1), bool)
    occ[0, 0, 0] = True
    c = math.sqrt(0.5)
    assert Fraction(1, 2) < Fraction(c) ** 2  # the exact centre distance is below c
    assert inflate(VoxelGrid(occ), c).occupancy[1, 1, 0]


def test_inflation_guarantee_with_cell_size_and_origin_exact_oracle():
    rng = np.random.default_rng(45)
    for _ in range(10):
        occ = rng.random((6, 5, 4)) < 0.08
        cs = 0.25
        g = VoxelGrid(occ, cell_size=cs, origin=(-1.3, 2.0, 0.7))
        r = float(rng.choice([0.2, 0.3, 0.55, 0.8]))
        for measure in ("centre", "cell"):
            inf = inflate(g, r, measure=measure)
            assert inf.cell_size == g.cell_size and np.array_equal(inf.origin, g.origin)
            occ_cells = np.argwhere(occ)
            for cell in np.argwhere(~inf.occupancy):
                k = np.abs(occ_cells - cell)
                gap = np.where(k > 0, k - 0.5, 0.0) if measure == "centre" else \
                    np.maximum(k - 1.0, 0.0)
                d2 = min(sum(Fraction(float(v)) ** 2 for v in row) for row in gap) \
                    if len(gap) else math.inf
                assert d2 * Fraction(cs) ** 2 >= Fraction(r) ** 2


def test_a_huge_clearance_blocks_everything_and_an_overflowing_one_is_refused():
    occ = np.zeros((5, 4, 3), bool)
    occ[2, 1, 1] = True
    g = VoxelGrid(occ, cell_size=1e-3)
    assert inflate(g, 1e306).n_occupied == occ.size  # 1e309 cells: reach capped at the grid
    with pytest.raises(InvalidParameterError, match="overflows"):
        inflate(g, 1e308, margin=1e308)


@pytest.mark.parametrize("kwargs", [dict(radius=-1), dict(radius=float("nan")),
                                    dict(radius=1, margin=-0.1),
                                    dict(radius=1, measure="surface")])
def test_bad_parameters(kwargs):
    g = VoxelGrid(np.ones((2, 2, 2), bool))
    with pytest.raises(InvalidParameterError):
        inflate(g, **kwargs)
