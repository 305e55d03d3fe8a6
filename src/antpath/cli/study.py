"""``antpath study SPEC.toml --out DIR``: maps × scenarios × planners × settings × seeds,
on every core or a Dask cluster; also the ``--workers``/``--scheduler`` options that
``compare`` and ``experiment`` share."""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import ExecutorLost
from .args import check_output_folder, figure_formats, positive_int

__all__ = ["add_engine_arguments", "add_parser", "executor_from_args", "run"]


def add_engine_arguments(p, *, what: str = "tasks", default: str = "every core") -> None:
    """``--workers N`` and ``--scheduler local|tcp://HOST:PORT``."""
    p.add_argument("--workers", type=positive_int, default=None, metavar="N",
                   help=f"worker processes that run the {what} (default: {default})")
    p.add_argument("--scheduler", metavar="local|tcp://HOST:PORT", default=None,
                   help="run on Dask: 'local' starts a LocalCluster of --workers processes, "
                        "tcp://HOST:PORT uses a running `dask scheduler` (needs "
                        "antpath[dask])")


def executor_from_args(args, *, in_process: bool = False):
    """The executor that ``--workers``/``--scheduler`` ask for; with neither given, this
    process when ``in_process`` (``compare``), else a pool over every core."""
    if in_process and args.workers is None and args.scheduler is None:
        from ..study.engine import Inline
        return Inline()
    from ..study.engine import make_executor
    return make_executor(args.workers, args.scheduler)


def _quiet_dask_logs() -> None:
    """Dask's own log lines (a lost connection, a worker's traceback) never reach the
    terminal: a lost cluster is one line (:class:`~antpath.errors.ExecutorLost`)."""
    import logging

    for name in ("distributed", "tornado", "asyncio"):
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)


def add_parser(sub) -> None:
    """The ``study`` command."""
    p = sub.add_parser("study", help="run a study (maps x scenarios x planners x settings x "
                                     "seeds) into a results table and summary")
    p.add_argument("spec", metavar="SPEC.toml", help="the study's spec (see docs/study.md)")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="folder of results.parquet, summary.md, figures and the part files "
                        "of finished tasks (a rerun runs only what is missing)")
    add_engine_arguments(p)
    p.add_argument("--formats", type=figure_formats, default=("png",), metavar="F,...",
                   help="figure formats (default png)")
    p.add_argument("--max-tasks", type=positive_int, default=None, metavar="N",
                   help="the most tasks the study may hold (default 1000000); a larger spec "
                        "is refused before any task is built")
    p.add_argument("--retry-errors", action="store_true",
                   help="run again the tasks whose stored row is an error (e.g. after the "
                        "bug behind it was fixed); without it they are kept as they are")
    p.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")


def run(args) -> bool:
    """Run ``antpath study``; returns False when some task ended in status ``error``."""
    from ..io.atomic import stop_journal

    stop_journal()  # every part file is kept, whatever happens (a rerun resumes from them)
    executor = executor_from_args(args)  # a bad --scheduler fails before any work
    check_output_folder(args.out)
    from ..study.run import run_study  # pyarrow and the store load only for a study
    from ..study.spec import MAX_TASKS
    from ..study.store import Store

    Store.check(args.out)
    _quiet_dask_logs()
    try:
        outcome = run_study(args.spec, args.out, executor, quiet=args.quiet,
                            formats=args.formats, retry_errors=args.retry_errors,
                            max_tasks=args.max_tasks or MAX_TASKS)
    except ExecutorLost as exc:
        raise ExecutorLost(f"{exc}; every finished task is kept in "
                           f"{Path(args.out) / 'parts'}: rerun the same command to "
                           f"resume") from None
    out = Path(args.out)
    if not args.quiet:
        print(f"study: {outcome.tasks} tasks ({outcome.ran} run now, {outcome.reused} from "
              f"earlier runs), {outcome.errors} errors; wrote {out / 'results.parquet'}, "
              f"{out / 'summary.md'} and {len(outcome.files) - 2} figure files")
    if outcome.errors:
        print(f"antpath study: {outcome.errors} task{'s' * (outcome.errors != 1)} ended in "
              f"status 'error' (rows kept in the table; --retry-errors runs them again), "
              f"e.g. {outcome.first_errors[0]}",
              file=sys.stderr)
    return outcome.errors == 0
