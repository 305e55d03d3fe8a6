"""Flights into unknown Moving AI maps: D* Lite against A* repeated from scratch.

For each map (Simple, Complex, and DA1 when it is under ``--shared``) and each sensor range
(3 and 8 m), ``--scenarios N`` scenarios spread over the map's ``.3dscen`` file are flown
with an empty prior (unknown cells counted free), strict corners and climb weight 0 (the
benchmark's rules), replanning when the plan crosses a newly known obstacle.  Each flight is
flown twice, by ``dstar`` and by ``astar``, in turns (the first planner alternates from one
scenario to the next, and one flight per map is flown first and not counted, so neither
planner pays alone for the process's first pages); the table gives, per planner, the time
per replan over all flights (p50, p95, max), the first search's share, the median total
planning time per flight, and the ratio of the totals.  Every flight's path is checked on
the true map by ``fly`` itself.

Printed, not asserted: these are measurements of one machine at one load (given above the
table).  The colony's warm replan is not measured: the colony cannot start from a given
pheromone store through its public API yet (see docs/fly.md).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from _machine import load, machine  # benchmarks/ is on sys.path when run as a script
from antpath import CostModel
from antpath.fly import Sensor, fly
from antpath.io import load_map, load_scenarios

DEFAULT_SHARED = Path(__file__).resolve().parents[2] / "shared"
COST = CostModel(climb_weight=0.0)


PLANNERS = ("dstar", "astar")


def flight(grid, scenario, sensor_range: float, planner: str):
    return fly(grid, scenario.start, scenario.goal, sensor=Sensor(sensor_range),
               planner=planner, cost=COST, corner="strict")


def flights(grid, scenarios, sensor_range: float) -> dict:
    """Each scenario flown by both planners, the first of the two alternating."""
    out = {p: [] for p in PLANNERS}
    for i, s in enumerate(scenarios):
        for p in PLANNERS[::1 if i % 2 == 0 else -1]:
            out[p].append(flight(grid, s, sensor_range, p))
    return out


def row(name, r, planner, fl) -> dict:
    times = np.array([x["seconds"] for f in fl for x in f.replans]) * 1e3
    totals = np.array([f.planning_s for f in fl]) * 1e3
    first = np.array([f.replans[0]["seconds"] for f in fl]) * 1e3
    return {"map": name, "R": r, "planner": planner, "flights": len(fl),
            "solved": sum(f.status == "solved" for f in fl),
            "replans": len(times), "p50": np.percentile(times, 50),
            "p95": np.percentile(times, 95), "max": times.max(),
            "first_sum": float(first.sum()),
            "first_expanded": int(sum(f.replans[0]["expanded"] for f in fl)),
            "total_med": float(np.median(totals)), "total_sum": float(totals.sum()),
            "ratio_med": float(np.median([f.ratio for f in fl if f.ratio is not None])),
            "expanded": int(sum(x["expanded"] for f in fl for x in f.replans))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--shared", type=Path, default=DEFAULT_SHARED)
    ap.add_argument("--scenarios", type=int, default=5)
    ap.add_argument("--maps", default="Simple,Complex")
    ap.add_argument("--no-da1", action="store_true", help="leave DA1 (389x313x511) out")
    ap.add_argument("--ranges", default="3,8")
    args = ap.parse_args()
    mai = args.shared / "benchmarks" / "movingai3d"
    names = args.maps.split(",") + ([] if args.no_da1 else ["DA1"])
    info = machine(["numpy", "numba"])
    print(f"machine: {info['cpu']}, {info['cores']} cores, {info['memory']}; python "
          f"{info['python']}; antpath {info['antpath_commit']}")
    print(f"load before: {load()}")
    rows = []
    for name in names:
        if not (mai / f"{name}.3dmap").is_file():
            print(f"({name}: not under {mai}, skipped)")
            continue
        grid = load_map(mai / f"{name}.3dmap")
        scen = load_scenarios(mai / f"{name}.3dmap.3dscen")
        step = max(1, len(scen) // args.scenarios)
        picked = scen[step // 2::step][:args.scenarios]  # a fixed spread, short to long
        flight(grid, picked[0], 3.0, "astar")   # not counted: the map's first pages
        for r in (float(v) for v in args.ranges.split(",")):
            fl = flights(grid, picked, r)
            rows += [row(name, r, p, fl[p]) for p in PLANNERS]
    print(f"load after: {load()}\n")
    print("| map | R (m) | planner | flights (solved) | replans | per replan p50 / p95 / max "
          "(ms) | first searches (ms, cells) | planning per flight, median (ms) | all flights "
          "(ms) | A* / D* | flown / optimum, median | cells expanded |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for i, x in enumerate(rows):
        speed = ""
        if x["planner"] == "astar" and i > 0 and rows[i - 1]["planner"] == "dstar":
            speed = f"{x['total_sum'] / max(rows[i - 1]['total_sum'], 1e-9):.1f}x"
        print(f"| {x['map']} | {x['R']:g} | {x['planner']} | {x['flights']} ({x['solved']}) "
              f"| {x['replans']} | {x['p50']:.2f} / {x['p95']:.2f} / {x['max']:.2f} | "
              f"{x['first_sum']:.1f}, {x['first_expanded']:,} | {x['total_med']:.1f} | "
              f"{x['total_sum']:.1f} | {speed} | {x['ratio_med']:.3f} "
              f"| {x['expanded']:,} |")


if __name__ == "__main__":
    main()
