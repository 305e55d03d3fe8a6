"""Start-up time of antpath's commands: ``import antpath``, ``antpath scenes`` and
``antpath plan lab --planner astar``, each a fresh interpreter (numba's disk cache warm).

Give ``--src DIR`` once or more to time other checkouts' ``src`` folders side by side in the
same run (e.g. a worktree of an older commit), so before and after are measured together::

    python benchmarks/startup.py --src /tmp/antpath-old/src --src src

Prints the median of ``--repeat`` runs per command and checkout, in seconds, and the time of
one first ``plan lab`` with an empty numba cache (what compiling the kernels costs).  With
``--kernels`` it also lists, for that first run of the last ``--src``, every function numba
compiled and the CPU seconds its compilation took, callees' compilations not counted
(numba's event API, ``numba:compile``), so one can see what a command compiles.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _machine import load, machine

COMMANDS = {
    "import antpath": "import antpath",
    "antpath scenes": "from antpath.cli import main; main(['scenes'])",
    "plan lab --planner astar": ("from antpath.cli import main; "
                                 "main(['plan', 'lab', '--pair', 'case1', '--planner', 'astar',"
                                 " '-q'])"),
}


def time_once(code: str, src: str, **extra_env) -> float:
    env = dict(os.environ, PYTHONPATH=src, **extra_env)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], env=env, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


KERNELS = r"""
import sys, time
from collections import defaultdict
from numba.core import event
own, stack = defaultdict(float), []
class Timer(event.Listener):
    def on_start(self, ev):
        stack.append([ev.data["dispatcher"].py_func.__qualname__, time.process_time(), 0.0])
    def on_end(self, ev):
        name, t0, inner = stack.pop()
        dt = time.process_time() - t0
        own[name] += dt - inner
        if stack:
            stack[-1][2] += dt
event.register("numba:compile", Timer())
from antpath.cli import main
main(['plan', 'lab', '--pair', 'case1', '-q'])
for name, t in sorted(own.items(), key=lambda kv: -kv[1]):
    print(f"{t:.2f} {name}")
"""


def compiled_kernels(src: str) -> list[tuple[float, str]]:
    """(CPU seconds, function) for every compilation of a first ``plan lab``."""
    with tempfile.TemporaryDirectory() as cache:
        out = subprocess.run([sys.executable, "-c", KERNELS], check=True, text=True,
                             capture_output=True, env=dict(os.environ, PYTHONPATH=src,
                                                           NUMBA_CACHE_DIR=cache)).stdout
    rows = [line.split(" ", 1) for line in out.splitlines() if line.strip()]
    return [(float(t), name) for t, name in rows]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--src", action="append", default=None,
                    help="a src folder to time (default: this checkout's)")
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--kernels", action="store_true",
                    help="list what the first plan lab compiles, with CPU seconds")
    args = ap.parse_args()
    srcs = args.src or [str(Path(__file__).resolve().parents[1] / "src")]
    for key, value in machine(("numpy", "numba")).items():
        print(f"{key}: {value}")
    print(f"load before: {load()}")
    base = time_once("pass", srcs[0])
    print(f"bare interpreter: {base:.3f} s")
    head = "| command | " + " | ".join(srcs) + " |"
    print(head)
    print("|---|" + "---|" * len(srcs))
    for name, code in COMMANDS.items():
        cells = []
        for src in srcs:
            time_once(code, src)  # warm numba's cache and the OS file cache
            cells.append(statistics.median(time_once(code, src) for _ in range(args.repeat)))
        print(f"| {name} | " + " | ".join(f"{c:.3f} s" for c in cells) + " |")
    plan = ("from antpath.cli import main; "
            "main(['plan', 'lab', '--pair', 'case1', '-q'])")
    for src in srcs:  # the first run on a machine: numba compiles the colony's kernels
        with tempfile.TemporaryDirectory() as cache:
            first = time_once(plan, src, NUMBA_CACHE_DIR=cache)
        print(f"first `plan lab` with an empty numba cache ({src}): {first:.1f} s")
    if args.kernels:
        rows = compiled_kernels(srcs[-1])
        print(f"\nwhat it compiles ({srcs[-1]}): {len(rows)} functions, "
              f"{sum(t for t, _ in rows):.1f} CPU s\n\n| CPU s | function |\n|---|---|")
        for t, name in rows:
            if t >= 0.1:
                print(f"| {t:.2f} | `{name}` |")
        print(f"| {sum(t for t, _ in rows if t < 0.1):.2f} | the other "
              f"{sum(1 for t, _ in rows if t < 0.1)}, under 0.1 s each |")
    print(f"load after: {load()}")


if __name__ == "__main__":
    main()
