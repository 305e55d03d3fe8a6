"""What the ``guided`` preset's guidance costs, against an exact full-resolution field.

For scenarios spread over Moving AI Simple and Complex (strict corners, k = 0) it times, on
a fresh Problem each: the coarse cost-to-go field plus the tube search round the coarse
route (what ``guided`` computes before its ants walk), A* (which stops at the goal), and
-- on the first scenario of each map only, it takes seconds -- the exact cost-to-go field
over every cell, which would make the colony A* in disguise::

    python benchmarks/guidance.py [--scenarios 10] [--shared DIR]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import antpath as ap
from _machine import load, machine
from antpath.colony.guidance import coarse_guide, coarse_route_path
from antpath.exact import cost_to_go
from antpath.io import load_scenarios

DEFAULT_SHARED = Path(__file__).resolve().parents[2] / "shared"


def main() -> None:
    ap_ = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap_.add_argument("--scenarios", type=int, default=10)
    ap_.add_argument("--shared", type=Path, default=DEFAULT_SHARED)
    args = ap_.parse_args()
    for key, value in machine(("numpy", "numba")).items():
        print(f"{key}: {value}")
    print(f"load before: {load()}")
    block = ap.preset("guided").guidance.block
    print("| map | guidance (median / max) | A* (median / max) | exact full field |")
    print("|---|---|---|---|")
    for name in ("Simple", "Complex"):
        path = args.shared / "benchmarks" / "movingai3d" / f"{name}.3dmap"
        grid = ap.load_map(path)
        scen = load_scenarios(Path(f"{path}.3dscen"))
        step = max(1, len(scen) // args.scenarios)
        picks = scen[::step][:args.scenarios]

        def problem(s, grid=grid):
            return ap.Problem(grid, s.start, s.goal, cost=ap.CostModel(climb_weight=0.0))

        warm = problem(picks[0])  # compile / load every kernel, and the per-map coarse grid
        coarse_guide(warm, block)
        coarse_route_path(warm, block, 2 * block)
        ap.AStar().solve(warm)
        guide_t, astar_t = [], []
        for s in picks:
            p = problem(s)
            t0 = time.perf_counter()
            coarse_guide(p, block)
            coarse_route_path(p, block, 2 * block)
            guide_t.append(time.perf_counter() - t0)
            p = problem(s)
            t0 = time.perf_counter()
            ap.AStar().solve(p)
            astar_t.append(time.perf_counter() - t0)
        p = problem(picks[0])
        t0 = time.perf_counter()
        cost_to_go(p)
        full = time.perf_counter() - t0
        print(f"| {name} | {1e3 * statistics.median(guide_t):.1f} / {1e3 * max(guide_t):.1f} ms"
              f" | {1e3 * statistics.median(astar_t):.1f} / {1e3 * max(astar_t):.1f} ms"
              f" | {full:.2f} s |")
    print(f"load after: {load()}")


if __name__ == "__main__":
    main()
