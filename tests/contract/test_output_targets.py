"""The CLI contract (docs/contract.md): output targets, signals and pipes,
messages and options.  In-process where possible; real processes for signals and pipes."""

from __future__ import annotations

import json
import os
import signal
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from antpath import __version__
from helpers import run, without_compile_note

SHARED = Path(__file__).resolve().parents[2] / "shared" / "benchmarks" / "movingai3d"
needs_movingai = pytest.mark.skipif(not (SHARED / "Complex.3dmap").is_file(),
                                    reason="needs ../shared/benchmarks/movingai3d")
ASTAR = ["plan", "lab", "--pair", "case1", "--planner", "astar"]


def refused(code, out, err, *files):
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("antpath: error: "), err
    for f in files:
        assert not Path(f).exists(), f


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
    refused(*run(capsys, *ASTAR, *opts), *[o for o in opts if not o.startswith("--")])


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


# ------------------------------------------------------------------ messages and options
@pytest.mark.parametrize("opts, needs", [
    (["--home", "47,8,400"], "--export"), (["--heading", "30"], "--export"),
    (["--firmware", "ardupilot"], "--export"), (["--plot-formats", "png"], "--plot"),
    (["--clearance-measure", "cell"], "--uav-radius"),
])
def test_modifier_options_are_refused_without_their_base(capsys, opts, needs):
    code, out, err = run(capsys, *ASTAR, *opts)
    refused(code, out, err)
    assert needs in err


def test_abbreviations_are_not_guessed(capsys):
    refused(*run(capsys, "plan", "lab", "--pair", "case1", "--plann", "astar"))


def test_version(capsys):
    code, out, _ = run(capsys, "--version")
    assert code == 0 and out.strip() == f"antpath {__version__}"


def test_exactly_one_line_on_exit_2_even_after_a_warning(capsys):
    # --uav-radius 0.1 warns (blocks no cell); the start outside the grid then refuses
    code, out, err = run(capsys, "plan", "lab", "--start", "99,0,0", "--goal", "2,6,1",
                         "--planner", "astar", "--uav-radius", "0.1")
    refused(code, out, err)
    assert "warning" not in err


def test_every_error_has_one_prefix(capsys):
    for argv in (["plan"], ["plan", "lab", "--bogus"], ["nosuch"],
                 ["plan", "lab", "--pair", "case1", "--seed", "x"]):
        code, out, err = run(capsys, *argv)
        refused(code, out, err)
        assert "error::" not in err


def test_out_prints_a_wrote_line_and_spline_prints_the_new_w(capsys, tmp_path):
    code, out, _ = run(capsys, *ASTAR, "--smooth", "spline", "--out", tmp_path / "r.json")
    assert code == 0 and f"wrote {tmp_path / 'r.json'}" in out
    assert "W 10.7067 -> " in out


def test_a_stop_reason_other_than_iterations_is_said(capsys):
    code, out, _ = run(capsys, "plan", "lab", "--pair", "case1", "--planner", "paper",
                       "--patience", "1")
    assert code == 0 and "stopped by patience" in out.splitlines()[0]


@needs_movingai
def test_scen_line_runs_a_benchmark_line_and_prints_the_listed_optimum(capsys):
    code, out, err = run(capsys, "plan", SHARED / "Complex.3dmap", "--scen",
                         SHARED / "Complex.3dmap.3dscen", "--line", "0", "--planner", "astar")
    assert code == 0, err
    assert "k=0" in out and "listed optimum" in out and "gap +0.00%" in out
    # coordinates, not 8-digit cell numbers, on a big map
    assert "cells x,y,z:" in out


def test_scen_needs_line_and_refuses_other_rules(capsys, tmp_path):
    refused(*run(capsys, "plan", "lab", "--scen", tmp_path / "x.3dscen"))


# ------------------------------------------------------------------ signals and pipes
def _cli(*argv, **kw):
    return subprocess.Popen([sys.executable, "-m", "antpath.cli", *map(str, argv)],
                            stderr=subprocess.PIPE, text=True, **kw)


def _interrupted_after_4_s(p, out, tmp_path):
    """Four seconds into its work (imports, map, kernels), SIGINT ends ``p`` within a second:
    exit 130, one line, no output file left behind."""
    time.sleep(4.0)
    assert p.poll() is None, p.stderr.read()
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=10)
    assert time.monotonic() - sent < 1.0 + 0.5  # 0.5 s of slack for a loaded machine
    assert p.returncode == 130 and err == "antpath: interrupted\n"
    assert not out.exists() and not list(tmp_path.iterdir())


@needs_movingai
def test_sigint_during_a_compiled_search_exits_130_within_a_second(tmp_path):
    out = tmp_path / "r.json"
    p = _cli("plan", SHARED / "DA1.3dmap", "--start", "0,0,0", "--goal", "388,312,0",
             "--planner", "dijkstra", "--out", out, "--quiet", stdout=subprocess.DEVNULL)
    _interrupted_after_4_s(p, out, tmp_path)


def test_a_closed_stdout_never_costs_the_files(tmp_path):
    out, figs = tmp_path / "r.json", tmp_path / "figs"
    p = _cli(*ASTAR, "--out", out, "--plot", figs, "--plot-formats", "png",
             stdout=subprocess.PIPE)
    p.stdout.readline()
    p.stdout.close()  # like | head -1
    err = p.stderr.read()
    p.wait(60)
    assert p.returncode == 0 and without_compile_note(err) == "", err
    assert json.loads(out.read_text())["status"] == "solved" and list(figs.glob("*.png"))


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
def test_a_full_stdout_never_costs_the_files(tmp_path):
    out = tmp_path / "r.json"
    with open("/dev/full", "w") as full:
        p = _cli(*ASTAR, "--out", out, stdout=full)
        _, err = p.communicate(timeout=60)
    assert p.returncode == 0
    err = without_compile_note(err)
    assert err.count("\n") == 1 and "stdout could not be written" in err
    assert json.loads(out.read_text())["status"] == "solved"


def test_sigint_during_a_colony_run_exits_130_within_a_second(tmp_path):
    out = tmp_path / "r.json"
    p = _cli("plan", "lab", "--pair", "case2", "--planner", "paper", "--iterations",
             "100000000", "--out", out, "--quiet", stdout=subprocess.DEVNULL)
    _interrupted_after_4_s(p, out, tmp_path)


def test_sigint_while_the_command_line_loads_is_one_line_and_130():
    p = subprocess.Popen([sys.executable, "-m", "antpath", "scenes"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    time.sleep(0.15)  # the interpreter is up, the libraries are loading (or just loaded)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=30)
    if p.returncode == 0:  # the whole command was already done: nothing to interrupt
        pytest.skip("the command finished before the signal arrived")
    assert p.returncode == 130 and err == "antpath: interrupted\n", err
