"""Map readers and writers.  :func:`load_map` and :func:`save_map` pick a format by suffix."""

from . import binvox, octomap, pointcloud  # noqa: F401  (they register their formats)
from . import maps as _maps
from .maps import load_map, load_scene, register_format, save_map
from .movingai import Scenario, load_scenarios
from .scene import Scene

__all__ = ["MAP_SUFFIXES", "Scenario", "Scene", "load_map", "load_scenarios", "load_scene",
           "register_format", "save_map"]


def __getattr__(name):
    if name == "MAP_SUFFIXES":  # every readable suffix, including formats registered later
        return _maps.MAP_SUFFIXES
    raise AttributeError(name)
