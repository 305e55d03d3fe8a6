"""How fast ``antpath study --scheduler local`` ends on Ctrl-C: a study on a Dask
LocalCluster of 2 workers is interrupted half a second after its first part file (the
workers mid-task), and the time from the signal to the exit is measured, with the exit code
and whether stderr held the one line the contract promises.

Each checkout named by ``--src`` (default: this one) is interrupted ``--tries`` times, the
checkouts in turns.

    .venv/bin/python benchmarks/interrupt.py [--src SRC ...] [--tries N]
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _machine import load

HERE = Path(__file__).resolve()
SPEC = """[study]
seeds = 3000
[[maps]]
path = "lab"
named = ["case1"]
[[planners]]
name = "paper"
params = { ants = 3, iterations = 60 }
"""


def interrupt_once(src: Path, folder: Path) -> tuple[float, int, bool]:
    spec, out = folder / "s.toml", folder / "o"
    spec.write_text(SPEC)
    shutil.rmtree(out, ignore_errors=True)
    p = subprocess.Popen([sys.executable, "-m", "antpath.cli", "study", str(spec), "--out",
                          str(out), "--scheduler", "local", "--workers", "2", "-q"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         start_new_session=True, env={**os.environ, "PYTHONPATH": str(src)})
    deadline = time.monotonic() + 120
    while not list((out / "parts").glob("part-*.parquet")):
        if p.poll() is not None or time.monotonic() > deadline:
            raise RuntimeError(f"the study ended or stalled before its first part file: "
                               f"{p.stderr.read() if p.poll() is not None else 'timeout'}")
        time.sleep(0.1)
    time.sleep(0.5)
    sent = time.monotonic()
    os.killpg(p.pid, signal.SIGINT)
    _, err = p.communicate(timeout=60)
    return time.monotonic() - sent, p.returncode, err == "antpath: interrupted\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--src", action="append", type=Path,
                        help="a checkout's src folder (repeatable; default this one's)")
    parser.add_argument("--tries", type=int, default=5)
    args = parser.parse_args(argv)
    srcs = args.src or [HERE.parents[1] / "src"]
    print(f"load before: {load()}\n")
    seen: dict = {s: [] for s in srcs}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.tries):
            for src in srcs:
                seen[src].append(interrupt_once(src, Path(tmp)))
    print("| src | tries | exit after SIGINT, median (s) | min-max (s) | exit 130 | one line |")
    print("|---|---|---|---|---|---|")
    for src, rows in seen.items():
        t = [r[0] for r in rows]
        print(f"| {src} | {len(rows)} | {statistics.median(t):.2f} | {min(t):.2f}-{max(t):.2f}"
              f" | {sum(r[1] == 130 for r in rows)} | {sum(r[2] for r in rows)} |")
    print(f"\nload after: {load()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
