"""Progress display for long runs: a tqdm bar on stderr that stays silent when it should.

A bar appears only when stderr is a terminal, the caller did not ask for quiet, and the
run lasts longer than about a second (tqdm's ``delay``), so short commands, pipes, log
files and tests print nothing.
"""

from __future__ import annotations

import sys
from collections.abc import Callable

from tqdm import tqdm

__all__ = ["Progress", "progress_enabled", "DELAY_S"]

#: seconds before a bar is first drawn; shorter runs never show one
DELAY_S = 1.0


def progress_enabled(quiet: bool = False, stream=None) -> bool:
    """Whether to show progress: not quiet and writing to a terminal."""
    stream = sys.stderr if stream is None else stream
    if quiet:
        return False
    isatty = getattr(stream, "isatty", None)
    return bool(isatty and isatty())


class Progress:
    """A progress bar over ``total`` steps (e.g. runs of an experiment).

    Use as a context manager; :meth:`advance` moves it on, :meth:`colony_callback`
    returns a ``callback(info)`` for ``planner.solve`` that shows the current run's
    iteration and best cost W in the bar's postfix.

    Parameters
    ----------
    total : int
        Number of steps.
    description : str
        Text before the bar.
    enabled : bool, optional
        Force on or off; default :func:`progress_enabled` ``(quiet)``.
    quiet : bool, default False
    """

    def __init__(self, total: int, description: str = "", *, enabled: bool | None = None,
                 quiet: bool = False, unit: str = "run"):
        self.enabled = progress_enabled(quiet) if enabled is None else bool(enabled)
        self._bar = tqdm(total=total, desc=description, disable=not self.enabled,
                         delay=DELAY_S, file=sys.stderr, leave=False, dynamic_ncols=True,
                         unit=unit)
        self.label = ""
        self.done = 0   #: steps advanced so far (counted even when the bar is hidden)

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._bar.close()

    def set_label(self, label: str) -> None:
        """Name what is running now (shown after the bar)."""
        self.label = label
        if self.enabled:
            self._bar.set_postfix_str(label, refresh=False)

    def advance(self, n: int = 1) -> None:
        self.done += n
        self._bar.update(n)

    def update_to(self, done: int, total: int) -> None:
        """Show ``done`` of ``total`` steps (a total that grows as work is found): the
        ``progress(done, total)`` callback of :func:`antpath.tour.plan_tour`."""
        if self._bar.total != total:
            self._bar.total = total
        step = done - self.done
        self.done = done
        if step:
            self._bar.update(step)

    def colony_callback(self) -> Callable[[dict], None]:
        """A ``callback(info)`` for a colony's ``solve`` that reports iteration and best W."""
        def _cb(info: dict) -> None:
            if not self.enabled:
                return
            best = info.get("best_cost")
            best_txt = f"{best:.4f}" if isinstance(best, float | int) else "-"
            self._bar.set_postfix_str(
                f"{self.label} it {info.get('iteration')}/{info.get('iterations')} "
                f"best W {best_txt}", refresh=True)
        return _cb
