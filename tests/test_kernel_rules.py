"""The contract both colonies share: the run state's named slots, the MAX-MIN bounds and the
stop rule (one compiled definition each), and the one table of the 26 moves."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import antpath as ap
from antpath import _kernels
from antpath.colony.presets import preset
from antpath.colony.rules import MaxMinBounds, StopRule
from antpath.problem import MOVES
from antpath.tour.colony import TourColony

INT_SLOTS = ("BEST_LENGTH", "BEST_ITERATION", "SINCE_IMPROVED", "SINCE_RESET", "NEXT_STAMP",
             "BOUNDS_SET", "STOP_CODE", "ITERATIONS_DONE", "MOVES_MADE")
FLOAT_SLOTS = ("BEST_COST", "TAU_MIN", "TAU_MAX")


def test_every_slot_of_the_run_state_has_its_own_place_and_a_fresh_state_is_empty():
    state = _kernels.new_run_state()
    ints = [getattr(_kernels, name) for name in INT_SLOTS]
    floats = [getattr(_kernels, name) for name in FLOAT_SLOTS]
    assert sorted(ints) == list(range(state.ints.shape[0]))
    assert sorted(floats) == list(range(state.floats.shape[0]))
    assert [int(state.ints[s]) for s in ints] == [0, 0, 0, 0, 1, 0, 0, 0, 0]
    assert state.floats[_kernels.BEST_COST] == math.inf
    assert (state.floats[_kernels.TAU_MIN], state.floats[_kernels.TAU_MAX]) == (0.0, math.inf)


def test_the_run_state_names_what_a_run_reports():
    problem = ap.Problem(ap.VoxelGrid(np.zeros((6, 1, 1), bool)), (0, 0, 0), (5, 0, 0))
    seen = []
    original = _kernels.run_colony

    def keep(*args):
        out = original(*args)
        seen.append(out[2])
        return out

    _kernels.run_colony = keep
    try:
        r = preset("paper", ants=3, iterations=7, patience=4).solve(problem, seed=0)
    finally:
        _kernels.run_colony = original
    state = seen[-1]
    assert r.stats["stop_reason"] == "patience" == _kernels.STOP_REASONS[
        int(state.ints[_kernels.STOP_CODE])]
    assert int(state.ints[_kernels.ITERATIONS_DONE]) == r.stats["iterations"] == 5
    assert int(state.ints[_kernels.BEST_ITERATION]) == r.stats["best_iteration"] == 1
    assert int(state.ints[_kernels.SINCE_IMPROVED]) == 4
    assert int(state.ints[_kernels.BEST_LENGTH]) == len(r.path) == 6
    assert state.floats[_kernels.BEST_COST] == r.cost == 5.0
    assert int(state.ints[_kernels.MOVES_MADE]) == 5 * 3 * 5  # one way, 5 moves an ant
    assert int(state.ints[_kernels.NEXT_STAMP]) == 1 + 5 * 3
    b = MaxMinBounds()
    assert state.floats[_kernels.TAU_MAX] == b.tau_max(100.0, 0.3, 5.0)
    assert state.floats[_kernels.TAU_MIN] == b.tau_min(b.tau_max(100.0, 0.3, 5.0), 5)


@pytest.mark.parametrize("p_best, branching", [(0.05, 5.0), (0.5, 2.0), (0.999, 1.5)])
@pytest.mark.parametrize("n_moves", [0, 1, 4, 97])
def test_max_min_bounds_are_stutzle_and_hoos_formulas(p_best, branching, n_moves):
    b = MaxMinBounds(p_best=p_best, branching=branching)
    hi = b.tau_max(100.0, 0.3, 7.0)
    assert hi == _kernels.tau_max_of(100.0, 0.3, 7.0)
    assert hi == pytest.approx(100.0 / (0.7 * 7.0), rel=1e-15)
    root = p_best ** (1 / max(n_moves, 1))
    lo = b.tau_min(hi, n_moves)
    assert lo == _kernels.tau_min_of(hi, p_best, branching, n_moves)
    assert lo == pytest.approx(min(hi, hi * (1 - root) / ((branching - 1) * root)), rel=1e-14)
    assert lo <= hi


def test_the_stop_rule_answers_target_before_patience_and_the_time_limit_last():
    rule = StopRule(iterations=10, patience=3, target_cost=2.0, time_limit=1.0)
    target, patience = rule.compiled()
    assert (target, patience) == (2.0, 3)
    assert StopRule().compiled() == (-math.inf, 0)
    code = _kernels.stop_code
    assert code(2.0, 5, target, patience) == _kernels.STOP_TARGET_COST
    assert code(2.5, 3, target, patience) == _kernels.STOP_PATIENCE
    assert code(2.5, 2, target, patience) == _kernels.GO_ON
    assert code(1e9, 10**6, *StopRule().compiled()) == _kernels.GO_ON
    assert rule.reason(_kernels.STOP_TARGET_COST, 5.0) == "target_cost"
    assert rule.reason(_kernels.STOP_PATIENCE, 5.0) == "patience"
    assert rule.reason(_kernels.GO_ON, 1.0) == "time_limit"
    assert rule.reason(_kernels.GO_ON, 0.5) is None


def test_both_colonies_stop_by_the_same_patience():
    problem = ap.io.load_scene("lab")
    path = preset("paper", patience=6, iterations=500).solve(
        ap.Problem(problem.grid, *problem.pairs["case1"]), seed=2)
    assert path.stats["stop_reason"] == "patience"
    assert path.stats["iterations"] == path.stats["best_iteration"] + 6
    rng = np.random.default_rng(1)
    xy = rng.random((14, 2))
    d = np.sqrt(((xy[:, None] - xy[None]) ** 2).sum(-1))
    tour = TourColony().with_stop(iterations=500, patience=6).solve(d, seed=2)
    assert tour.stats["stop_reason"] == "patience"
    assert tour.stats["iterations"] == tour.stats["best_iteration"] + 6


def test_the_26_moves_are_one_table_dx_outermost():
    assert MOVES is _kernels.MOVES
    assert MOVES.tolist() == [list(d) for d in itertools.product((-1, 0, 1), repeat=3)
                              if d != (0, 0, 0)]
    from antpath._kernels import grid
    assert grid._MOVES is MOVES
