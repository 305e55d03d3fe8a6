"""Property-based fuzzing of the contract: every reader's input mutated, random
``plan`` flag sets; only the contract is asserted -- exits 0/1/2, one stderr line on 2, no
file on 2, bounded time and memory."""

from __future__ import annotations

import contextlib
import io
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pypcd4 import Encoding, PointCloud

from antpath import MapFormatError, VoxelGrid, cli
from antpath.io import load_scene, save_map

SUFFIXES = (".toml", ".3dmap", ".npy", ".binvox", ".bt", ".ot", ".ply", ".pcd", ".xyz", ".las",
            ".laz")
#: a reader may take this long and this much memory on a file of a few hundred bytes
READ_S, READ_BYTES = 2.0, 200 * 2**20


def _seed_files() -> dict[str, bytes]:
    occ = np.zeros((4, 3, 2), bool)
    occ[1:3, 1, :] = True
    g = VoxelGrid(occ, cell_size=0.5, origin=(1.0, -2.0, 0.0), name="seed")
    out = {}
    with tempfile.TemporaryDirectory() as d:
        for suffix in SUFFIXES:
            p = Path(d) / f"seed{suffix}"
            save_map(g if suffix not in (".3dmap", ".npy") else VoxelGrid(occ), p)
            out[suffix] = p.read_bytes()
        # and an encoding only a library writes: binary_compressed PCD (pypcd4)
        pts = np.repeat(np.array([[1.25, -1.75, 0.25], [1.75, -1.75, 0.75]], np.float32),
                        4, axis=0)
        p = Path(d) / "compressed.pcd"
        PointCloud.from_xyz_points(pts).save(p, encoding=Encoding.BINARY_COMPRESSED)
        out["compressed.pcd"] = p.read_bytes()
    assert b"DATA binary_compressed" in out["compressed.pcd"]
    return out


SEEDS = _seed_files()

# the mutations a damaged or hostile file shows: flipped, inserted, deleted, repeated bytes,
# a cut, and numbers replaced by absurd ones
ABSURD = [b"1e308", b"-1e308", b"nan", b"inf", b"9" * 25, b"-1", b"0", b"[[[[[[[[", b"\x00",
          b"99999999999999999999", b"1e-320", b"\xff\xfe"]


@st.composite
def mutated(draw):
    key = draw(st.sampled_from(sorted(SEEDS)))
    suffix = Path(key).suffix or key
    data = bytearray(SEEDS[key])
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["flip", "insert", "delete", "cut", "absurd", "repeat"]))
        i = draw(st.integers(0, max(len(data) - 1, 0)))
        if kind == "flip" and data:
            data[i] ^= 1 << draw(st.integers(0, 7))
        elif kind == "insert":
            data[i:i] = draw(st.binary(min_size=1, max_size=8))
        elif kind == "delete":
            del data[i:i + draw(st.integers(1, 16))]
        elif kind == "cut":
            del data[i:]
        elif kind == "absurd":
            digits = [j for j in range(len(data)) if chr(data[j]).isdigit()]
            j = draw(st.sampled_from(digits)) if digits else i
            data[j:j + 1] = draw(st.sampled_from(ABSURD))
        elif kind == "repeat":
            data[i:i] = data[i:i + draw(st.integers(1, 64))] * draw(st.integers(2, 50))
    return suffix, bytes(data)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_every_reader_takes_any_mutation_within_the_contract(case):
    suffix, data = case
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / f"m{suffix}"
        path.write_bytes(data)
        tracemalloc.start()
        t = time.perf_counter()
        try:
            load_scene(path).grid  # noqa: B018 - deferred scenes voxelise on first use
        except MapFormatError as exc:
            msg = str(exc)
            assert "\n" not in msg and str(path) in msg, msg
            assert " object at 0x" not in msg, msg
        finally:
            _, peak = tracemalloc.get_traced_memory()
            tracemalloc.stop()
        assert time.perf_counter() - t < READ_S
        assert peak < READ_BYTES


# ------------------------------------------------------------------ random flag sets
VALUES = {
    "--planner": st.sampled_from(["astar", "dijkstra", "paper", "nosuch"]),
    "--pair": st.sampled_from(["case1", "case2", "nope"]),
    "--start": st.sampled_from(["7,1,0", "0,0,0", "99,0,0", "-1,2,3", "a,b,c", "1,2"]),
    "--goal": st.sampled_from(["2,6,1", "9,9,4", "5,5,5", "1e9,0,0"]),
    "--start-cell": st.sampled_from(["18", "0", "501", "9" * 30]),
    "--corner": st.sampled_from(["strict", "loose", "sideways"]),
    "--climb-weight": st.sampled_from(["0", "1", "2.5", "-1", "nan", "1e308", "1e400"]),
    "--climb": st.sampled_from(["ascent", "abs"]),
    "--seed": st.sampled_from(["0", "7", "-3", "x"]),
    "--iterations": st.sampled_from(["1", "3", "0", "1e3"]),
    "--ants": st.sampled_from(["2", "5", "0"]),
    "--uav-radius": st.sampled_from(["0", "0.1", "0.6", "5", "inf"]),
    "--margin": st.sampled_from(["0", "0.2", "-1"]),
    "--clearance-measure": st.sampled_from(["centre", "cell"]),
    "--smooth": st.sampled_from(["none", "shortcut", "spline", "bogus"]),
    "--export": st.sampled_from(["w.csv", "w.plan", "w.waypoints", "w.txt", "r.json"]),
    "--home": st.sampled_from(["47.3,8.5,400", "91,0,0", "x"]),
    "--heading": st.sampled_from(["30", "nan"]),
    "--out": st.sampled_from(["r.json", "-", "sub/r.json", "w.csv"]),
    "--resolution": st.sampled_from(["0.5", "0"]),
    "--plann": st.just("astar"),
}
FLAGS = sorted(VALUES)


