"""The house's shape, checked: imports run one way (no cycle, function-level imports
included), no module past 600 lines, a light ``import antpath``, the public API pinned,
every docstring example run; and the structure check -- short functions and commands,
private names kept private, no dead module, no cache keyed by ``id()``, tests named for
what they test -- each check fed a bad example so that it can fail."""

from __future__ import annotations

import ast
import doctest
import importlib
import io
import pkgutil
import re
import subprocess
import sys
import tokenize
import tomllib
from pathlib import Path
from typing import NamedTuple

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


def _loaded_after(statement: str, modules: tuple[str, ...]) -> list[str]:
    """Which of ``modules`` a fresh interpreter has loaded after running ``statement``."""
    code = f"import sys; {statement}; print(sorted(m for m in {modules!r} if m in sys.modules))"
    return ast.literal_eval(subprocess.run([sys.executable, "-c", code], capture_output=True,
                                           text=True, check=True, timeout=120).stdout)


def test_import_antpath_stays_light():
    assert _loaded_after("import antpath", ("matplotlib", "plotly", "pyoctomap", "tqdm",
                                            "scipy", "numba", "numpy")) == []


def test_the_command_line_loads_without_numba():
    # `antpath scenes` and `--help` need no compiled kernel
    assert _loaded_after("from antpath.cli import build_parser; build_parser()",
                         ("numba", "scipy", "matplotlib", "plotly", "pyoctomap")) == []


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


# ------------------------------------------------------------------ the structure check
# The outside structure check of the house: short functions and
# commands, private names kept private, no dead module, no cache keyed by ``id()``, tests
# named for what they test.  Each check is a plain function over source text, so the
# self-tests below can feed it a bad example; each violation prints as ``file:line: name
# detail``.  A violation's key (``check file::name``) leaves the line out, so that an
# allow-list entry survives edits above it.

ROOT = SRC.parent.parent
TESTS = Path(__file__).resolve().parent

FUNCTION_MAX = 80          #: lines from ``def`` to the last line, decorators left out
KERNEL_FUNCTION_MAX = 100  #: the same in ``_kernels`` (a compiled loop is one function)
COMMAND_RUN_MAX = 45       #: a command's ``run(args)``: argv -> one library call -> print


class Violation(NamedTuple):
    check: str
    file: str     # relative to the checkout
    line: int
    name: str
    detail: str = ""

    @property
    def key(self) -> str:
        return f"{self.check} {self.file}::{self.name}"

    def __str__(self) -> str:
        return f"{self.file}:{self.line}: {self.name} {self.detail}".rstrip()


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def long_functions(file: str, source: str, limit: int, *, check: str = "long-function",
                   only: str | None = None, top_level: bool = False) -> list[Violation]:
    """Functions (methods and nested ones included) longer than ``limit`` lines."""
    tree = ast.parse(source)
    nodes = tree.body if top_level else ast.walk(tree)
    out = []
    for node in nodes:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) \
                and (only is None or node.name == only):
            length = node.end_lineno - node.lineno + 1
            if length > limit:
                out.append(Violation(check, file, node.lineno, node.name,
                                     f"{length} lines (limit {limit})"))
    return out


def long_command_runs(file: str, source: str) -> list[Violation]:
    """A command module's ``run`` over :data:`COMMAND_RUN_MAX` lines."""
    return long_functions(file, source, COMMAND_RUN_MAX, check="long-command", only="run",
                          top_level=True)


def _module_parts(name: str) -> list[tuple[str, str]]:
    """(package, private part) for each private part of a dotted module name."""
    parts = name.split(".")
    return [(".".join(parts[:i]), p) for i, p in enumerate(parts) if i and _private(p)]


def _in_kernels(module: str) -> bool:
    return module == "antpath._kernels" or module.startswith("antpath._kernels.")


