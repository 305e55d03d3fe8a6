"""Argument helpers shared by the commands: the parser class, value types, the options
every planning command takes, colony flags derived from the rules' declarations, and
the checks that make a command fail before a long run rather than after it."""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
from pathlib import Path

from ..colony.rules import COLONY_PARAMS, OPTIONAL_RULES, Param, flat_params
from ..cost import CLIMB_MODES
from ..errors import AntpathError, InvalidParameterError
from ..export import check_export_target
from ..io.atomic import check_writable_folder, is_stream
from ..problem import CORNER_RULES
from ..viz.style import FIGURE_FORMATS, figure_files

__all__ = [
    "Given", "Parser", "UsageError", "add_colony_arguments", "add_problem_arguments",
    "any_float", "check_distinct_targets", "check_folder_apart", "check_modifiers",
    "check_output_folder",
    "check_output_path", "colony_params", "drop_notes", "figure_formats",
    "join_negative_values", "nonneg_float", "nonneg_int", "note", "planner_list",
    "positive_float", "positive_int", "resolve_endpoints", "take_notes", "triple",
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


def check_modifiers(args, rules) -> None:
    """Refuse an option that modifies another one when that other one is off.

    ``rules`` maps a modifier flag to ``(is_on, base flag text)``; a modifier counts as
    given only when the user typed it (see :class:`Given`).
    """
    given = getattr(args, "given", None) or set()
    for flag, (on, base) in rules.items():
        if flag in given and not on:
            raise UsageError(f"{flag} needs {base}")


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


def take_notes() -> list[str]:
    """The queued notes, removed from the queue."""
    out = list(_NOTES)
    _NOTES.clear()
    return out


def drop_notes() -> None:
    _NOTES.clear()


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


def resolve_endpoints(args, scene) -> tuple[tuple, tuple]:
    """Start and goal from ``--pair`` and ``--start…``/``--goal…`` (the latter win)."""
    grid = scene.grid
    start = goal = None
    if args.pair:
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
        raise UsageError(f"antpath {args.command}: a {missing} is needed: --{missing} X,Y,Z, "
                         f"--{missing}-cell G or --pair NAME")
    return start, goal


# ------------------------------------------------------------------ colony flags
def _flag_of(flat: str, p: Param | None = None) -> str:
    return (p.flag if p is not None and p.flag else None) or "--" + flat.replace("_", "-")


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
            group.add_argument(_flag_of(flat, p), dest=f"aco_{flat}", choices=p.choices,
                               default=None, help=p.help)
        else:
            group.add_argument(_flag_of(flat, p), dest=f"aco_{flat}", type=_value_type(p),
                               default=None, metavar="V", help=p.help)
    group.add_argument("--bounds", dest="aco_bounds", action="store_true", default=None,
                       help="turn MAX-MIN bounds on")
    group.add_argument("--no-bounds", dest="aco_bounds", action="store_false",
                       help="turn MAX-MIN bounds off")
    group.add_argument("--no-local-update", dest="aco_local_update", action="store_false",
                       default=None, help="turn the local update (eq. 6) off")
    assert set(OPTIONAL_RULES) >= {"bounds", "local_update"}


def colony_params(args, planner: str, *, is_colony: bool) -> dict:
    """The colony parameters the user gave, by flat name (``preset_name`` for ``aco``);
    refused for a planner that is not a colony."""
    given = {k[4:]: v for k, v in vars(args).items()
             if k.startswith("aco_") and v is not None}
    # ranges are checked by the rule objects themselves when the colony is built
    if not is_colony:
        if given or args.preset:
            flags = ", ".join(sorted(_flag_of(k, _colony_flags().get(k)) for k in given)) \
                or "--preset"
            raise InvalidParameterError(f"{flags}: colony options need --planner aco or a "
                                        f"colony preset, not {planner!r}")
        return {}
    if args.preset and planner != "aco":
        raise InvalidParameterError(f"--preset needs --planner aco, not {planner!r}")
    if planner == "aco":
        given["preset_name"] = args.preset or "paper"
    return given


# ------------------------------------------------------------------ output targets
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
    """Fail before a long run, not after it, when the file ``path`` cannot be written.

    A FIFO or character device is written as a stream; a link is checked at its target."""
    if is_stream(path):
        if not os.access(path, os.W_OK):
            raise InvalidParameterError(f"{path}: cannot be written (permission denied)")
        return
    p = Path(path)
    if p.is_symlink():
        p = Path(os.path.realpath(p))
    if p.is_dir():
        raise InvalidParameterError(f"{p}: is a folder, not a file")
    _check_creatable(p)


def check_mission_targets(args, inputs: dict, figures: tuple[str, ...] = ()) -> None:
    """The ``--out``/``--export``/``--plot``/``--html`` of a command that flies a path (plan,
    tour): each can be written, no two name one file, none is one of ``inputs``, none is a
    file the ``--plot`` folder receives (``figures``: their names without the format)."""
    check_distinct_targets({"--out": args.out, "--export": args.export, "--plot": args.plot,
                            "--html": args.html}, inputs)
    if args.plot:
        check_folder_apart("--plot", args.plot, figure_files(figures, args.plot_formats),
                           {"--out": args.out, "--export": args.export, "--html": args.html})
    if args.out and args.out != "-":
        check_output_path(args.out)
    if args.export:
        check_export_target(args.export, args.home)
        check_output_path(args.export)
    if args.plot:
        check_output_folder(args.plot)
    if args.html:
        check_output_path(args.html)


def check_output_folder(path) -> None:
    """Fail before a long run, not after it, when the folder ``path`` cannot be created
    (a file stands where it or one of its parents should be)."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InvalidParameterError(f"{p}: is a file, not a folder")
    _check_creatable(p)


def _real(path) -> str:
    return os.path.realpath(os.path.abspath(os.fspath(path)))


def check_folder_apart(option: str, folder, names, files: dict) -> None:
    """Refuse, before any work, a file output (``files``: option -> path) that is one of
    the files ``names`` the output folder ``folder`` receives, the folder itself, or a
    folder above it: one would overwrite the other."""
    root = _real(folder)
    taken = {os.path.join(root, n) for n in names}
    for other, path in files.items():
        if not path or str(path) == "-" or is_stream(path):
            continue
        p = _real(path)
        if p in taken:
            raise InvalidParameterError(f"{other} {path} is a file that {option} {folder} "
                                        f"writes; give it another name")
        if p == root or root.startswith(p.rstrip(os.sep) + os.sep):
            raise InvalidParameterError(f"{other} {path} would be a file where {option} "
                                        f"{folder} needs a folder")


def _identity(path):
    """What makes two names the same file: device and inode when it exists, else the
    resolved path."""
    try:
        st = os.stat(path)
        return ("inode", st.st_dev, st.st_ino)
    except (OSError, ValueError):
        return ("path", os.path.realpath(path))


def check_distinct_targets(outputs: dict, inputs: dict | None = None) -> None:
    """Refuse, before any work, two options naming one file, or an output onto an input.

    ``outputs`` and ``inputs`` map an option name (``--out``, ``MAP``) to a path or None;
    streams (``-``, FIFOs, character devices) are never replaced and may repeat.
    """
    seen: dict = {}
    for option, path in outputs.items():
        if not path or str(path) == "-" or is_stream(path):
            continue
        key = _identity(path)
        if key in seen:
            other, other_path = seen[key]
            raise InvalidParameterError(f"{other} {other_path} and {option} {path} name the "
                                        f"same file; give each its own")
        seen[key] = (option, path)
    for option, path in (inputs or {}).items():
        if not path or is_stream(path) or not os.path.isfile(path):
            continue
        key = _identity(path)
        if key in seen:
            out, out_path = seen[key]
            raise InvalidParameterError(f"{out} {out_path} would overwrite the input "
                                        f"{option} {path}")
