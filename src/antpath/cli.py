"""The ``antpath`` command line: a thin layer over the public API.

Exit codes: 0 solved (or a command that succeeded), 1 no path (the result file is still
written), 2 bad input (one line on stderr, no output file), 3 internal error (a planner
returned a path that fails validation; it is never written).
"""

from __future__ import annotations

import argparse
import math
import re
import sys
import time
from pathlib import Path

import numpy as np

from . import scenes
from .cost import CLIMB_MODES, CostModel
from .errors import AntpathError, InvalidParameterError
from .grid import VoxelGrid
from .io.atomic import check_writable_folder, write_text_atomic
from .io.maps import load_scene, save_map
from .planners import make_planner, planner_names
from .problem import CORNER_RULES, Problem
from .progress import Progress
from .result import Result, to_json
from .validate import PathInvalid, validate_path

__all__ = ["main", "build_parser"]

EXIT_OK, EXIT_NO_PATH, EXIT_BAD_INPUT, EXIT_INTERNAL = 0, 1, 2, 3


class UsageError(AntpathError):
    """Bad command-line usage."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, no usage dump
        raise UsageError(f"{self.prog}: {message}")


# ------------------------------------------------------------------ value parsers
def _triple(text: str) -> tuple[int, int, int]:
    parts = text.replace(" ", "").split(",")
    try:
        vals = tuple(int(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected X,Y,Z as three integers, got {text!r}") from None
    if len(vals) != 3:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z as three integers, got {text!r}")
    return vals  # type: ignore[return-value]


def _finite(text: str, *, minimum: float | None = None, strict: bool = False) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    if minimum is not None and (v < minimum or (strict and v == minimum)):
        op = ">" if strict else ">="
        raise argparse.ArgumentTypeError(f"must be {op} {minimum:g}, got {text!r}")
    return v


def nonneg_float(text: str) -> float:
    return _finite(text, minimum=0.0)


def positive_float(text: str) -> float:
    return _finite(text, minimum=0.0, strict=True)


def any_float(text: str) -> float:
    return _finite(text)


def nonneg_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text!r}")
    return v


def positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text!r}")
    return v


def _cell_number(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a cell number (1-based integer), got {text!r}") from None


# ------------------------------------------------------------------ parser
#: Hooks that add options to ``plan`` and act on its result; later modules register here
#: (colony parameters, plotting, smoothing, export) so this file stays a thin layer.
PLAN_OPTION_HOOKS: list = []
PLAN_PLANNER_PARAMS: list = []   # fn(args, planner_name) -> dict of planner params, or {}
PLAN_RESULT_HOOKS: list = []     # fn(args, result, scene) -> None, after solving
PLAN_SCENE_HOOKS: list = []      # fn(args, scene) -> scene, right after loading the map
_EXTRA_COMMANDS: list = []       # setup(subparsers) of each registered command


def add_problem_arguments(p: argparse.ArgumentParser, *, with_endpoints: bool = True) -> None:
    """Map, start/goal and cost options shared by the commands that plan."""
    p.add_argument("map", help="map file (.toml, .3dmap, .npy, ...) or built-in scene name")
    if with_endpoints:
        s = p.add_mutually_exclusive_group()
        s.add_argument("--start", type=_triple, metavar="X,Y,Z",
                       help="start cell, 0-based indices")
        s.add_argument("--start-cell", type=_cell_number, metavar="G",
                       help="start cell, the paper's 1-based number")
        g = p.add_mutually_exclusive_group()
        g.add_argument("--goal", type=_triple, metavar="X,Y,Z",
                       help="goal cell, 0-based indices")
        g.add_argument("--goal-cell", type=_cell_number, metavar="G",
                       help="goal cell, the paper's 1-based number")
        p.add_argument("--pair", metavar="NAME",
                       help="a start/goal pair named in the scene (e.g. case1 for lab); "
                            "--start/--goal options given too replace its ends")
    p.add_argument("--corner", choices=CORNER_RULES, default="strict",
                   help="corner rule: strict (no cutting of occupied corners, default) or "
                        "loose (any free neighbour, the paper as written)")
    p.add_argument("--climb-weight", type=nonneg_float, default=1.0, metavar="K",
                   help="climb weight k in W = L + k*h (default 1)")
    p.add_argument("--climb", choices=CLIMB_MODES, default="ascent",
                   help="climb height h: total ascent (default) or total |dz|")


def build_parser() -> argparse.ArgumentParser:
    from . import _cli_ext  # noqa: F401  (modules that register options and commands)

    parser = _Parser(prog="antpath",
                     description="Indoor UAV path planning in 3D voxel maps (ant colony "
                                 "optimisation and exact planners).")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")
    sub.required = True

    plan = sub.add_parser("plan", help="plan a path on a map")
    add_problem_arguments(plan)
    plan.add_argument("--planner", default=None,
                      help=f"planner: {', '.join(planner_names())} (default: "
                           f"{default_planner()}, the paper's modified ant colony)")
    plan.add_argument("--seed", type=nonneg_int, default=0, help="random seed (default 0)")
    plan.add_argument("--out", metavar="FILE", help="write the result as JSON")
    plan.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")
    for hook in PLAN_OPTION_HOOKS:
        hook(plan)

    conv = sub.add_parser("convert", help="convert a map between formats (by suffix)")
    conv.add_argument("source", metavar="IN", help="map file or built-in scene name")
    conv.add_argument("target", metavar="OUT", help="output map file")

    sub.add_parser("scenes", help="list the built-in scenes")
    for setup in _EXTRA_COMMANDS:
        setup(sub)
    return parser


# ------------------------------------------------------------------ commands
def resolve_endpoints(args, scene):
    grid = scene.grid
    start = goal = None
    if getattr(args, "pair", None):
        if args.pair not in scene.pairs:
            known = ", ".join(scene.pairs) or "none"
            raise InvalidParameterError(f"no pair {args.pair!r} in map {args.map!r} "
                                        f"(pairs: {known})")
        start, goal = scene.pairs[args.pair]
    if args.start is not None:
        start = args.start
    elif args.start_cell is not None:
        start = grid.number_to_cell(args.start_cell)
    if args.goal is not None:
        goal = args.goal
    elif args.goal_cell is not None:
        goal = grid.number_to_cell(args.goal_cell)
    if start is None or goal is None:
        missing = "start" if start is None else "goal"
        raise UsageError(f"antpath plan: a {missing} is needed: --{missing} X,Y,Z, "
                         f"--{missing}-cell G or --pair NAME")
    return start, goal


def build_problem(args, scene) -> Problem:
    start, goal = resolve_endpoints(args, scene)
    cost = CostModel(climb_weight=args.climb_weight, climb=args.climb)
    return Problem(scene.grid, start, goal, cost=cost, corner=args.corner)


def warm_up(planner, problem: Problem) -> float:
    """Solve a 3-cell problem with the same rules so that compiling (or loading) the numba
    kernels is not timed as part of the real run; return the seconds it took."""
    t0 = time.perf_counter()
    tiny = Problem(VoxelGrid(np.zeros((3, 1, 1), bool)), (0, 0, 0), (2, 0, 0),
                   cost=problem.cost, corner=problem.corner)
    planner.solve(tiny, seed=0)
    return time.perf_counter() - t0


def default_planner() -> str:
    return "paper" if "paper" in planner_names() else "astar"


def summary(result: Result) -> str:
    p = result.problem
    head = (f"{result.planner}: {result.status} on {p.grid.name or 'map'} "
            f"{p.start} -> {p.goal} ({p.corner} corners, k={p.cost.climb_weight:g})")
    if not result.solved:
        return head
    cells = result.path_cells
    shown = " ".join(map(str, cells)) if len(cells) <= 24 else \
        " ".join(map(str, cells[:10])) + " ... " + " ".join(map(str, cells[-10:]))
    return (f"{head}\n  W = {result.cost:.4f}  (L = {result.length:.4f} m, "
            f"h = {result.climb:.4f} m), {len(cells)} cells, {result.elapsed_s:.3f} s, "
            f"seed {result.seed}\n  cells: {shown}")


def _check_creatable(p: Path) -> None:
    parent = p.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise InvalidParameterError(f"{p}: cannot be created, {parent} is not a folder")
    if parent == p.parent:  # the folder exists: make sure a file can really be made in it
        try:
            check_writable_folder(parent)
        except OSError as exc:
            raise InvalidParameterError(f"{p}: cannot be written ({exc.strerror})") from None


def check_output_path(path) -> None:
    """Fail before a long run, not after it, when the file ``path`` cannot be written."""
    p = Path(path)
    if p.is_dir():
        raise InvalidParameterError(f"{p}: is a folder, not a file")
    _check_creatable(p)


def check_output_folder(path) -> None:
    """Fail before a long run, not after it, when the folder ``path`` cannot be created
    (a file stands where it or one of its parents should be)."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InvalidParameterError(f"{p}: is a file, not a folder")
    _check_creatable(p)


