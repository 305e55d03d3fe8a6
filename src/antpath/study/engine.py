"""Run tasks on every core or on a Dask cluster: the executors and the one driver loop.

=====================  =====================================================================
:class:`ProcessPool`   a local pool of worker processes (the default; no Dask needed); the
                       maps reach each worker once, through the pool's initializer
:class:`DaskExecutor`  ``distributed.LocalCluster`` (``"local"``) or a running scheduler
                       (``"tcp://host:port"``); the maps are scattered to every worker once
                       (``broadcast=True``), a batch carries only a reference to its map
:class:`Inline`        this process, one batch after the other (the library default of
                       ``compare`` and the paper experiment; tests)
=====================  =====================================================================

:func:`execute` feeds any of them: tasks go out in batches sized from the measured time a
task of its planner on its map takes (about :data:`BATCH_TARGET_S` of work each, so the
engine's cost per task stays small even for tasks of a fraction of a millisecond), at most
two batches per worker in flight, and the outcomes of a batch are handed to ``on_batch`` as
soon as it is back.  A batch lost with its worker (a killed process, a lost Dask worker) is
run again, task by task; a task that takes its worker down three times becomes an ``error`` row.
"""

from __future__ import annotations

import contextlib
import math
import multiprocessing
import os
import signal
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor
from concurrent.futures import wait as wait_futures
from concurrent.futures.process import BrokenProcessPool
from dataclasses import replace

from .. import interrupts
from ..cores import usable_cores
from ..errors import AntpathError, ExecutorLost, InvalidParameterError
from ..problem import Problem
from ..result import Result
from . import tasks as worker
from .tasks import MapPayload, Task, TaskOutcome

__all__ = ["BATCH_TARGET_S", "DaskExecutor", "ExecutorLost", "Inline", "ProcessPool",
           "check_scheduler_address", "execute", "make_executor", "run_results"]

#: seconds of work a batch aims at once the cost of a task is known
BATCH_TARGET_S = 0.25
#: most tasks in one batch
MAX_BATCH = 512
#: what the engine adds to a task's own time in a batch (validation, row), as budgeted
TASK_OVERHEAD_S = 2e-4
#: a task whose worker died this many times is given up as an ``error`` row
MAX_ATTEMPTS = 3
#: the address schemes of a Dask scheduler
SCHEDULER_SCHEMES = ("tcp", "tls")


def _cores() -> int:
    return usable_cores()


def _capped(workers: int | None) -> int:
    """``workers`` (default every core), at most this machine's cores (with a warning):
    more processes than cores only cost memory."""
    cores = _cores()
    if workers is None:
        return cores
    if workers > cores:
        import warnings

        warnings.warn(f"{workers} workers are more than this machine's {cores} cores; "
                      f"running {cores}", stacklevel=3)
        return cores
    return workers


# ------------------------------------------------------------------ executors
class Inline:
    """Run batches in this process, at once (no parallelism)."""

    workers = 1

    def start(self, maps: Sequence[MapPayload]) -> None:
        worker.install_maps(maps)

    def submit(self, map_key: str, batch: list[Task], keep: bool) -> Future:
        f: Future = Future()
        f.set_result(worker.run_batch(None, batch, keep))
        return f

    def wait(self, futures, timeout: float):
        return set(futures)

    def close(self) -> None:
        worker.clear_worker()

    abort = close


