"""The compiled corridor search (the colony's local search) against a plain-Python twin: the
cells within a Chebyshev radius of a path cut out of the map as a grid of their own, solved
by the library's A*."""

from __future__ import annotations

import numpy as np
import pytest

import antpath as ap
from antpath import _kernels


def corridor_twin(problem: ap.Problem, flat_cells: np.ndarray, radius: int):
    """The exact optimum inside the cells within ``radius`` of a path, in plain Python:
    ``(flat cells, cost)``, or ``None`` when the corridor holds no path."""
    cells = problem.from_flat(flat_cells).reshape(-1, 3)
    shape = np.asarray(problem.grid.shape)
    lo = np.maximum(cells.min(axis=0) - radius, 0)
    hi = np.minimum(cells.max(axis=0) + radius + 1, shape)
    sub = problem.grid.occupancy[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]]
    inside = np.zeros(sub.shape, bool)
    for c in cells - lo:
        a, b = np.maximum(c - radius, 0), c + radius + 1
        inside[a[0]:b[0], a[1]:b[1], a[2]:b[2]] = True
    rel = cells - lo
    sub_problem = ap.Problem(ap.VoxelGrid(sub | ~inside, cell_size=problem.grid.cell_size),
                             tuple(rel[0]), tuple(rel[-1]), cost=problem.cost,
                             corner=problem.corner)
    r = ap.AStar().solve(sub_problem)
    return (problem.to_flat(r.path + lo), r.cost) if r.solved else None


def compiled(problem: ap.Problem, flat_cells: np.ndarray, radius: int):
    cost = problem.cost
    return _kernels.corridor_search(problem.tables, np.asarray(problem.grid.shape, np.int64),
                                    flat_cells, radius, float(problem.grid.cell_size),
                                    float(cost.climb_weight), cost.climb == "abs")


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("radius", [0, 1, 2])
def test_the_compiled_corridor_search_finds_the_twins_optimum(seed, radius):
    rng = np.random.default_rng(seed)
    occ = rng.random((9, 8, 4)) < 0.25
    occ[0, 0, 0] = occ[8, 7, 3] = occ[8, 0, 0] = False
    cost = ap.CostModel(float(seed % 3), climb="abs" if seed % 2 else "ascent")
    problem = ap.Problem(ap.VoxelGrid(occ, cell_size=0.5), (0, 0, 0), (8, 7, 3), cost=cost,
                         corner=("strict", "loose")[seed % 2])
    walk = ap.Dijkstra().solve(problem)
    if not walk.solved:
        pytest.skip("this map has no path")
    # a detour through the map: the colony hands the search a tour, not an optimum
    route = ap.AStar().solve(ap.Problem(problem.grid, (0, 0, 0), (8, 0, 0), cost=cost,
                                        corner=problem.corner))
    back = ap.AStar().solve(ap.Problem(problem.grid, (8, 0, 0), (8, 7, 3), cost=cost,
                                       corner=problem.corner))
    path = walk.path if not (route.solved and back.solved) \
        else np.vstack([route.path, back.path[1:]])
    flat = problem.to_flat(path)
    cells, w = compiled(problem, flat, radius)
    twin = corridor_twin(problem, flat, radius)
    assert (twin is None) == (cells.shape[0] == 0)
    if radius >= 1:  # the path lies in its corridor, the cells its corners need too
        assert twin is not None
    if twin is None:  # radius 0 under the strict rule: a diagonal needs cells off the path
        assert radius == 0 and problem.corner == "strict"
        return
    assert w == pytest.approx(twin[1], rel=1e-12)
    assert w <= problem.cost.path_cost(path, problem.grid.cell_size).cost + 1e-9
    ap.validate_path(problem, problem.from_flat(cells).reshape(-1, 3), w)
