"""``python -m antpath.cli``: the same as the ``antpath`` command."""

from ..__main__ import run

run()
