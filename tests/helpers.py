"""Small builders and runners shared by several test files (imported as ``from helpers
import ...``, like :mod:`graph_oracle`); the fixtures are in ``conftest.py``."""

from __future__ import annotations

import contextlib
import importlib.util
import io
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from antpath import MapFormatError, Problem, Result, VoxelGrid
from antpath.io import load_map, load_scene

#: the repository (``docs/``, ``README.md``) and the Moving AI maps shared beside it
REPO = Path(__file__).resolve().parents[1]
MOVINGAI = REPO.parent / "shared" / "benchmarks" / "movingai3d"
TSPLIB = REPO.parent / "shared" / "benchmarks" / "tsplib"

#: for tests of OctoMap files, which need the optional ``pyoctomap`` binding
needs_pyoctomap = pytest.mark.skipif(importlib.util.find_spec("pyoctomap") is None,
                                     reason="OctoMap files need the pyoctomap package")
#: for tests on the Moving AI maps, read from the shared folder (never copied in)
needs_movingai = pytest.mark.skipif(not (MOVINGAI / "Complex.3dmap").is_file(),
                                    reason="needs ../shared/benchmarks/movingai3d")


# ------------------------------------------------------------------ problems and grids
def lab(case: str = "case1", cost=None) -> Problem:
    """The built-in lab scene's problem for one of its pairs."""
    scene = load_scene("lab")
    return Problem(scene.grid, *scene.pairs[case], cost=cost)


def grid(shape=(4, 4, 3), blocked=(), **kw) -> VoxelGrid:
    """An empty grid of ``shape`` with the ``blocked`` cells occupied."""
    occ = np.zeros(shape, bool)
    for c in blocked:
        occ[c] = True
    return VoxelGrid(occ, **kw)


def tiny() -> VoxelGrid:
    """A 4x3x2 room with a wall of four cells in the middle."""
    return grid((4, 3, 2), blocked=[(x, 1, z) for x in (1, 2) for z in (0, 1)], name="tiny")


def some_grid() -> VoxelGrid:
    """A 3x4x2 grid with two occupied cells, named ``some``."""
    return grid((3, 4, 2), blocked=[(0, 1, 1), (2, 3, 0)], name="some")


class Cheat:
    """A planner that breaks the rules: one jump from start to goal, called solved."""

    def solve(self, problem, *, seed=None, callback=None):
        path = np.array([problem.start, problem.goal])        # one giant leap: not a move
        c = problem.cost.path_cost(path)
        return Result(status="solved", planner="cheat", problem=problem, path=path,
                      cost=c.cost, length=c.length, climb=c.climb, seed=seed, params={},
                      elapsed_s=0.0)


def tsplib_coords(rows, kind="EUC_2D", name="c") -> str:
    """A TSPLIB file of the cities at ``rows`` (one coordinate tuple per city)."""
    body = "\n".join(f"{i} {' '.join(map(str, r))}" for i, r in enumerate(rows, 1))
    return (f"NAME : {name}\nTYPE : TSP\nDIMENSION : {len(rows)}\nEDGE_WEIGHT_TYPE : {kind}\n"
            f"NODE_COORD_SECTION\n{body}\nEOF\n")


def tsplib_explicit(n, body, fmt="FULL_MATRIX") -> str:
    """A TSPLIB file of ``n`` nodes whose weights ``body`` is written in ``fmt``."""
    return (f"NAME : t\nTYPE : TSP\nDIMENSION : {n}\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
            f"EDGE_WEIGHT_FORMAT : {fmt}\nEDGE_WEIGHT_SECTION\n{body}\nEOF\n")


def without_timings(value):
    """A record without what a rerun measures rather than computes (its wall times)."""
    if isinstance(value, dict):
        return {k: without_timings(v) for k, v in value.items()
                if k not in ("elapsed_s", "time_mean_s", "time_to_best_mean_s")}
    if isinstance(value, list):
        return [without_timings(v) for v in value]
    return value


