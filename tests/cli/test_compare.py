"""``antpath compare``: the table, the figures and the view it writes, its exact reference
and gap, its checks before running, on worker processes, and a planner that breaks the rules
never handed out."""

from __future__ import annotations

import json
import re

import pytest

from antpath.cli import main
from antpath.planners import PLANNERS
from helpers import Cheat, run, without_timings

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def test_compare_on_a_start_that_is_its_goal_has_gap_0(capsys, tmp_path):
    code, out, err = run(capsys, "compare", "lab", "--start", "7,1,0", "--goal", "7,1,0",
                         "--planners", "paper,astar", "--out", tmp_path / "o", "-q")
    assert code == 0, err
    rows = json.loads((tmp_path / "o" / "compare.json").read_text())["rows"]
    assert [r["gap_pct"] for r in rows] == [0.0, 0.0]
    assert all(r["cost"] == 0 for r in rows)


def test_compare_never_hands_out_an_invalid_path(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(PLANNERS, "cheat", Cheat)
    folder = tmp_path / "cmp"
    code, out, err = run(capsys, "compare", "lab", "--pair", "case1", "--planners",
                         "astar,cheat", "--out", folder, "-q")
    assert code == 3
    assert not (folder / "compare.json").exists()


def test_compare_command_writes_table_and_figure(tmp_path, capsys):
    out = tmp_path / "cmp"
    html = tmp_path / "cmp.html"
    code = main(["compare", "lab", "--pair", "case2", "--planners",
                 "paper,ant_colony_system,ant_system,astar", "--iterations", "10",
                 "--out", str(out), "--html", str(html)])
    assert code == 0
    text = capsys.readouterr().out
    for name in ("paper", "ant_colony_system", "ant_system", "astar"):
        assert re.search(rf"^{name}\s+solved", text, re.M)
    assert "exact optimum W* = 13.6569" in text
    md = (out / "compare.md").read_text()
    assert md.count("\n| ") >= 5 and "![paths](compare_paths.png)" in md
    for f in ("compare_paths.png", "compare_paths.svg", "compare_convergence.png",
              "compare.json"):
        assert (out / f).stat().st_size > 500
    rows = json.loads((out / "compare.json").read_text())["rows"]
    astar = next(r for r in rows if r["planner"] == "astar")
    assert astar["optimal"] is True and astar["gap_pct"] == 0
    assert all(r["gap_pct"] >= -1e-9 for r in rows)
    assert html.stat().st_size > 1_000_000


def test_compare_rejects_unknown_planner(capsys):
    assert main(["compare", "lab", "--pair", "case1", "--planners", "astar,nope"]) == 2
    assert "unknown planner" in capsys.readouterr().err


def test_compare_on_two_workers_gives_the_same_rows(tmp_path, capsys):
    outs = []
    for extra in ([], ["--workers", "2"]):
        code, out, err = run(capsys, "compare", "lab", "--pair", "case2", "--planners",
                             "paper,ant_system,astar", "--iterations", "5",
                             "--out", tmp_path / f"c{len(outs)}", "-q", *extra)
        assert code == 0, err
        rows = json.loads((tmp_path / f"c{len(outs)}" / "compare.json").read_text())["rows"]
        outs.append(without_timings(rows))
    assert outs[0] == outs[1]


def test_cli_compare_checks_its_outputs_before_running(tmp_path, capsys):
    from antpath.cli import main

    blocker = tmp_path / "blocker"
    blocker.write_text("x")
    for extra in (["--out", str(blocker)], ["--html", str(tmp_path)]):
        rc = main(["compare", "lab", "--pair", "case1", "--planners", "astar", "-q", *extra])
        err = capsys.readouterr().err.strip().splitlines()
        assert rc == 2 and len(err) == 1
    assert [p.name for p in tmp_path.iterdir()] == ["blocker"]


def test_compare_refuses_a_bad_scheduler(capsys):
    code, out, err = run(capsys, "compare", "lab", "--pair", "case1", "--scheduler", "x")
    assert code == 2 and "--scheduler" in err
