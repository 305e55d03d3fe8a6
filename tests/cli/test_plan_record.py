"""The JSON record of ``antpath plan --out``: every key docs/record.md lists is present."""

from __future__ import annotations

import json
import re

import pytest

from antpath.cli import main
from helpers import REPO

DOC = REPO / "docs" / "record.md"

RUNS = {  # condition -> the plan that must show it
    "always": ["--planner", "astar"],
    "exact": ["--planner", "dijkstra"],
    "colony": ["--planner", "paper", "--iterations", "3"],
    "inflation": ["--planner", "astar", "--uav-radius", "0.55"],
    "smoothing": ["--planner", "astar", "--smooth", "shortcut"],
}


def documented_keys() -> list[tuple[str, str]]:
    rows = re.findall(r"^\| `([a-z_.]+)` \| (\w+) \|", DOC.read_text(encoding="utf-8"), re.M)
    assert len(rows) > 40, "docs/record.md lists no keys"
    return rows


@pytest.fixture(scope="module")
def records(tmp_path_factory):
    out = {}
    for cond, argv in RUNS.items():
        f = tmp_path_factory.mktemp(cond) / "r.json"
        assert main(["plan", "lab", "--pair", "case2", *argv, "--out", str(f), "-q"]) == 0
        out[cond] = json.loads(f.read_text())
    return out


def lookup(record: dict, dotted: str):
    node = record
    for part in dotted.split("."):
        assert isinstance(node, dict) and part in node, f"{dotted}: no {part!r}"
        node = node[part]
    return node


def test_the_conditions_in_the_doc_are_the_ones_tested():
    assert {cond for _, cond in documented_keys()} == set(RUNS)


@pytest.mark.parametrize("key,cond", documented_keys())
def test_every_documented_key_is_in_the_record(records, key, cond):
    lookup(records[cond], key)
    if cond == "always":  # present in every record, whatever the planner and options
        for rec in records.values():
            lookup(rec, key)


def test_the_pipeline_steps_are_absent_when_they_did_not_run(records):
    assert "inflation" not in records["always"]["stats"]
    assert "smoothing" not in records["always"]["stats"]
    assert records["inflation"]["stats"]["inflation"]["cells_blocked"] > 0
