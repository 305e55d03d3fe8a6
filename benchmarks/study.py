"""Throughput of the study engine: tasks/s with 1 and 2 workers, process pool and Dask.

Two workloads:

- **tiny**: ``paper`` with 1 ant and 1 iteration on the built-in ``lab`` scene (a task of a
  fraction of a millisecond), to measure what the engine adds per task: batching,
  shipping, validation, the row, its part file.  ``overhead/task`` is ``wall × workers /
  tasks`` minus the mean time the planner itself took (``elapsed_s``).  Target: ≤ 2 ms.
- **complex**: ``paper_ls`` on Moving AI Complex scenarios (a task of about 0.1-0.3 s), to
  measure how the engine scales: ``efficiency = (tasks/s with 2 workers) / (2 × tasks/s
  with 1 worker)``.  Target: ≥ 85 %.

Workers are started and warmed up before the clock starts (a first small run), and every
batch's rows are written as part files, as in a real study.

A third table, **one space per map** (``--spaces N``), runs N A* scenarios on one map (Moving
AI Complex, or ``lab`` without the data) in this process, twice in turns: as the worker does
(one :class:`antpath.Space` per map and rule set, every scenario a query on it) and with a
space built for every scenario.  It counts the spaces built and the time they took.

    .venv/bin/python benchmarks/study.py [--tiny N] [--complex N] [--spaces N]
                                         [--shared DIR] [--only pool|dask]
"""

from __future__ import annotations

import argparse
import logging
import statistics
import sys
import tempfile
import time
from pathlib import Path

from _machine import load, machine
from antpath import space as space_module
from antpath.study import tasks as worker
from antpath.study.engine import DaskExecutor, Inline, ProcessPool, execute
from antpath.study.spec import load_spec
from antpath.study.store import Store
from antpath.study.tasks import build_tasks, grid_payload

DEFAULT_SHARED = Path(__file__).resolve().parents[2] / "shared"


def _spec(folder: Path, text: str) -> Path:
    p = folder / "spec.toml"
    p.write_text(text)
    return p


def tiny_spec(folder: Path, n: int) -> Path:
    return _spec(folder, f"""
[study]
seeds = {n // 2}
climb_weight = 1.0
[[maps]]
path = "lab"
named = ["case1", "case2"]
[[planners]]
name = "paper"
params = {{ ants = 1, iterations = 1 }}
""")


