"""Property-based fuzzing of the contract with damaged input files: every map reader's input
mutated (bounded time and memory, one line naming the file), TSPLIB and waypoint files for
``tour`` and study specs for ``study`` (exit 0/1/2, one line on 2, no file on 2, and the
answers at exit 0 right: a tour's length is the sum of its legs, never negative; every
waypoint row is a waypoint).  Random flag sets are in test_fuzz_flags.py."""

from __future__ import annotations

import json
import re
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pypcd4 import Encoding, PointCloud

from antpath import MapFormatError, VoxelGrid
from antpath.io import load_scene, save_map
from antpath.io.tsplib import parse_tsplib, tour_length
from helpers import cli_in_a_folder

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


# ------------------------------------------------------------------ tour and study inputs
ABSURD_NUMBERS = ["1e308", "-1e308", "nan", "inf", "-inf", "9" * 25, "-1", "0", "1e300",
                  "4e18", "1.5", "+7", "--1", "\u00b2", "", "\x00", "\xff"]


TSP_SEEDS = {
    "coords": "NAME : c\nTYPE : TSP\nDIMENSION : 5\nEDGE_WEIGHT_TYPE : {kind}\n"
              "NODE_COORD_SECTION\n1 0 0\n2 3 0\n3 3 4\n4 0 4\n5 1 2\nEOF\n",
    "full": "NAME : f\nTYPE : {tsp}\nDIMENSION : 4\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
            "EDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n0 3 5 4\n3 0 4 5\n"
            "5 4 0 3\n4 5 3 0\nEOF\n",
    "upper": "NAME : u\nTYPE : TSP\nDIMENSION : 4\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
             "EDGE_WEIGHT_FORMAT : UPPER_ROW\nEDGE_WEIGHT_SECTION\n3 5 4\n4 5\n3\nEOF\n",
}


def _mutate_numbers(draw, text: str) -> str:
    """Some numbers of ``text`` replaced by absurd ones, some lines dropped or repeated."""
    tokens = re.split(r"(\s+)", text)
    numeric = [i for i, t in enumerate(tokens) if re.fullmatch(r"-?\d+(\.\d+)?", t)]
    for _ in range(draw(st.integers(0, 3))):
        if numeric:
            tokens[draw(st.sampled_from(numeric))] = draw(st.sampled_from(ABSURD_NUMBERS))
    lines = "".join(tokens).split("\n")
    for _ in range(draw(st.integers(0, 2))):
        i = draw(st.integers(0, len(lines) - 1))
        kind = draw(st.sampled_from(["drop", "repeat", "cut"]))
        if kind == "drop":
            del lines[i]
        elif kind == "repeat":
            lines[i:i] = [lines[i]] * draw(st.integers(1, 3))
        else:
            lines[i] = lines[i][: len(lines[i]) // 2]
    return "\n".join(lines)


@st.composite
def tsplib_files(draw):
    key = draw(st.sampled_from(sorted(TSP_SEEDS)))
    text = TSP_SEEDS[key].format(
        kind=draw(st.sampled_from(["EUC_2D", "CEIL_2D", "ATT", "MAN_2D", "MAX_2D", "GEO"])),
        tsp=draw(st.sampled_from(["TSP", "ATSP"])))
    return _mutate_numbers(draw, text)


@st.composite
def waypoint_files(draw):
    rows = [draw(st.sampled_from(["x,y,z", "X;Y;Z", "# a comment", ""]))]
    for _ in range(draw(st.integers(1, 6))):
        rows.append(draw(st.sampled_from(["7,1,0", "6,0,0", "2,6,1", "1,9,0", "7,1,0"])))
    return _mutate_numbers(draw, "\n".join(rows) + "\n")


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tsplib_files())
def test_mutated_tsplib_files_keep_the_contract_and_answer_right(text):
    with cli_in_a_folder(["tour", "t.tsp", "--out", "r.json", "-q"],
                         {"t.tsp": text}) as (code, out, err, d):
        assert code in (0, 2), err
        if code != 0:
            return
        rec = json.loads((d / "r.json").read_text())
        inst = parse_tsplib((d / "t.tsp").read_text(encoding="utf-8"))
        assert sorted(rec["order"]) == list(range(inst.dimension))
        assert rec["length"] == tour_length(inst.matrix, rec["order"]) >= 0
        assert "warning" not in err


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(waypoint_files())
def test_mutated_waypoint_files_never_lose_a_row(text):
    with cli_in_a_folder(["tour", "lab", "--waypoints", "w.csv", "--out", "r.json", "-q"],
                         {"w.csv": text}) as (code, out, err, d):
        if code != 0:
            return
        rec = json.loads((d / "r.json").read_text())
        data_rows = [ln for ln in text.splitlines()
                     if re.search(r"\d", ln.split("#", 1)[0])]
        assert len(rec["waypoints"]) == len(data_rows), (text, rec["waypoints"])


SPEC = """[study]
seeds = 2
corner = "strict"
[[maps]]
path = "lab"
named = ["case1"]
random_pairs = 1
random_seed = 3
[[planners]]
name = "paper"
params = { ants = [3, 4], iterations = 2 }
[[planners]]
name = "astar"
"""


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_mutated_study_specs_keep_the_contract(data):
    text = _mutate_numbers(data.draw, SPEC)
    with cli_in_a_folder(["study", "s.toml", "--out", "out", "--max-tasks", "40",
                          "--workers", "1", "-q"], {"s.toml": text}) as (code, out, err, d):
        if code == 0:
            assert (d / "out" / "results.parquet").is_file()
