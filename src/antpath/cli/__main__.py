"""``python -m antpath.cli``: the same as the ``antpath`` command."""

import sys

from ..__main__ import leave_now
from . import main

code = main()
if code == 130:
    leave_now(code)
sys.exit(code)