def cmd_plan(args) -> int:
    if args.out:
        check_output_path(args.out)
    scene = load_scene(args.map)
    for hook in PLAN_SCENE_HOOKS:
        scene = hook(args, scene)
    problem = build_problem(args, scene)
    name = args.planner or default_planner()
    params = {}
    for hook in PLAN_PLANNER_PARAMS:
        params.update(hook(args, name))
    planner = make_planner(name, **params)
    compile_s = warm_up(planner, problem)
    with Progress(1, f"plan {name}", quiet=args.quiet) as bar:
        result = planner.solve(problem, seed=args.seed, callback=bar.colony_callback())
        bar.advance()
    if result.solved:
        # never hand out a path that breaks the rules, whoever produced it
        validate_path(problem, result.path, result.cost)
    result.stats["map_source"] = str(args.map)
    if not args.quiet or not result.solved:
        print(summary(result))
        if compile_s > 1.0:
            print(f"  (first run of these kernels here: {compile_s:.1f} s to compile them, "
                  f"not counted above; later runs load them from numba's disk cache)")
    for hook in PLAN_RESULT_HOOKS:  # smoothing, export, figures: paths checked before solving
        hook(args, result, scene)
    if args.out:
        write_text_atomic(args.out, to_json(result.to_dict()))
    return EXIT_OK if result.solved else EXIT_NO_PATH


