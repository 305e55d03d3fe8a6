"""The paper's experiment as a library (``antpath.study.paper``, ``claims``, ``stats``): runs
counted, success measured against the optimum, the claims' verdicts, the same numbers on a
process pool.  The command is tested in cli/test_experiment.py, the committed report in
test_experiment_report.py."""

from pathlib import Path

import numpy as np
import pytest

from antpath import AStar
from antpath.planners import make_planner
from antpath.progress import Progress
from antpath.study.claims import evaluate_claims
from antpath.study.paper import n_runs, run_paper_experiment
from antpath.study.stats import is_optimal, summarise_runs
from helpers import lab, without_timings

COMMITTED = Path(__file__).resolve().parents[1] / "docs" / "paper-experiment"

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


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


def test_the_experiment_gives_the_same_numbers_on_a_process_pool():
    from antpath.study.engine import ProcessPool

    kw = dict(seeds=2, ants=5, iterations=5, variants=["paper", "ant_system"])
    here = run_paper_experiment(**kw)
    pooled = run_paper_experiment(**kw, executor=ProcessPool(2))
    from antpath.result import to_json
    assert to_json(without_timings(pooled.data["studies"])) == to_json(
        without_timings(here.data["studies"]))
    run0 = pooled.results["case1"]["paper"][0]
    assert run0.problem is pooled.results["case1"]["paper"][1].problem   # the driver's
    assert run0.path_cells == here.results["case1"]["paper"][0].path_cells
