"""``python -m antpath.cli``: the same as the ``antpath`` command."""

import sys

from . import main

sys.exit(main())
