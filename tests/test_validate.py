"""validate_path: the independent check that every returned path obeys its problem."""

import math

import numpy as np
import pytest

from antpath import AntpathError, CostModel, PathInvalid, Problem, VoxelGrid, validate_path

R2 = math.sqrt(2)


@pytest.fixture
def problem():
    # 3x3x2 room, one block at (1, 0, 0) guarding the corner between (0,0,0) and (1,1,0)
    occ = np.zeros((3, 3, 2), bool)
    occ[1, 0, 0] = True
    return Problem(VoxelGrid(occ), (0, 0, 0), (2, 2, 1), cost=CostModel(2.0))


GOOD = [(0, 0, 0), (0, 1, 0), (1, 2, 0), (2, 2, 1)]      # 1 + sqrt2 + sqrt2 (+ k*1)


def test_valid_path_returns_its_cost(problem):
    expected = 1 + R2 + R2 + 2.0 * 1
    assert validate_path(problem, GOOD) == pytest.approx(expected, rel=1e-12)
    assert validate_path(problem, np.array(GOOD), expected) == pytest.approx(expected)
    # a revisit is legal, only wasteful
    assert validate_path(problem, GOOD[:2] + [(0, 0, 0)] + GOOD[1:]) == pytest.approx(
        expected + 2)


def test_cost_uses_cell_size_and_climb_mode():
    g = VoxelGrid(np.zeros((1, 1, 3)), cell_size=0.5)
    up_down = [(0, 0, 0), (0, 0, 1), (0, 0, 2), (0, 0, 1), (0, 0, 0)]
    asc = Problem(g, (0, 0, 0), (0, 0, 0), cost=CostModel(3.0, "ascent"))
    ab = Problem(g, (0, 0, 0), (0, 0, 0), cost=CostModel(3.0, "abs"))
    assert validate_path(asc, up_down) == pytest.approx(4 * 0.5 + 3.0 * 1.0)
    assert validate_path(ab, up_down) == pytest.approx(4 * 0.5 + 3.0 * 2.0)


@pytest.mark.parametrize("path, message", [
    ([], "empty path"),
    ([(0, 1, 0), (1, 2, 0), (2, 2, 1)], "not at the start"),
    ([(0, 0, 0), (0, 1, 0), (1, 2, 0)], "not at the goal"),
    ([(0, 0, 0), (0, 1, 0), (2, 2, 1)], r"step 2: \(0, 1, 0\) -> \(2, 2, 1\) is not a move"),
    ([(0, 0, 0), (0, 0, 0), (0, 1, 0), (1, 2, 0), (2, 2, 1)], "step 1: .* is not a move"),
    ([(0, 0, 0), (1, 0, 0), (2, 1, 0), (2, 2, 1)], r"step 1: cell \(1, 0, 0\) is occupied"),
    ([(0, 0, 0), (0, 1, 0), (-1, 2, 0), (0, 2, 0), (1, 2, 0), (2, 2, 1)],
     r"step 2: cell \(-1, 2, 0\) is occupied or outside"),
    ([(0, 0, 0), (1, 1, 0), (2, 2, 1)], r"step 1: .* cuts the occupied cell \(1, 0, 0\)"),
])
def test_broken_rules_are_named(problem, path, message):
    with pytest.raises(PathInvalid, match=message):
        validate_path(problem, path)


def test_corner_cut_is_legal_under_the_loose_rule(problem):
    loose = Problem(problem.grid, problem.start, problem.goal, cost=problem.cost,
                    corner="loose")
    assert validate_path(loose, [(0, 0, 0), (1, 1, 0), (2, 2, 1)]) == pytest.approx(
        R2 + math.sqrt(3) + 2.0)


def test_reported_cost_must_match(problem):
    true = validate_path(problem, GOOD)
    validate_path(problem, GOOD, true * (1 + 1e-12))
    for wrong in (true + 1e-6, true - 1, 0.0, float("nan"), float("inf")):
        with pytest.raises(PathInvalid, match="reported cost"):
            validate_path(problem, GOOD, wrong)
    # the tolerance is adjustable
    validate_path(problem, GOOD, true + 1e-6, rel_tol=1e-3)


def test_path_invalid_is_a_bug_report_not_bad_input():
    assert issubclass(PathInvalid, AssertionError)
    assert not issubclass(PathInvalid, AntpathError)


def test_fractional_cells_are_rejected(problem):
    with pytest.raises(PathInvalid):
        validate_path(problem, [(0, 0, 0), (0.6, 1, 0), (1, 2, 0), (2, 2, 1)])
