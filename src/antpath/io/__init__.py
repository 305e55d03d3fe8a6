"""Map readers and writers.  :func:`load_map` and :func:`save_map` pick a format by suffix."""

from .maps import MAP_SUFFIXES, load_map, save_map
from .movingai import Scenario, load_scenarios

__all__ = ["MAP_SUFFIXES", "Scenario", "load_map", "load_scenarios", "save_map"]
