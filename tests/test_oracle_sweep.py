"""A sweep of 10,000 random problems, every planner against the SciPy graph oracle:
exact planners match the oracle's optimum (or its proof that none exists);
colonies return valid paths never below it, and never "solved" where none exists.
Marked slow: a few minutes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.sparse.csgraph import dijkstra

from antpath import CostModel, Problem, VoxelGrid, validate_path
from antpath.planners import EXACT_PLANNERS, make_planner, planner_names
from graph_oracle import graph

N_PROBLEMS = 10_000
PAIRS_PER_GRID = 10
SMALL = {"ants": 4, "iterations": 4}


def _random_problems(rng):
    """(grid, corner, cost, [(start, goal, oracle cost or inf)]) in batches that share
    one grid and one oracle graph."""
    shape = tuple(int(v) for v in rng.integers(1, 6, size=3))
    occ = rng.random(shape) < rng.uniform(0.0, 0.5)
    corner = str(rng.choice(["strict", "loose"]))
    cost = CostModel(climb_weight=float(rng.choice([0.0, 1.0, 2.5])),
                     climb=str(rng.choice(["ascent", "abs"])))
    cell = float(rng.choice([1.0, 0.5, 0.3]))
    free = np.argwhere(~occ)
    if len(free) == 0:
        return None
    g = graph(occ, corner=corner, climb_weight=cost.climb_weight, climb=cost.climb,
              cell_size=cell)
    sources = rng.integers(0, len(free), size=PAIRS_PER_GRID)
    goals = rng.integers(0, len(free), size=PAIRS_PER_GRID)
    ids = [np.ravel_multi_index(tuple(free[s]), shape) for s in sources]
    dist = dijkstra(g, indices=ids)
    pairs = []
    for k, (s, t) in enumerate(zip(sources, goals, strict=True)):
        goal = tuple(int(v) for v in free[t])
        pairs.append((tuple(int(v) for v in free[s]), goal,
                      float(dist[k, np.ravel_multi_index(goal, shape)])))
    return VoxelGrid(occ, cell_size=cell), corner, cost, pairs


@pytest.mark.slow
def test_every_planner_against_the_oracle_on_10000_random_problems():
    rng = np.random.default_rng(9)
    names = planner_names()
    planners = {n: make_planner(n) if n in EXACT_PLANNERS else make_planner(n, **SMALL)
                for n in names}
    done = 0
    while done < N_PROBLEMS:
        batch = _random_problems(rng)
        if batch is None:
            continue
        grid, corner, cost, pairs = batch
        for start, goal, best in pairs:
            problem = Problem(grid, start, goal, corner=corner, cost=cost)
            for name, planner in planners.items():
                r = planner.solve(problem, seed=done)
                where = (name, grid.shape, corner, start, goal, best)
                if math.isinf(best):
                    assert not r.solved, where
                    if name in EXACT_PLANNERS:
                        assert r.status == "no_path", where
                    continue
                if name in EXACT_PLANNERS:
                    assert r.solved and math.isclose(r.cost, best, rel_tol=1e-9,
                                                     abs_tol=1e-9), (where, r.cost)
                if r.solved:
                    w = validate_path(problem, r.path, r.cost)
                    assert w >= best - 1e-9, (where, w)
            done += 1
    assert done >= N_PROBLEMS