def cmd_convert(args) -> int:
    check_output_path(args.target)
    scene = load_scene(args.source)
    g = scene.grid
    suffix = Path(args.target).suffix.lower()
    if suffix in PLACEMENT_FREE_FORMATS and (g.cell_size != 1.0 or np.any(g.origin != 0)):
        print(f"antpath: note: {suffix} keeps occupancy only; the cell size {g.cell_size:g} m "
              f"and origin {tuple(float(v) for v in g.origin)} are not stored (reading it "
              f"back gives 1 m cells at the origin)", file=sys.stderr)
    save_map(scene.grid, args.target, scene=scene)
    print(f"wrote {args.target}: {'x'.join(map(str, g.shape))}, {g.n_occupied} occupied")
    return EXIT_OK


def cmd_scenes(args) -> int:
    for name in scenes.names():
        s = scenes.get(name)
        pairs = ", ".join(f"{k} {s.grid.cell_to_number(a)}->{s.grid.cell_to_number(b)}"
                          for k, (a, b) in s.pairs.items())
        print(f"{name}: {'x'.join(map(str, s.grid.shape))} cells, {s.grid.n_occupied} "
              f"occupied; pairs: {pairs or 'none'}")
        if s.description:
            print("  " + s.description.strip().splitlines()[0])
    return EXIT_OK


#: formats that store occupancy only, without cell size and origin
PLACEMENT_FREE_FORMATS = (".3dmap", ".npy")

COMMANDS = {"plan": cmd_plan, "convert": cmd_convert, "scenes": cmd_scenes}


def register_command(name: str, setup, run) -> None:
    """Add a subcommand: ``setup(subparsers)`` adds its parser, ``run(args)`` executes it."""
    _EXTRA_COMMANDS.append(setup)
    COMMANDS[name] = run


def _join_negative_values(argv):
    """``--opt -1,2,3`` -> ``--opt=-1,2,3``: argparse would take ``-1,2,3`` for an option.

    Coordinates and numbers may well be negative (a southern latitude for ``--home``, a
    heading of -30 degrees), so a value that looks like a negative number is kept with its
    option.
    """
    args = [str(a) for a in argv]
    out = []
    i = 0
    while i < len(args):
        tok = args[i]
        if tok.startswith("--") and "=" not in tok and i + 1 < len(args) \
                and re.match(r"^-\.?\d", args[i + 1]):
            out.append(f"{tok}={args[i + 1]}")
            i += 2
        else:
            out.append(tok)
            i += 1
    return out


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(_join_negative_values(sys.argv[1:] if argv is None else argv))
        return COMMANDS[args.command](args)
    except AntpathError as exc:
        msg = str(exc)
        print(msg if msg.startswith("antpath") else f"antpath: error: {msg}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except PathInvalid as exc:  # a planner bug: never hand the path out, never exit 0/1
        print(f"antpath: internal error: the planner returned an invalid path ({exc})",
              file=sys.stderr)
        return EXIT_INTERNAL
    except MemoryError:
        print("antpath: error: out of memory (the map or the run is too large for this "
              "machine)", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("antpath: interrupted", file=sys.stderr)
        return 130
    except OSError as exc:  # e.g. an output folder that cannot be written
        where = f" {exc.filename}" if getattr(exc, "filename", None) else ""
        print(f"antpath: error:{where}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