def private_imports(module: str, file: str, source: str, is_package: bool,
                    modules: set[str]) -> list[Violation]:
    """Private names one module takes from another.

    Counts ``from m import _x`` and ``m._x`` (``m`` an antpath module bound by an import),
    and a private *module* imported from outside the package it belongs to (``antpath._kernels``
    belongs to ``antpath``, so every antpath module may import it; ``antpath.io._x`` only
    modules of ``antpath.io``).  Importing a public name under a private alias (``from . import
    maps as _maps``) hides a name, it does not reach into one: not counted.  Inside
    ``_kernels`` its modules share private helpers freely (one compiled unit).
    """
    out: list[Violation] = []
    aliases: dict[str, str] = {}   # local name -> antpath module it is bound to

    def reach(target: str, name: str, line: int) -> None:
        """``module`` uses name ``name`` of antpath module ``target``."""
        if target != module and _private(name) \
                and not (_in_kernels(module) and _in_kernels(target)):
            out.append(Violation("private-import", file, line, f"{target}.{name}",
                                 f"used in {module}"))

    def module_path(name: str, line: int) -> None:
        for package, part in _module_parts(name):
            if not (module == package or module.startswith(package + ".")):
                out.append(Violation("private-import", file, line, f"{package}.{part}",
                                     f"private module used in {module}"))
                return

    tree = ast.parse(source)
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == "antpath":
                    module_path(a.name, node.lineno)
                    if a.asname:
                        aliases[a.asname] = a.name
                    else:
                        aliases["antpath"] = "antpath"
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(module, is_package, node.level, node.module) if node.level \
                else node.module or ""
            if base.split(".")[0] != "antpath":
                continue
            module_path(base, node.lineno)
            for a in node.names:
                full = f"{base}.{a.name}"
                if full in modules:
                    module_path(full, node.lineno)
                    aliases[a.asname or a.name] = full
                else:
                    reach(base, a.name, node.lineno)

    def resolve(expr) -> str | None:
        if isinstance(expr, ast.Name):
            return aliases.get(expr.id)
        if isinstance(expr, ast.Attribute):
            owner = resolve(expr.value)
            if owner and f"{owner}.{expr.attr}" in modules:
                return f"{owner}.{expr.attr}"
        return None

    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and _private(node.attr):
            owner = resolve(node.value)
            if owner is not None:
                if f"{owner}.{node.attr}" in modules:
                    module_path(f"{owner}.{node.attr}", node.lineno)
                else:
                    reach(owner, node.attr, node.lineno)
    return out


def _is_id_call(node) -> bool:
    return (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
            and node.func.id == "id")


def _holds_id(node) -> bool:
    """``id(x)``, or a tuple with one in it (a composite key)."""
    return _is_id_call(node) or (isinstance(node, ast.Tuple)
                                 and any(_is_id_call(e) for e in node.elts))


_KEYED = {"get", "setdefault", "pop", "__getitem__", "__setitem__", "__contains__"}


def id_keyed_caches(file: str, source: str) -> list[Violation]:
    """``id(x)`` used as a key: ``d[id(x)]``, ``d.get(id(x))`` / ``setdefault`` / ``pop``,
    ``{id(x): ...}``, ``id(x) in d``, or ``key = (id(x), ...)``."""
    found: dict[int, str] = {}
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Subscript) and _holds_id(node.slice):
            found.setdefault(node.lineno, "subscript")
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) \
                and node.func.attr in _KEYED and node.args and _holds_id(node.args[0]):
            found.setdefault(node.lineno, f".{node.func.attr}()")
        elif isinstance(node, ast.Dict) and any(k is not None and _holds_id(k)
                                                for k in node.keys):
            found.setdefault(node.lineno, "dict key")
        elif isinstance(node, ast.Compare) and _holds_id(node.left) \
                and any(isinstance(op, ast.In | ast.NotIn) for op in node.ops):
            found.setdefault(node.lineno, "'in' test")
        elif isinstance(node, ast.Assign) and _holds_id(node.value) \
                and any(isinstance(t, ast.Name) and "key" in t.id.lower()
                        for t in node.targets):
            found.setdefault(node.lineno, "key assignment")
    return [Violation("id-keyed-cache", file, line, "id()", f"as a key ({how})")
            for line, how in sorted(found.items())]


#: an issue cited by number: the word issue (or issues) and a number, or a hash and a
#: number -- not a colour such as #1f77b4
ISSUE_NUMBER = re.compile(r"\bissues?\s*#?\s*\d+\b|(?<![\w&#])#\d+\b", re.IGNORECASE)


def issue_citations(file: str, source: str) -> list[Violation]:
    """Comments and docstrings that cite an issue number instead of saying what they test."""
    out = []
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT and ISSUE_NUMBER.search(tok.string[1:]):
            out.append(Violation("issue-citation", file, tok.start[0], "comment",
                                 repr(ISSUE_NUMBER.search(tok.string[1:]).group())))
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef
                      | ast.AsyncFunctionDef):
            doc = ast.get_docstring(node, clean=False)
            if doc and ISSUE_NUMBER.search(doc):
                line = node.body[0].lineno
                name = getattr(node, "name", "module")
                out.append(Violation("issue-citation", file, line, f"{name} docstring",
                                     repr(ISSUE_NUMBER.search(doc).group())))
    return out


def review_named(files: list[str]) -> list[Violation]:
    """Test files named after a review rather than what they test."""
    return [Violation("review-named", f, 1, Path(f).name) for f in files
            if "review" in Path(f).name.lower()]


