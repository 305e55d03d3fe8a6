"""``python -m antpath.cli``: the same as ``python -m antpath`` (the ``antpath`` command),
run as that module rather than imported from it, so the command line does not reach back
up to the entry point above it."""

import runpy

runpy.run_module("antpath", run_name="__main__", alter_sys=True)
