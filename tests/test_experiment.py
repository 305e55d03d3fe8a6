"""The paper's experiment end to end, its claims and verdicts, the committed report, compare,
and the plan --plot/--html options."""

import json
import re
from pathlib import Path

import numpy as np
import pytest

from antpath import AStar, InvalidParameterError
from antpath.cli import main
from antpath.planners import make_planner
from antpath.progress import Progress, progress_enabled
from antpath.study.claims import evaluate_claims
from antpath.study.compare import compare, compare_rows, compare_table
from antpath.study.paper import n_runs, run_paper_experiment
from antpath.study.report import N_FIGURES, report_markdown
from antpath.study.stats import is_optimal, summarise_runs
from helpers import lab, run

COMMITTED = Path(__file__).resolve().parents[1] / "docs" / "paper-experiment"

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


def test_run_paper_experiment_in_library_with_progress_counts_runs():
    with Progress(n_runs(2, ["paper", "ant_system"]), enabled=False) as bar:
        exp = run_paper_experiment(seeds=2, iterations=5, ants=5,
                                   variants=["paper", "ant_system"], progress=bar)
        assert bar.done == n_runs(2, ["paper", "ant_system"]) == 10
    assert len(exp.results["case1"]["paper"]) == 2
    assert exp.reference["case2"].cost == pytest.approx(13.656854, abs=1e-6)


def test_summarise_runs_counts_success_against_the_optimum():
    problem = lab("case2")
    opt = AStar().solve(problem).cost
    runs = [make_planner("ant_system", ants=5, iterations=3).solve(problem, seed=k)
            for k in range(4)]
    summ = summarise_runs(runs, opt)
    assert summ["successes"] == sum(is_optimal(r.cost, opt) for r in runs)
    assert summ["mean_cost"] == pytest.approx(np.mean([r.cost for r in runs]))
    assert summ["worst_cost"] == max(r.cost for r in runs)


def test_is_optimal_uses_a_tight_relative_tolerance():
    assert is_optimal(10.0 + 1e-12, 10.0)
    assert not is_optimal(10.0 + 1e-6, 10.0)
    assert not is_optimal(float("nan"), 10.0)


def _fake_data(mod_ok, other_ok, n=30):
    def runs(ok):
        return [{"success": i < ok, "best_iteration": 3 if i < ok else 20, "iterations": 50,
                 "elapsed_s": 0.01} for i in range(n)]

    def summary(ok):
        return {"successes": ok, "runs": n, "success_rate": ok / n, "time_mean_s": 0.01,
                "flat_runs": n}
    variants = {"paper": {"runs": runs(mod_ok), "summary": summary(mod_ok)},
                "ant_system": {"runs": runs(other_ok), "summary": summary(other_ok)}}
    return {"config": {"variants": ["paper", "ant_system"]},
            "studies": {"case1": {"variants": variants}}}


def test_claim_verdicts_follow_the_numbers():
    better = {c["key"]: c["verdict"] for c in evaluate_claims(_fake_data(30, 5))}
    assert better["premature_convergence"] == "agrees"
    assert better["convergence_speed"] == "agrees"
    worse = {c["key"]: c["verdict"] for c in evaluate_claims(_fake_data(5, 30))}
    assert worse["premature_convergence"] == "disagrees"
    assert worse["convergence_speed"] == "disagrees"
    same = {c["key"]: c["verdict"] for c in evaluate_claims(_fake_data(20, 19))}
    assert same["premature_convergence"] == "not shown"


def _runs(successes: int, n: int) -> list[dict]:
    return [{"success": i < successes, "best_iteration": 5, "iterations": 50,
             "elapsed_s": 0.01} for i in range(n)]


def _study(rates: dict[str, int], n: int = 30) -> dict:
    return {"variants": {v: {"summary": {"successes": s, "runs": n, "success_rate": s / n,
                                         "time_mean_s": 0.01},
                             "runs": _runs(s, n)} for v, s in rates.items()}}


def test_overall_verdict_is_disagrees_when_nothing_agrees():
    data = {"config": {"variants": ["paper", "ant_system", "ant_colony_system"]},
            "studies": {"case1": _study({"paper": 0, "ant_system": 30,
                                         "ant_colony_system": 0})}}
    claim = next(c for c in evaluate_claims(data) if c["key"] == "premature_convergence")
    assert {r["verdict"] for r in claim["rows"]} == {"disagrees", "not shown"}
    assert claim["verdict"] == "disagrees"


def test_verdict_agrees_when_every_row_agrees():
    data = {"config": {"variants": ["paper", "ant_system"]},
            "studies": {"case1": _study({"paper": 30, "ant_system": 0}),
                        "case2": _study({"paper": 29, "ant_system": 2})}}
    claim = next(c for c in evaluate_claims(data) if c["key"] == "premature_convergence")
    assert claim["verdict"] == "agrees"
    assert [r["verdict"] for r in claim["rows"]] == ["agrees", "agrees"]


