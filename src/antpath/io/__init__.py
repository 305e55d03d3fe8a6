"""Map readers and writers.  :func:`load_map` / :func:`load_scene` and :func:`save_map` pick
a format by suffix (the table is in :mod:`.maps`, a module per format beside it); built-in
scenes are in :mod:`.scenes`, TSPLIB instances in :mod:`.tsplib`; every write is atomic
(:mod:`.atomic`) and every other text input is read with a size limit (:mod:`.text`)."""

from . import maps as _maps
from . import scenes
from .maps import UNKNOWN_MODES, load_map, load_scene, register_format, save_map
from .movingai import Scenario, load_scenarios
from .scene import DeferredScene, Scene

__all__ = ["MAP_SUFFIXES", "UNKNOWN_MODES", "DeferredScene", "Scenario", "Scene", "load_map",
           "load_scenarios", "load_scene", "register_format", "save_map", "scenes"]


def __getattr__(name):
    if name == "MAP_SUFFIXES":  # every readable suffix, including formats registered later
        return _maps.MAP_SUFFIXES
    raise AttributeError(name)
