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
    sys.exit(main())


if __name__ == "__main__":
    run()
