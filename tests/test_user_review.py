"""Defects found by a first-time user review of the CLI, each pinned by a test (now fixed)."""

import json
import os
import warnings
from pathlib import Path

import numpy as np
import pytest

from antpath import Result, cli
from antpath.planners import PLANNERS

SMALL = """\
name = "small"
[grid]
size = [8, 6, 4]
cell_size = 0.25
origin = [1.0, -2.0, 0.5]
[[box]]
from = [3, 0, 0]
to = [3, 4, 3]
"""


def _unwritable():
    """A file in an existing folder that cannot take new files (even as root): /proc."""
    if not os.path.isdir("/proc/self"):
        pytest.skip("needs Linux /proc")
    return Path("/proc/antpath-user-review.json")


def run(capsys, *argv):
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_southern_home_after_a_flag_option(tmp_path, capsys):
    mission = tmp_path / "m.plan"
    code, out, err = run(capsys, "plan", "lab", "--pair", "case1", "--planner", "astar",
                         "--export", mission, "--quiet", "--home", "-33.86,151.2,20")
    assert (code, err) == (0, "")
    assert mission.exists()


def test_plan_resolution_is_used_for_a_large_point_cloud(tmp_path, capsys):
    cloud = tmp_path / "hall.xyz"
    cloud.write_text("5 5 5\n605 605 65\n")  # 600 m across: too many cells at 0.1 m
    code, out, err = run(capsys, "plan", cloud, "--resolution", "10", "--planner", "astar",
                         "--start", "1,1,0", "--goal", "3,3,0", "-q")
    assert (code, err) == (0, "")


def test_no_export_left_behind_when_out_cannot_be_written(tmp_path, capsys):
    export = tmp_path / "m.csv"
    out_json = _unwritable()
    code, out, err = run(capsys, "plan", "lab", "--pair", "case1", "--planner", "astar",
                         "--export", export, "--out", out_json, "-q")
    assert code == 2 and err.count("\n") == 1
    assert not export.exists()


def test_long_but_legal_out_name_is_written(tmp_path, capsys):
    out_json = tmp_path / ("r" * 245 + ".json")  # 250 characters: allowed by the OS
    try:
        (tmp_path / ("s" * 245 + ".json")).write_text("")
    except OSError:
        pytest.skip("this file system does not allow 250-character names")
    code, out, err = run(capsys, "plan", "lab", "--pair", "case1", "--planner", "astar",
                         "--out", out_json, "-q")
    assert (code, err) == (0, "")
    assert json.loads(out_json.read_text())["status"] == "solved"


def test_write_error_names_the_users_file(capsys):
    out_json = _unwritable()
    code, out, err = run(capsys, "plan", "lab", "--pair", "case1", "--planner", "astar",
                         "--out", out_json, "-q")
    assert code == 2 and err.count("\n") == 1
    assert ".tmp" not in err


def test_voxelize_resolution_on_a_voxel_map_is_not_silently_ignored(tmp_path, capsys):
    target = tmp_path / "lab.npy"
    code, out, err = run(capsys, "voxelize", "lab", target, "--resolution", "0.5")
    refused = code == 2 and err.count("\n") == 1 and not target.exists()
    honoured = code == 0 and "of 0.5 m" in out
    assert refused or honoured


def test_negative_count_message_names_the_real_bound(capsys):
    code, out, err = run(capsys, "plan", "lab", "--pair", "case1", "--ants", "-3")
    assert code == 2
    assert ">= 1" in err


def test_convert_into_a_file_used_as_folder_says_why(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("x")
    code, out, err = run(capsys, "convert", "lab", tmp_path / "notes.txt" / "x.npy")
    assert code == 2 and err.count("\n") == 1
    assert "File exists" not in err and "folder" in err


@pytest.mark.parametrize("suffix", [".3dmap", ".npy"])
def test_convert_does_not_silently_drop_cell_size(tmp_path, capsys, suffix):
    src = tmp_path / "small.toml"
    src.write_text(SMALL)
    target = tmp_path / f"small{suffix}"
    code, out, err = run(capsys, "convert", src, target)
    assert code != 0 or "cell size" in err


def test_compare_never_hands_out_an_invalid_path(tmp_path, monkeypatch, capsys):
    class Cheat:
        def solve(self, problem, *, seed=None, callback=None):
            path = np.array([problem.start, problem.goal])  # one jump: not a move
            c = problem.cost.path_cost(path)
            return Result("solved", "cheat", problem, path, c.cost, c.length, c.climb, seed,
                          {}, 0.0)

    monkeypatch.setitem(PLANNERS, "cheat", Cheat)
    folder = tmp_path / "cmp"
    code, out, err = run(capsys, "compare", "lab", "--pair", "case1", "--planners",
                         "astar,cheat", "--out", folder, "-q")
    assert code == 3
    assert not (folder / "compare.json").exists()


def test_experiment_with_nothing_to_compare_is_refused_or_explained(tmp_path, capsys):
    folder = tmp_path / "exp"
    code, out, err = run(capsys, "experiment", "paper", "--seeds", "1", "--variants",
                         "paper,paper", "--ants", "3", "--iterations", "3", "--formats",
                         "png", "--out", folder, "-q")
    if code == 2:
        assert err.count("\n") == 1 and not (folder / "report.md").exists()
    else:
        assert "** ." not in (folder / "report.md").read_text()


def test_huge_climb_weight_raises_no_numpy_warning(capsys):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        code, out, err = run(capsys, "plan", "lab", "--pair", "case1", "--climb-weight",
                             "1e308", "-q")
    # handled quietly, or refused as bad input in one line (k is capped far below overflow)
    assert (code == 0 and err == "") or (code == 2 and err.count("\n") == 1), err
    assert not [w for w in caught if issubclass(w.category, RuntimeWarning)]