def _start_time(pid: int) -> str | None:
    """The kernel's start time of process ``pid`` (``/proc``), or None when it is gone;
    with the pid it names one process, even after the pid is reused."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as fh:
            return fh.read().rsplit(b")", 1)[1].split()[19].decode()
    except (OSError, IndexError):
        return None


def _alive(pid: int, started: str | None) -> bool:
    if started is not None:
        return _start_time(pid) == started
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _init_process_worker(maps, threads, driver: int, driver_started: str | None) -> None:
    # Ctrl-C reaches the whole process group: the driver decides, workers carry on
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # A worker starts no process; with "fork" as its default, the lock numba makes when it
    # launches its threads is unlinked at once instead of registered with the resource
    # tracker, which would report it as leaked when the worker is killed (Ctrl-C).
    multiprocessing.set_start_method("fork", force=True)
    worker.share_threads(threads)
    worker.install_maps(maps)

    # A driver killed with SIGKILL leaves no worker behind.  The parent of a worker is the
    # fork server, which outlives the driver as long as a worker holds its pipe; so the
    # driver itself is watched, by its pid and start time.
    def watch():
        while True:
            time.sleep(1.0)
            if not _alive(driver, driver_started):
                os._exit(1)
    threading.Thread(target=watch, daemon=True).start()


@contextlib.contextmanager
def _sigint_deferred():
    """Hold Ctrl-C back for the few milliseconds of starting a worker process: one
    interrupted half-way is not yet the pool's to end, and would start after the driver
    is gone (a traceback from the fork server).  The signal arrives right after."""
    if threading.current_thread() is not threading.main_thread() \
            or not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


class ProcessPool:
    """A pool of ``workers`` local processes (default: every core).

    Workers start from a fork server that has imported antpath already, so a worker is
    ready in a fraction of a second, and never inherits the driver's threads.
    """

    def __init__(self, workers: int | None = None):
        if workers is not None and workers < 1:
            raise InvalidParameterError(f"workers must be >= 1, got {workers}")
        self.workers = _capped(workers)
        self._pool: ProcessPoolExecutor | None = None
        self._maps: Sequence[MapPayload] = ()

    def start(self, maps: Sequence[MapPayload]) -> None:
        self._maps = list(maps)
        self._new_pool()

    def _new_pool(self) -> None:
        method = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() \
            else "spawn"
        ctx = multiprocessing.get_context(method)
        if method == "forkserver":
            ctx.set_forkserver_preload(["antpath.study.tasks"])
        self._pool = ProcessPoolExecutor(self.workers, mp_context=ctx,
                                         initializer=_init_process_worker,
                                         initargs=(self._maps,
                                                   worker.threads_per_worker(self.workers),
                                                   os.getpid(), _start_time(os.getpid())))

    def submit(self, map_key: str, batch: list[Task], keep: bool) -> Future:
        with _sigint_deferred():  # a submit may start a worker: never half-started
            try:
                return self._pool.submit(worker.run_batch, None, batch, keep)
            except BrokenProcessPool:
                self._restart()
                return self._pool.submit(worker.run_batch, None, batch, keep)

    def wait(self, futures, timeout: float):
        return wait_futures(futures, timeout=timeout, return_when=FIRST_COMPLETED).done

    def lost(self, exc: BaseException) -> bool:
        """Whether ``exc`` means a worker died (the pool is rebuilt for what is left)."""
        if isinstance(exc, BrokenProcessPool):
            self._restart()
            return True
        return False

    def _restart(self) -> None:
        if self._pool is not None and getattr(self._pool, "_broken", False):
            self.abort()
            self._new_pool()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def abort(self) -> None:
        """Stop at once: cancel what waits and end the workers (Ctrl-C)."""
        pool, self._pool = self._pool, None
        if pool is None:
            return
        procs = list(getattr(pool, "_processes", {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            with contextlib.suppress(Exception):
                p.kill()


def _ignore_sigint_plugin():
    """A worker plugin (made on first use: Dask is optional) that ignores SIGINT."""
    import distributed

    class IgnoreSigint(distributed.WorkerPlugin):
        """A LocalCluster worker shares the driver's terminal: Ctrl-C is the driver's."""

        name = "antpath-ignore-sigint"

        def setup(self, worker):
            if threading.current_thread() is threading.main_thread():
                signal.signal(signal.SIGINT, signal.SIG_IGN)
    return IgnoreSigint()


class DaskExecutor:
    """Dask distributed: ``scheduler="local"`` starts a ``LocalCluster`` of ``workers``
    processes (default every core, one thread each); ``"tcp://host:port"`` connects to a
    running scheduler (``dask scheduler``, then ``dask worker tcp://…`` on each machine)."""

    def __init__(self, scheduler: str, workers: int | None = None):
        self.scheduler = scheduler
        self._n = workers
        self.workers = _capped(workers) if scheduler == "local" else (workers or 1)
        self._cluster = self._client = None
        self._maps: dict = {}
        self._threads = 1

    def start(self, maps: Sequence[MapPayload]) -> None:
        try:
            import distributed
        except ImportError:
            raise InvalidParameterError(
                "--scheduler needs Dask: pip install 'antpath[dask]'") from None
        import logging

        if self.scheduler == "local":
            # its worker processes are started with Ctrl-C blocked, so that the signal a
            # terminal sends the whole group reaches only the driver, which ends them (no
            # KeyboardInterrupt tracebacks from every worker and nanny)
            with _sigint_deferred():
                self._cluster = distributed.LocalCluster(
                    n_workers=self.workers, threads_per_worker=1, processes=True,
                    dashboard_address=":0", silence_logs=logging.ERROR)
            self._client = distributed.Client(self._cluster)
            # and every worker, also one started later, ignores it from then on
            self._client.register_plugin(_ignore_sigint_plugin())
        else:
            self._client = _connect(distributed, self.scheduler)
        self.workers = max(1, sum(self._client.nthreads().values()))
        if not self._client.nthreads():
            self.close()
            raise InvalidParameterError(f"the Dask scheduler at {self.scheduler} has no "
                                        f"workers: start some with `dask worker "
                                        f"{self.scheduler}`")
        # a LocalCluster's workers share this machine; a remote worker is taken to have a
        # core per Dask thread (docs/study.md: one worker process per core, --nthreads 1)
        self._threads = worker.threads_per_worker(self.workers) \
            if self.scheduler == "local" else 1
        # each map goes to every worker once; a batch refers to it by its future
        self._maps = {m.key: self._client.scatter(m, broadcast=True, hash=False)
                      for m in maps}

    def submit(self, map_key: str, batch: list[Task], keep: bool):
        # the batch's map and its flights' prior map files, by their futures
        keys = [map_key, *sorted({t.prior_key for t in batch if t.prior_key} - {map_key})]
        return self._client.submit(worker.run_batch, [self._maps[k] for k in keys], batch,
                                   keep, self._threads, pure=False)

    def wait(self, futures, timeout: float):
        import distributed

        try:
            return distributed.wait(list(futures), timeout=timeout,
                                    return_when="FIRST_COMPLETED").done
        except TimeoutError:  # nothing finished in time (Dask raises rather than returns)
            return set()

    def lost(self, exc: BaseException) -> bool:
        import distributed

        return isinstance(exc, distributed.KilledWorker | OSError | TimeoutError)

    def explain(self, exc: BaseException) -> str:
        """What an exception out of Dask means: the cluster (or every worker holding a
        map) was lost -- a task's own failure is a row, never an exception."""
        what = "the Dask LocalCluster" if self.scheduler == "local" else \
            f"the Dask scheduler at {self.scheduler}"
        msg = " ".join(str(exc).split())[:100]
        return f"{what} was lost ({type(exc).__name__}{': ' + msg if msg else ''})"

    def close(self) -> None:
        if self._client is not None:
            with contextlib.suppress(Exception):
                self._client.close()
        if self._cluster is not None:
            with contextlib.suppress(Exception):
                self._cluster.close()
        self._client = self._cluster = None

    def abort(self) -> None:
        """Stop at once.  A LocalCluster's worker processes are killed first: their tasks
        are lost anyway, and a graceful close waits for busy workers (Ctrl-C mid-task took
        4.16-4.25 s to exit, 0.15-0.21 s with the kill: ``benchmarks/interrupt.py``); each
        nanny is told first, so it starts no new worker.  Then closing the client releases
        every future it holds.  Dask says nothing more: its in-process scheduler could log a
        "Couldn't gather keys" error for the batch it was collecting, a second line after
        ours."""
        import logging

        for name in [n for n in logging.Logger.manager.loggerDict if n.startswith("distributed")]:
            logging.getLogger(name).setLevel(logging.CRITICAL)
        if self._cluster is not None:
            for nanny in list(getattr(self._cluster, "workers", {}).values()):
                with contextlib.suppress(Exception):
                    nanny.close_gracefully()
                    os.kill(nanny.process.process.pid, signal.SIGKILL)
        self.close()


#: seconds a scheduler address may take to connect and answer as a Dask scheduler
CONNECT_TIMEOUT_S = 10.0


def _connect(distributed, address: str):
    """A client of the scheduler at ``address``, or one line within
    :data:`CONNECT_TIMEOUT_S` (also when what listens there is no Dask scheduler)."""
    box: dict = {}

    def attempt():
        try:
            box["client"] = distributed.Client(address,
                                               timeout=f"{CONNECT_TIMEOUT_S - 1:g}s")
        except BaseException as exc:  # noqa: BLE001 - reported below
            box["error"] = exc
    t = threading.Thread(target=attempt, daemon=True, name="antpath-dask-connect")
    t.start()
    t.join(CONNECT_TIMEOUT_S)
    if "client" in box:
        return box["client"]
    why = "no answer as a Dask scheduler" if t.is_alive() else \
        " ".join(str(box.get("error") or "").split())[:120] or type(box["error"]).__name__
    raise InvalidParameterError(f"cannot reach the Dask scheduler at {address} within "
                                f"{CONNECT_TIMEOUT_S:g} s ({why})")


def check_scheduler_address(address: str) -> None:
    """Refuse a ``--scheduler`` that is neither ``local`` nor ``tcp://HOST:PORT`` (or
    ``tls://``), before anything connects."""
    from urllib.parse import urlsplit

    def bad(why):
        return InvalidParameterError(f"--scheduler takes 'local' or a scheduler address like "
                                     f"tcp://host:8786, got {address!r} ({why})")
    if "://" not in address:
        raise bad("no scheme")
    try:
        parts = urlsplit(address)
        port = parts.port
    except ValueError:
        raise bad("the port is not a number in 1..65535") from None
    if parts.scheme not in SCHEDULER_SCHEMES:
        raise bad(f"the scheme must be {' or '.join(SCHEDULER_SCHEMES)}")
    if not parts.hostname:
        raise bad("no host")
    if port is None or not 1 <= port <= 65535:
        raise bad("no port" if port is None else "the port is not in 1..65535")
    if parts.path not in ("", "/") or parts.query or parts.fragment:
        raise bad("only scheme://host:port")


def make_executor(workers: int | None = None, scheduler: str | None = None):
    """The executor of ``--workers`` and ``--scheduler``: a :class:`ProcessPool` unless a
    scheduler (``"local"`` or ``"tcp://…"``) is given.  A bad address, or Dask missing, is
    refused here, before anything is created or connected."""
    if scheduler is None:
        return ProcessPool(workers)
    if scheduler != "local":
        check_scheduler_address(scheduler)
    import importlib.util

    if importlib.util.find_spec("distributed") is None:
        raise InvalidParameterError("--scheduler needs Dask: pip install 'antpath[dask]'")
    if scheduler != "local" and workers is not None:
        raise InvalidParameterError("--workers does not apply to a running scheduler (its "
                                    "workers are started with `dask worker`)")
    return DaskExecutor(scheduler, workers)


# ------------------------------------------------------------------ the driver loop
def _lost_task(task: Task, attempts: int) -> TaskOutcome:
    row = worker.task_row(task)
    row["error"] = f"WorkerLost: the worker running this task died {attempts} times"
    return TaskOutcome(row)


def execute(tasks: Iterable[Task], executor, *,
            on_batch: Callable[[list[TaskOutcome]], None], keep_results: bool = False,
            poll_s: float = 0.2) -> int:
    """Run ``tasks`` on a started ``executor``; call ``on_batch(outcomes)`` with the
    outcomes of each batch as soon as it is back.

    Returns how many tasks ran.  On Ctrl-C the executor is aborted and the interrupt
    raised again; every outcome handed over before it stays handed over.
    """
    queue: deque[tuple[Task, int]] = deque((t, 0) for t in tasks)
    if not queue:
        return 0
    n_total = len(queue)
    in_flight: dict = {}
    cost: dict[tuple[str, str], float] = {}  # seconds a task takes, by (planner, map)
    done = 0
    workers = max(1, executor.workers)

    def next_batch() -> list[tuple[Task, int]]:
        """Tasks of one map worth about BATCH_TARGET_S of work; a task of a kind not yet
        measured, or one whose batch was lost, runs alone."""
        cap = min(MAX_BATCH, max(1, math.ceil(len(queue) / (2 * workers))))
        batch: list[tuple[Task, int]] = []
        spent = 0.0
        while queue and len(batch) < cap:
            task, attempts = queue[0]
            est = cost.get((task.planner, task.map_key))
            if batch and (est is None or attempts or task.map_key != batch[0][0].map_key
                          or spent + est > BATCH_TARGET_S):
                break
            batch.append(queue.popleft())
            if est is None or attempts:
                break
            spent += est + TASK_OVERHEAD_S
        return batch

    try:
        while queue or in_flight:
            interrupts.check()   # a Ctrl-C swallowed where it landed (a gc callback)
            while queue and len(in_flight) < 2 * workers:
                batch = next_batch()
                f = executor.submit(batch[0][0].map_key, [t for t, _ in batch], keep_results)
                in_flight[f] = batch
            for f in executor.wait(in_flight, poll_s):
                batch = in_flight.pop(f)
                try:
                    outcomes = f.result()
                except Exception as exc:  # noqa: BLE001
                    if not getattr(executor, "lost", lambda e: False)(exc):
                        raise
                    for t, attempts in batch:
                        if attempts + 1 >= MAX_ATTEMPTS:
                            on_batch([_lost_task(t, attempts + 1)])
                            done += 1
                        else:
                            queue.appendleft((t, attempts + 1))
                    continue
                for o in outcomes:
                    key = (o.row["planner"], batch[0][0].map_key)
                    own = o.row["elapsed_s"] or 0.0
                    cost[key] = own if key not in cost else 0.7 * cost[key] + 0.3 * own
                on_batch(outcomes)
                done += len(outcomes)
    except BaseException as exc:
        executor.abort()
        explain = getattr(executor, "explain", None)
        if explain is not None and isinstance(exc, Exception) \
                and not isinstance(exc, AntpathError | ExecutorLost):
            raise ExecutorLost(f"{explain(exc)}; {done} of {n_total} tasks had "
                               f"finished") from None
        raise
    assert done == n_total
    return done


def run_results(tasks: Sequence[Task], problems: Sequence[Problem], maps: Sequence[MapPayload],
                executor=None, *, progress=None) -> list[Result]:
    """Run ``tasks`` and return their Results in order, each composed with its problem
    from ``problems`` (the driver's; the map is not shipped back).  ``executor`` defaults
    to :class:`Inline`; ``progress`` (a :class:`~antpath.progress.Progress`) is advanced
    once per task.  A task that raised in its worker raises here."""
    executor = executor or Inline()
    got: dict[str, TaskOutcome] = {}

    def keep(outcomes):
        for o in outcomes:
            got[o.row["task_id"]] = o
        if progress is not None:
            progress.advance(len(outcomes))

    executor.start(maps)
    try:
        execute(tasks, executor, on_batch=keep, keep_results=True)
    finally:
        executor.close()
    out = []
    for t, problem in zip(tasks, problems, strict=True):
        o = got[t.task_id]
        if o.result is None:
            raise RuntimeError(f"{t.planner} (seed {t.seed}) failed: {o.row['error']}")
        out.append(replace(o.result, problem=problem))
    return out
