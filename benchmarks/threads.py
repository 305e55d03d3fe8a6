"""The colony's two threads against one in one process, and the global update's cost.

``--section threads`` (default, with ``update``): Complex ``paper`` (8 scenarios spread over
its ``.3dscen``, k = 1) and DA1 ``paper`` (3 queries from the harder half), each solved with
``threads=1`` and ``threads=2`` forced, alternating, in a fresh child process per wait
setting (``--spins``: values of ``GOMP_SPINCOUNT``, ``passive`` for
``OMP_WAIT_POLICY=PASSIVE``), so the only difference between the two columns is the second
thread.  Prints the total time per problem set and the ratio one / two threads.

``--section update``: one bounded global update of a single tour (120 edges) on a store of
``--rows`` rows: antpath's one-pass update (``_kernels.global_update``) against evaporate,
deposit and clamp called one after the other (the general way, the same numbers).

Run from the repository root: ``.venv/bin/python benchmarks/threads.py``.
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
MAI = HERE.parent.parent / "shared" / "benchmarks" / "movingai3d"


def child(rounds: int) -> dict:
    import antpath as ap
    from antpath.colony import preset
    out = {}
    for name in ("Complex", "DA1"):
        if not (MAI / f"{name}.3dmap").is_file():
            continue
        grid = ap.io.load_map(MAI / f"{name}.3dmap")
        scen = ap.io.load_scenarios(MAI / f"{name}.3dmap.3dscen")
        idx = (np.unique(np.linspace(0, len(scen) - 1, 8).round().astype(int))
               if name == "Complex" else
               np.linspace(len(scen) // 2, len(scen) - 1, 3).round().astype(int))
        space = ap.Space(grid, cost=ap.CostModel(climb_weight=1.0 if name == "Complex" else 0.0))
        problems = [ap.Problem(space, scen[i].start, scen[i].goal) for i in idx]
        colony = preset("paper")
        for th in (1, 2):
            colony.solve(problems[0], seed=10_000, threads=th)
        spent = {1: 0.0, 2: 0.0}
        for r in range(rounds):
            for p in problems:
                for th in (1, 2) if r % 2 == 0 else (2, 1):
                    t0 = time.perf_counter()
                    colony.solve(p, seed=r, threads=th)
                    spent[th] += time.perf_counter() - t0
        out[name] = spent
    return out


def section_threads(spins: list[str], rounds: int) -> None:
    print("| wait | map | one thread (s) | two threads (s) | one / two |")
    print("|---|---|---|---|---|")
    for spin in spins:
        env = dict(os.environ)
        env.pop("OMP_WAIT_POLICY", None)
        env.pop("GOMP_SPINCOUNT", None)
        if spin == "passive":
            env["OMP_WAIT_POLICY"] = "PASSIVE"
        else:
            env["GOMP_SPINCOUNT"] = spin
        res = subprocess.run([sys.executable, __file__, "--child", str(rounds)], env=env,
                             capture_output=True, text=True, check=True, cwd=HERE)
        for name, spent in json.loads(res.stdout.splitlines()[-1]).items():
            one, two = spent["1"], spent["2"]
            label = "passive" if spin == "passive" else f"spin {spin}"
            print(f"| {label} | {name} | {one:.3f} | {two:.3f} | {one / two:.2f}x |")


def section_update(rows: int) -> None:
    from antpath import _kernels as K
    rng = np.random.default_rng(1)
    cells = rng.choice(10 * rows, rows, replace=False).astype(np.int64)
    store = K.reset_rows(K.new_pheromone(1.0), cells, 1.0)
    store.rows[:store.nrows] = rng.uniform(0.1, 2.0, (store.nrows, 26))
    path = rng.choice(10 * rows, 121, replace=False).astype(np.int64)
    dirs = rng.integers(0, 26, 120).astype(np.int64)
    tour = K.Tours(path, dirs, np.array([0, 121], np.int64), np.ones(1, bool),
                   np.array([50.0]))
    mc = np.ones(26)

    def general(ph):
        K.evaporate(ph.rows, ph.nrows, 0.9)
        ph = K.deposit(ph._replace(background=ph.background * 0.9), path, dirs, 0, 121, 0,
                       100.0, 50.0, mc)
        K.clamp(ph.rows, ph.nrows, 0.01, 2.0)
        return ph

    def one_pass(ph):
        return K.global_update(ph, tour, mc, 0.9, 0, 100.0, True, 0.01, 2.0)

    print("| update | rows | µs per update (median of 9 x 300) |\n|---|---|---|")
    for label, fn in (("evaporate, deposit, clamp", general), ("one pass", one_pass)):
        ph = fn(K.Pheromone(store.index.copy(), store.row_cells.copy(), store.rows.copy(),
                            store.nrows, store.background))
        times = []
        for _ in range(9):
            t0 = time.perf_counter()
            for _ in range(300):
                ph = fn(ph)
            times.append((time.perf_counter() - t0) / 300)
        print(f"| {label} | {ph.nrows} | {np.median(times) * 1e6:.1f} |")


def main() -> None:
    if len(sys.argv) == 3 and sys.argv[1] == "--child":
        print(json.dumps(child(int(sys.argv[2]))))
        return
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--section", choices=("all", "threads", "update"), default="all")
    ap.add_argument("--spins", default="passive,0,3000,30000,300000")
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--rows", type=int, default=7000)
    args = ap.parse_args()
    print(machine(["numpy", "numba"]))
    print(f"load before: {load()}\n")
    if args.section in ("all", "threads"):
        section_threads(args.spins.split(","), args.rounds)
        print()
    if args.section in ("all", "update"):
        section_update(args.rows)
    print(f"\nload after: {load()}")


if __name__ == "__main__":
    main()
