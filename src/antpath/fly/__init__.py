"""Flying into the unknown: replanning while the map is discovered or changes.

:class:`KnownMap` is what the UAV knows, :class:`DStarLite` and :class:`RepeatedAStar` the
exact replanners over it.
"""

from .known import KnownMap
from .replan import DStarLite, Plan, RepeatedAStar

__all__ = ["DStarLite", "KnownMap", "Plan", "RepeatedAStar"]
