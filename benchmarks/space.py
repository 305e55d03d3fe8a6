"""The space and its queries, timed: what a map change costs, and what a query costs through
the convenience ``Problem(grid, ...)`` -- the figures of docs/benchmarks.md's "Before and
after the space, mission and kernel-names restructure" and of the space's docstrings.

Each checkout named by ``--src`` (default: this one) runs in its own process, the checkouts
in turns, ``--rounds`` times:

- ``queries``: 4 Moving AI Complex scenarios (k = 0, strict corners) built with
  ``Problem(grid, ...)`` and solved by ``AStar``, 3 repetitions (problem build and solve
  times); and ``paper`` on lab case 2 (strict, k = 1), 40 seeded runs after a warm-up
  (median and fastest run).  Runs on any checkout, also one from before ``Space``.
- ``update`` (checkouts with ``antpath.Space`` only): ``Space.update`` marking one free
  Complex cell occupied, the first call and the next 4, then the grid snapshot of the
  changed map.

    .venv/bin/python benchmarks/space.py [--src SRC ...] [--rounds N] [--shared DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from _machine import load

HERE = Path(__file__).resolve()
DEFAULT_SHARED = HERE.parents[2] / "shared"


def child(shared: Path) -> dict:
    """The measurements, in this process (its antpath is the one on ``sys.path``)."""
    import statistics

    import antpath as ap
    from antpath.io import load_scene
    from antpath.io.movingai import load_scenarios

    mai = shared / "benchmarks" / "movingai3d"
    grid = load_scene(str(mai / "Complex.3dmap")).grid
    scen = load_scenarios(str(mai / "Complex.3dmap.3dscen"))[::2000][:4]
    cost = ap.CostModel(climb_weight=0.0)
    astar = ap.AStar()
    astar.solve(ap.Problem(grid, scen[0].start, scen[0].goal, cost=cost))   # compiled/loaded
    builds, solves = [], []
    for _ in range(3):
        tb = ts = 0.0
        for s in scen:
            t = time.perf_counter()
            p = ap.Problem(grid, s.start, s.goal, cost=cost, corner="strict")
            tb += time.perf_counter() - t
            t = time.perf_counter()
            astar.solve(p)
            ts += time.perf_counter() - t
        builds.append(tb)
        solves.append(ts)
    lab = ap.load_scene("lab")
    p = ap.Problem(lab.grid, *lab.pairs["case2"], cost=ap.CostModel(climb_weight=1.0),
                   corner="strict")
    colony = ap.preset("paper")
    colony.solve(p, seed=0)
    runs = []
    for seed in range(40):
        t = time.perf_counter()
        colony.solve(p, seed=seed)
        runs.append(time.perf_counter() - t)
    out = {"build_ms": [1e3 * v for v in builds], "solve_ms": [1e3 * v for v in solves],
           "paper_median_ms": 1e3 * statistics.median(runs), "paper_min_ms": 1e3 * min(runs)}
    if hasattr(ap, "Space"):
        import numpy as np

        space = ap.Space(grid)
        free = np.argwhere(~grid.occupancy)[:5]
        updates = []
        for cell in free:
            t = time.perf_counter()
            space.update(occupied=[cell])
            updates.append(1e3 * (time.perf_counter() - t))
        t = time.perf_counter()
        space.grid  # noqa: B018 -- the snapshot of the changed map is made when asked for
        out.update(update_first_ms=updates[0], update_next_ms=updates[1:],
                   snapshot_ms=1e3 * (time.perf_counter() - t))
    return out


def span(values) -> str:
    return f"{min(values):.2f}-{max(values):.2f}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--src", action="append", type=Path,
                        help="a checkout's src folder (repeatable; default this one's)")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--shared", type=Path, default=DEFAULT_SHARED)
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        print(json.dumps(child(args.shared)))
        return 0
    srcs = args.src or [HERE.parents[1] / "src"]
    print(f"load before: {load()}\n")
    print("| src | round | Problem(grid) build, 4 queries (ms) | A* solve, 4 queries (ms) | "
          "lab paper median / fastest (ms) | update first / next (ms) | grid snapshot (ms) |")
    print("|---|---|---|---|---|---|---|")
    for r in range(1, args.rounds + 1):
        for src in srcs:
            env = {**os.environ, "PYTHONPATH": str(src)}
            done = subprocess.run([sys.executable, str(HERE), "--child", "--shared",
                                   str(args.shared)], env=env, capture_output=True,
                                  text=True, check=True)
            m = json.loads(done.stdout.strip().splitlines()[-1])
            upd = (f"{m['update_first_ms']:.2f} / {span(m['update_next_ms'])}"
                   if "update_first_ms" in m else "–")
            snap = f"{m['snapshot_ms']:.1f}" if "snapshot_ms" in m else "–"
            print(f"| {src} | {r} | {span(m['build_ms'])} | {span(m['solve_ms'])} | "
                  f"{m['paper_median_ms']:.2f} / {m['paper_min_ms']:.2f} | {upd} | {snap} |",
                  flush=True)
    print(f"\nload after: {load()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
