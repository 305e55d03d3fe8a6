"""The committed paper report (docs/paper-experiment) is what a rerun gives: its
seeded numbers are rerun and compared exactly, and report.md is checked to be the text its
results.json makes.  Wall times are measured, not seeded: they (and the claim about time)
are left out of the comparison."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from antpath.result import to_json
from antpath.study.claims import evaluate_claims
from antpath.study.paper import run_paper_experiment
from antpath.study.report import report_markdown

DOCS = Path(__file__).resolve().parents[1] / "docs" / "paper-experiment"


def _seeded(x, key=""):
    """``x`` without what a rerun measures rather than computes from its seeds."""
    if isinstance(x, dict):
        return {k: _seeded(v, k) for k, v in x.items()
                if "time" not in k and "elapsed" not in k and k not in ("python", "figures")}
    if isinstance(x, list):
        return [_seeded(v, key) for v in x
                if not (isinstance(v, dict) and v.get("key") == "time")]
    return x


def test_report_md_is_the_text_its_results_json_makes_and_its_verdicts_are_recomputed():
    committed = json.loads((DOCS / "results.json").read_text())
    assert report_markdown(committed) == (DOCS / "report.md").read_text()
    assert [c["verdict"] for c in evaluate_claims(committed)] == \
        [c["verdict"] for c in committed["claims"]]


@pytest.mark.slow
def test_the_committed_paper_report_matches_a_rerun():
    committed = json.loads((DOCS / "results.json").read_text())
    cfg = committed["config"]
    exp = run_paper_experiment(seeds=cfg["seeds"], ants=cfg["ants"],
                               iterations=cfg["iterations"], variants=cfg["variants"],
                               scene=cfg["scene"], corner=cfg["corner"],
                               first_seed=cfg["first_seed"])
    fresh = json.loads(to_json(exp.data))
    assert _seeded(fresh) == _seeded(committed), (
        "docs/paper-experiment no longer matches a rerun: regenerate it with `antpath "
        "experiment paper --seeds 100 --out docs/paper-experiment --formats png`")
