"""Golden results: prove that a refactor of antpath changed no result.

``record`` runs a fixed set of plans and the paper experiment through the public CLI entry
point ``antpath.cli.main(argv)`` (in-process, nothing else from antpath is imported, so the
script keeps working when modules move) and writes every result as JSON. ``compare`` checks
two such folders for exact equality: record once on the old commit, once on the new one,
compare, and the refactor is proven result-neutral only if every file is ``same``.

Usage::

    # baseline from a worktree of the old commit (PYTHONPATH shadows the editable install)
    git worktree add /tmp/antpath-base HEAD
    PYTHONPATH=/tmp/antpath-base/src .venv/bin/python benchmarks/golden.py record /tmp/golden-base
    # after the change
    .venv/bin/python benchmarks/golden.py record /tmp/golden-new
    .venv/bin/python benchmarks/golden.py compare /tmp/golden-base /tmp/golden-new

``record OUTDIR [--quick] [--shared DIR]`` (OUTDIR must be empty or new) writes:

- ``lab-<case>-<planner>-s<seed>.json`` -- ``plan lab`` for every planner (paper,
  ant_system, ant_colony_system, max_min_ant_system, paper_ls, aco, astar, dijkstra and
  ``aco --preset ant_system``) on case1 (k = 1), case1 ``--corner loose``, case2 (k = 1) and
  case2 ``--climb-weight 0``, seeds 0, 1 and 2;
- ``mai-<map>-<index>-<planner>.json`` -- the same planners, seed 0, on 10 scenarios spread
  over each of Simple.3dmap and Complex.3dmap (Moving AI 3D, ``--climb-weight 0 --corner
  strict``; the colonies with ``--iterations 10``); ``--quick`` skips Complex. The maps are
  passed by file name from inside their folder, so the recorded ``map_source`` does not
  depend on where the data or the checkout lives;
- ``experiment/results.json`` -- ``experiment paper --seeds 10 --formats png`` (the figures
  and report.md are kept beside it but not compared);
- ``_index.json`` -- every run's argv (with the output file name, not its path) and the exit
  code of ``main`` (0 solved, 1 no path, 2 bad input), plus timings and machine facts.

``compare DIR_A DIR_B`` loads every ``*.json`` under both folders and compares them
recursively: dict keys as sets (key order is not compared), lists element by element, and
scalars with ``==`` *and* the same type (so ``2`` is not ``2.0`` and ``True`` is not ``1``);
floats must be exactly equal, NaN equals NaN, None equals None. It prints one line per file
(same / DIFFERENT with the first differing key path and both values / missing) and exits 1
if anything differs or is missing, else 0.

Ignored keys (wall-clock timings and machine facts, which change from run to run):

- ``elapsed_s`` -- a run's wall time (plan JSON, experiment runs, the index);
- ``time_mean_s``, ``time_to_best_mean_s`` -- experiment summaries of wall times;
- ``total_s`` -- the index's total record time;
- ``python`` -- the experiment config's Python version;
- ``machine`` -- the index's Python / package versions and antpath source location;
- in the experiment's claim whose ``key`` is ``"time"`` ("a good solution in much less
  time"): its ``rows``, ``evidence`` and ``verdict``, because they are medians, a
  Mann-Whitney p-value and a verdict computed from wall times. The claim's ``key``,
  ``claim`` and ``measure`` texts are still compared.

The experiment's ``figures`` map holds file names only (no timings), so it is compared.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import time
import traceback
from importlib import metadata, util
from pathlib import Path

DEFAULT_SHARED = Path(__file__).resolve().parents[2] / "shared"

PLANNERS: list[tuple[str, list[str]]] = [
    (name, ["--planner", name]) for name in
    ("paper", "ant_system", "ant_colony_system", "max_min_ant_system", "paper_ls", "aco",
     "astar", "dijkstra")
] + [("aco-preset-ant_system", ["--planner", "aco", "--preset", "ant_system"])]
EXACT = {"astar", "dijkstra"}

LAB_CASES: list[tuple[str, list[str]]] = [
    ("case1", ["--pair", "case1"]),
    ("case1-loose", ["--pair", "case1", "--corner", "loose"]),
    ("case2", ["--pair", "case2"]),
    ("case2-k0", ["--pair", "case2", "--climb-weight", "0"]),
]
LAB_SEEDS = (0, 1, 2)
MAI_MAPS = ("Simple", "Complex")
MAI_PER_MAP = 10
MAI_ITERATIONS = "10"

IGNORED_KEYS = frozenset({"elapsed_s", "time_mean_s", "time_to_best_mean_s", "total_s",
                          "python", "machine"})
TIME_CLAIM_KEYS = frozenset({"rows", "evidence", "verdict"})
INDEX = "_index.json"


# ------------------------------------------------------------------ record

def _main():
    from antpath.cli import main  # the only antpath name this script uses

    return main


def _run(argv: list[str]) -> tuple[int | None, str | None]:
    """Call ``main(argv)``; return its exit code, or None and the error if it raised."""
    try:
        return _main()(argv), None
    except SystemExit as exc:  # argparse rejects an argument
        return (exc.code if isinstance(exc.code, int) else 2), None
    except Exception as exc:  # recorded; the other runs go on
        traceback.print_exc()
        return None, f"{type(exc).__name__}: {exc}"


def read_scenarios(path: Path) -> list[tuple[int, list[int], list[int]]]:
    """Moving AI .3dscen: ``version 1``, the map name, then ``sx sy sz gx gy gz opt ratio``.

    Returns (0-based scenario index, start, goal) for every scenario."""
    lines = path.read_text().splitlines()
    if not lines or lines[0].split()[:1] != ["version"]:
        raise SystemExit(f"golden: {path}: not a .3dscen file (no 'version' line)")
    out = []
    for line in lines[2:]:
        f = line.split()
        if len(f) >= 6:
            out.append((len(out), [int(v) for v in f[0:3]], [int(v) for v in f[3:6]]))
    return out


def _spread(items: list, n: int) -> list:
    step = max(1, len(items) // n)
    return items[::step][:n]


def _machine() -> dict:
    spec = util.find_spec("antpath")
    origin = spec.origin if spec and spec.origin else "?"
    try:
        commit = subprocess.run(["git", "-C", str(Path(origin).parent), "rev-parse", "HEAD"],
                                capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    versions = {}
    for pkg in ("numpy", "numba", "scipy", "matplotlib"):
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            versions[pkg] = None
    return {"python": platform.python_version(), "platform": platform.platform(),
            "antpath_source": origin, "antpath_commit": commit, "packages": versions}


def _jobs(mai_dir: Path, quick: bool) -> list[tuple[str, list[str], Path | None]]:
    """(output file name, argv without --out/--quiet, folder to run in) for every plan."""
    jobs = []
    for case, case_args in LAB_CASES:
        for seed in LAB_SEEDS:
            for label, planner_args in PLANNERS:
                jobs.append((f"lab-{case}-{label}-s{seed}.json",
                             ["plan", "lab", *case_args, *planner_args, "--seed", str(seed)],
                             None))
    for map_name in MAI_MAPS[:1] if quick else MAI_MAPS:
        map_file = f"{map_name}.3dmap"
        scen = _spread(read_scenarios(mai_dir / f"{map_file}.3dscen"), MAI_PER_MAP)
        for idx, start, goal in scen:
            ends = ["--start", ",".join(map(str, start)), "--goal", ",".join(map(str, goal))]
            for label, planner_args in PLANNERS:
                extra = [] if label in EXACT else ["--iterations", MAI_ITERATIONS]
                jobs.append((f"mai-{map_name.lower()}-{idx:05d}-{label}.json",
                             ["plan", map_file, "--climb-weight", "0", "--corner", "strict",
                              *ends, *planner_args, *extra, "--seed", "0"],
                             mai_dir))
    return jobs


def record(outdir: Path, quick: bool, shared: Path) -> int:
    outdir = outdir.resolve()
    if outdir.exists() and any(outdir.iterdir()):
        print(f"golden: {outdir} is not empty; record into a new folder", file=sys.stderr)
        return 2
    outdir.mkdir(parents=True, exist_ok=True)
    mai_dir = (shared / "benchmarks" / "movingai3d").resolve()
    jobs = _jobs(mai_dir, quick)
    index: dict = {"quick": quick, "machine": _machine(), "runs": [], "experiment": None}
    t_all = time.perf_counter()
    home = Path.cwd()
    n = len(jobs) + 1
    for i, (name, argv, cwd) in enumerate(jobs, 1):
        full = [*argv, "--out", str(outdir / name), "--quiet"]
        t0 = time.perf_counter()
        os.chdir(cwd or home)
        try:
            rc, err = _run(full)
        finally:
            os.chdir(home)
        dt = time.perf_counter() - t0
        entry = {"file": name, "argv": [*argv, "--out", name, "--quiet"], "rc": rc,
                 "written": (outdir / name).is_file(), "elapsed_s": dt}
        if err:
            entry["error"] = err
        index["runs"].append(entry)
        print(f"[{i:3d}/{n}] {name:<52} rc={rc} {dt:7.2f} s", flush=True)

    exp_dir = outdir / "experiment"
    argv = ["experiment", "paper", "--seeds", "10", "--out", str(exp_dir), "--quiet",
            "--formats", "png"]
    t0 = time.perf_counter()
    rc, err = _run(argv)
    dt = time.perf_counter() - t0
    index["experiment"] = {"argv": [*argv[:5], "experiment", *argv[6:]], "rc": rc,
                           "written": (exp_dir / "results.json").is_file(), "elapsed_s": dt,
                           **({"error": err} if err else {})}
    print(f"[{n:3d}/{n}] {'experiment/results.json':<52} rc={rc} {dt:7.2f} s", flush=True)

    total = time.perf_counter() - t_all
    index["total_s"] = total
    (outdir / INDEX).write_text(json.dumps(index, indent=1) + "\n")
    bad = [r["file"] for r in index["runs"] if r["rc"] not in (0, 1) or not r["written"]]
    if rc != 0:
        bad.append("experiment")
    print(f"recorded {n} runs into {outdir} in {total:.1f} s"
          + (f"; {len(bad)} did not give a result: {', '.join(bad)}" if bad else ""))
    return 0


# ------------------------------------------------------------------ compare

class _Diff(Exception):
    def __init__(self, path: str, a, b):
        super().__init__(path)
        self.path, self.a, self.b = path, a, b


def _short(v, width: int = 60) -> str:
    s = "<absent>" if v is _ABSENT else json.dumps(v) if not isinstance(v, float) else repr(v)
    return s if len(s) <= width else s[:width - 3] + "..."


_ABSENT = object()


def _equal_scalar(a, b) -> bool:
    if type(a) is not type(b):
        return False
    if isinstance(a, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def diff(a, b, path: str = "") -> None:
    """Raise _Diff at the first place ``a`` and ``b`` differ (ignored keys skipped)."""
    if isinstance(a, dict) and isinstance(b, dict):
        skip = IGNORED_KEYS
        if a.get("key") == "time" == b.get("key") and "claim" in a:
            skip = skip | TIME_CLAIM_KEYS
        for k in list(a) + [k for k in b if k not in a]:
            if k in skip:
                continue
            sub = f"{path}.{k}" if path else k
            if k not in a or k not in b:
                raise _Diff(sub, a.get(k, _ABSENT), b.get(k, _ABSENT))
            diff(a[k], b[k], sub)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            raise _Diff(f"{path} (length)", len(a), len(b))
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            diff(x, y, f"{path}[{i}]")
    elif not _equal_scalar(a, b):
        raise _Diff(path or "<root>", a, b)


def _load(path: Path):
    return json.loads(path.read_text())  # NaN / Infinity parse to floats


def compare(dir_a: Path, dir_b: Path) -> int:
    for d in (dir_a, dir_b):
        if not d.is_dir():
            print(f"golden: {d}: no such folder", file=sys.stderr)
            return 2
    files_a = {p.relative_to(dir_a).as_posix() for p in dir_a.rglob("*.json")}
    files_b = {p.relative_to(dir_b).as_posix() for p in dir_b.rglob("*.json")}
    names = sorted(files_a | files_b)
    width = max((len(n) for n in names), default=10)
    counts = {"same": 0, "DIFFERENT": 0, "missing": 0}
    for name in names:
        if name not in files_a or name not in files_b:
            where = dir_b if name not in files_b else dir_a
            counts["missing"] += 1
            print(f"{name:<{width}}  missing in {where}")
            continue
        try:
            diff(_load(dir_a / name), _load(dir_b / name))
        except _Diff as d:
            counts["DIFFERENT"] += 1
            print(f"{name:<{width}}  DIFFERENT at {d.path}: {_short(d.a)} != {_short(d.b)}")
            continue
        counts["same"] += 1
        print(f"{name:<{width}}  same")
    print(f"{len(names)} files: {counts['same']} same, {counts['DIFFERENT']} different, "
          f"{counts['missing']} missing")
    return 0 if counts["same"] == len(names) and names else 1


# ------------------------------------------------------------------ command line

def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("record", help="run the golden set and write its JSON into OUTDIR")
    r.add_argument("outdir", type=Path, metavar="OUTDIR")
    r.add_argument("--quick", action="store_true", help="skip the Complex.3dmap scenarios")
    r.add_argument("--shared", type=Path, default=DEFAULT_SHARED,
                   help="the shared folder holding benchmarks/movingai3d")
    c = sub.add_parser("compare", help="compare two recorded folders exactly")
    c.add_argument("dir_a", type=Path, metavar="DIR_A")
    c.add_argument("dir_b", type=Path, metavar="DIR_B")
    return p


def cli(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if args.command == "record":
        return record(args.outdir, args.quick, args.shared)
    return compare(args.dir_a, args.dir_b)


if __name__ == "__main__":
    sys.exit(cli())
