"""``antpath fly`` through :func:`antpath.cli.main`: records, figures, exit codes, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from antpath.cli import main
from helpers import interrupt_after


def _map(tmp_path, occ, name="true.npy"):
    path = tmp_path / name
    np.save(path, occ)
    return str(path)


@pytest.fixture
def wall(tmp_path):
    occ = np.zeros((9, 7, 1), bool)
    occ[4, :, 0] = True
    occ[4, 1, 0] = occ[4, 5, 0] = False
    return _map(tmp_path, occ)


def test_fly_lab_writes_the_record_figures_and_view(tmp_path, capsys):
    out, html, plot = tmp_path / "f.json", tmp_path / "f.html", tmp_path / "figs"
    code = main(["fly", "lab", "--pair", "case1", "--sensor-range", "3", "--out", str(out),
                 "--html", str(html), "--plot", str(plot), "--plot-formats", "png"])
    assert code == 0
    rec = json.loads(out.read_text())
    assert rec["status"] == "solved" and rec["ratio"] >= 1 and rec["replans"]
    assert set(rec["replans"][0]) == {"step", "cells_changed", "seconds", "expanded", "cost"}
    assert rec["params"]["sensor_range"] == 3.0 and rec["params"]["planner"] == "dstar"
    assert rec["cost"] >= rec["optimum"] - 1e-9 and rec["path"][0] == [7, 1, 0]
    assert sorted(p.name for p in plot.iterdir()) == ["flight.png", "replan_latency.png"]
    assert "antpath-view" in html.read_text()[:10_000_000]
    assert "solved" in capsys.readouterr().out


def test_fly_to_stdout_with_astar_and_events(tmp_path, wall, capsys):
    ev = tmp_path / "events.csv"
    ev.write_text("step,x,y,z,state\n2,4,1,0,occupied\n")
    code = main(["fly", wall, "--start", "0,1,0", "--goal", "8,1,0", "--planner", "astar",
                 "--sensor-range", "2", "--events", str(ev), "--out", "-"])
    cap = capsys.readouterr()
    rec = json.loads(cap.out)
    assert code == 0 and rec["status"] == "solved" and [4, 1, 0] not in rec["path"]
    assert rec["params"]["events"] == 1 and "fly astar" in cap.err


def test_unreachable_is_exit_1_with_the_path_so_far(tmp_path, capsys):
    occ = np.zeros((9, 7, 1), bool)
    occ[4, :, 0] = True
    out = tmp_path / "f.json"
    code = main(["fly", _map(tmp_path, occ), "--start", "0,1,0", "--goal", "8,1,0",
                 "--sensor-range", "2", "--out", str(out)])
    rec = json.loads(out.read_text())
    assert code == 1 and rec["status"] == "unreachable" and rec["optimum"] is None
    assert rec["path"][0] == [0, 1, 0] and len(rec["path"]) > 1


@pytest.mark.parametrize("given, rule, radius", [
    ([], None, 2), (["--repair", "keep"], "keep", None),
    (["--repair", "restart"], "restart", None), (["--repair-radius", "3"], "reset", 3),
    (["--repair", "reset", "--repair-radius", "0"], "reset", 0),
])
def test_repair_reaches_the_colony_replanner_and_its_record(tmp_path, wall, monkeypatch,
                                                            given, rule, radius):
    import antpath.fly
    from antpath.fly import DEFAULT_REPAIR
    calls = []

    def spy(**kw):
        calls.append(kw["repair"])
        return flown(**kw)
    flown = antpath.fly.fly
    monkeypatch.setattr("antpath.fly.fly", spy)
    out = tmp_path / "f.json"
    code = main(["fly", wall, "--start", "0,1,0", "--goal", "8,1,0", "--planner", "paper",
                 "--sensor-range", "2", *given, "--out", str(out), "-q"])
    colony = json.loads(out.read_text())["params"]["colony"]
    assert code == 0 and colony["preset"] == "paper"
    assert colony["repair"] == (rule or DEFAULT_REPAIR.name)
    assert colony.get("repair_radius") == radius
    expected = None if rule is None else antpath.fly.repair_rule(
        rule, radius=radius if "--repair-radius" in given else None)
    assert calls == [expected]


@pytest.mark.parametrize("extra, needle", [
    (["--repair", "forget"], "argument --repair: invalid choice: 'forget'"),
    (["--repair", "keep"], "--repair keep: the dstar planner has no pheromone"),
    (["--planner", "astar", "--repair", "reset"],
     "--repair reset: the astar planner has no pheromone"),
    (["--repair-radius", "3"], "--repair-radius 3: the dstar planner has no pheromone"),
    (["--planner", "paper", "--repair", "keep", "--repair-radius", "3"],
     "--repair-radius 3: a radius applies to --repair reset only, not keep"),
    (["--planner", "paper", "--repair-radius", "-1"], "argument --repair-radius"),
    (["--planner", "paper", "--repair-radius", "100"], "argument --repair-radius: must be <= 64"),
    (["--sensor-range", "0"], "--sensor-range"),
    (["--sensor-range", "nan"], "--sensor-range"),
    (["--sensor-range", "-2"], "--sensor-range"),
    (["--start", "4,0,0"], "start 4,0,0"),
    (["--goal", "4,3,0"], "goal 4,3,0"),
    (["--known", "PRIOR"], "--known"),
    (["--events", "EVENTS"], "line 2"),
    (["--events", "OUTSIDE"], "outside the 9x7x1 grid"),
])
def test_bad_input_is_exit_2_one_line_nothing_written(tmp_path, wall, capsys, extra,
                                                       needle):
    np.save(tmp_path / "prior.npy", np.zeros((9, 7, 2), bool))
    (tmp_path / "bad.csv").write_text("step,x,y,z,state\n1,2,x,0,free\n")
    (tmp_path / "out.csv").write_text("step,x,y,z,state\n1,9,0,0,free\n")
    subs = {"PRIOR": str(tmp_path / "prior.npy"), "EVENTS": str(tmp_path / "bad.csv"),
            "OUTSIDE": str(tmp_path / "out.csv")}
    extra = [subs.get(e, e) for e in extra]
    args = {"--start": "0,1,0", "--goal": "8,1,0"}
    for flag in ("--start", "--goal"):
        if flag in extra:
            args[flag] = extra[extra.index(flag) + 1]
            del extra[extra.index(flag):extra.index(flag) + 2]
    out = tmp_path / "f.json"
    code = main(["fly", wall, "--start", args["--start"], "--goal", args["--goal"], *extra,
                 "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and needle in err[0], err
    assert not out.exists()


def test_ctrl_c_is_exit_130_and_writes_nothing(tmp_path, wall, monkeypatch, capsys):
    def interrupted(**kw):
        raise KeyboardInterrupt
    monkeypatch.setattr("antpath.fly.fly", interrupted)
    out = tmp_path / "f.json"
    code = main(["fly", wall, "--start", "0,1,0", "--goal", "8,1,0", "--out", str(out)])
    assert code == 130 and not out.exists()
    assert capsys.readouterr().err.strip() == "antpath: interrupted"


def test_sigint_during_a_long_flight_exits_130_within_a_second(tmp_path):
    """Ctrl-C for real: ``python -m antpath fly`` on a serpentine of 300 corridors (some
    180,000 steps, replanning at each: over 30 s of flying on an idle machine, where 150
    corridors had ended in 9 s, close to the 8 s the helper waits) is interrupted while it
    flies."""

    occ = np.zeros((601, 601, 1), bool)
    for i, y in enumerate(range(1, 600, 2)):     # walls with their gap at alternate ends
        occ[:, y, 0] = True
        occ[600 if i % 2 == 0 else 0, y, 0] = False
    path = _map(tmp_path, occ, "serpentine.npy")
    out = tmp_path / "f.json"
    interrupt_after(["fly", path, "--start", "0,0,0", "--goal", "0,600,0", "--replan",
                     "every-step", "--out", out], out)


@pytest.mark.parametrize("quiet", [False, True])
def test_the_first_flight_says_it_compiles_before_the_wait(tmp_path, wall, monkeypatch,
                                                          capsys, quiet):
    """A flight whose kernels must be compiled says so once, on stderr, before the wait
    (as ``plan`` does); ``--quiet`` says nothing.  A fresh, uncached numba function stands in
    for a cold cache."""
    import numba

    from antpath.fly import flight as flight_module

    @numba.njit  # never cached: its first call compiles
    def fresh(x):
        return x + 1

    warm = flight_module.warm_up
    order = []

    def cold_warm_up():
        order.append("compiling")
        fresh(1)
        warm()
    monkeypatch.setattr(flight_module, "warm_up", cold_warm_up)
    out = tmp_path / "f.json"
    argv = ["fly", wall, "--start", "0,3,0", "--goal", "8,3,0", "--out", str(out)]
    assert main(argv + (["--quiet"] if quiet else [])) == 0
    err = capsys.readouterr().err
    notes = [line for line in err.splitlines() if line.startswith("antpath: compiling")]
    assert order == ["compiling"] and len(notes) == (0 if quiet else 1)
