"""The contract's signals and pipes (docs/contract.md), on real processes: Ctrl-C ends every
command in its long phases with exit 130 and one line and leaves no output behind (within a
second where the contract says so); a closed or full stdout never costs the files."""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time

import pytest

from helpers import MOVINGAI, needs_movingai, tsplib_coords, without_compile_note

ASTAR = ["plan", "lab", "--pair", "case1", "--planner", "astar"]
WPS = ["--waypoint", "7,1,0", "--waypoint", "6,0,0"]


def _cli(*argv, **kw):
    """``antpath argv`` as a process, its stderr piped (and its stdout as ``kw`` says)."""
    return subprocess.Popen([sys.executable, "-m", "antpath.cli", *map(str, argv)],
                            stderr=subprocess.PIPE, text=True, **kw)


def _interrupt(p, after, within=None):
    """SIGINT ``after`` seconds into ``p``'s work ends it with exit 130 and the one line:
    within ``within`` seconds when given, else in a generous bound (not a timing
    measurement: the work left would take far longer), no worker left to finish first."""
    time.sleep(after)
    assert p.poll() is None, p.stderr.read()
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    try:
        _, err = p.communicate(timeout=30)
    finally:
        p.kill()
    if within is not None:
        assert time.monotonic() - sent < within
    # a cold numba cache (a fresh clone) adds the compile note first: no error, no warning
    assert p.returncode == 130 and without_compile_note(err) == "antpath: interrupted\n", err


# ------------------------------------------------------------------ Ctrl-C within a second
@needs_movingai
def test_sigint_during_a_compiled_search_exits_130_within_a_second(tmp_path):
    out = tmp_path / "r.json"
    p = _cli("plan", MOVINGAI / "DA1.3dmap", "--start", "0,0,0", "--goal", "388,312,0",
             "--planner", "dijkstra", "--out", out, "--quiet", stdout=subprocess.DEVNULL)
    _interrupt(p, 4.0, within=1.0 + 0.5)  # 0.5 s of slack for a loaded machine
    assert not out.exists() and not list(tmp_path.iterdir())


def test_sigint_during_a_colony_run_exits_130_within_a_second(tmp_path):
    out = tmp_path / "r.json"
    p = _cli("plan", "lab", "--pair", "case2", "--planner", "paper", "--iterations",
             "100000000", "--out", out, "--quiet", stdout=subprocess.DEVNULL)
    _interrupt(p, 4.0, within=1.0 + 0.5)
    assert not out.exists() and not list(tmp_path.iterdir())


def test_sigint_while_the_command_line_loads_is_one_line_and_130():
    p = subprocess.Popen([sys.executable, "-m", "antpath", "scenes"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    time.sleep(0.15)  # the interpreter is up, the libraries are loading (or just loaded)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=30)
    if p.returncode == 0:  # the whole command was already done: nothing to interrupt
        pytest.skip("the command finished before the signal arrived")
    assert p.returncode == 130 and err == "antpath: interrupted\n", err


# ------------------------------------------------------------------ Ctrl-C in long phases
def test_sigint_ends_a_comparison_on_worker_processes(tmp_path):
    _interrupt(_cli("compare", "lab", "--pair", "case2", "--planners", "paper,ant_system",
                    "--iterations", "100000000", "--workers", "2", "--out", "o",
                    stdout=subprocess.DEVNULL, cwd=tmp_path), 5.0)
    assert not (tmp_path / "o").exists()


def test_sigint_ends_the_experiment(tmp_path):
    _interrupt(_cli("experiment", "paper", "--seeds", "2", "--iterations", "100000000",
                    "--workers", "2", "--out", "o", stdout=subprocess.DEVNULL, cwd=tmp_path),
               5.0)
    assert not (tmp_path / "o").exists()


def test_sigint_ends_a_tour_while_the_colony_orders_it(tmp_path):
    rng = random.Random(1)
    cities = [(rng.randint(0, 10**5), rng.randint(0, 10**5)) for _ in range(1500)]
    (tmp_path / "r.tsp").write_text(tsplib_coords(cities, name="r"))
    _interrupt(_cli("tour", "r.tsp", "--out", "t.json", stdout=subprocess.DEVNULL,
                    cwd=tmp_path), 8.0)
    assert not (tmp_path / "t.json").exists()


# ------------------------------------------------------------------ closed and full pipes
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


@pytest.mark.parametrize("cmd", [ASTAR, ["tour", "lab", *WPS]])
def test_out_dev_stdout_to_a_closed_reader_keeps_the_exit_code(tmp_path, cmd):
    figs = tmp_path / "F"
    p = _cli(*cmd, "--plot", figs, "--plot-formats", "png", "--out", "/dev/stdout",
             stdout=subprocess.PIPE)
    p.stdout.readline()
    p.stdout.close()  # like | head -1: the figures are still to be drawn, the record written
    err = p.stderr.read()
    p.wait(120)
    assert p.returncode == 0, err
    assert "Broken pipe" not in err and "error" not in err
    assert list(figs.glob("*.png"))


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


def test_a_ctrl_c_swallowed_where_it_landed_still_ends_the_command(monkeypatch, capsys):
    """Python drops a KeyboardInterrupt raised inside a callback it calls itself (a garbage
    collector callback, as Dask installs): the command must still end with 130 and one
    line, not run on and exit 0."""
    from antpath import interrupts
    from antpath.cli import COMMANDS, main

    def swallowing(args):
        try:
            signal.raise_signal(signal.SIGINT)   # Ctrl-C, landing ...
        except KeyboardInterrupt:
            pass                                 # ... where it is dropped
        return True                              # the command would go on to the end
    monkeypatch.setitem(COMMANDS, "scenes", swallowing)
    assert main(["scenes"]) == 130
    assert capsys.readouterr().err == "antpath: interrupted\n"
    assert not interrupts.interrupted()          # the next command starts afresh
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_the_study_engine_hears_a_swallowed_ctrl_c_while_it_waits():
    from antpath import interrupts
    from antpath.study.engine import Inline, execute

    with interrupts.armed():
        try:
            signal.raise_signal(signal.SIGINT)
        except KeyboardInterrupt:
            pass
        assert interrupts.interrupted()
        with pytest.raises(KeyboardInterrupt):
            execute([object()], Inline(), on_batch=lambda outcomes: None)