def lazy_imports(module: str, is_package: bool, source: str, modules: set[str]) -> set[str]:
    """Modules a module loads through ``importlib.import_module`` by a name in a table (the
    lazy ``__getattr__`` of ``antpath`` and ``antpath._kernels``): every string constant that
    names a module relative to its package."""
    tree = ast.parse(source)
    if not any(isinstance(n, ast.Attribute) and n.attr == "import_module"
               for n in ast.walk(tree)):
        return set()
    package = module if is_package else module.rsplit(".", 1)[0]
    return {f"{package}.{n.value.lstrip('.')}" for n in ast.walk(tree)
            if isinstance(n, ast.Constant) and isinstance(n.value, str)
            and f"{package}.{n.value.lstrip('.')}" in modules}


def dead_modules(graph: dict[str, set[str]], files: dict[str, str],
                 entry_points: set[str]) -> list[Violation]:
    """Modules no other module imports, that are no package, no ``__main__`` and no entry
    point."""
    imported = {t for m, ts in graph.items() for t in ts if t != m}
    return [Violation("dead-module", files[m], 1, m, "is imported by no module")
            for m in sorted(graph)
            if m not in imported and m not in entry_points
            and not files[m].endswith(("__init__.py", "__main__.py"))]


def entry_point_modules() -> set[str]:
    """Modules named in pyproject's ``[project.scripts]`` / ``[project.entry-points]``."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    targets = list(project.get("scripts", {}).values())
    targets += list(project.get("gui-scripts", {}).values())
    for group in project.get("entry-points", {}).values():
        targets += list(group.values())
    return {t.split(":")[0].strip() for t in targets}


# --- the checks run over the house
def _rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


def structure_violations() -> list[Violation]:
    files = module_files()
    names = set(files)
    out: list[Violation] = []
    graph = import_graph()
    for mod, path in files.items():
        source = path.read_text(encoding="utf-8")
        rel = _rel(path)
        is_pkg = path.name == "__init__.py"
        limit = KERNEL_FUNCTION_MAX if _in_kernels(mod) else FUNCTION_MAX
        out += long_functions(rel, source, limit)
        if mod.startswith("antpath.cli."):
            out += long_command_runs(rel, source)
        out += private_imports(mod, rel, source, is_pkg, names)
        out += id_keyed_caches(rel, source)
        graph[mod] |= lazy_imports(mod, is_pkg, source, names)
    out += dead_modules(graph, {m: _rel(p) for m, p in files.items()}, entry_point_modules())
    tests = sorted(TESTS.rglob("*.py"))
    out += review_named([_rel(f) for f in tests])
    for f in tests:
        out += issue_citations(_rel(f), f.read_text(encoding="utf-8"))
    return out


#: Violations in files other issue-17 branches are rewriting -- being fixed on issue-17
#: branches (Problem/space, the mission pipeline, the records, the kernel state, the test
#: reorganisation).  The lead empties this list after merging them; an entry that no
#: longer matches a violation fails test_the_allow_list_is_current.
KNOWN: set[str] = set()


def test_the_structure_check_passes():
    bad = [v for v in structure_violations() if v.key not in KNOWN]
    assert not bad, "structure violations:\n" + "\n".join(f"  [{v.check}] {v}" for v in bad)


def test_the_allow_list_is_current():
    keys = {v.key for v in structure_violations()}
    stale = sorted(KNOWN - keys)
    assert not stale, "fixed, remove from KNOWN:\n" + "\n".join(f"  {k}" for k in stale)


# --- each check flags a bad example (so that a passing check means something)
def test_a_long_function_is_flagged():
    body = "\n".join(f"    x{i} = {i}" for i in range(80))
    bad = long_functions("m.py", f"def f():\n{body}\n", FUNCTION_MAX)
    assert [(v.line, v.name, v.detail) for v in bad] == [(1, "f", "81 lines (limit 80)")]
    assert long_functions("m.py", f"def f():\n{body[:-len('    x79 = 79') - 1]}\n",
                          FUNCTION_MAX) == []
    deep = body.replace("    ", "            ")
    nested = f"class C:\n    def g(self):\n        def h():\n{deep}\n"
    assert {v.name for v in long_functions("m.py", nested, FUNCTION_MAX)} == {"g", "h"}


def test_a_long_command_run_is_flagged():
    body = "\n".join(f"    x{i} = {i}" for i in range(45))
    source = f"def run(args):\n{body}\n    return True\n\ndef other():\n{body}\n"
    bad = long_command_runs("cli/x.py", source)
    assert [(v.name, v.detail) for v in bad] == [("run", "47 lines (limit 45)")]
    method = body.replace("    ", "        ")
    assert long_command_runs("cli/x.py", f"class A:\n    def run(self):\n{method}\n") == []


def test_a_private_import_is_flagged():
    modules = {"antpath", "antpath.io", "antpath.io.maps", "antpath.io._raw", "antpath.viz",
               "antpath.viz.plot", "antpath._kernels", "antpath._kernels.grid",
               "antpath._kernels.search", "antpath.exact"}

    def flagged(module, source, is_package=False):
        return [v.name for v in private_imports(module, "f.py", source, is_package, modules)]

    assert flagged("antpath.viz.tours", "from .plot import _draw_top, save") \
        == ["antpath.viz.plot._draw_top"]
    assert flagged("antpath.viz.tours", "from antpath.viz.plot import _draw_top") \
        == ["antpath.viz.plot._draw_top"]
    assert flagged("antpath.viz.tours", "from . import plot\nplot._draw_top()") \
        == ["antpath.viz.plot._draw_top"]
    assert flagged("antpath.cli.x", "import antpath.viz.plot as p\np._top") \
        == ["antpath.viz.plot._top"]
    assert flagged("antpath.cli.x", "import antpath.viz.plot\nantpath.viz.plot._top") \
        == ["antpath.viz.plot._top"]
    assert flagged("antpath.cli.x", "from antpath.io import _raw") == ["antpath.io._raw"]
    assert flagged("antpath.cli.x", "from antpath.io._raw import read") == ["antpath.io._raw"]
    # not counted: private kernels inside _kernels, the private package by its own package,
    # a public module under a private alias, dunders, a module's own private names
    assert flagged("antpath._kernels.search", "from .grid import _MOVES") == []
    assert flagged("antpath.exact", "from . import _kernels\n_kernels.astar()") == []
    assert flagged("antpath.io.maps", "from . import _raw\nfrom ._raw import read") == []
    assert flagged("antpath.io", "from . import maps as _maps\n_maps.x", True) == []
    assert flagged("antpath.cli.x", "from antpath.viz import plot\nplot.__doc__") == []
    assert flagged("antpath.cli.x", "def _f(): pass\n_f()\nx = obj._y") == []
    assert flagged("antpath.exact", "from ._kernels.grid import _MOVES") \
        == ["antpath._kernels.grid._MOVES"]


def test_a_cache_keyed_by_id_is_flagged():
    source = "\n".join([
        "CACHE = {}",
        "a = CACHE[id(grid)]",
        "b = CACHE.get(id(grid))",
        "c = CACHE.setdefault((id(grid), 2), [])",
        "d = {id(grid): 1}",
        "e = id(grid) in CACHE",
        "key = (id(grid), n)",
        "print(id(grid))",                  # an id printed or compared is no key
        "same = id(a) == id(b)",
    ])
    assert [v.line for v in id_keyed_caches("m.py", source)] == [2, 3, 4, 5, 6, 7]


def test_a_test_citing_an_issue_is_flagged():
    source = '\n'.join([
        '"""What issue 12 found."""',
        'def test_x():',
        '    """See #12."""',
        '    colour = "#1f77b4"  # the default blue',
        '    n = 3  # issues 4 and 5',
        'def test_y():',
        '    """The corner rule holds on a 3x3 map."""',
        '    label = "issue 7"   # a string in a test is data, not a citation',
    ])
    bad = issue_citations("tests/test_x.py", source)
    assert sorted((v.line, v.name) for v in bad) \
        == [(1, "module docstring"), (3, "test_x docstring"), (5, "comment")]
    assert [v.name for v in review_named(["tests/test_colony_review.py",
                                          "tests/test_colony.py"])] \
        == ["test_colony_review.py"]


