"""The ``antpath`` command line: a client of the library, one module per command group.

=============  ===============================  =========================================
command        module                           library calls
=============  ===============================  =========================================
plan           :mod:`antpath.cli.plan`          mission.plan_mission and its writers
tour           :mod:`antpath.cli.tour`          mission.fly_tour (order_tsplib) and its
                                                writers
convert        :mod:`antpath.cli.maps`          io.load_scene, io.save_map
voxelize       :mod:`antpath.cli.maps`          io.load_scene(resolution=, unknown=)
scenes         :mod:`antpath.cli.maps`          io.scenes
compare        :mod:`antpath.cli.compare`       mission.compare_on_map, study.compare, viz
experiment     :mod:`antpath.cli.experiment`    study.paper, study.report
study          :mod:`antpath.cli.study`         study.run (study.engine executors)
fly            :mod:`antpath.cli.fly`           io.load_scene, fly.fly, viz.fly_plots
=============  ===============================  =========================================

Exit codes (:func:`main` is the one place that maps outcomes to them): 0 solved (or a
command that succeeded), 1 no path (the result file is still written), 2 bad input (one line
on stderr, no output file), 3 internal error (a planner returned a path that fails
validation; it is never written), 4 a study's executor lost mid-run (a Dask scheduler
or its workers; one line saying what was lost, finished tasks kept: rerun to resume),
130 interrupted (one line ``antpath: interrupted``, nothing half-written).  Warnings and
notes are queued and printed when the command ends, so exit 2 prints exactly one line.
``docs/contract.md`` states the whole contract.
"""

from __future__ import annotations

import errno
import os
import sys
import threading
import warnings

from .. import __version__, interrupts
from ..errors import AntpathError, ExecutorLost, plain_message
from ..io.atomic import abort_writes, allow_writes, undo_new_writes
from ..validate import PathInvalid
from . import compare, experiment, fly, maps, plan, study, tour
from .args import Parser, join_negative_values, note, take_notes

__all__ = ["COMMANDS", "EXIT_BAD_INPUT", "EXIT_EXECUTOR_LOST", "EXIT_INTERNAL",
           "EXIT_INTERRUPTED", "EXIT_NO_PATH", "EXIT_OK", "build_parser", "main"]

EXIT_OK, EXIT_NO_PATH, EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
#: a study's executor was lost mid-run (Dask scheduler or workers); finished tasks are kept
EXIT_EXECUTOR_LOST = 4

#: command -> run(args), which returns whether it succeeded (False: no path)
COMMANDS = {
    "plan": plan.run,
    "convert": maps.run_convert,
    "voxelize": maps.run_voxelize,
    "scenes": maps.run_scenes,
    "compare": compare.run,
    "experiment": experiment.run,
    "study": study.run,
    "tour": tour.run,
    "fly": fly.run,
}


def build_parser() -> Parser:
    """The parser of every command."""
    parser = Parser(prog="antpath",
                    description="Indoor UAV path planning in 3D voxel maps (ant colony "
                                "optimisation and exact planners).")
    parser.add_argument("--version", action="version", version=f"antpath {__version__}")
    sub = parser.add_subparsers(dest="command", parser_class=Parser, metavar="COMMAND")
    sub.required = True
    plan.add_parser(sub)
    maps.add_parsers(sub)
    experiment.add_parser(sub)
    compare.add_parser(sub)
    study.add_parser(sub)
    tour.add_parser(sub)
    fly.add_parser(sub)
    return parser


#: commands that run in the main thread: they wait in Python and handle Ctrl-C themselves
#: (the study engine aborts its executor and keeps finished tasks)
MAIN_THREAD_COMMANDS = ("study",)


def _in_main_thread(args) -> bool:
    """Whether the command waits on worker processes (a study, the experiment, a comparison
    with --workers or --scheduler): then it runs in the main thread, where Ctrl-C reaches
    the engine's wait and it ends its workers at once, instead of leaving them to run on
    while the interpreter waits for them at exit."""
    if args.command in MAIN_THREAD_COMMANDS or args.command == "experiment":
        return True
    return args.command == "compare" and (args.workers is not None
                                          or args.scheduler is not None)


