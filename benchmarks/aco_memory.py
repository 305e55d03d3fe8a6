"""Time and peak memory of one query on Moving AI DA1: A*, ``paper_ls`` and ``guided``.

Each (scenario, planner) runs in a fresh process: the map is loaded, the problem built and
every kernel warmed up on a short query of the same map, then ``ru_maxrss`` is read before and
after the timed solve, so the memory column is what that solve added to the process's peak.
Scenarios are spread over the file (the last ones are the longest).  Usage::

    .venv/bin/python benchmarks/aco_memory.py [--scenarios 6] [--shared DIR]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from _machine import load

DEFAULT_SHARED = Path(__file__).resolve().parents[2] / "shared"
PLANNERS = ("astar", "paper_ls", "guided")

CHILD = """
import json, resource, sys, time
import antpath as ap
from antpath.colony import preset
path, i, name = sys.argv[1], int(sys.argv[2]), sys.argv[3]
grid = ap.io.load_map(path)
scen = ap.io.load_scenarios(path + ".3dscen")
make = (lambda: ap.AStar()) if name == "astar" else (lambda: preset(name))
cost = ap.CostModel(climb_weight=0.0)
warm = ap.Problem(grid, scen[0].start, scen[0].goal, cost=cost)
make().solve(warm, seed=1)
problem = ap.Problem(grid, scen[i].start, scen[i].goal, cost=cost)
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
t = time.perf_counter()
r = make().solve(problem, seed=i)
dt = time.perf_counter() - t
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
w = ap.validate_path(problem, r.path, r.cost) if r.solved else float("nan")
print(json.dumps({"time_s": dt, "peak_added_mb": (after - before) / 1024,
                  "peak_mb": after / 1024, "cost": w, "optimal": scen[i].optimal}))
"""


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--shared", type=Path, default=DEFAULT_SHARED)
    parser.add_argument("--scenarios", type=int, default=6)
    parser.add_argument("--index", type=int, nargs="*", help="these scenarios instead")
    args = parser.parse_args(argv)
    path = str(args.shared / "benchmarks" / "movingai3d" / "DA1.3dmap")
    import antpath as ap  # only to count the scenarios the children will read
    n = len(ap.io.load_scenarios(path + ".3dscen"))
    idx = args.index or np.linspace(n // 10, n - 1, args.scenarios).round().astype(int)
    print(f"load before: {load()}\n")
    print("| scenario | optimum W | planner | time | peak memory added | process peak | gap |")
    print("|---|---|---|---|---|---|---|")
    for i in idx:
        for name in PLANNERS:
            out = subprocess.run([sys.executable, "-c", CHILD, path, str(i), name],
                                 capture_output=True, text=True, check=True).stdout
            r = json.loads(out.strip().splitlines()[-1])
            gap = r["cost"] / r["optimal"] - 1
            print(f"| {i} | {r['optimal']:.1f} | {name} | {r['time_s'] * 1e3:.0f} ms | "
                  f"{r['peak_added_mb']:.0f} MB | {r['peak_mb']:.0f} MB | "
                  f"{max(gap, 0) * 100:.2f} % |", flush=True)
    print(f"\nload after: {load()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
