"""The ``antpath`` command line: a client of the library, one module per command group.

=============  ===============================  =========================================
command        module                           library calls
=============  ===============================  =========================================
plan           :mod:`antpath.cli.plan`          io, inflate, Problem, planners, smooth,
                                                export, viz; the JSON record
convert        :mod:`antpath.cli.maps`          io.load_scene, io.save_map
voxelize       :mod:`antpath.cli.maps`          io.load_scene(resolution=, unknown=)
scenes         :mod:`antpath.cli.maps`          io.scenes
compare        :mod:`antpath.cli.compare`       study.compare, viz
experiment     :mod:`antpath.cli.experiment`    study.paper, study.report
=============  ===============================  =========================================

Exit codes (:func:`main` is the one place that maps outcomes to them): 0 solved (or a
command that succeeded), 1 no path (the result file is still written), 2 bad input (one line
on stderr, no output file), 3 internal error (a planner returned a path that fails
validation; it is never written), 130 interrupted.
"""

from __future__ import annotations

import sys

from ..errors import AntpathError
from ..validate import PathInvalid
from . import compare, experiment, maps, plan, study
from .args import Parser, join_negative_values

__all__ = ["COMMANDS", "EXIT_BAD_INPUT", "EXIT_INTERNAL", "EXIT_INTERRUPTED", "EXIT_NO_PATH",
           "EXIT_OK", "build_parser", "main"]

EXIT_OK, EXIT_NO_PATH, EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 3, 130

#: command -> run(args), which returns whether it succeeded (False: no path)
COMMANDS = {
    "plan": plan.run,
    "convert": maps.run_convert,
    "voxelize": maps.run_voxelize,
    "scenes": maps.run_scenes,
    "compare": compare.run,
    "experiment": experiment.run,
    "study": study.run,
}


def build_parser() -> Parser:
    """The parser of every command."""
    parser = Parser(prog="antpath",
                    description="Indoor UAV path planning in 3D voxel maps (ant colony "
                                "optimisation and exact planners).")
    sub = parser.add_subparsers(dest="command", parser_class=Parser, metavar="COMMAND")
    sub.required = True
    plan.add_parser(sub)
    maps.add_parsers(sub)
    experiment.add_parser(sub)
    compare.add_parser(sub)
    study.add_parser(sub)
    return parser


def main(argv=None) -> int:
    """Run one command; returns its exit code (see the module docstring)."""
    parser = build_parser()
    try:
        args = parser.parse_args(join_negative_values(sys.argv[1:] if argv is None else argv))
        return EXIT_OK if COMMANDS[args.command](args) else EXIT_NO_PATH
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
        return EXIT_INTERRUPTED
    except OSError as exc:  # e.g. an output folder that cannot be written
        where = f" {exc.filename}" if getattr(exc, "filename", None) else ""
        print(f"antpath: error:{where}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
