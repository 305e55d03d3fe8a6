"""Child process of ``benchmarks/fly.py --section peers``: python-motion-planning's D* Lite
on a 2D map, run in the peers' venv (``benchmarks/requirements-fly-peers.txt``).

Reads one JSON object on stdin -- ``free`` (the slice as rows of 0/1, ``[x][y]``, 1 =
blocked), ``start``, ``goal`` (``[x, y]``), ``blocks`` (a list of replans, each a list of
``[x, y]`` cells that become blocked) -- and writes JSON on stdout: per plan (the first
and one per replan) its wall time, the path cost its ``extractPath`` reports, ``g`` of the
start after ``computeShortestPath`` and the nodes it expanded.

The peer's grid is the slice shifted by one cell (its ``Grid`` makes the border cells
obstacles).  A replan does what the peer's own ``OnPress`` does for a new obstacle (add it
to the obstacle set, ``updateVertex`` of its neighbours -- for all of a replan's cells,
added to the set first --, ``computeShortestPath``) with the start kept, then
``extractPath``; ``env.update`` (which only rebuilds a KD-tree for plotting and local
planners) is left out, so the peer is not charged for it.
"""

import json
import sys
import time

import python_motion_planning as pmp
from python_motion_planning.global_planner.graph_search.d_star_lite import DStarLite


def main() -> None:
    job = json.load(sys.stdin)
    occ = job["occupied"]
    nx, ny = len(occ), len(occ[0])
    env = pmp.Grid(nx + 2, ny + 2)
    obstacles = set(env.obstacles)
    obstacles |= {(x + 1, y + 1) for x in range(nx) for y in range(ny) if occ[x][y]}
    env.update(obstacles)
    start = tuple(v + 1 for v in job["start"])
    goal = tuple(v + 1 for v in job["goal"])
    t0 = time.perf_counter()
    planner = DStarLite(start, goal, env)
    built = time.perf_counter() - t0
    out = []
    t0 = time.perf_counter()
    cost, path, _ = planner.plan()
    out.append({"seconds": time.perf_counter() - t0, "cost": cost if path else None,
                "g_start": planner.start.g, "expanded": len(planner.EXPAND),
                "steps": len(path) - 1 if path else None})
    for cells in job["blocks"]:
        t0 = time.perf_counter()
        planner.EXPAND = []
        # all of a replan's cells become obstacles before any neighbour is updated (updated
        # one by one, a cell of the block still free could be queued, then blocked)
        block = [(x + 1, y + 1) for x, y in cells]
        planner.obstacles.update(block)
        for c in block:
            for n in planner.getNeighbor(planner.map[c]):
                planner.updateVertex(n)
        planner.computeShortestPath()
        cost, path = planner.extractPath()
        out.append({"seconds": time.perf_counter() - t0, "cost": cost if path else None,
                    "g_start": planner.start.g, "expanded": len(planner.EXPAND),
                    "steps": len(path) - 1 if path else None})
    json.dump({"version": pmp.__version__ if hasattr(pmp, "__version__") else None,
               "built_s": built, "plans": out}, sys.stdout)


if __name__ == "__main__":
    main()
