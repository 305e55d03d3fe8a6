"""The contract's output targets (docs/contract.md) for every command: links, pipes and
devices written as streams, ``--out -``, two options naming one file, an output onto the
input, a figure folder and the files in it, stale partial files, unwritable targets, and a
failure after the work removing what the run wrote."""

from __future__ import annotations

import json
import os
import stat
import threading
from pathlib import Path

import pytest

from helpers import refused, run

ASTAR = ["plan", "lab", "--pair", "case1", "--planner", "astar"]
PLAN = [*ASTAR, "--quiet"]
#: a tour of two free cells of the lab scene
WPS = ["--waypoint", "7,1,0", "--waypoint", "6,0,0"]


# ------------------------------------------------------------------ output targets
def test_a_symlink_is_followed_and_its_target_written_whole(capsys, tmp_path):
    target = tmp_path / "real.json"
    target.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    code, _, _ = run(capsys, *ASTAR, "--out", link)
    assert code == 0 and link.is_symlink()
    assert json.loads(target.read_text())["status"] == "solved"
    assert [p.name for p in tmp_path.iterdir()] != [] and not list(tmp_path.glob(".*tmp"))


def test_a_fifo_is_written_as_a_stream_not_replaced(capsys, tmp_path):
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    got = {}

    def reader():
        with open(fifo, encoding="utf-8") as fh:
            got["text"] = fh.read()
    t = threading.Thread(target=reader)
    t.start()
    code, _, _ = run(capsys, *ASTAR, "--out", fifo)
    t.join(10)
    assert code == 0 and stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert json.loads(got["text"])["status"] == "solved"


def test_a_character_device_is_written_as_a_stream(capsys, tmp_path):
    link = tmp_path / "w.csv"  # the export format comes from the name; the link's target
    link.symlink_to(os.devnull)  # is the device
    code, _, err = run(capsys, *ASTAR, "--out", os.devnull, "--html", os.devnull,
                       "--export", link)
    assert code == 0, err
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode) and link.is_symlink()


def test_out_dash_writes_the_record_to_stdout_and_the_summary_to_stderr(capsys):
    code, out, err = run(capsys, *ASTAR, "--out", "-")
    assert code == 0
    assert json.loads(out)["status"] == "solved"
    assert "astar: solved" in err


@pytest.mark.parametrize("opts", [
    ["--out", "x.csv", "--export", "x.csv"],
    ["--out", "v.html", "--html", "v.html"],
    ["--export", "w.csv", "--out", "./w.csv"],
])
def test_two_options_naming_one_file_are_refused(capsys, tmp_path, monkeypatch, opts):
    monkeypatch.chdir(tmp_path)
    refused(*run(capsys, *ASTAR, *opts), absent=[o for o in opts if not o.startswith("--")])


def test_an_output_onto_the_input_map_is_refused(capsys, tmp_path):
    m = tmp_path / "m.3dmap"
    m.write_text("voxel 3 1 1\n")
    before = m.read_text()
    refused(*run(capsys, "plan", m, "--start", "0,0,0", "--goal", "2,0,0", "--planner",
                 "astar", "--out", m))
    assert m.read_text() == before
    code, _, err = run(capsys, "convert", m, m)
    assert code == 2 and err.count("\n") == 1


def test_stale_partial_files_are_named_as_such_and_cleaned(capsys, tmp_path):
    stale = tmp_path / ".r.json.antpath-partial-999999999-abcd1234.tmp"  # no such process
    stale.write_text("{half")
    mine = tmp_path / f".r.json.antpath-partial-{os.getppid()}-abcd1234.tmp"  # alive: kept
    mine.write_text("{half")
    code, _, _ = run(capsys, *ASTAR, "--out", tmp_path / "r.json")
    assert code == 0 and not stale.exists() and mine.exists()


# ------------------------------------------------------------------ a failure after the work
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



# ------------------------------------------------------------------ unwritable targets
def test_unwritable_output_is_exit_2(capsys, tmp_path):
    (tmp_path / "file").write_text("x")
    code, _, err = run(capsys, "plan", "lab", "--pair", "case1", "--planner", "astar",
                       "--out", tmp_path / "file" / "r.json")
    assert code == 2 and err.count("\n") == 1 and err.startswith("antpath: error:")


