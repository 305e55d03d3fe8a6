"""The ``antpath`` command's entry point (also ``python -m antpath``).

It imports the command line inside a guard, so that Ctrl-C while the libraries load (numpy,
numba: the first half second) is one line and exit 130 like Ctrl-C at any later moment;
``import antpath`` itself loads nothing heavy.
"""

from __future__ import annotations

import sys


def run() -> None:
    """Load the command line and run it; exits with its code."""
    try:
        from antpath.cli import main
    except KeyboardInterrupt:
        print("antpath: interrupted", file=sys.stderr)
        sys.exit(130)
    code = main()
    if code == 130:
        leave_now(code)
    sys.exit(code)


def leave_now(code: int) -> None:
    """Exit at once, past the interpreter's shutdown, when a command was interrupted while
    its work still runs on a worker thread inside a compiled kernel: shutting down under
    it, the thread is torn down when the kernel hands back, and that could abort the
    process (SIGABRT, seen under load on ``fly``).  Nothing is left to write: the command
    has printed its line and its files are whole or absent."""
    import os
    import threading

    busy = [t for t in threading.enumerate() if t.name.startswith("antpath-") and t.is_alive()]
    if busy:  # (a command run in the main thread shuts down as usual: its pools clean up)
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(code)


if __name__ == "__main__":
    run()
