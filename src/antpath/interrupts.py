"""Ctrl-C that is never lost.

Python turns SIGINT into a ``KeyboardInterrupt`` raised wherever the main thread happens to
be.  When that is inside a callback the interpreter calls on its own -- a garbage
collector callback (Dask's ``distributed`` installs one), a weakref finaliser --, the
exception is printed as "Exception ignored in ..." and dropped, and the command runs on as
if nothing had been pressed (seen once in CI: a study on a LocalCluster ran to the end and
exited 0).  So while a command runs, :func:`armed` installs a handler that also *records*
the interrupt, and the loops that wait (the study engine's, the command line's) call
:func:`check`, which raises it again if it was swallowed.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

__all__ = ["armed", "check", "interrupted"]

_SEEN = threading.Event()


def _on_sigint(signum, frame):
    _SEEN.set()
    raise KeyboardInterrupt


def interrupted() -> bool:
    """Whether Ctrl-C was pressed since the command began."""
    return _SEEN.is_set()


def check() -> None:
    """Raise ``KeyboardInterrupt`` if Ctrl-C was pressed (and the first one was swallowed
    where it landed); call it where a loop waits."""
    if _SEEN.is_set():
        raise KeyboardInterrupt


@contextmanager
def armed():
    """The block with SIGINT recorded as well as raised (in the main thread only: elsewhere
    signal handlers cannot be set, and the block runs as it is)."""
    _SEEN.clear()
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    before = signal.getsignal(signal.SIGINT)
    if before is not signal.default_int_handler:  # someone else's handler (or SIG_IGN)
        yield
        return
    signal.signal(signal.SIGINT, _on_sigint)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, before)
        _SEEN.clear()