def test_a_dead_module_is_flagged():
    graph = {"antpath": {"antpath.a"}, "antpath.a": {"antpath.b"}, "antpath.b": set(),
             "antpath.c": set(), "antpath.__main__": set(), "antpath.d": {"antpath.d"},
             "antpath.e": set()}
    files = {m: m.replace(".", "/") + ".py" for m in graph}
    files["antpath"] = "antpath/__init__.py"
    assert [v.name for v in dead_modules(graph, files, {"antpath.e"})] \
        == ["antpath.c", "antpath.d"]
    source = '_HOME = {"f": "grid", "g": "nowhere"}\nimportlib.import_module("." + x)'
    assert lazy_imports("antpath._kernels", True, source,
                        {"antpath._kernels", "antpath._kernels.grid"}) \
        == {"antpath._kernels.grid"}
    assert lazy_imports("antpath.k", False, '_HOME = {"f": "grid"}',
                        {"antpath.grid"}) == set()


def test_the_house_is_read():
    checks = {v.check for v in structure_violations()} | {"dead-module"}
    assert entry_point_modules() == {"antpath.__main__"}
    assert "antpath.colony.run" not in import_graph()   # a module that does not exist
    assert checks <= {"long-function", "long-command", "private-import", "id-keyed-cache",
                      "dead-module", "review-named", "issue-citation"}
