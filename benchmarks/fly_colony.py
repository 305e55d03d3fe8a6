"""The colony that remembers: iterations to a good replan, warm against cold, per event.

An *event* is a replan after the known map changed.  Two kinds, on the same maps:

- ``sensed``: the replans of a real flight into an unknown map (empty prior, unknown cells
  free, strict corners, climb weight 0, sensor range ``--range``), flown by ``dstar``; each
  replan's UAV cell and the cells it had just found occupied are replayed in turn.
- ``door``: the whole map known (prior = true map); three times in turn the UAV moves a
  quarter of the way along the current optimum and a door closes across it: the free cells
  within ``--door`` cells (Chebyshev) of the middle cell of the rest of the optimum become
  occupied.

Every event is replayed by one :class:`antpath.fly.ColonyReplanner` per repair rule --
``restart`` (the cold start), ``reset`` (radius 2), ``keep`` -- side by side on one known
map, each carrying its own pheromone from event to event, all with the same seed per event
(the replanner draws it from ``(seed, event number)``), the first of the three to run
taking turns from event to event.  For each event and rule: the first
iteration whose best cost is within 1 % of the A* optimum on the known map (``--iterations``
at most, patience off, so the count is not cut short; a run that never gets there counts
as not reaching it).  The first replan of a flight or door sequence has no pheromone to
remember and is not counted.  A warm rule *wins* an event when it gets within 1 % in fewer
iterations than the cold start (the issue's target: on >= 80 % of events).

Printed, not asserted: one machine at one load (given above the table).  Every returned
path is checked on the known map by the replanner itself (``validate_path``).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from _machine import load, machine  # benchmarks/ is on sys.path when run as a script
from antpath import AStar, CostModel
from antpath.fly import ColonyReplanner, Keep, KnownMap, Reset, Restart, Sensor, fly
from antpath.io import load_map, load_scenarios
from antpath.io.maps import load_scene

DEFAULT_SHARED = Path(__file__).resolve().parents[2] / "shared"
COST = CostModel(climb_weight=0.0)
RULES = {"restart": Restart(), "reset": Reset(2), "keep": Keep()}
WITHIN = 0.01


def sensed_events(grid, start, goal, sensor_range: float):
    """The replans of a ``dstar`` flight: ``(UAV cell, cells found occupied since the last
    replan)`` each, from the flight's frames."""
    f = fly(grid, start, goal, sensor=Sensor(sensor_range), planner="dstar", cost=COST,
            corner="strict", keep_frames=True)
    out, last = [], -1
    for r in f.replans:
        s = r["step"]
        new = [fr["new"] for fr in f.frames[last + 1:s + 1] if len(fr["new"])]
        out.append((tuple(f.frames[s]["at"]),
                    np.concatenate(new) if new else np.empty((0, 3), np.int64)))
        last = s
    return out


def _optimum_path(known: KnownMap, at):
    return AStar().solve(known.problem(at)).path


