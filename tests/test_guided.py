"""The ``guided`` preset (beyond the paper): never below the exact optimum, and right on real
maps (statistical, slow)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import antpath as ap
from antpath.colony import preset
from antpath.colony.guidance import coarse_guide, coarse_route_path

SHARED = Path(__file__).resolve().parents[2] / "shared" / "benchmarks" / "movingai3d"


def _random_problem(rng):
    shape = tuple(int(s) for s in rng.integers(3, 13, size=3))
    occ = rng.random(shape) < rng.uniform(0.0, 0.4)
    free = np.argwhere(~occ)
    if len(free) < 2:
        return None
    a, b = rng.choice(len(free), 2, replace=False)
    cost = ap.CostModel(climb_weight=float(rng.choice([0.0, 1.0, 2.5])))
    return ap.Problem(ap.VoxelGrid(occ, cell_size=float(rng.choice([1.0, 0.5]))),
                      tuple(free[a]), tuple(free[b]), cost=cost,
                      corner=str(rng.choice(["strict", "loose"])))


def test_guided_is_never_below_the_optimum_on_random_maps():
    rng = np.random.default_rng(11)
    colony = preset("guided", iterations=5, guide_block=int(rng.integers(1, 5)))
    checked = 0
    for k in range(60):
        problem = _random_problem(rng)
        if problem is None:
            continue
        colony = colony.with_params(guide_block=int(rng.integers(1, 5)))
        exact = ap.AStar().solve(problem)
        r = colony.solve(problem, seed=k)
        if not exact.solved:
            assert not r.solved
            continue
        if r.solved:
            w = ap.validate_path(problem, r.path, r.cost)
            assert w >= exact.cost * (1 - 1e-12), (k, w, exact.cost)
            checked += 1
    assert checked >= 30


def test_the_coarse_route_tube_path_is_a_valid_path_no_cheaper_than_the_optimum():
    rng = np.random.default_rng(5)
    for _ in range(30):
        problem = _random_problem(rng)
        if problem is None or problem.start == problem.goal:
            continue
        exact = ap.AStar().solve(problem)
        seed = coarse_route_path(problem, 2, 4)
        if seed is None:
            continue
        assert exact.solved
        path = problem.from_flat(seed[0]).reshape(-1, 3)
        w = ap.validate_path(problem, path, seed[1])
        assert w >= exact.cost * (1 - 1e-12)


def test_the_guide_is_kept_per_problem_and_the_goal_block_anchors_on_the_goal():
    occ = np.zeros((9, 9, 3), bool)
    occ[4, :7, :] = True  # a wall with a gap at y >= 7
    problem = ap.Problem(ap.VoxelGrid(occ), (0, 0, 0), (8, 0, 0))
    guide, nx, ny = coarse_guide(problem, 3)
    assert coarse_guide(problem, 3)[0] is guide
    goal_block = 8 // 3 + 0 * nx
    assert tuple(guide[goal_block, 1:]) == (8, 0, 0) and guide[goal_block, 0] == 0
    r = preset("guided", guide_block=3).solve(problem, seed=1)
    assert r.cost == pytest.approx(ap.AStar().solve(problem).cost)


@pytest.mark.slow
@pytest.mark.skipif(not (SHARED / "Complex.3dmap").is_file(),
                    reason="needs ../shared/benchmarks/movingai3d")
@pytest.mark.parametrize("map_name", ["Simple", "Complex"])
def test_guided_reaches_the_moving_ai_optimum(map_name):
    """25 scenarios spread over the file, strict corners, k = 0: every run valid and never
    below the listed optimum, the optimum in >= 80 % of them, none more than 5 % above."""
    grid = ap.io.load_map(SHARED / f"{map_name}.3dmap")
    scen = ap.io.load_scenarios(SHARED / f"{map_name}.3dmap.3dscen")
    idx = np.linspace(0, len(scen) - 1, 25).round().astype(int)
    colony = preset("guided")
    gaps = []
    for i in idx:
        problem = ap.Problem(grid, scen[i].start, scen[i].goal,
                             cost=ap.CostModel(climb_weight=0.0))
        r = colony.solve(problem, seed=int(i))
        assert r.solved
        w = ap.validate_path(problem, r.path, r.cost)
        gaps.append(w / scen[i].optimal - 1)
    gaps = np.asarray(gaps)
    assert gaps.min() > -1e-7
    assert np.mean(gaps <= 1e-7) >= 0.8, gaps
    assert gaps.max() <= 0.05, gaps
