"""Property-based fuzzing of the contract for the commands besides ``plan``:
mutated TSPLIB files and waypoint files for ``tour``, mutated study specs, random flag sets
of ``compare``, ``convert``, ``study`` and ``experiment``.  Beside the contract (exit 0/1/2,
one line on 2, no file on 2) the answers at exit 0 are checked: a tour's length is the sum
of its legs, never negative; every waypoint row is a waypoint."""

from __future__ import annotations

import contextlib
import io
import json
import re
import tempfile
import time
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from antpath import cli
from antpath.io.tsplib import parse_tsplib, tour_length

ABSURD = ["1e308", "-1e308", "nan", "inf", "-inf", "9" * 25, "-1", "0", "1e300", "4e18",
          "1.5", "+7", "--1", "\u00b2", "", "\x00", "\xff"]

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
            tokens[draw(st.sampled_from(numeric))] = draw(st.sampled_from(ABSURD))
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


def _run(argv, files: dict[str, str]):
    """Run the CLI in a temporary folder holding ``files``: (code, stdout, stderr, folder
    listing after the run, the folder)."""
    d = tempfile.mkdtemp()
    for name, text in files.items():
        (Path(d) / name).write_text(text, encoding="utf-8", errors="surrogateescape")
    argv = [str(Path(d) / a) if a.split("/")[0] in files or a.endswith(
        (".json", ".csv", ".md", ".npy", ".toml", ".html")) or a.startswith("out")
        else a for a in argv]
    out, err = io.StringIO(), io.StringIO()
    t = time.perf_counter()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    assert time.perf_counter() - t < 60
    e = err.getvalue()
    assert code in (0, 1, 2), (argv, code, e)
    if code == 2:
        assert e.count("\n") == 1 and e.startswith("antpath: error: "), (argv, e)
        made = [p for p in Path(d).rglob("*") if p.name not in files]
        assert not made, (argv, made)
    assert "Traceback" not in e, e
    return code, out.getvalue(), e, Path(d)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tsplib_files())
def test_mutated_tsplib_files_keep_the_contract_and_answer_right(text):
    code, out, err, d = _run(["tour", "t.tsp", "--out", "r.json", "-q"], {"t.tsp": text})
    assert code in (0, 2), err
    if code == 0:
        rec = json.loads((d / "r.json").read_text())
        inst = parse_tsplib((d / "t.tsp").read_text(encoding="utf-8"))
        assert sorted(rec["order"]) == list(range(inst.dimension))
        assert rec["length"] == tour_length(inst.matrix, rec["order"]) >= 0
        assert "warning" not in err


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(waypoint_files())
def test_mutated_waypoint_files_never_lose_a_row(text):
    code, out, err, d = _run(["tour", "lab", "--waypoints", "w.csv", "--out", "r.json", "-q"],
                             {"w.csv": text})
    if code == 0:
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
    code, out, err, d = _run(["study", "s.toml", "--out", "out", "--max-tasks", "40",
                              "--workers", "1", "-q"], {"s.toml": text})
    if code == 0:
        assert (d / "out" / "results.parquet").is_file()


def mostly(good, bad):
    return st.one_of(st.sampled_from(good), st.sampled_from(good), st.sampled_from(good),
                     st.sampled_from(bad))


COMPARE_VALUES = {
    "--pair": mostly(["case1", "case2"], ["nope"]),
    "--start": mostly(["7,1,0", "2,6,1"], ["99,0,0", "a,b,c", "9" * 25 + ",0,0"]),
    "--goal": mostly(["2,6,1", "7,1,0"], ["-1,0,0"]),
    "--planners": mostly(["astar", "astar,dijkstra", "paper,astar"], ["nosuch", ","]),
    "--iterations": mostly(["2", "3"], ["0", "x"]),
    "--ants": mostly(["3"], ["0"]),
    "--out": mostly(["out", "out/sub"], ["r.json"]),
    "--html": mostly(["v.html", "out/v.html"], ["out", "out/compare.md"]),
    "--formats": mostly(["png"], ["gif"]),
    "--scheduler": st.sampled_from(["tcp://h:notaport", "udp://h:1", "tcp://h"]),
    "--corner": mostly(["strict", "loose"], ["sideways"]),
}


@st.composite
def compare_flag_sets(draw):
    argv = ["compare", draw(mostly(["lab"], ["nosuchscene"]))]
    for flag in draw(st.lists(st.sampled_from(sorted(COMPARE_VALUES)), max_size=5,
                              unique=True)):
        argv += [flag, draw(COMPARE_VALUES[flag])]
    if "--planners" not in argv:
        argv += ["--planners", "astar"]
    return argv + ["-q"]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(compare_flag_sets())
def test_random_compare_flag_sets_keep_the_contract(argv):
    _run(argv, {})


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(["lab", "nosuch", "m.toml", "m.npy", "bad.toml"]),
       st.sampled_from(["out.npy", "out.toml", "out.3dmap", "out.gif", "m.toml", "out",
                        "out/sub/x.npy", "/dev/null"]))
def test_random_convert_arguments_keep_the_contract(src, dst):
    files = {"m.toml": "[map]\nsize = [3, 3, 2]\n", "bad.toml": "[map\nsize = ["}
    code, out, err, d = _run(["convert", src, dst], files)
    if code == 0 and dst.endswith(".npy") and dst != "/dev/null":
        assert (d / dst).is_file()


EXPERIMENT_BAD = {
    "--seeds": st.sampled_from(["0", "-1", "x", "1e3"]),
    "--first-seed": st.sampled_from(["-1", "y"]),
    "--ants": st.sampled_from(["0", "-3"]),
    "--iterations": st.sampled_from(["0", "z"]),
    "--variants": st.sampled_from(["nosuch", "astar", ","]),
    "--corner": st.sampled_from(["sideways"]),
    "--formats": st.sampled_from(["gif", ""]),
    "--workers": st.sampled_from(["0", "-2"]),
    "--scheduler": st.sampled_from(["tcp://h:notaport", "nowhere", "udp://h:1"]),
    "--plann": st.just("x"),
}


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(sorted(EXPERIMENT_BAD)), min_size=1, max_size=3, unique=True),
       st.data())
def test_bad_experiment_flags_are_one_line_and_write_nothing(flags, data):
    argv = ["experiment", "paper", "--seeds", "1", "--out", "out"]
    for f in flags:
        argv += [f, data.draw(EXPERIMENT_BAD[f])]
    code, out, err, d = _run(argv, {})
    assert code == 2, (argv, err)
