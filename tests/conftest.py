"""Fixtures shared by several test files; plain helpers are in ``helpers.py``."""

import os
from pathlib import Path

import pytest


@pytest.fixture
def unwritable() -> Path:
    """A file in an existing folder that cannot take new files (even as root): /proc."""
    if not os.path.isdir("/proc/self"):
        pytest.skip("needs Linux /proc")
    return Path("/proc/antpath-unwritable.json")