def complex_spec(folder: Path, shared: Path, n: int) -> Path:
    seeds = 2
    count = max(1, n // seeds)
    lines = [i * (10000 // count) + 7 for i in range(count)]   # spread over the file
    return _complex(folder, shared, seeds, lines, "paper_ls")


def _complex(folder: Path, shared: Path, seeds: int, lines: list[int], planner: str) -> Path:
    """A spec of Moving AI Complex scenarios (k = 0, the benchmark's rules)."""
    mai = shared / "benchmarks" / "movingai3d"
    return _spec(folder, f"""
[study]
seeds = {seeds}
climb_weight = 0.0
[[maps]]
path = "{mai / 'Complex.3dmap'}"
scenarios = "{mai / 'Complex.3dmap.3dscen'}"
lines = {lines}
[[planners]]
name = "{planner}"
""")


def measure(spec_path: Path, make_executor, folder: Path) -> dict:
    """Run every planner task of the spec once (timed) after a warm-up run."""
    spec = load_spec(spec_path)
    payloads = [grid_payload(m.grid) for m in spec.maps]
    tasks, _ = build_tasks(spec, {m.name: p.key for m, p in zip(spec.maps, payloads,
                                                                 strict=True)})
    executor = make_executor()
    executor.start(payloads)
    own: list[float] = []
    try:
        with Store(folder / "warm") as store:   # start every worker, load the kernels
            execute(tasks[:4 * executor.workers], executor,
                    on_batch=lambda outs: store.add([o.row for o in outs]))
        with Store(folder / "timed") as store:
            def keep(outs):
                store.add([o.row for o in outs])
                own.extend(o.row["elapsed_s"] for o in outs)
            t0 = time.perf_counter()
            n = execute(tasks, executor, on_batch=keep)
            wall = time.perf_counter() - t0
    finally:
        executor.close()
    workers = executor.workers
    return {"tasks": n, "workers": workers, "wall_s": wall, "rate": n / wall,
            "own_ms": 1000 * statistics.fmean(own),
            "overhead_ms": 1000 * (wall * workers / n - statistics.fmean(own))}


def spaces_spec(folder: Path, shared: Path, n: int) -> Path:
    mai = shared / "benchmarks" / "movingai3d"
    if not (mai / "Complex.3dmap").exists():
        return _spec(folder, f"""
[study]
seeds = {n // 2}
[[maps]]
path = "lab"
named = ["case1", "case2"]
[[planners]]
name = "astar"
""")
    return _complex(folder, shared, 1, list(range(1, n + 1)), "astar")


def measure_spaces(spec_path: Path, per_scenario: bool) -> dict:
    """Run the spec's planner tasks inline, counting the spaces built and their time."""
    spec = load_spec(spec_path)
    payloads = [grid_payload(m.grid) for m in spec.maps]
    tasks, _ = build_tasks(spec, {m.name: p.key for m, p in zip(spec.maps, payloads,
                                                                 strict=True)})
    built: list[float] = []
    original_init = space_module.Space.__init__

    def counted(self, *a, **k):
        t = time.perf_counter()
        original_init(self, *a, **k)
        built.append(time.perf_counter() - t)

    executor = Inline()
    executor.start(payloads)
    space_module.Space.__init__ = counted
    try:
        execute(tasks[:2], executor, on_batch=lambda outs: None)   # kernels loaded
        built.clear()
        if per_scenario:
            worker._SPACES.clear()
            keep = worker._space
            worker._space = lambda key, rules: space_module.Space(
                worker._GRIDS[key], cost=rules.cost(), corner=rules.corner)
        t0 = time.perf_counter()
        try:
            n = execute(tasks, executor, on_batch=lambda outs: None)
        finally:
            if per_scenario:
                worker._space = keep
        wall = time.perf_counter() - t0
    finally:
        space_module.Space.__init__ = original_init
        executor.close()
    return {"tasks": n, "spaces": len(built), "build_s": sum(built), "wall_s": wall}


def _dask(workers: int):
    return lambda: DaskExecutor("local", workers)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tiny", type=int, default=4000, help="tiny lab tasks (4000; 0: skip)")
    parser.add_argument("--complex", type=int, default=40,
                        help="Moving AI Complex paper_ls tasks (40; 0: skip)")
    parser.add_argument("--spaces", type=int, default=1000,
                        help="A* scenarios on one map for the space table (1000; 0: skip)")
    parser.add_argument("--shared", type=Path, default=DEFAULT_SHARED)
    parser.add_argument("--only", choices=("pool", "dask"), help="one kind of executor")
    args = parser.parse_args(argv)
    logging.getLogger("distributed").setLevel(logging.ERROR)
    m = machine(("numpy", "numba", "dask", "distributed", "pyarrow"))
    print(f"# antpath study engine benchmark\n\n{m['cpu']}, {m['cores']} cores, "
          f"{m['memory']}; Python {m['python']}, "
          + ", ".join(f"{k} {v}" for k, v in m["versions"].items())
          + f"\n{m['os']}; antpath at {m['antpath_commit']}; load before: {load()}\n")
    executors = [("process pool", 1, lambda: ProcessPool(1)),
                 ("process pool", 2, lambda: ProcessPool(2)),
                 ("Dask LocalCluster", 1, _dask(1)), ("Dask LocalCluster", 2, _dask(2))]
    if args.only:
        executors = [e for e in executors if e[0].startswith("Dask") == (args.only == "dask")]
    if args.spaces:
        with tempfile.TemporaryDirectory() as tmp:
            spec = spaces_spec(Path(tmp), args.shared, args.spaces)
            print("| one map, A* scenarios | tasks | spaces built | time building them | "
                  "wall |\n|---|---|---|---|---|")
            for label, fresh in [("a space per map (the worker)", False),
                                 ("a space per scenario", True)] * 2:
                r = measure_spaces(spec, fresh)
                print(f"| {label} | {r['tasks']} | {r['spaces']} | {r['build_s']:.3f} s | "
                      f"{r['wall_s']:.2f} s |", flush=True)
        print()
    print("| workload | executor | workers | tasks | wall | tasks/s | planner time/task | "
          "engine overhead/task | scaling 1 → 2 |")
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        workloads = [("tiny lab", tiny_spec(tmp, args.tiny))] if args.tiny else []
        if not args.complex:
            pass
        elif (args.shared / "benchmarks" / "movingai3d" / "Complex.3dmap").exists():
            (tmp / "c").mkdir()
            workloads.append(("Complex paper_ls", complex_spec(tmp / "c", args.shared,
                                                               args.complex)))
        else:
            print(f"(no Moving AI data under {args.shared}: the Complex workload is skipped)")
        for name, spec in workloads:
            one: dict[str, float] = {}
            for i, (label, workers, make) in enumerate(executors):
                r = measure(spec, make, tmp / f"{name}-{i}".replace(" ", "_"))
                scale = ""
                if workers == 1:
                    one[label] = r["rate"]
                else:
                    scale = f"{100 * r['rate'] / (2 * one[label]):.0f} %"
                print(f"| {name} | {label} | {workers} | {r['tasks']} | {r['wall_s']:.2f} s | "
                      f"{r['rate']:.0f} | {r['own_ms']:.3f} ms | {r['overhead_ms']:.3f} ms | "
                      f"{scale} |", flush=True)
    print(f"\nload after: {load()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
