"""``antpath plan``, tested in-process: the endpoints (a pair, cells, cell numbers), the
summary, the record file, exit codes 0, 1, 2 and 3, one-line errors on bad input and bad
values.  Its other options are in test_plan_options.py, its outputs beside the record in
test_plan_outputs.py, the record's keys in test_plan_record.py; what every command shares is
in tests/contract/."""

import json
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from antpath import AStar, Result
from antpath.planners import PLANNERS
from helpers import Cheat, run, write

WALLED = """\
name = "walled"
[grid]
size = [5, 3, 2]
[[box]]
from = [2, 0, 0]
to = [2, 2, 1]
[[pair]]
name = "blocked"
start = [0, 1, 0]
goal = [4, 1, 1]
"""

PLAN = ["plan", "lab", "--pair", "case1", "--planner", "astar", "--quiet"]


# ------------------------------------------------------------------ endpoints and exit codes
def test_plan_case1_with_astar(capsys):
    code, out, err = run(capsys, "plan", "lab", "--pair", "case1", "--planner", "astar")
    assert code == 0 and err == ""
    assert out.startswith("astar: solved on lab (7, 1, 0) -> (2, 6, 1) (strict corners, k=1)")
    assert "W = 10.7067  (L = 8.7067 m, h = 2.0000 m), 7 cells" in out
    assert "seed 0" in out
    assert "cells: 18 " in out and out.rstrip().endswith(" 163")


def test_plan_by_cell_numbers_with_options(capsys):
    code, out, _ = run(capsys, "plan", "lab", "--start-cell", 7, "--goal-cell", 92,
                       "--planner", "dijkstra", "--climb-weight", 0, "--corner", "loose")
    assert code == 0
    assert out.startswith("dijkstra: solved on lab (6, 0, 0) -> (1, 9, 0) (loose corners, k=0)")


def test_explicit_endpoints_override_the_pair(capsys):
    code, out, _ = run(capsys, "plan", "lab", "--pair", "case1", "--goal-cell", 92,
                       "--planner", "astar")
    assert code == 0 and "(7, 1, 0) -> (1, 9, 0)" in out


def test_long_paths_are_shortened_in_the_summary(capsys, tmp_path):
    corridor = tmp_path / "corridor.npy"
    np.save(corridor, np.zeros((30, 1, 1), bool))
    code, out, _ = run(capsys, "plan", corridor, "--start", "0,0,0", "--goal", "29,0,0",
                       "--planner", "astar")
    assert code == 0
    assert "W = 29.0000" in out and "30 cells" in out
    assert out.rstrip().endswith("cells: 1 2 3 4 5 6 7 8 9 10 ... "
                                 "21 22 23 24 25 26 27 28 29 30")


def test_plan_writes_the_result_file(capsys, tmp_path):
    f = tmp_path / "out" / "result.json"
    code, out, _ = run(capsys, "plan", "lab", "--start", "7,1,0", "--goal", "2,6,1",
                       "--climb-weight", 0, "--planner", "astar", "--seed", 5, "--out", f,
                       "--quiet")
    assert code == 0 and out == ""
    d = json.loads(f.read_text())
    assert d["status"] == "solved" and d["planner"] == "astar" and d["seed"] == 5
    assert d["path_cells"][0] == 18 and d["path_cells"][-1] == 163
    assert d["cost"] == pytest.approx(8.70674, abs=1e-5)
    assert d["problem"] == {"map": "lab", "shape": [10, 10, 5], "cell_size": 1.0,
                            "origin": [0.0, 0.0, 0.0],
                            "start": [7, 1, 0], "goal": [2, 6, 1], "corner": "strict",
                            "climb_weight": 0.0, "climb": "ascent"}


