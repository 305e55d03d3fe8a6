"""The colony's random stream: splitmix64, so an ant's choices depend on its seed alone."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _splitmix_next(state):
    """One step of splitmix64: returns (new_state, uniform in [0, 1))."""
    state = (state + np.uint64(0x9E3779B97F4A7C15)) & np.uint64(0xFFFFFFFFFFFFFFFF)
    z = state
    z = ((z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)) \
        & np.uint64(0xFFFFFFFFFFFFFFFF)
    z = ((z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)) \
        & np.uint64(0xFFFFFFFFFFFFFFFF)
    z = z ^ (z >> np.uint64(31))
    return state, (z >> np.uint64(11)) * (1.0 / 9007199254740992.0)
