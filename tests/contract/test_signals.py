"""docs/contract.md for the commands besides ``plan``: ``compare`` on a start that
is its goal, a closed reader of ``--out /dev/stdout``, a failure after the work removing
what the run wrote, ``--workers`` capped."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from helpers import run

WPS = ["--waypoint", "7,1,0", "--waypoint", "6,0,0"]


def test_compare_on_a_start_that_is_its_goal_has_gap_0(capsys, tmp_path):
    code, out, err = run(capsys, "compare", "lab", "--start", "7,1,0", "--goal", "7,1,0",
                         "--planners", "paper,astar", "--out", tmp_path / "o", "-q")
    assert code == 0, err
    rows = json.loads((tmp_path / "o" / "compare.json").read_text())["rows"]
    assert [r["gap_pct"] for r in rows] == [0.0, 0.0]
    assert all(r["cost"] == 0 for r in rows)


@pytest.mark.parametrize("cmd", [
    ["plan", "lab", "--pair", "case1", "--planner", "astar"],
    ["tour", "lab", *WPS],
])
def test_out_dev_stdout_to_a_closed_reader_keeps_the_exit_code(tmp_path, cmd):
    figs = tmp_path / "F"
    argv = [sys.executable, "-m", "antpath.cli", *cmd, "--plot", str(figs), "--plot-formats",
            "png", "--out", "/dev/stdout"]
    p = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    p.stdout.readline()
    p.stdout.close()  # like | head -1: the figures are still to be drawn, the record written
    err = p.stderr.read()
    p.wait(120)
    assert p.returncode == 0, err
    assert "Broken pipe" not in err and "error" not in err
    assert list(figs.glob("*.png"))


@pytest.mark.parametrize("cmd, late", [
    (["plan", "lab", "--pair", "case1", "--planner", "astar"], "antpath.mission.record.to_json"),
    (["tour", "lab", *WPS], "antpath.mission.record.to_json"),
])
def test_a_failure_after_the_work_removes_what_the_run_wrote(capsys, tmp_path, monkeypatch,
                                                             cmd, late):
    def fails(*a, **k):
        raise OSError(28, "No space left on device", str(tmp_path / "r.json"))
    monkeypatch.setattr(late, fails)
    old = tmp_path / "old.csv"
    old.write_text("kept\n")
    code, out, err = run(capsys, *cmd, "--plot", tmp_path / "new" / "F", "--html",
                         tmp_path / "v.html", "--export", old, "--out", tmp_path / "r.json")
    assert code == 2 and err.count("\n") == 1 and "No space left" in err, err
    # the figures, their new folders and the view are gone; a file the run replaced
    # cannot come back, but is whole
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.csv"]
    assert old.read_text().startswith("x_m,y_m,z_m")


def test_a_study_keeps_its_parts_whatever_fails_later(capsys, tmp_path, monkeypatch):
    spec = tmp_path / "s.toml"
    spec.write_text('[[maps]]\npath = "lab"\nnamed = ["case1"]\n[[planners]]\nname = '
                    '"astar"\n')

    def fails(*a, **k):
        raise OSError(28, "No space left on device", "summary.md")
    monkeypatch.setattr("antpath.study.summary.write_summary", fails)
    code, out, err = run(capsys, "study", spec, "--out", tmp_path / "o")
    assert code == 2 and err.count("\n") == 1
    assert list((tmp_path / "o" / "parts").glob("part-*.parquet"))


def test_tour_workers_beyond_the_cores_are_capped(capsys, tmp_path):
    f = tmp_path / "t.tsp"
    f.write_text("NAME : t\nTYPE : TSP\nDIMENSION : 3\nEDGE_WEIGHT_TYPE : EUC_2D\n"
                 "NODE_COORD_SECTION\n1 0 0\n2 3 0\n3 0 4\nEOF\n")
    code, out, err = run(capsys, "tour", f, "--workers", "1000000")
    assert code == 0 and "length 12" in out
    assert "--workers 1000000 is more than this machine's" in err


# ------------------------------------------------------------------ Ctrl-C in long phases
def _interrupted(argv, tmp_path, after=5.0):
    """SIGINT ``after`` seconds into a run that would go on for minutes ends it: exit 130,
    the one line, and no worker left to finish its task first (a generous bound, not a
    timing measurement: the work left would take far longer)."""
    import signal
    import time

    p = subprocess.Popen([sys.executable, "-m", "antpath.cli", *map(str, argv)],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         cwd=tmp_path)
    time.sleep(after)
    assert p.poll() is None, p.stderr.read()
    p.send_signal(signal.SIGINT)
    try:
        _, err = p.communicate(timeout=30)
    finally:
        p.kill()
    assert p.returncode == 130 and err == "antpath: interrupted\n", err


def test_sigint_ends_a_comparison_on_worker_processes(tmp_path):
    _interrupted(["compare", "lab", "--pair", "case2", "--planners", "paper,ant_system",
                  "--iterations", "100000000", "--workers", "2", "--out", "o"], tmp_path)
    assert not (tmp_path / "o").exists()


def test_sigint_ends_the_experiment(tmp_path):
    _interrupted(["experiment", "paper", "--seeds", "2", "--iterations", "100000000",
                  "--workers", "2", "--out", "o"], tmp_path)
    assert not (tmp_path / "o").exists()


def test_sigint_ends_a_tour_while_the_colony_orders_it(tmp_path):
    import random

    rng = random.Random(1)
    n = 1500
    body = "\n".join(f"{i} {rng.randint(0, 10**5)} {rng.randint(0, 10**5)}"
                     for i in range(1, n + 1))
    (tmp_path / "r.tsp").write_text(f"NAME : r\nTYPE : TSP\nDIMENSION : {n}\n"
                                    f"EDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n"
                                    f"{body}\nEOF\n")
    _interrupted(["tour", "r.tsp", "--out", "t.json"], tmp_path, after=8.0)
    assert not (tmp_path / "t.json").exists()


def test_a_full_disk_is_one_line_naming_the_file(capsys, tmp_path, monkeypatch):
    import antpath.io.atomic as atomic

    def numpy_like(tmp):  # numpy's tofile on a full disk: an OSError without errno
        Path(tmp).write_bytes(b"x")
        raise OSError("1455300 requested and 12160 written")
    monkeypatch.setattr(atomic, "_disk_full", lambda folder: True)
    with pytest.raises(OSError) as exc:
        atomic.atomic_write(tmp_path / "m.npy", numpy_like)
    assert exc.value.filename == str(tmp_path / "m.npy")
    assert exc.value.strerror == "No space left on device"
    assert list(tmp_path.iterdir()) == []

    def enospc(tmp):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr("antpath.io.npy.atomic_write",
                        lambda path, writer: atomic.atomic_write(path, enospc))
    code, out, err = run(capsys, "convert", "lab", tmp_path / "m.npy")
    assert code == 2 and err == f"antpath: error: {tmp_path / 'm.npy'}: No space left on " \
                                "device\n", err