@st.composite
def flag_sets(draw):
    argv = ["plan", draw(st.sampled_from(["lab", "nosuchscene"]))]
    for flag in draw(st.lists(st.sampled_from(FLAGS), max_size=6, unique=True)):
        argv += [flag, draw(VALUES[flag])]
    if draw(st.booleans()):
        argv.append("--quiet")
    return argv


def mostly(good, bad):
    """Values of one flag: a good one three times in four."""
    return st.one_of(st.sampled_from(good), st.sampled_from(good), st.sampled_from(good),
                     st.sampled_from(bad))


TOUR_WAYPOINT = mostly(["7,1,0", "2,6,1", "0,0,0", "1,9,0", "9,2,2"], ["99,0,0", "a,b,c", "1,2"])
TOUR_VALUES = {
    "--waypoint": TOUR_WAYPOINT,
    "--waypoints": st.sampled_from(["w.csv", "nosuch.csv"]),
    "--start": mostly(["6,0,0", "9,9,4"], ["-1,0,0"]),
    "--open": None,
    "--method": mostly(["auto", "exact", "colony"], ["greedy"]),
    "--preset": mostly(["mmas", "acs"], ["as"]),
    "--corner": mostly(["strict", "loose"], ["sideways"]),
    "--climb-weight": mostly(["0", "1", "2.5"], ["-1", "nan", "1e400"]),
    "--seed": mostly(["0", "7"], ["-3"]),
    "--time-limit": mostly(["1", "5"], ["0", "-1", "inf"]),
    "--workers": mostly(["0", "1", "2"], ["-1"]),
    "--uav-radius": mostly(["0", "0.1", "0.4"], ["5", "inf"]),
    "--smooth": mostly(["none", "shortcut", "spline"], ["bogus"]),
    "--export": mostly(["t.csv", "t.plan"], ["t.txt", "r.json"]),
    "--home": mostly(["47.3,8.5,400"], ["91,0,0"]),
    "--out": mostly(["r.json", "-", "sub/r.json"], ["t.csv"]),
}
TOUR_FLAGS = sorted(TOUR_VALUES)


@st.composite
def tour_flag_sets(draw):
    argv = ["tour", draw(mostly(["lab"], ["nosuchscene"]))]
    for flag in draw(st.lists(st.sampled_from(TOUR_FLAGS), max_size=6, unique=True)):
        argv += [flag] if TOUR_VALUES[flag] is None else [flag, draw(TOUR_VALUES[flag])]
    for _ in range(draw(st.integers(1, 4))):  # more waypoints, repeats allowed
        argv += ["--waypoint", draw(TOUR_WAYPOINT)]
    if draw(st.booleans()):
        argv.append("--quiet")
    return argv


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(flag_sets())
def test_random_flag_sets_keep_the_contract(argv):
    _keeps_the_contract(argv)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tour_flag_sets())
def test_random_tour_flag_sets_keep_the_contract(argv):
    _keeps_the_contract(argv, inputs={"w.csv": "x,y,z\n7,1,0\n2,6,1\n1,9,0\n"})


def _keeps_the_contract(argv, inputs=None):
    """Exit 0, 1 or 2 within 30 s; on 2 exactly one ``antpath: error:`` line and no file
    written.  ``inputs`` are files made in the temporary folder before the run."""
    with tempfile.TemporaryDirectory() as d:
        for name, text in (inputs or {}).items():
            (Path(d) / name).write_text(text)
        argv = [a if not a.endswith((".json", ".csv", ".plan", ".waypoints", ".txt"))
                else str(Path(d) / a) for a in argv]
        out, err = io.StringIO(), io.StringIO()
        t = time.perf_counter()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = cli.main(argv)
        assert time.perf_counter() - t < 30
        e = err.getvalue()
        assert code in (0, 1, 2), (argv, code, e)
        if code == 2:
            assert e.count("\n") == 1 and e.startswith("antpath: error: "), (argv, e)
            made = [p for p in Path(d).rglob("*") if p.name not in (inputs or {})]
            assert not made, (argv, made)
