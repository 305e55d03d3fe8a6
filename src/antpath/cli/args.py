"""Argument helpers shared by the commands: the parser class, value types, the options
every planning command takes, colony flags derived from the rules' declarations, and
the checks that make a command fail before a long run rather than after it."""

from __future__ import annotations

import argparse
import math
import re
import sys

from ..colony.rules import COLONY_PARAMS, OPTIONAL_RULES, Param, flat_params
from ..cost import CLIMB_MODES
from ..errors import AntpathError
from ..export import GeoReference
from ..mission.options import Endpoints, MissionOptions
from ..mission.path import colony_flag
from ..mission.targets import (
    check_distinct_targets,
    check_folder_apart,
    check_output_folder,
    check_output_path,
)
from ..problem import CORNER_RULES
from ..viz.style import FIGURE_FORMATS

__all__ = [
    "Given", "Parser", "UsageError", "add_colony_arguments", "add_problem_arguments",
    "any_float", "check_distinct_targets", "check_folder_apart", "check_output_folder",
    "check_output_path", "colony_given", "endpoints", "figure_formats",
    "given", "home", "join_negative_values", "nonneg_float", "nonneg_int", "note",
    "planner_list", "positive_float", "positive_int", "resolve_endpoints", "take_notes",
    "triple", "typed",
    "warning",
]


class UsageError(AntpathError):
    """Bad command-line usage."""


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line and exit 2 (through ``main``), and
    which never guesses an option from its abbreviation (``--plann`` is an error)."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message):  # one line, exit 2, no usage dump
        command = self.prog.removeprefix("antpath").strip()
        message = " ".join(str(message).split())
        raise UsageError(f"{command}: {message}" if command else message)


class Given(argparse._StoreAction):
    """A store action that also records that the option was given (``args.given``), so
    an option with a default can still be told apart from one the user typed."""

    def __call__(self, parser, namespace, values, option_string=None):
        super().__call__(parser, namespace, values, option_string)
        given = set(getattr(namespace, "given", None) or ())
        given.add(option_string or self.dest)
        namespace.given = given


# ------------------------------------------------------------------ notes
#: warnings and notes of the running command: printed when it ends, dropped on exit 2 so
#: that a refusal is always exactly one line
_NOTES: list[str] = []


def note(message: str) -> None:
    """Queue a warning or note for stderr (printed by ``main`` unless the run fails)."""
    _NOTES.append(" ".join(str(message).split()))


def compiling_note() -> None:
    """Say at once, on stderr, why the first run waits: numba is compiling the kernels
    (:func:`antpath.planners.warm_up` calls this when a compilation starts)."""
    try:
        print("antpath: compiling the planner's kernels for their first run here (once; "
              "later runs load them from numba's disk cache)", file=sys.stderr, flush=True)
    except (OSError, ValueError):  # stderr closed or full: the note is not worth failing
        pass


def compile_note(quiet: bool):
    """The ``on_compile`` callback of a library call: :func:`compiling_note`, or ``None``
    under ``--quiet``."""
    return None if quiet else compiling_note


def take_notes() -> list[str]:
    """The queued notes, removed from the queue."""
    out = list(_NOTES)
    _NOTES.clear()
    return out


# ------------------------------------------------------------------ value types
def triple(text: str) -> tuple[int, int, int]:
    """``X,Y,Z``: three integers."""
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


def _whole(text: str, minimum: int) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v < minimum:
        raise argparse.ArgumentTypeError(f"must be >= {minimum}, got {text!r}")
    return v


def nonneg_int(text: str) -> int:
    return _whole(text, 0)


def positive_int(text: str) -> int:
    return _whole(text, 1)


def cell_number(text: str) -> int:
    """A cell by the paper's 1-based number."""
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a cell number (1-based integer), got {text!r}") from None


def figure_formats(text: str) -> tuple[str, ...]:
    """``png,svg``: figure formats."""
    fmts = tuple(f.strip().lower() for f in text.split(",") if f.strip())
    bad = [f for f in fmts if f not in FIGURE_FORMATS]
    if not fmts or bad:
        raise argparse.ArgumentTypeError(
            f"formats must be a comma-separated list of {', '.join(FIGURE_FORMATS)}, "
            f"got {text!r}")
    return fmts