def door_events(grid, start, goal, doors: int, radius: int):
    """``doors`` door closings on the fully known map (see the module text), each as
    ``(UAV cell, cells closed)``; the first event is the take-off plan."""
    known = KnownMap(grid, start, goal, cost=COST, corner="strict", prior=grid.occupancy)
    out, at = [(tuple(start), np.empty((0, 3), np.int64))], tuple(start)
    occ = grid.occupancy.copy()
    for _ in range(doors):
        path = _optimum_path(known, at)
        if len(path) < 8:
            break
        at = tuple(int(v) for v in path[len(path) // 4])
        rest = path[len(path) // 4:]
        mid = rest[len(rest) // 2]
        axis = np.arange(-radius, radius + 1)
        cube = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), -1).reshape(-1, 3)
        cells = mid + cube
        keep = ((cells >= 0) & (cells < grid.shape)).all(axis=1)
        cells = cells[keep]
        cells = cells[~occ[tuple(cells.T)]]
        cells = np.array([c for c in cells if tuple(c) not in (at, tuple(goal))], np.int64)
        occ[tuple(cells.T)] = True
        known.set_cells(cells, True)
        if not AStar().solve(known.problem(at)).solved:
            break   # the door cut the goal off: no replan to measure
        out.append((at, cells))
    return out


def _reached(history: np.ndarray, optimum: float, iterations: int) -> int | None:
    ok = np.flatnonzero(np.nan_to_num(history, nan=np.inf) <= optimum * (1 + WITHIN) + 1e-12)
    return int(ok[0]) + 1 if len(ok) and ok[0] < iterations else None


def replay(grid, start, goal, events, preset: str, seed: int, iterations: int,
           prior: bool) -> list[dict]:
    """Each event replayed by one replanner per repair rule; a row per event after the
    first."""
    known = KnownMap(grid, start, goal, cost=COST, corner="strict",
                     prior=grid.occupancy if prior else None)
    params = {"iterations": iterations, "patience": None}
    pilots = {n: ColonyReplanner(known, preset, seed=seed, params=params, repair=r)
              for n, r in RULES.items()}
    rows = []
    for i, (at, cells) in enumerate(events):
        changed = known.set_cells(cells, True) if len(cells) else np.empty((0, 3), np.int64)
        optimum = AStar().solve(known.problem(at)).cost
        row = {"event": i, "changed": len(changed), "optimum": optimum}
        names = list(pilots)
        for n in names[i % 3:] + names[:i % 3]:   # in turns: none always pays the first
            pilot = pilots[n]                      # pass over cells the change touched
            t0 = time.perf_counter()
            p = pilot.plan(at, changed)
            best = np.nan_to_num(pilot.last.history["best_cost"], nan=np.inf)
            row[n] = _reached(best, optimum, iterations)
            row[n + "_gap5"] = best[min(4, len(best) - 1)] / optimum - 1
            row[n + "_gap"] = best[-1] / optimum - 1
            row[n + "_s"] = time.perf_counter() - t0
            row[n + "_found"] = p.found
        if i > 0:
            rows.append(row)
    return rows


def _median_iters(vals, iterations: int) -> str:
    v = np.array([x if x is not None else np.inf for x in vals], float)
    m = np.median(v) if len(v) else np.nan
    return "–" if np.isnan(m) else (f"> {iterations}" if np.isinf(m) else f"{m:g}")


def _wins(rows, rule: str, iterations: int) -> tuple[int, int, int]:
    big = iterations + 1
    fewer = sum((r[rule] or big) < (r["restart"] or big) for r in rows)
    ties = sum((r[rule] or big) == (r["restart"] or big) for r in rows)
    return fewer, ties, len(rows) - fewer - ties


def _gap(rows, key: str) -> str:
    v = np.array([r[key] for r in rows], float)
    return "–" if not len(v) else f"{100 * np.median(v):.2f} %"


def summary_rows(label: str, rows: list[dict], iterations: int) -> list[str]:
    out = []
    for rule in RULES:
        reached = sum(r[rule] is not None for r in rows)
        secs = np.mean([r[rule + "_s"] for r in rows]) * 1e3 if rows else np.nan
        cell = "–"
        if rule != "restart" and rows:
            fewer, ties, more = _wins(rows, rule, iterations)
            cell = f"{fewer} ({100 * fewer / len(rows):.0f} %) / {ties} / {more}"
        out.append(f"| {label} | {rule} | {len(rows)} | {reached} | "
                   f"{_median_iters([r[rule] for r in rows], iterations)} | {cell} | "
                   f"{_gap(rows, rule + '_gap5')} | {_gap(rows, rule + '_gap')} | "
                   f"{secs:.1f} |")
    return out


def _cases(args):
    lab = load_scene("lab")
    out = [("lab", lab.grid, [lab.pairs["case1"], lab.pairs["case2"]])]
    mai = args.shared / "benchmarks" / "movingai3d"
    for name in args.maps.split(","):
        if not name or not (mai / f"{name}.3dmap").is_file():
            continue
        grid = load_map(mai / f"{name}.3dmap")
        scen = load_scenarios(mai / f"{name}.3dmap.3dscen")
        step = max(1, len(scen) // args.scenarios)
        picked = scen[step // 2::step][:args.scenarios]
        out.append((name, grid, [(s.start, s.goal) for s in picked]))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--shared", type=Path, default=DEFAULT_SHARED)
    ap.add_argument("--maps", default="Simple,Complex")
    ap.add_argument("--scenarios", type=int, default=2)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--iterations", type=int, default=50)
    ap.add_argument("--range", type=float, default=3.0, dest="sensor_range")
    ap.add_argument("--door", type=int, default=2)
    ap.add_argument("--presets", default="paper,guided")
    args = ap.parse_args()
    info = machine(["numpy", "numba"])
    print(f"machine: {info['cpu']}, {info['cores']} cores, {info['memory']}; python "
          f"{info['python']}; antpath {info['antpath_commit']}")
    print(f"load before: {load()}")
    table: dict[tuple, list[dict]] = {}
    t0 = time.perf_counter()
    for name, grid, pairs in _cases(args):
        for start, goal in pairs:
            kinds = {"sensed": (sensed_events(grid, start, goal, args.sensor_range), False),
                     "door": (door_events(grid, start, goal, 3, args.door), True)}
            for kind, (events, prior) in kinds.items():
                for preset in args.presets.split(","):
                    for seed in range(args.seeds):
                        table.setdefault((preset, name, kind), []).extend(
                            replay(grid, start, goal, events, preset, seed, args.iterations,
                                   prior))
    print(f"load after: {load()}; {time.perf_counter() - t0:.0f} s\n")
    print(f"Iterations to within {100 * WITHIN:g} % of the A* optimum on the known map, per "
          f"event after the first ({args.seeds} seeds x events; at most {args.iterations} "
          f"iterations, patience off)\n")
    print("| preset, map, events | rule | events | reached 1 % | median iterations | "
          "fewer than cold (share) / as many / more | median gap after 5 iterations | "
          f"median gap after {args.iterations} | ms per replan |")
    print("|---|---|---|---|---|---|---|---|---|")
    for preset in args.presets.split(","):
        every = []
        for (p, name, kind), rows in table.items():
            if p == preset:
                every += rows
                for line in summary_rows(f"{preset}, {name}, {kind}", rows, args.iterations):
                    print(line)
        for line in summary_rows(f"**{preset}, all**", every, args.iterations):
            print(line)


if __name__ == "__main__":
    main()
