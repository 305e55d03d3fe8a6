"""The house's shape, checked: imports run one way (no cycle, function-level imports
included), no module past 600 lines, a light ``import antpath``, the public API pinned, and
every docstring example run."""

from __future__ import annotations

import ast
import doctest
import importlib
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

import antpath

SRC = Path(antpath.__file__).resolve().parent


def module_files() -> dict[str, Path]:
    out = {}
    for f in sorted(SRC.rglob("*.py")):
        rel = f.relative_to(SRC.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = f
    return out


def _resolve(module: str, is_package: bool, level: int, target: str | None) -> str:
    base = module.split(".")
    if not is_package:
        base = base[:-1]
    if level > 1:
        base = base[:len(base) - (level - 1)]
    return ".".join(base + ([target] if target else []))


def import_graph() -> dict[str, set[str]]:
    """Module -> the antpath modules it imports, anywhere in its body."""
    files = module_files()
    graph: dict[str, set[str]] = {m: set() for m in files}
    for mod, f in files.items():
        is_pkg = f.name == "__init__.py"
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _resolve(mod, is_pkg, node.level, node.module) if node.level \
                    else node.module or ""
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in files else base
                           for a in node.names]
            for t in targets:
                while t and t not in files and "." in t:
                    t = t.rsplit(".", 1)[0]
                if t in files and t != mod and t.startswith("antpath"):
                    graph[mod].add(t)
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                return stack[stack.index(n):] + [n]
            if n not in state:
                found = visit(n)
                if found:
                    return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state:
            found = visit(m)
            if found:
                return found
    return None


def test_the_import_graph_is_read():
    g = import_graph()
    assert "antpath.io.maps" in g["antpath.cli.plan"]
    assert "antpath._kernels" in g["antpath.exact"]
    assert "antpath.viz.plot" in g["antpath.mission.record"]   # a function-level import counts


def test_no_import_cycle():
    assert find_cycle(import_graph()) is None


def test_the_cycle_finder_finds_one():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]


#: who may import a room: the CLI is a client only; the missions (the commands' pipelines)
#: serve the CLI; studies, figures and tours serve the missions and the CLI
ALLOWED_IMPORTERS = {
    "antpath.cli": ("antpath.cli", "antpath.__main__"),
    "antpath.mission": ("antpath.cli", "antpath.mission"),
    "antpath.study": ("antpath.cli", "antpath.mission", "antpath.study"),
    "antpath.viz": ("antpath.cli", "antpath.mission", "antpath.study", "antpath.viz"),
    "antpath.tour": ("antpath.cli", "antpath.mission", "antpath.tour"),
}


@pytest.mark.parametrize("room", list(ALLOWED_IMPORTERS))
def test_imports_run_down_the_floors(room):
    bad = [(m, t) for m, ts in import_graph().items() for t in ts
           if (t == room or t.startswith(room + "."))
           and not m.startswith(ALLOWED_IMPORTERS[room])]
    assert bad == []


def test_the_colony_depends_on_no_planner_table_or_client():
    for m, ts in import_graph().items():
        if m.startswith("antpath.colony"):
            assert not {t for t in ts if t.startswith(("antpath.planners", "antpath.cli",
                                                       "antpath.study", "antpath.viz"))}, m


@pytest.mark.parametrize("name", sorted(module_files()))
def test_no_module_is_past_600_lines(name):
    lines = module_files()[name].read_text(encoding="utf-8").count("\n")
    assert lines <= 600, f"{name}: {lines} lines"


def test_import_antpath_stays_light():
    code = ("import sys, antpath; "
            "print(sorted(m for m in ('matplotlib', 'plotly', 'pyoctomap', 'tqdm', 'scipy', "
            "'numba', 'numpy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120).stdout
    assert out.strip() == "[]"


def test_the_command_line_loads_without_numba():
    code = ("import sys; from antpath.cli import build_parser; build_parser(); "
            "print(sorted(m for m in ('numba', 'scipy', 'matplotlib', 'plotly', 'pyoctomap') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120).stdout
    assert out.strip() == "[]"   # `antpath scenes` and `--help` need no compiled kernel


PUBLIC = [
    "AStar", "AntColony", "AntpathError", "CostModel", "Dijkstra", "InvalidParameterError",
    "InvalidProblemError", "MapFormatError", "PathCost", "PathInvalid", "Problem", "Result",
    "SmoothPath", "Space", "VoxelGrid", "cost_to_go", "io", "load_map", "load_scene",
    "make_planner", "planner_names", "preset", "preset_names", "save_map", "shortcut", "smooth",
    "smooth_tour",
    "spline", "validate_path",
]


def test_the_public_api_is_pinned():
    assert sorted(antpath.__all__) == sorted(PUBLIC)
    for name in PUBLIC:
        assert getattr(antpath, name) is not None


def all_modules() -> list[str]:
    names = ["antpath"]
    for info in pkgutil.walk_packages(antpath.__path__, "antpath."):
        if not info.name.endswith("__main__"):
            names.append(info.name)
    return sorted(names)


def test_every_module_is_found():
    assert set(all_modules()) == {m for m in module_files() if not m.endswith("__main__")}


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
@pytest.mark.parametrize("name", all_modules())
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    tests = [t for t in finder.find(module, name) if t.examples]
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    for t in tests:
        runner.run(t)
    assert runner.failures == 0, f"{name}: {runner.failures} failing example(s)"
