"""How many cores antpath may use, and how many of them are free right now.

Every threaded part of antpath (the colony's ants, a tour's legs and its ants, a study's
workers) asks here instead of counting cores itself.  Two numbers matter:

- :func:`usable_cores`: the cores this process may run on -- its CPU affinity (``taskset``,
  a container's cpuset) and a cgroup CPU quota (``docker --cpus``), not just the machine's
  count.
- :func:`free_cores`: the usable cores that no other program is using at this moment.  A
  parallel loop that meets its threads at every iteration stalls for a whole time slice
  whenever one of them waits behind another program (a simulator, SLAM, a browser, another
  study), so antpath uses only the cores that are free: on a busy machine one thread is the
  fastest choice (docs/benchmarks.md, ``benchmarks/busy.py``).

"Free now" is read from the kernel's count of runnable tasks (``/proc/loadavg``, field 4:
tasks running or waiting for a core at the moment of reading), less this process's own
runnable threads (``/proc/self/task/*/stat``).
It is one sample of a few small files, taken where a choice is made (:class:`Pace` takes one
at most every :data:`SAMPLE_EVERY_S`); where there is no
``/proc`` the one-minute load average stands in.
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

__all__ = ["SAMPLE_EVERY_S", "Pace", "free_cores", "others_running", "thread_cap",
           "usable_cores"]

#: how often a :class:`Pace` looks at the machine's load: reading it costs tens of
#: ``/proc`` files' worth of system calls, and a colony with a callback makes a compiled call
#: per iteration, so sampling at every call would put that cost into every iteration
SAMPLE_EVERY_S = 0.02


def _quota_cores() -> float:
    """The cgroup v2 (``cpu.max``) or v1 (``cpu.cfs_quota_us``) CPU quota in cores, or inf."""
    try:
        quota, period = Path("/sys/fs/cgroup/cpu.max").read_text().split()[:2]
        if quota != "max":
            return int(quota) / int(period)
    except (OSError, ValueError):
        pass
    try:
        quota = int(Path("/sys/fs/cgroup/cpu/cpu.cfs_quota_us").read_text())
        period = int(Path("/sys/fs/cgroup/cpu/cpu.cfs_period_us").read_text())
        if quota > 0 and period > 0:
            return quota / period
    except (OSError, ValueError):
        pass
    return math.inf


def usable_cores() -> int:
    """The cores this process may run on: its affinity, capped by a cgroup CPU quota; at
    least 1."""
    try:
        n = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not on Linux
        n = os.cpu_count() or 1
    quota = _quota_cores()
    if quota < n:
        n = max(1, math.ceil(quota))
    return max(1, n)


def thread_cap() -> int | None:
    """The threads a process of antpath may run its work on, as the user capped them with
    ``NUMBA_NUM_THREADS`` (numba's own knob, which caps the colony's compiled threads), or
    ``None``.  antpath's Python threads (a tour's legs and its ants) keep to the same cap,
    so that ``NUMBA_NUM_THREADS=1`` means one thread for every part of a run."""
    try:
        n = int(os.environ["NUMBA_NUM_THREADS"])
    except (KeyError, ValueError):
        return None
    return n if n >= 1 else None


def _running_here() -> int:
    """This process's threads that are running or runnable now (the caller among them):
    a worker thread that has just finished a parallel loop may still be on its way to
    sleep, and must not count as another program's load."""
    n = 0
    try:
        for tid in os.listdir("/proc/self/task"):
            try:
                with open(f"/proc/self/task/{tid}/stat", "rb") as f:
                    # the state follows the command name, which is in parentheses
                    if f.read().rsplit(b")", 1)[1].split()[0] == b"R":
                        n += 1
            except (OSError, IndexError):
                continue
    except OSError:
        return 1
    return max(n, 1)


def others_running() -> float:
    """How many tasks of other processes are running or waiting for a core now.

    Linux: the runnable count of ``/proc/loadavg`` less this process's runnable threads;
    elsewhere the one-minute load average less one (it lags by tens of seconds); 0 when
    neither is known.
    """
    try:
        with open("/proc/loadavg", "rb") as f:
            field = f.read().split()[3]
        return max(0.0, float(field.split(b"/")[0]) - _running_here())
    except (OSError, IndexError, ValueError):
        pass
    try:
        return max(0.0, os.getloadavg()[0] - 1.0)
    except (AttributeError, OSError):
        return 0.0


def free_cores(limit: int | None = None, *, others: float | None = None,
               usable: int | None = None) -> int:
    """The usable cores not taken by other programs now, counting the caller's own; at least
    1, at most ``limit`` (when given) and at most :func:`thread_cap`.  ``others`` and
    ``usable``: the other programs' running tasks and :func:`usable_cores`, when the caller
    has them already.

    With 2 usable cores: 2 on an idle machine, 1 with one other busy program, 1 with two.
    """
    if others is None:
        others = others_running()
    if usable is None:
        usable = usable_cores()
    n = usable - math.floor(others)
    if limit is not None:
        n = min(n, int(limit))
    cap = thread_cap()
    if cap is not None:
        n = min(n, cap)
    return max(1, n)


class Pace:
    """How many threads each round of a repeated parallel step uses (a colony's iterations).

    Threads meet at the end of every round, and waking and meeting them costs tens of
    microseconds (more for a Python thread pool), so a round is shared out only when one
    thread would take at least ``min_round_s`` on it -- guessed up front (``round_s``), then
    measured round by round -- and then only over the cores that are free now, at most
    ``limit()`` (a callable, so that a limit that starts a thread pool is asked only when
    threads may pay).  ``fixed`` forces a count instead (capped by ``limit()``).
    """

    def __init__(self, min_round_s: float, limit, *, round_s: float = 0.0,
                 fixed: int | None = None):
        self.min_round_s, self.limit, self.fixed = min_round_s, limit, fixed
        self.round_s = round_s
        self._others = math.inf  # the sample before the last one
        self._last = math.inf    # the last one ...
        self._when = -math.inf   # ... and when it was taken
        self._usable = None      # usable_cores(): affinity and quota, read once

    def next(self) -> int:
        """The threads for the next rounds.  Another program counts when it was running at
        this sample and the one before: a kernel thread or a short job caught once is no
        load worth giving a core up for, a busy program is seen every time."""
        if self.fixed is not None:
            return max(1, min(self.fixed, self.limit()))
        if self.round_s < self.min_round_s:
            return 1
        t = time.monotonic()
        if t - self._when >= SAMPLE_EVERY_S:
            self._others, self._last, self._when = self._last, others_running(), t
        if self._usable is None:
            self._usable = usable_cores()
        return free_cores(limit=self.limit(), others=min(self._last, self._others),
                          usable=self._usable)

    def measured(self, seconds: float, rounds: int, threads: int) -> None:
        """``rounds`` took ``seconds`` on ``threads`` threads: one thread's time per round is
        taken as ``seconds * threads / rounds`` (an upper bound when they were not all busy,
        which errs towards keeping the threads)."""
        if rounds > 0:
            self.round_s = seconds * threads / rounds