def test_experiment_rejects_exact_and_unknown_variants(capsys):
    assert main(["experiment", "paper", "--seeds", "1", "--variants", "astar,paper"]) == 2
    assert "exact planner" in capsys.readouterr().err
    assert main(["experiment", "paper", "--seeds", "1", "--variants", "nope"]) == 2
    assert "unknown planner" in capsys.readouterr().err
    assert main(["experiment", "paper", "--seeds", "0"]) == 2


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


def test_compare_library_and_table():
    problem = lab("case1")
    results = compare(problem, ["astar", "paper"], params={"ants": 5, "iterations": 3})
    assert [r.planner for r in results] == ["astar", "paper"]
    rows = compare_rows(results, results[0].cost)
    table = compare_table(rows)
    assert table.splitlines()[0].startswith("| planner | status | W")
    assert len(table.splitlines()) == 4


def test_compare_rejects_unknown_planner(capsys):
    assert main(["compare", "lab", "--pair", "case1", "--planners", "astar,nope"]) == 2
    assert "unknown planner" in capsys.readouterr().err


def test_progress_is_quiet_when_not_a_terminal(capsys):
    assert not progress_enabled(quiet=True)

    class Tty:
        def isatty(self):
            return True
    assert progress_enabled(stream=Tty())
    assert not progress_enabled(quiet=True, stream=Tty())
    # pytest captures stderr, which is no terminal: nothing is drawn
    with Progress(3, "x") as bar:
        bar.colony_callback()({"iteration": 1, "iterations": 3, "best_cost": 1.0})
        bar.advance(3)
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("rows, overall", [
    (["agrees", "agrees"], "agrees"),
    (["agrees", "not shown"], "partly"),
    (["agrees", "disagrees"], "partly"),
    (["partly", "not shown"], "partly"),
    (["disagrees", "not shown"], "disagrees"),
    (["disagrees"], "disagrees"),
    (["not shown", "not shown"], "not shown"),
    ([], "not shown"),
])
def test_overall_verdict_from_the_rows(rows, overall):
    from antpath.study.claims import _verdict

    got = _verdict("k", "claim", "measure", [{"verdict": v} for v in rows], lambda r: "row")
    assert got["verdict"] == overall


def test_compare_warms_each_planner_up_before_timing_it():
    problem = lab("case1")
    seen = []

    class Spy:
        def solve(self, p, *, seed=None, callback=None):
            seen.append(p.grid.shape)
            return AStar().solve(p)

    import antpath.planners as planners
    planners.PLANNERS["spy"] = Spy
    try:
        results = compare(problem, ["spy"])
    finally:
        del planners.PLANNERS["spy"]
    assert seen == [(3, 1, 1), problem.grid.shape]  # the warm-up first, then the timed run
    assert results[0].solved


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


def test_committed_report_matches_its_results_json():
    if not (COMMITTED / "results.json").exists():
        pytest.skip("no committed experiment report")
    data = json.loads((COMMITTED / "results.json").read_text(encoding="utf-8"))
    assert report_markdown(data) == (COMMITTED / "report.md").read_text(encoding="utf-8")
    recomputed = evaluate_claims(data)
    assert [c["verdict"] for c in recomputed] == [c["verdict"] for c in data["claims"]]


def _no_timing(value):
    if isinstance(value, dict):
        return {k: _no_timing(v) for k, v in value.items()
                if k not in ("elapsed_s", "time_mean_s", "time_to_best_mean_s")}
    if isinstance(value, list):
        return [_no_timing(v) for v in value]
    return value


def test_the_experiment_gives_the_same_numbers_on_a_process_pool():
    from antpath.study.engine import ProcessPool

    kw = dict(seeds=2, ants=5, iterations=5, variants=["paper", "ant_system"])
    here = run_paper_experiment(**kw)
    pooled = run_paper_experiment(**kw, executor=ProcessPool(2))
    from antpath.result import to_json
    assert to_json(_no_timing(pooled.data["studies"])) == to_json(
        _no_timing(here.data["studies"]))
    run0 = pooled.results["case1"]["paper"][0]
    assert run0.problem is pooled.results["case1"]["paper"][1].problem   # the driver's
    assert run0.path_cells == here.results["case1"]["paper"][0].path_cells


def test_compare_on_two_workers_gives_the_same_rows(tmp_path, capsys):
    outs = []
    for extra in ([], ["--workers", "2"]):
        code, out, err = run(capsys, "compare", "lab", "--pair", "case2", "--planners",
                             "paper,ant_system,astar", "--iterations", "5",
                             "--out", tmp_path / f"c{len(outs)}", "-q", *extra)
        assert code == 0, err
        rows = json.loads((tmp_path / f"c{len(outs)}" / "compare.json").read_text())["rows"]
        outs.append(_no_timing(rows))
    assert outs[0] == outs[1]


def test_compare_and_experiment_refuse_a_bad_scheduler(capsys):
    code, out, err = run(capsys, "compare", "lab", "--pair", "case1", "--scheduler", "x")
    assert code == 2 and "--scheduler" in err
    code, out, err = run(capsys, "experiment", "paper", "--seeds", "1", "--scheduler",
                         "tcp://h:1", "--workers", "2")
    assert code == 2 and "--workers does not apply" in err