class _GuardedStdout:
    """``sys.stdout`` for the length of a command: a closed pipe (``| head -1``) or a full
    device (``> /dev/full``) never stops the command or costs it the files it writes.

    The first failure is remembered; later writes are dropped, and the descriptor is
    pointed at ``/dev/null`` so that Python's own flush at exit cannot fail again.
    """

    def __init__(self, stream):
        self.stream = stream
        self.failure: OSError | None = None

    def _failed(self, exc: OSError) -> None:
        if self.failure is None:
            self.failure = exc
        try:
            fd = self.stream.fileno()
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, fd)
            os.close(null)
        except (OSError, AttributeError, ValueError):
            pass

    def write(self, text):
        if self.failure is None:
            try:
                return self.stream.write(text)
            except OSError as exc:
                self._failed(exc)
        return len(text)

    def flush(self):
        if self.failure is None:
            try:
                self.stream.flush()
            except OSError as exc:
                self._failed(exc)

    def __getattr__(self, name):
        return getattr(self.stream, name)


def _in_worker(run, args):
    """``run(args)`` in a worker thread while this (the main) thread waits with a timeout,
    so Ctrl-C is honoured within a fraction of a second even while a compiled kernel runs
    (the kernels release the GIL)."""
    box: dict = {}

    def work():
        try:
            box["value"] = run(args)
        except BaseException as exc:  # noqa: BLE001 - handed to the main thread
            box["error"] = exc
    worker = threading.Thread(target=work, name=f"antpath-{args.command}", daemon=True)
    worker.start()
    while worker.is_alive():
        worker.join(0.05)
        interrupts.check()   # a Ctrl-C that landed where it was swallowed
    if "error" in box:
        raise box["error"]
    return box["value"]


def _outcome(argv) -> tuple[int, str | None]:
    """Run one command: (exit code, the one error line or None)."""
    try:
        parser = build_parser()
        args = parser.parse_args(join_negative_values(sys.argv[1:] if argv is None else argv))
        run = COMMANDS[args.command]
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            ok = run(args) if _in_main_thread(args) else _in_worker(run, args)
        interrupts.check()   # pressed at the very end, or swallowed where it landed
        for w in caught:
            note(f"antpath: warning: {w.message}")
        return (EXIT_OK if ok else EXIT_NO_PATH), None
    except AntpathError as exc:
        msg = " ".join(str(exc).split())
        return EXIT_BAD_INPUT, f"antpath: error: {msg.removeprefix('antpath: error: ')}"
    except ExecutorLost as exc:  # a Dask cluster gone mid-study: what was lost, rerun
        return EXIT_EXECUTOR_LOST, f"antpath: error: {' '.join(str(exc).split())}"
    except PathInvalid as exc:  # a planner bug: never hand the path out, never exit 0/1
        return EXIT_INTERNAL, ("antpath: internal error: the planner returned an invalid "
                               f"path ({' '.join(str(exc).split())})")
    except MemoryError:
        return EXIT_BAD_INPUT, ("antpath: error: out of memory (the map or the run is too "
                                "large for this machine)")
    except KeyboardInterrupt:
        abort_writes()
        return EXIT_INTERRUPTED, "antpath: interrupted"
    except SystemExit as exc:  # --help, --version: argparse printed them
        return (exc.code if isinstance(exc.code, int) else EXIT_OK), None
    except OSError as exc:  # e.g. an output folder that cannot be written
        where = f" {exc.filename}:" if getattr(exc, "filename", None) else ""
        return EXIT_BAD_INPUT, f"antpath: error:{where} {exc.strerror or plain_message(exc)}"


def main(argv=None) -> int:
    """Run one command; returns its exit code (see the module docstring and
    ``docs/contract.md``)."""
    take_notes()
    allow_writes()
    guarded = _GuardedStdout(sys.stdout)
    sys.stdout = guarded
    try:
        try:
            with interrupts.armed():
                code, error = _outcome(argv)
        except KeyboardInterrupt:  # between two steps of the handling above
            abort_writes()
            code, error = EXIT_INTERRUPTED, "antpath: interrupted"
        guarded.flush()
        if code in (EXIT_BAD_INPUT, EXIT_INTERNAL):  # a failure after some outputs were
            undo_new_writes()                        # written: remove what this run added
    finally:
        sys.stdout = guarded.stream
    notes = take_notes()
    if code not in (EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_EXECUTOR_LOST):
        failure = guarded.failure
        if failure is not None and failure.errno != errno.EPIPE:  # a closed pipe is no news
            notes.append(f"antpath: warning: stdout could not be written "
                         f"({failure.strerror or failure}); every file was still written")
        for line in notes:
            print(line, file=sys.stderr)
    if error:
        print(error, file=sys.stderr)
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