def test_no_path_exits_1_and_still_writes_the_result(capsys, tmp_path):
    scene = write(tmp_path / "walled.toml", WALLED)
    f = tmp_path / "r.json"
    code, out, err = run(capsys, "plan", scene, "--pair", "blocked", "--planner", "astar",
                         "--out", f, "-q")
    assert code == 1 and err == ""
    assert out.strip() == "astar: no_path on walled (0, 1, 0) -> (4, 1, 1) " \
                          "(strict corners, k=1)"
    d = json.loads(f.read_text())
    assert d["status"] == "no_path" and d["cost"] is None and d["path"] == []


@pytest.mark.parametrize("argv", [
    [],
    ["fly"],
    ["plan", "nolab", "--pair", "case1"],
    ["plan", "lab", "--start", "1,4,0", "--goal", "0,0,0"],        # start in the racks
    ["plan", "lab", "--start", "10,0,0", "--goal", "0,0,0"],       # outside
    ["plan", "lab", "--start-cell", "0", "--goal-cell", "5"],
    ["plan", "lab", "--start-cell", "x", "--goal-cell", "5"],
    ["plan", "lab", "--start", "1,2", "--goal", "0,0,0"],
    ["plan", "lab", "--start", "1,2,z", "--goal", "0,0,0"],
    ["plan", "lab", "--start", "0,0,0"],
    ["plan", "lab", "--goal", "0,0,0"],
    ["plan", "lab", "--pair", "case9"],
    ["plan", "lab", "--pair", "case1", "--start", "0,0,0", "--start-cell", "1"],
    ["plan", "lab", "--pair", "case1", "--climb-weight", "-1"],
    ["plan", "lab", "--pair", "case1", "--climb-weight", "nan"],
    ["plan", "lab", "--pair", "case1", "--climb-weight", "heavy"],
    ["plan", "lab", "--pair", "case1", "--climb", "up"],
    ["plan", "lab", "--pair", "case1", "--corner", "diagonal"],
    ["plan", "lab", "--pair", "case1", "--planner", "teleport"],
    ["plan", "lab", "--pair", "case1", "--seed", "-1"],
    ["plan", "lab", "--pair", "case1", "--seed", "1.5"],
    ["plan", "missing.toml", "--pair", "case1"],
    ["plan", "missing.png", "--pair", "case1"],
])
def test_bad_input_is_one_line_exit_2_and_no_file(capsys, tmp_path, monkeypatch, argv):
    monkeypatch.chdir(tmp_path)
    argv = argv + (["--out", "r.json", "--planner", "astar"]
                   if argv[:1] == ["plan"] and "--planner" not in argv else [])
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("antpath")
    assert list(tmp_path.iterdir()) == []


def test_malformed_map_names_file_and_line(capsys, tmp_path):
    bad = write(tmp_path / "bad.toml", "[grid]\nsize = [2, 2]\n")
    code, _, err = run(capsys, "plan", bad, "--start", "0,0,0", "--goal", "1,1,0",
                       "--planner", "astar")
    assert code == 2
    assert err == f"antpath: error: {bad}, line 2: grid size must be a list of 3 numbers, " \
                  "got [2, 2]\n"


@pytest.mark.parametrize("name, text", [
    ("huge.3dmap", "voxel 100000 100000 100000\n"),
    ("huge.toml", "[grid]\nsize = [100000, 100000, 100000]\n"),
])
def test_an_impossibly_large_map_is_bad_input(capsys, tmp_path, name, text):
    f = write(tmp_path / name, text)
    code, _, err = run(capsys, "plan", f, "--start", "0,0,0", "--goal", "1,1,1",
                       "--planner", "astar")
    assert code == 2 and err.count("\n") == 1 and err.startswith("antpath: error:")


def test_the_record_is_composed_and_the_planners_result_is_not_edited(capsys, monkeypatch,
                                                                     tmp_path):
    seen = []

    class Spy:
        def solve(self, problem, *, seed=None, callback=None):
            seen.append(AStar().solve(problem))
            return seen[-1]

    monkeypatch.setitem(PLANNERS, "spy", Spy)
    f = tmp_path / "r.json"
    code, _, _ = run(capsys, "plan", "lab", "--pair", "case2", "--planner", "spy", "--out", f)
    assert code == 0
    [result] = seen[1:]                                   # the warm-up, then the real run
    assert isinstance(result, Result) and result.solved
    assert "map_source" not in result.stats               # the planner's record is its own
    record = json.loads(f.read_text())
    assert record["stats"]["map_source"] == "lab"         # the pipeline's step is in the file
    assert record["cost"] == result.cost


