"""The public surface: exported names, the error tree, the planner registry, doc examples."""

import doctest
import importlib
import re
from pathlib import Path

import pytest

import antpath
from antpath import errors
from antpath.planners import PLANNERS, make_planner, planner_names, register_planner

README = Path(__file__).resolve().parents[1] / "README.md"
FOUNDATION = ["antpath", "antpath.cost", "antpath.errors", "antpath.exact", "antpath.grid",
              "antpath.problem", "antpath.result", "antpath.validate", "antpath.planners",
              "antpath.io.scenes", "antpath.io", "antpath.io.atomic", "antpath.io.maps",
              "antpath.io.movingai", "antpath.io.npy", "antpath.io.scene", "antpath.mission",
              "antpath.smoothing", "antpath.tour"]


@pytest.mark.parametrize("name", FOUNDATION)
def test_every_exported_name_exists(name):
    module = importlib.import_module(name)
    exported = getattr(module, "__all__", None)
    assert exported, f"{name} has no __all__"
    assert len(set(exported)) == len(exported)
    for attr in exported:
        assert hasattr(module, attr), f"{name}.__all__ names missing {attr!r}"


def test_top_level_exports_the_pipeline():
    for attr in ["VoxelGrid", "Problem", "CostModel", "AStar", "Dijkstra", "Result",
                 "validate_path", "cost_to_go", "io", "AntpathError", "MapFormatError",
                 "InvalidProblemError", "InvalidParameterError"]:
        assert attr in antpath.__all__
    assert re.fullmatch(r"\d+\.\d+\.\d+", antpath.__version__)


def test_error_tree():
    for cls in (errors.MapFormatError, errors.InvalidProblemError,
                errors.InvalidParameterError):
        assert issubclass(cls, errors.AntpathError)
    assert issubclass(errors.AntpathError, ValueError)


@pytest.mark.parametrize("kw, text", [
    ({}, "bad"),
    ({"path": "m.toml"}, "m.toml: bad"),
    ({"path": "m.toml", "line": 3}, "m.toml, line 3: bad"),
    ({"line": 3}, "bad"),
])
def test_map_format_error_message(kw, text):
    e = errors.MapFormatError("bad", **kw)
    assert str(e) == text
    assert e.path == kw.get("path") and e.line == kw.get("line")


# ------------------------------------------------------------------ registry
def test_exact_planners_are_registered():
    assert {"astar", "dijkstra"} <= set(planner_names())
    assert isinstance(make_planner("astar"), antpath.AStar)
    assert isinstance(make_planner("dijkstra"), antpath.Dijkstra)


def test_unknown_planner_names_the_known_ones():
    with pytest.raises(antpath.InvalidParameterError, match="unknown planner 'warp'; known: "
                       ".*astar.*dijkstra"):
        make_planner("warp")


def test_register_planner(monkeypatch):
    monkeypatch.setattr("antpath.planners.PLANNERS", dict(PLANNERS))
    register_planner("mine", lambda **kw: ("mine", kw))
    assert "mine" in planner_names()
    assert make_planner("mine", speed=3) == ("mine", {"speed": 3})


def test_unknown_parameter_is_an_antpath_error():
    with pytest.raises(antpath.InvalidParameterError):
        make_planner("astar", ants=3)


# ------------------------------------------------------------------ documented examples
@pytest.mark.parametrize("name", ["antpath.grid", "antpath.exact"])
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    failed, attempted = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert attempted > 0 and failed == 0


def test_readme_library_examples_run(tmp_path, monkeypatch):
    """Every python block of the README, in order, in one namespace, as a reader would."""
    text = README.read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) >= 3, "README lost a python example"
    monkeypatch.chdir(tmp_path)   # the mission example writes its export here
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, str(README), "exec"), namespace)
    result = namespace["result"]
    assert result.solved and result.cost == pytest.approx(10.7067, abs=1e-4)
    assert namespace["costs"][0] == pytest.approx(result.cost, abs=1e-12)
    assert namespace["changed"].tolist() == [[3, 3, 0]]
    assert (tmp_path / "mission.csv").exists()