# ------------------------------------------------------------------ the command line
def without_compile_note(err: str) -> str:
    """``err`` without the line that says kernels are being compiled (only a cold numba
    cache prints it, whatever the machine's load; it is no error and no warning)."""
    return "".join(line for line in err.splitlines(keepends=True)
                   if not line.startswith("antpath: compiling"))


def run(capsys, *argv):
    """Run the CLI in-process: (exit code, stdout, stderr less the compile note, which only
    a cold numba cache prints)."""
    from antpath import cli

    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, without_compile_note(err)


def refused(code, out, err, *must, absent=()):
    """The contract's exit 2: one ``antpath: error:`` line holding every ``must``, and no
    file of ``absent`` written."""
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("antpath: error: "), err
    for m in must:
        assert m in err, err
    for f in absent:
        assert not Path(f).exists(), f


#: argument endings that name a file of the run (made in its temporary folder)
_FILE_ENDINGS = (".json", ".csv", ".plan", ".waypoints", ".txt", ".md", ".npy", ".toml",
                 ".html")


@contextlib.contextmanager
def cli_in_a_folder(argv, files=None, seconds=60):
    """Run the CLI in-process in a temporary folder holding ``files`` ({name: text}), file
    arguments made to point into it, and check the contract whatever the outcome: exit 0,
    1 or 2 within ``seconds``, no traceback, and on 2 one ``antpath: error:`` line and
    nothing written.  Yields (code, stdout, stderr, folder) while the folder exists."""
    from antpath import cli

    files = files or {}
    with tempfile.TemporaryDirectory() as name:
        d = Path(name)
        for file, text in files.items():
            (d / file).write_text(text, encoding="utf-8", errors="surrogateescape")
        argv = [str(d / a) if a.split("/")[0] in files or a.endswith(_FILE_ENDINGS)
                or a.startswith("out") else a for a in argv]
        out, err = io.StringIO(), io.StringIO()
        t = time.perf_counter()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = cli.main(argv)
        assert time.perf_counter() - t < seconds
        e = err.getvalue()
        assert code in (0, 1, 2), (argv, code, e)
        assert "Traceback" not in e, e
        if code == 2:
            assert e.count("\n") == 1 and e.startswith("antpath: error: "), (argv, e)
            made = [p for p in d.rglob("*") if p.name not in files]
            assert not made, (argv, made)
        yield code, out.getvalue(), e, d


# ------------------------------------------------------------------ map files
def write(path, data):
    """Write ``data`` (text as ASCII, or bytes) to ``path`` and return the path."""
    if isinstance(data, str):
        data = data.encode("ascii")
    path.write_bytes(data)
    return path


def err_line(exc) -> str:
    """The message of a caught error, checked to be one line."""
    msg = str(exc.value)
    assert "\n" not in msg
    return msg


def assert_refused(path, content: bytes, match: str, read=load_map) -> None:
    """Reading ``content`` from ``path`` fails with a one-line error naming the file."""
    write(path, content)
    with pytest.raises(MapFormatError, match=match) as exc:
        read(path)
    assert str(path) in err_line(exc)


def interrupt_after(argv, out, *, wait_s: float = 8.0, within_s: float = 3.0) -> None:
    """Start ``python -m antpath ARGV``, send it Ctrl-C (SIGINT) after ``wait_s`` seconds of
    work, and check the contract: exit 130 within ``within_s`` seconds (a second in the
    contract, with slack for a shared machine), one line on stderr, ``out`` not written."""
    import os
    import signal
    import subprocess
    import sys

    p = subprocess.Popen([sys.executable, "-m", "antpath", *map(str, argv)],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        time.sleep(wait_s)   # the map is loaded and the work is running
        assert p.poll() is None, p.stderr.read()
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=30)
    finally:
        p.kill()
    assert time.monotonic() - sent < within_s
    # a cold numba cache (a fresh clone) adds the compile note first: no error, no warning
    assert p.returncode == 130 and without_compile_note(err) == "antpath: interrupted\n", err
    assert not out.exists()