def test_a_planner_breaking_the_rules_is_never_handed_out(capsys, monkeypatch, tmp_path):
    monkeypatch.setitem(PLANNERS, "cheat", Cheat)
    f = tmp_path / "r.json"
    code, out, err = run(capsys, "plan", "lab", "--pair", "case1", "--planner", "cheat",
                         "--out", f)
    assert code == 3                   # neither "solved" nor "no path exists" nor bad input
    assert out == "" and err.count("\n") == 1
    assert err.startswith("antpath: internal error:") and "not a move" in err
    assert not f.exists()


CHEAT = f"""
import sys
sys.path.insert(0, {str(Path(__file__).resolve().parents[1])!r})
from antpath import cli
from antpath.planners import PLANNERS
from helpers import Cheat

PLANNERS["cheat"] = Cheat
sys.exit(cli.main(["plan", "lab", "--pair", "case1", "--planner", "cheat"]))
"""


def test_a_broken_path_exits_3_as_a_process():
    p = subprocess.run([sys.executable, "-c", CHEAT], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 3, p.stderr


def test_negative_values_stay_with_their_option(capsys, tmp_path):
    # argparse alone would read "-1,0,0" as an unknown option
    code, _, err = run(capsys, "plan", "lab", "--start", "-1,0,0", "--goal", "1,1,1",
                       "--planner", "astar")
    assert code == 2 and "start -1,0,0 is outside" in err
    plan = tmp_path / "m.plan"
    code, _, err = run(capsys, "plan", "lab", "--pair", "case1", "--planner", "astar", "-q",
                       "--export", plan, "--home", "-33.86,151.2,10", "--heading", "-30")
    assert code == 0, err
    home = json.loads(plan.read_text())["mission"]["plannedHomePosition"]
    assert home[0] == pytest.approx(-33.86) and home[1] == pytest.approx(151.2)


# ------------------------------------------------------------------ bad values
def test_negative_count_message_names_the_real_bound(capsys):
    code, out, err = run(capsys, "plan", "lab", "--pair", "case1", "--ants", "-3")
    assert code == 2
    assert ">= 1" in err


def test_huge_climb_weight_is_refused_without_a_numpy_warning(capsys):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        code, out, err = run(capsys, "plan", "lab", "--pair", "case1", "--climb-weight",
                             "1e308", "-q")
    # refused as bad input in one line (k is capped far below overflow)
    assert code == 2 and err.count("\n") == 1, err
    assert not [w for w in caught if issubclass(w.category, RuntimeWarning)]


def test_cli_infinite_clearance_is_exit_2(capsys):
    code, _, err = run(capsys, *PLAN, "--uav-radius", "1e308", "--margin", "1e308")
    assert code == 2
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("extra", [["--heading", "nan"], ["--home", "91,0,0"],
                                   ["--home", "1,2"], ["--uav-radius", "-0.1"],
                                   ["--margin", "inf"], ["--smooth", "bezier"]])
def test_cli_bad_mission_values_exit_2_without_output(tmp_path, capsys, extra):
    out = tmp_path / "m.plan"
    code, _, err = run(capsys, *PLAN, "--home", "47,8,500", "--export", out, *extra)
    assert code == 2
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_southern_home_after_a_flag_option(tmp_path, capsys):
    mission = tmp_path / "m.plan"
    code, out, err = run(capsys, "plan", "lab", "--pair", "case1", "--planner", "astar",
                         "--export", mission, "--quiet", "--home", "-33.86,151.2,20")
    assert (code, err) == (0, "")
    assert mission.exists()