def test_long_but_legal_out_name_is_written(tmp_path, capsys):
    out_json = tmp_path / ("r" * 245 + ".json")  # 250 characters: allowed by the OS
    try:
        (tmp_path / ("s" * 245 + ".json")).write_text("")
    except OSError:
        pytest.skip("this file system does not allow 250-character names")
    code, out, err = run(capsys, *PLAN, "--out", out_json)
    assert (code, err) == (0, "")
    assert json.loads(out_json.read_text())["status"] == "solved"


def test_write_error_names_the_users_file(capsys, unwritable):
    code, out, err = run(capsys, *PLAN, "--out", unwritable)
    assert code == 2 and err.count("\n") == 1
    assert ".tmp" not in err


def test_no_export_left_behind_when_out_cannot_be_written(tmp_path, capsys, unwritable):
    export = tmp_path / "m.csv"
    code, out, err = run(capsys, *PLAN, "--export", export, "--out", unwritable)
    assert code == 2 and err.count("\n") == 1
    assert not export.exists()


@pytest.mark.parametrize("flag", ["--html", "--plot"])
def test_cli_unwritable_view_output_leaves_no_export_file(tmp_path, capsys, flag):
    blocker = tmp_path / "blocker"
    if flag == "--html":
        blocker.mkdir()       # a folder where the HTML file should go
    else:
        blocker.write_text("x")  # a file where the figure folder should go
    out = tmp_path / "mission.csv"
    code, _, err = run(capsys, *PLAN, "--export", out, flag, blocker)
    assert code == 2
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_cli_html_into_a_folder_names_the_given_path(tmp_path, capsys):
    folder = tmp_path / "view"
    folder.mkdir()
    code, _, err = run(capsys, *PLAN, "--html", folder)
    assert code == 2
    assert ".tmp" not in err and str(folder) in err
    assert [p.name for p in tmp_path.iterdir()] == ["view"]



# ------------------------------------------------------------------ figure folders
@pytest.mark.parametrize("cmd, folder_opt, other, name", [
    (["tour", "lab", *WPS], "--plot", "--html", "tour.png"),
    (["tour", "lab", *WPS], "--plot", "--out", "tour.svg"),
    (["tour", "lab", *WPS], "--plot", "--export", "tour_convergence.png"),
    (["plan", "lab", "--pair", "case1", "--planner", "astar"], "--plot", "--html",
     "top_view.svg"),
    (["plan", "lab", "--pair", "case1", "--planner", "astar"], "--plot", "--out",
     "path3d.png"),
    (["compare", "lab", "--pair", "case1", "--planners", "astar"], "--out", "--html",
     "compare_paths.png"),
    (["compare", "lab", "--pair", "case1", "--planners", "astar"], "--out", "--html",
     "compare.json"),
])
def test_a_file_the_figure_folder_receives_is_refused_as_another_output(capsys, tmp_path, cmd,
                                                                        folder_opt, other,
                                                                        name):
    d = tmp_path / "D"
    code, out, err = run(capsys, *cmd, folder_opt, d, other, d / name)
    refused(code, out, err, other, folder_opt)
    assert not d.exists()


@pytest.mark.parametrize("cmd, folder_opt, other", [
    (["tour", "lab", *WPS], "--plot", "--out"),
    (["compare", "lab", "--pair", "case1", "--planners", "astar"], "--out", "--html"),
])
def test_a_file_output_where_the_folder_goes_is_refused(capsys, tmp_path, cmd, folder_opt,
                                                        other):
    d = tmp_path / "D"
    code, out, err = run(capsys, *cmd, folder_opt, d / "sub", other, d)
    refused(code, out, err, "needs a folder")
    code, out, err = run(capsys, *cmd, folder_opt, d, other, d)
    assert code == 2 and not d.exists()


def test_other_files_in_the_figure_folder_are_fine(capsys, tmp_path):
    d = tmp_path / "D"
    code, out, err = run(capsys, "tour", "lab", *WPS, "--plot", d, "--html", d / "view.html",
                         "--plot-formats", "png", "-q")
    assert code == 0, err
    assert sorted(p.name for p in d.iterdir()) == ["tour.png", "view.html"]
