"""D* Lite against A* from scratch: after every change of the known map and every move of
the start, its plan costs what A* finds on the same map (to 1e-9) and is a valid path."""

from __future__ import annotations

import math

import numpy as np
import pytest

from antpath import AStar, CostModel, VoxelGrid, validate_path
from antpath.fly import DStarLite, KnownMap, RepeatedAStar
from graph_oracle import distances_to

SHAPES = [(6, 6, 3), (5, 5, 5), (8, 4, 2), (4, 4, 4), (7, 7, 1)]


def _free_cell(rng, occ, avoid=()):
    free = np.argwhere(~occ)
    free = [tuple(int(v) for v in c) for c in free if tuple(c) not in avoid]
    return free[rng.integers(len(free))] if free else None


def _check_state(dstar) -> int:
    """The invariants the plan's trace relies on, over every slot of the D* state: the
    hash table finds each slot's cell; rhs is inf exactly when no move is recorded; else
    rhs = c(s, via) + g(via) with the move legal on the known map now and rhs no more than
    any other successor's c + g (rhs is the minimum of its definition)."""
    st, known = dstar._state, dstar.known
    tables = known.tables(known.start)
    n = int(st.ints[6])
    slot = dict(zip(st.cell[:n].tolist(), range(n), strict=True))
    keys = st.hkeys[st.hkeys != 0] - 1
    assert sorted(keys.tolist()) == sorted(slot)
    blocked = tables.blocked
    goal = int(st.ints[3])
    for j in range(n):
        s, rhs, via = int(st.cell[j]), st.rhs[j], int(st.via[j])
        if s == goal:
            assert rhs == 0.0
            continue
        best = math.inf
        for d in range(26):
            v = s + int(tables.move_offsets[d])
            legal = not blocked[s] and not any(
                blocked[s + int(o)] for o in tables.check_offsets[d, :tables.check_counts[d]])
            if legal and v in slot:
                best = min(best, st.qcost[d] + st.g[slot[v]])
        assert rhs == best, (s, rhs, best)
        if rhs == math.inf:
            assert via == -1
        else:
            v = s + int(tables.move_offsets[via])
            assert st.qcost[via] + st.g[slot[v]] == rhs
    return n


