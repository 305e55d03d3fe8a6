"""The colony on a busy machine: default threads against one thread, with other programs
running.

A user's machine is rarely idle (a simulator, SLAM, a browser, another study), so this
script makes the load itself: CPU spinners -- plain ``while True: pass`` processes -- on no
core, on one core and on every core.  Under each load it runs the same cases twice in fresh
processes of the installed package, once with antpath's default threads and once with
``NUMBA_NUM_THREADS=1``, alternating the two for ``--rounds`` rounds so that both see the same
machine, and prints each case's median and 90th percentile per run and their ratios.

Cases (each warmed up first, untimed):

- ``lab`` case 1 and case 2 (Table 1, k = 1, strict corners), presets ``paper``,
  ``guided``, ``paper_ls``, ``--seeds`` seeds each;
- Moving AI ``Complex``: ``--scenarios`` scenarios spread over its ``.3dscen`` (k = 1,
  strict), presets ``paper``, ``guided``, ``paper_ls``, 2 seeds each;
- the large work, where threads must pay on an idle machine: Complex ``paper``, ``DA1``
  ``paper`` queries (when the map is present) and a tour's leg matrix on Complex
  (``--waypoints`` random free waypoints, every run the same ones; the legs' ``auto``
  strategy).  ``NUMBA_NUM_THREADS=1`` caps the legs' threads too (:mod:`antpath.cores`).

``--variants omp-passive,omp-active,omp-spin,workqueue`` adds the other ways of running the
threads that were measured when choosing (OpenMP's passive and active waits, a longer spin,
numba's workqueue layer), each in a pass of its own against a one-thread process (an
active wait keeps spinning between runs, so it loads the one-thread process beside it too).

Targets (issue 16), default against one thread under every load: median <= 1.1x and
p90 <= 1.25x on lab and Complex; on an idle machine the large work >= 1.6x faster than
one thread on 2 cores.  The table marks each ratio that misses.

Usage (from the repository root)::

    .venv/bin/python benchmarks/busy.py                 # every load, a few minutes
    .venv/bin/python benchmarks/busy.py --quick         # fewer seeds and scenarios
    .venv/bin/python benchmarks/busy.py --loads 0,1     # chosen loads (spinner counts)
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from _machine import load, machine

HERE = Path(__file__).resolve().parent
SHARED = HERE.parent.parent / "shared" / "benchmarks" / "movingai3d"
PRESETS = ("paper", "guided", "paper_ls")
SMALL = ("lab", "complex")   # the cases held to "never a loss"
#: the cases where threads must pay when the machine is idle (issue 16: Complex ``paper``,
#: DA1 queries, a tour's leg matrix)
LARGE = ("complex:paper", "da1", "legs")


# ------------------------------------------------------------------ the child: one process
def _complex_problems(ap, n: int, k: float = 1.0):
    grid = ap.io.load_map(SHARED / "Complex.3dmap")
    scen = ap.io.load_scenarios(SHARED / "Complex.3dmap.3dscen")
    idx = np.unique(np.linspace(0, len(scen) - 1, n).round().astype(int))
    return grid, [ap.Problem(grid, scen[i].start, scen[i].goal,
                             cost=ap.CostModel(climb_weight=k)) for i in idx]


def _timed_runs(solve, problems, seeds, warm=None) -> list[float]:
    import gc
    (warm or solve)(problems[0], 10_000)  # kernels loaded or compiled, pages touched
    times = []
    gc.disable()
    try:
        for p in problems:
            for s in seeds:
                t0 = time.perf_counter()
                solve(p, s)
                times.append(time.perf_counter() - t0)
    finally:
        gc.enable()
    return times


def child(cases: list[str], seeds: int, scenarios: int, waypoints: int, cache: dict) -> dict:
    """Time every case in this process; {case: [seconds per run]}.  ``cache`` keeps maps
    and problems between requests."""
    import antpath as ap
    from antpath.colony import preset

    out = {}
    scene = ap.io.load_scene("lab")
    lab = [ap.Problem(scene.grid, *scene.pairs[c], cost=ap.CostModel(climb_weight=1.0))
           for c in ("case1", "case2")]
    complex_ = cache.get("complex")
    for case in cases:
        where, name = case.split(":")
        if where == "lab":
            colony = preset(name)
            out[case] = _timed_runs(lambda p, s, c=colony: c.solve(p, seed=s), lab, range(seeds))
        elif where == "complex":
            complex_ = cache["complex"] = complex_ or _complex_problems(ap, scenarios)
            colony = preset(name)
            out[case] = _timed_runs(lambda p, s, c=colony: c.solve(p, seed=s), complex_[1],
                                    range(2))
        elif where == "da1":
            if "da1" not in cache:
                grid = ap.io.load_map(SHARED / "DA1.3dmap")
                scen = ap.io.load_scenarios(SHARED / "DA1.3dmap.3dscen")
                idx = np.linspace(len(scen) // 2, len(scen) - 1, 3).round().astype(int)
                cache["da1"] = [ap.Problem(grid, scen[i].start, scen[i].goal) for i in idx]
            problems = cache["da1"]
            colony = preset(name)
            out[case] = _timed_runs(lambda p, s, c=colony: c.solve(p, seed=s), problems, range(1))
        elif where == "legs":
            from antpath.tour.legs import leg_matrix
            complex_ = cache["complex"] = complex_ or _complex_problems(ap, scenarios)
            grid = complex_[0]
            free = np.argwhere(~grid.occupancy)
            pick = free[np.random.default_rng(16).choice(len(free), waypoints, replace=False)]
            problem = ap.Space(grid)
            names = [f"w{i}" for i in range(len(pick))]
            def legs(p, s, w=pick, n=names):
                return leg_matrix(p, w, n)

            def warm(p, s, w=pick[:3], n=names[:3]):
                return leg_matrix(p, w, n)

            out[case] = _timed_runs(legs, [problem], range(1), warm=warm)
    return out


# ------------------------------------------------------------------ the parent: loads, tables
def spinners(n: int) -> list[subprocess.Popen]:
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(n)]


class Child:
    """A fresh process of the installed package that times one case per request, so that
    the default and the one-thread process can take turns case by case, close in time."""

    def __init__(self, env_extra: dict, args):
        cmd = [sys.executable, str(Path(__file__).resolve()), "--child", "serve",
               "--seeds", str(args.seeds), "--scenarios", str(args.scenarios),
               "--waypoints", str(args.waypoints)]
        env = {k: v for k, v in dict(os.environ, **env_extra).items() if v is not None}
        self.proc = subprocess.Popen(cmd, env=env, cwd=HERE,
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)

    def time(self, case: str) -> list[float]:
        self.proc.stdin.write(case + "\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            raise SystemExit(f"the child process for {case} died (exit {self.proc.wait()})")
        return json.loads(line)[case]

    def close(self):
        self.proc.stdin.close()
        self.proc.wait()


def pct(xs, q) -> float:
    return float(np.percentile(np.asarray(xs), q))


def fmt_ms(s: float) -> str:
    return f"{s * 1e3:.2f}" if s < 1 else f"{s * 1e3:.0f}"


#: other ways to run the threads, for ``--variants`` (each against one thread, like the
#: default, which spins 3,000 turns and then sleeps): OpenMP's passive wait (sleep at once),
#: its active wait, a longer spin before sleeping, numba's workqueue layer.  ``None``: the
#: variable is removed from the child's environment.
VARIANTS = {"omp-passive": {"OMP_WAIT_POLICY": "PASSIVE"},
            "omp-active": {"OMP_WAIT_POLICY": "ACTIVE"},
            "omp-spin": {"OMP_WAIT_POLICY": None, "GOMP_SPINCOUNT": "20000"},
            "workqueue": {"NUMBA_THREADING_LAYER": "workqueue"}}


def measure(cases, args) -> list[dict]:
    """Each load, then each way of running the threads (the default, then ``--variants``)
    in a pass of its own beside a one-thread process: a process whose OpenMP threads wait
    actively keeps a core busy between its runs, and would load its neighbours."""
    rows = []
    for n_spin in args.loads:
        procs = spinners(n_spin)
        try:
            time.sleep(1.0)  # the spinners are up and scheduled
            for label in ["default", *args.variants]:
                rows += _pass(label, VARIANTS.get(label, {}), n_spin, cases, args)
        finally:
            for p in procs:
                p.kill()
            for p in procs:
                p.wait()
        time.sleep(2.0)
    return rows


def _pass(label, env, n_spin, cases, args) -> list[dict]:
    before = load()
    runs = {label: {}, "one": {}}
    children = {label: Child(env, args), "one": Child({"NUMBA_NUM_THREADS": "1"}, args)}
    try:
        for case in cases:
            for _ in range(args.rounds):
                for name, c in children.items():
                    runs[name].setdefault(case, []).extend(c.time(case))
    finally:
        for c in children.values():
            c.close()
    after = load()
    rows = []
    for case in cases:
        d, o = runs[label][case], runs["one"][case]
        rows.append({"spinners": n_spin, "case": case, "variant": label, "runs": len(d),
                     "default_median_s": pct(d, 50), "default_p90_s": pct(d, 90),
                     "one_median_s": pct(o, 50), "one_p90_s": pct(o, 90),
                     "load_before": before, "load_after": after})
    return rows


def verdict(row, cores: int) -> str:
    if row["variant"] != "default":
        return "(not antpath's default)"
    med = row["default_median_s"] / row["one_median_s"]
    p90 = row["default_p90_s"] / row["one_p90_s"]
    where = row["case"].split(":")[0]
    misses = []
    if where in SMALL or row["spinners"] > 0:
        if med > 1.1:
            misses.append("median > 1.1x")
        if p90 > 1.25:
            misses.append("p90 > 1.25x")
    large = where in LARGE or row["case"] in LARGE
    if large and row["spinners"] == 0 and cores >= 2 and 1 / med < 1.6:
        misses.append("speed-up < 1.6x")
    return "; ".join(misses) or "met"


def table(rows, cores) -> str:
    head = ["spinners", "case", "threads", "runs", "median ms", "p90 ms",
            "1 thread median ms", "1 thread p90 ms", "median ratio", "p90 ratio", "target"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        lines.append("| " + " | ".join([
            str(r["spinners"]), r["case"], r["variant"], str(r["runs"]),
            fmt_ms(r["default_median_s"]),
            fmt_ms(r["default_p90_s"]), fmt_ms(r["one_median_s"]), fmt_ms(r["one_p90_s"]),
            f"{r['default_median_s'] / r['one_median_s']:.2f}",
            f"{r['default_p90_s'] / r['one_p90_s']:.2f}", verdict(r, cores)]) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--quick", action="store_true", help="fewer seeds, scenarios, rounds")
    ap.add_argument("--loads", default=None,
                    help="spinner counts, comma-separated (default: 0, 1 and one per core)")
    ap.add_argument("--seeds", type=int, default=40, help="lab seeds per case and preset")
    ap.add_argument("--scenarios", type=int, default=8, help="Complex scenarios")
    ap.add_argument("--waypoints", type=int, default=20, help="leg matrix waypoints")
    ap.add_argument("--rounds", type=int, default=3,
                    help="turns of the default and the one-thread process per case")
    ap.add_argument("--cases", default=None, help="only these cases (comma-separated)")
    ap.add_argument("--variants", default="",
                    help=f"also run the threads these ways: {', '.join(VARIANTS)}")
    ap.add_argument("--json", type=Path, help="write the rows here too")
    args = ap.parse_args(argv)
    if args.child:  # serve: one case per line of stdin, its times as a JSON line
        cache = {}
        for line in sys.stdin:
            print(json.dumps(child([line.strip()], args.seeds, args.scenarios,
                                   args.waypoints, cache)), flush=True)
        return 0
    from antpath.cores import usable_cores
    cores = usable_cores()
    if args.quick:
        args.seeds, args.scenarios, args.rounds = 15, 4, 2
    args.variants = [v for v in args.variants.split(",") if v]
    unknown = set(args.variants) - set(VARIANTS)
    if unknown:
        ap.error(f"unknown variant(s) {', '.join(sorted(unknown))}; known: {', '.join(VARIANTS)}")
    args.loads = ([int(v) for v in args.loads.split(",")] if args.loads
                  else sorted({0, 1, cores}))
    cases = [f"{w}:{p}" for w in ("lab", "complex") for p in PRESETS]
    if (SHARED / "DA1.3dmap").exists():
        cases.append("da1:paper")
    cases.append("legs:auto")
    if not (SHARED / "Complex.3dmap").exists():
        cases = [c for c in cases if c.startswith("lab")]
        print("Moving AI maps not found beside the repository: lab cases only")
    if args.cases:
        cases = [c for c in cases if c in args.cases.split(",")]
    info = machine(["numpy", "numba"])
    print(f"# antpath on a busy machine\n\n{info['cpu']}, {info['cores']} cores "
          f"({cores} usable), {info['memory']}; Python {info['python']}, numba "
          f"{info['versions']['numba']}; antpath {info['antpath_commit']}\n"
          f"a default and a NUMBA_NUM_THREADS=1 process per load, taking {args.rounds} "
          f"turns per case; "
          f"lab {args.seeds} seeds x 2 cases, Complex {args.scenarios} scenarios x 2 seeds")
    t0 = time.perf_counter()
    rows = measure(cases, args)
    print()
    print(table(rows, cores))
    print("\nload (1/5/15 min) per spinner count: " + "; ".join(
        sorted({f"{r['spinners']}: {r['load_before']} -> {r['load_after']}" for r in rows})))
    print(f"total {time.perf_counter() - t0:.0f} s")
    if args.json:
        args.json.write_text(json.dumps({"machine": info, "rows": rows}, indent=1))
    return 0 if all(verdict(r, cores) in ("met", "(not antpath's default)") for r in rows) \
        else 1


if __name__ == "__main__":
    sys.exit(main())
