"""``antpath experiment``: the paper's experiment end to end (its results, report, tables
and figures), the variants it takes, its figure count, its engine options."""

from __future__ import annotations

import json
import re

import pytest

from antpath import InvalidParameterError
from antpath.cli import main
from antpath.study.paper import run_paper_experiment
from antpath.study.report import N_FIGURES
from helpers import run

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


@pytest.fixture(scope="module")
def paper3(tmp_path_factory):
    out = tmp_path_factory.mktemp("exp") / "report"
    code = main(["experiment", "paper", "--seeds", "3", "--out", str(out), "--quiet"])
    return code, out


def test_experiment_paper_runs_end_to_end(paper3):
    code, out = paper3
    assert code == 0
    data = json.loads((out / "results.json").read_text())
    cfg = data["config"]
    assert cfg["seeds"] == 3 and cfg["ants"] == 31 and cfg["iterations"] == 50
    assert cfg["variants"] == ["paper", "ant_system", "ant_colony_system"]
    assert set(data["studies"]) == {"case1", "case2", "case2_k0"}
    # the exact optima of docs/lab.md
    assert data["studies"]["case1"]["optimum"]["cost"] == pytest.approx(10.7067, abs=1e-4)
    assert data["studies"]["case2"]["optimum"]["cost"] == pytest.approx(13.6569, abs=1e-4)
    assert data["studies"]["case2_k0"]["optimum"]["cost"] == pytest.approx(12.3424, abs=1e-4)
    for study, entry in data["studies"].items():
        expected = cfg["variants"] if study != "case2_k0" else ["paper"]
        assert list(entry["variants"]) == expected
        opt = entry["optimum"]["cost"]
        for rec in entry["variants"].values():
            runs = rec["runs"]
            assert [r["seed"] for r in runs] == [0, 1, 2]
            for r in runs:   # success is measured against the exact optimum
                assert r["success"] == (abs(r["cost"] - opt) <= 1e-9 * opt)
                assert r["cost"] >= opt - 1e-9
            s = rec["summary"]
            assert s["successes"] == sum(r["success"] for r in runs)
            assert s["best_cost"] == min(r["cost"] for r in runs)
            assert s["worst_cost"] == max(r["cost"] for r in runs)
            assert len(rec["curves"]["iteration_best_cost"]["median"]) == 50
            assert len(rec["success_curve"]) == 50


def test_experiment_report_holds_every_table_and_figure(paper3):
    _, out = paper3
    report = (out / "report.md").read_text()
    data = json.loads((out / "results.json").read_text())
    for title in ("## The paper's claims against our measurements", "## Case 1:",
                  "## Case 2:", "## Case 2 with k = 0:", "## Case 2: what the climb weight does",
                  "## Algorithms and parameters"):
        assert title in report
    # a results table for each study, one row per algorithm
    for v in ("paper", "ant_system", "ant_colony_system"):
        assert len(re.findall(rf"^\| `{v}` \| \d+/3 ", report, re.M)) == (
            3 if v == "paper" else 2)
    # every claim has a computed verdict
    for c in data["claims"]:
        assert c["verdict"] in ("agrees", "disagrees", "partly", "not shown")
        assert f"**{c['verdict']}**" in report
    assert {c["key"] for c in data["claims"]} == {
        "premature_convergence", "convergence_speed", "time", "climb_weight"}
    # every figure is referenced and exists in both formats
    figs = data["figures"]
    assert len(figs) == N_FIGURES == 12
    for name, file in figs.items():
        assert f"]({file})" in report
        for fmt in ("png", "svg"):
            assert (out / f"{name}.{fmt}").stat().st_size > 1000
    assert not list(out.glob("*.tmp"))


def test_experiment_rejects_exact_and_unknown_variants(capsys):
    assert main(["experiment", "paper", "--seeds", "1", "--variants", "astar,paper"]) == 2
    assert "exact planner" in capsys.readouterr().err
    assert main(["experiment", "paper", "--seeds", "1", "--variants", "nope"]) == 2
    assert "unknown planner" in capsys.readouterr().err
    assert main(["experiment", "paper", "--seeds", "0"]) == 2


def test_experiment_needs_two_different_variants(capsys):
    with pytest.raises(InvalidParameterError, match="nothing to compare"):
        run_paper_experiment(seeds=1, variants=["paper", "paper"])
    assert main(["experiment", "paper", "--seeds", "1", "--variants", "ant_system"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "nothing to compare" in err


def test_experiment_with_the_same_variant_twice_is_refused(tmp_path, capsys):
    folder = tmp_path / "exp"
    code, out, err = run(capsys, "experiment", "paper", "--seeds", "1", "--variants",
                         "paper,paper", "--ants", "3", "--iterations", "3", "--formats",
                         "png", "--out", folder, "-q")
    assert code == 2
    assert err.count("\n") == 1 and not (folder / "report.md").exists()


def test_experiment_counts_figures_times_formats(tmp_path, capsys):
    code = main(["experiment", "paper", "--seeds", "1", "--variants", "paper,ant_system",
                 "--ants", "3", "--iterations", "2", "--formats", "png,svg",
                 "--out", str(tmp_path / "e")])
    assert code == 0
    out = capsys.readouterr().out
    assert "12 figures × 2 formats (png, svg) = 24 figure files (5 colony runs)" in out
    assert len(list((tmp_path / "e").glob("*.png"))) + \
        len(list((tmp_path / "e").glob("*.svg"))) == 24


def test_experiment_refuses_workers_with_a_scheduler(capsys):
    code, out, err = run(capsys, "experiment", "paper", "--seeds", "1", "--scheduler",
                         "tcp://h:1", "--workers", "2")
    assert code == 2 and "--workers does not apply" in err