def _sequence(seed: int, *, oracle: bool = False, steps: int = 8, state: bool = False):
    """One random change sequence: a map, a query, then ``steps`` rounds of (move the start
    along the plan or jump it, flip some cells), D* Lite checked after each round."""
    rng = np.random.default_rng(seed)
    shape = SHAPES[seed % len(SHAPES)]
    corner = ("strict", "loose")[seed // len(SHAPES) % 2]
    k = (0.0, 1.0, 2.5)[seed // (2 * len(SHAPES)) % 3]
    climb = ("ascent", "abs")[seed // (6 * len(SHAPES)) % 2]
    occ = rng.random(shape) < rng.uniform(0.1, 0.4)
    start = _free_cell(rng, occ)
    goal = _free_cell(rng, occ, avoid={start})
    if start is None or goal is None:
        return 0
    cost = CostModel(climb_weight=k, climb=climb)
    known = KnownMap(VoxelGrid(occ), start, goal, prior=occ, cost=cost, corner=corner)
    # every third sequence starts with room for 2 cells, so the arrays grow and rehash
    dstar = DStarLite(known, capacity=2 if seed % 3 == 0 else 1024)
    changed = np.empty((0, 3), np.int64)
    checks = 0
    for step in range(steps + 1):
        plan = dstar.plan(start, changed)
        problem = known.problem(start)
        best = AStar().solve(problem)
        if best.solved:
            assert plan.found, (seed, step)
            assert math.isclose(plan.cost, best.cost, rel_tol=0, abs_tol=1e-9), (seed, step)
            validate_path(problem, plan.path, plan.cost)
        else:
            assert not plan.found and plan.cost == math.inf, (seed, step)
        if oracle:
            d = distances_to(known.occupancy(), goal, corner=corner, climb_weight=k,
                             climb=climb)
            assert math.isclose(d[start], plan.cost, abs_tol=1e-9) or \
                (d[start] == math.inf and plan.cost == math.inf), (seed, step)
        if state:
            _check_state(dstar)
        checks += 1
        # the UAV moves: one or two cells along the plan, or (sometimes) anywhere free
        occ_now = known.occupancy()
        if plan.found and len(plan.path) > 1 and rng.random() < 0.8:
            start = tuple(int(v) for v in plan.path[min(len(plan.path) - 1,
                                                         int(rng.integers(1, 3)))])
        else:
            start = _free_cell(rng, occ_now) or start
        # the map changes: a few cells flip, never the start or the goal
        n_flip = int(rng.integers(0, 6))
        cells = [tuple(int(v) for v in rng.integers(0, shape)) for _ in range(n_flip)]
        cells = [c for c in cells if c not in (start, goal)]
        block = [c for c in cells if not occ_now[c]]
        clear = [c for c in cells if occ_now[c]]
        changed = np.concatenate([known.set_cells(np.reshape(block, (-1, 3)), True),
                                  known.set_cells(np.reshape(clear, (-1, 3)), False)])
    return checks


def test_dstar_matches_astar_on_random_change_sequences():
    checks = sum(_sequence(seed) for seed in range(400))   # 60 combinations of rules
    assert checks > 3000


def test_dstar_matches_the_scipy_free_oracle():
    assert sum(_sequence(10_000 + seed, oracle=True, steps=5) for seed in range(24)) > 120


def test_the_state_keeps_its_invariants():
    """After every replan of 60 sequences (all rule combinations), every slot's rhs is the
    minimum of its definition and the recorded move gives it (what the trace follows)."""
    assert sum(_sequence(20_000 + seed, steps=6, state=True) for seed in range(60)) > 300


def test_a_search_touches_only_the_cells_it_reaches():
    """The state grows with the cells the searches touch, not with the map: an open
    2 M-cell map, a 60-move query and a replan after a wall appears next to the UAV."""
    occ = np.zeros((200, 200, 50), bool)
    known = KnownMap(VoxelGrid(occ), (10, 10, 10), (70, 40, 30),
                     cost=CostModel(climb_weight=0.0))
    dstar = DStarLite(known, capacity=16)
    first = dstar.plan((10, 10, 10), np.empty((0, 3), int))
    assert first.cost == pytest.approx(AStar().solve(known.problem((10, 10, 10))).cost,
                                       abs=1e-9)
    assert dstar._state.ints[6] < 5_000 and dstar._state.cell.shape[0] < 8_192
    wall = known.set_cells([(12, y, z) for y in range(6, 15) for z in range(6, 15)], True)
    again = dstar.plan((11, 10, 10), wall)
    assert again.cost == pytest.approx(AStar().solve(known.problem((11, 10, 10))).cost,
                                       abs=1e-9)
    assert dstar._state.ints[6] < 200_000 < occ.size


@pytest.mark.slow
def test_dstar_matches_astar_on_many_more_sequences():
    assert sum(_sequence(100_000 + seed, steps=20) for seed in range(5000)) > 90_000


def test_dstar_repairs_instead_of_restarting():
    """A change far from the plan costs D* Lite few expansions; A* starts over."""
    occ = np.zeros((30, 30, 3), bool)
    known = KnownMap(VoxelGrid(occ), (0, 0, 0), (29, 29, 0), prior=occ)
    dstar, astar = DStarLite(known), RepeatedAStar(known)
    first = dstar.plan((0, 0, 0), np.empty((0, 3), int))
    changed = known.set_cells([(29, 0, 2)], True)          # a corner far from the diagonal
    again = dstar.plan((1, 1, 0), changed)
    scratch = astar.plan((1, 1, 0), changed)
    assert again.cost == pytest.approx(scratch.cost, abs=1e-9)
    assert again.expanded < 10 < scratch.expanded
    assert first.expanded > again.expanded


def test_unreachable_then_reachable_again():
    occ = np.zeros((5, 5, 1), bool)
    known = KnownMap(VoxelGrid(occ), (0, 2, 0), (4, 2, 0), prior=occ)
    dstar = DStarLite(known)
    wall = [(2, y, 0) for y in range(5)]
    cut = dstar.plan((0, 2, 0), known.set_cells(wall, True))
    assert not cut.found and cut.cost == math.inf
    door = dstar.plan((1, 2, 0), known.set_cells([(2, 2, 0)], False))
    assert door.found and door.cost == pytest.approx(3.0, abs=1e-12)
    assert [tuple(c) for c in door.path] == [(1, 2, 0), (2, 2, 0), (3, 2, 0), (4, 2, 0)]


def test_ties_go_towards_the_start():
    """On an open map every octile path ties; the first search walks them like A* breaking
    ties towards the deeper cell (Fig. 5's key expanded the whole tied region: 1,516 cells
    here), and a replan after a block near the UAV repairs the same way."""
    occ = np.zeros((40, 30, 4), bool)
    known = KnownMap(VoxelGrid(occ), (0, 0, 0), (39, 20, 3), prior=occ,
                     cost=CostModel(climb_weight=0.0))
    dstar = DStarLite(known)
    first = dstar.plan((0, 0, 0), np.empty((0, 3), int))
    assert len(first.path) == 40 and first.expanded < 2 * len(first.path)
    wall = known.set_cells([(2, y, z) for y in range(4) for z in range(4)], True)
    again = dstar.plan((1, 1, 0), wall)
    best = AStar().solve(known.problem((1, 1, 0)))
    assert again.cost == pytest.approx(best.cost, abs=1e-9)


@pytest.mark.parametrize("seed", range(6))
def test_a_key_out_of_the_exact_range_rebuilds_at_coarser_quanta(seed):
    """With quanta so fine that the first keys pass 2**52, the replanner starts again at a
    coarser quantum, and its plans still cost what A* finds."""
    rng = np.random.default_rng(seed)
    occ = rng.random((6, 6, 3)) < 0.25
    start, goal = (0, 0, 0), (5, 5, 2)
    occ[start] = occ[goal] = False
    known = KnownMap(VoxelGrid(occ), start, goal, prior=occ, cost=CostModel(climb_weight=1.0))
    dstar = DStarLite(known, bits=51)
    changed = np.empty((0, 3), np.int64)
    for _ in range(5):
        plan = dstar.plan(start, changed)
        best = AStar().solve(known.problem(start))
        assert plan.found == best.solved
        if best.solved:
            assert plan.cost == pytest.approx(best.cost, abs=1e-9)
        cells = [tuple(int(v) for v in rng.integers(0, (6, 6, 3))) for _ in range(3)]
        cells = [c for c in cells if c not in (start, goal)]
        changed = known.set_cells(np.reshape(cells, (-1, 3)), bool(rng.random() < 0.5))
    assert dstar.rebuilds >= 1 and dstar.bits < 51