def planner_list(text: str) -> list[str]:
    """``a,b,c``: planner names."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise argparse.ArgumentTypeError("expected a comma-separated list of planners")
    return names


def join_negative_values(argv) -> list[str]:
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


# ------------------------------------------------------------------ the problem
def add_problem_arguments(p: argparse.ArgumentParser) -> None:
    """Map, start/goal and cost options shared by the commands that plan."""
    p.add_argument("map", help="map file (.toml, .3dmap, .npy, ...) or built-in scene name")
    s = p.add_mutually_exclusive_group()
    s.add_argument("--start", type=triple, metavar="X,Y,Z", help="start cell, 0-based indices")
    s.add_argument("--start-cell", type=cell_number, metavar="G",
                   help="start cell, the paper's 1-based number")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--goal", type=triple, metavar="X,Y,Z", help="goal cell, 0-based indices")
    g.add_argument("--goal-cell", type=cell_number, metavar="G",
                   help="goal cell, the paper's 1-based number")
    p.add_argument("--pair", metavar="NAME",
                   help="a start/goal pair named in the scene (e.g. case1 for lab); "
                        "--start/--goal options given too replace its ends")
    p.add_argument("--corner", action=Given, choices=CORNER_RULES, default="strict",
                   help="corner rule: strict (no cutting of occupied corners, default) or "
                        "loose (any free neighbour, the paper as written)")
    p.add_argument("--climb-weight", action=Given, type=nonneg_float, default=1.0,
                   metavar="K",
                   help="climb weight k in W = L + k*h (default 1)")
    p.add_argument("--climb", choices=CLIMB_MODES, default="ascent",
                   help="climb height h: total ascent (default) or total |dz|")


# ------------------------------------------------------------------ colony flags
def _value_type(p: Param):
    """The CLI value type of a declared parameter: the sign check argparse makes (the rule
    checks the full range when the colony is built)."""
    if p.kind == "int":
        return nonneg_int if p.lo == 0 else positive_int
    if p.lo is None:
        return any_float
    return positive_float if (p.lo > 0 or p.lo_open) else nonneg_float


def _colony_flags() -> dict[str, Param]:
    return {**COLONY_PARAMS, **{flat: p for flat, (_, _, p) in flat_params().items()}}


def add_colony_arguments(group, preset_names) -> None:
    """``--preset`` and one flag per colony parameter, derived from the declarations in
    :mod:`antpath.colony.rules` (dest ``aco_<flat name>``)."""
    group.add_argument("--preset", choices=preset_names, default=None,
                       help="colony preset for --planner aco (default paper)")
    for flat, p in _colony_flags().items():
        if p.kind == "choice":
            group.add_argument(colony_flag(flat), dest=f"aco_{flat}", choices=p.choices,
                               default=None, help=p.help)
        else:
            group.add_argument(colony_flag(flat), dest=f"aco_{flat}", type=_value_type(p),
                               default=None, metavar="V", help=p.help)
    group.add_argument("--bounds", dest="aco_bounds", action="store_true", default=None,
                       help="turn MAX-MIN bounds on")
    group.add_argument("--no-bounds", dest="aco_bounds", action="store_false",
                       help="turn MAX-MIN bounds off")
    group.add_argument("--no-local-update", dest="aco_local_update", action="store_false",
                       default=None, help="turn the local update (eq. 6) off")
    assert set(OPTIONAL_RULES) >= {"bounds", "local_update"}


def colony_given(args) -> dict:
    """The colony parameters the user typed, by flat name (the ``aco_*`` options);
    :func:`antpath.mission.path.mission_planner` refuses them for an exact planner."""
    return {k[4:]: v for k, v in vars(args).items() if k.startswith("aco_") and v is not None}


# ------------------------------------------------------------------ to the library
def given(args) -> set[str]:
    """The flags of :class:`Given` options the user typed."""
    return set(getattr(args, "given", None) or ())


def typed(args, flag: str, value):
    """``value`` when the user typed ``flag``, else None (the library's "not given")."""
    return value if flag in given(args) else None


def home(text: str) -> GeoReference:
    """``LAT,LON,ALT``: the geodetic position of the map origin (``--home``)."""
    try:
        return GeoReference.parse(text)
    except Exception as exc:  # an InvalidParameterError, shown as argparse's one line
        raise argparse.ArgumentTypeError(str(exc)) from None


def warning(message: str) -> None:
    """Queue a library warning as the command's ``antpath: warning:`` line."""
    note(f"antpath: warning: {message}")


def mission_options(args) -> MissionOptions:
    """The mission options of ``plan`` or ``tour`` (the Namespace goes no further): an
    option with a default counts as given only when typed (see :class:`Given`)."""
    return MissionOptions(
        corner=typed(args, "--corner", args.corner),
        climb_weight=typed(args, "--climb-weight", args.climb_weight), climb=args.climb,
        uav_radius=args.uav_radius, margin=args.margin,
        clearance_measure=typed(args, "--clearance-measure", args.clearance_measure),
        smooth=args.smooth, export=args.export, home=args.home,
        heading_deg=typed(args, "--heading", args.heading),
        firmware=typed(args, "--firmware", args.firmware), out=args.out, plot=args.plot,
        plot_formats=typed(args, "--plot-formats", args.plot_formats), html=args.html,
        resolution=args.resolution, unknown=args.unknown)


def endpoints(args) -> Endpoints:
    """The query's ends as the user named them (``--scen``/``--line`` where the command
    takes them)."""
    return Endpoints(start=args.start, goal=args.goal, start_cell=args.start_cell,
                     goal_cell=args.goal_cell, pair=args.pair,
                     scen=getattr(args, "scen", None), line=getattr(args, "line", None))


def resolve_endpoints(args, scene) -> tuple[tuple, tuple]:
    """Start and goal from ``--pair`` and ``--start…``/``--goal…`` (the latter win), as
    :meth:`antpath.mission.Endpoints.resolve` finds them for this command."""
    return endpoints(args).resolve(scene, map_source=args.map, command=args.command)
