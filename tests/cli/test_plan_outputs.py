"""``antpath plan``'s outputs beside the record: figures (--plot, --plot-formats), the
interactive view (--html), a smoothed path (--smooth) and the mission files (--export,
--home, --heading).  The record's keys are in test_plan_record.py."""

from __future__ import annotations

import json

import numpy as np
import pytest

from antpath.cli import main
from antpath.export import read_waypoints_file
from helpers import run

ASTAR = ["plan", "lab", "--pair", "case1", "--planner", "astar"]


# ------------------------------------------------------------------ smoothing and the summary
def test_out_prints_a_wrote_line_and_spline_prints_the_new_w(capsys, tmp_path):
    code, out, _ = run(capsys, *ASTAR, "--smooth", "spline", "--out", tmp_path / "r.json")
    assert code == 0 and f"wrote {tmp_path / 'r.json'}" in out
    assert "W 10.7067 -> " in out


# ------------------------------------------------------------------ figures and the view
def test_plan_plot_and_html(tmp_path, capsys):
    figs = tmp_path / "figs"
    html = tmp_path / "view.html"
    code = main(["plan", "lab", "--pair", "case1", "--planner", "paper", "--iterations", "8",
                 "--plot", str(figs), "--html", str(html)])
    assert code == 0
    out = capsys.readouterr().out
    names = sorted(p.name for p in figs.iterdir())
    assert names == ["convergence.png", "convergence.svg", "path3d.png", "path3d.svg",
                     "top_view.png", "top_view.svg"]
    assert f"wrote {html}" in out
    assert "antpath-view" in html.read_text()


def test_plan_plot_for_an_exact_planner_has_no_convergence(tmp_path, capsys):
    figs = tmp_path / "figs"
    assert main(["plan", "lab", "--pair", "case2", "--planner", "astar", "--quiet",
                 "--plot", str(figs), "--plot-formats", "png"]) == 0
    assert capsys.readouterr().out == ""
    assert sorted(p.name for p in figs.iterdir()) == ["path3d.png", "top_view.png"]


def test_bad_plot_format_is_a_one_line_error(tmp_path, capsys):
    assert main(["plan", "lab", "--pair", "case2", "--planner", "astar",
                 "--plot", str(tmp_path), "--plot-formats", "gif"]) == 2
    err = capsys.readouterr().err
    assert "formats" in err and len(err.strip().splitlines()) == 1


# ------------------------------------------------------------------ mission files
def test_cli_plan_smooth_export(tmp_path, capsys):
    out, plan = tmp_path / "r.json", tmp_path / "m.plan"
    rc = main(["plan", "lab", "--pair", "case1", "--planner", "astar", "--smooth", "shortcut",
               "--export", str(plan), "--home", "47.3977419,8.545594,487.989",
               "--heading", "30", "--out", str(out)])
    assert rc == 0
    data = json.loads(out.read_text())
    sm = data["stats"]["smoothing"]
    assert sm["method"] == "shortcut"
    assert sm["length"] <= sm["length_before"] + 1e-9
    assert sm["length_before"] == pytest.approx(data["length"])
    assert np.allclose(read_waypoints_file(plan, heading_deg=30), sm["waypoints_m"], atol=1e-6)
    assert "exported" in capsys.readouterr().out


@pytest.mark.parametrize("extra, match", [
    (["--export", "m.plan"], "--home"),
    (["--export", "m.kml"], "suffix"),
    (["--home", "1,2"], "LAT,LON,ALT"),
    (["--smooth", "bezier"], "invalid choice"),
])
def test_cli_bad_export_arguments(tmp_path, capsys, monkeypatch, extra, match):
    monkeypatch.chdir(tmp_path)
    rc = main(["plan", "lab", "--pair", "case1", "--planner", "astar"] + extra)
    assert rc == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and match in err
    assert list(tmp_path.iterdir()) == []
