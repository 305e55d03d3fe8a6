"""antpath: indoor UAV path planning in 3D voxel maps with ant colony optimisation.

The library reads one way: a map (:mod:`antpath.io`) gives a :class:`VoxelGrid`; a
:class:`Space` makes it ready for queries (cost model, corner rule, shared tables) and a
:class:`Problem` is one query on it, a start and a goal; a planner (:func:`make_planner`: an
:class:`AntColony` preset or the exact :class:`AStar` / :class:`Dijkstra`) solves it into
a :class:`Result`, which :func:`validate_path` checks independently and the smoothers,
:mod:`antpath.export` and :mod:`antpath.viz` turn into flyable and visible output.
:mod:`antpath.mission` runs those steps as one call (what ``antpath plan`` and ``antpath
tour`` do), :mod:`antpath.tour` plans flights through many waypoints, :mod:`antpath.fly`
flies into a map discovered on the way, and :mod:`antpath.study` runs studies over many
runs.

Examples
--------
>>> import antpath as ap
>>> scene = ap.load_scene("lab")
>>> problem = ap.Problem(scene.grid, *scene.pairs["case1"])
>>> exact = ap.make_planner("astar").solve(problem)
>>> colony = ap.preset("paper", iterations=10).solve(problem, seed=0)
>>> w = ap.validate_path(problem, colony.path, colony.cost)   # the independent check
>>> bool(w >= exact.cost - 1e-9)                               # never below the optimum
True
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

#: public name -> the module that defines it; loaded on first use, so ``import antpath``
#: loads nothing heavy (numpy, numba, scipy, matplotlib... load where they are used)
_EXPORTS = {
    "AStar": "exact", "Dijkstra": "exact", "cost_to_go": "exact",
    "AntColony": "colony.engine",
    "preset": "colony.presets", "preset_names": "colony.presets",
    "CostModel": "cost", "PathCost": "cost",
    "AntpathError": "errors", "InvalidParameterError": "errors",
    "InvalidProblemError": "errors", "MapFormatError": "errors",
    "VoxelGrid": "grid",
    "load_map": "io.maps", "load_scene": "io.maps", "save_map": "io.maps",
    "make_planner": "planners", "planner_names": "planners",
    "Problem": "problem", "Space": "space",
    "Result": "result",
    "PathInvalid": "validate", "validate_path": "validate",
    "SmoothPath": "smoothing", "shortcut": "smoothing", "smooth": "smoothing",
    "smooth_tour": "smoothing", "spline": "smoothing",
}


def __getattr__(name: str):
    if name == "io":
        module = importlib.import_module(".io", __name__)
        globals()["io"] = module
        return module
    if name in _EXPORTS:
        value = getattr(importlib.import_module("." + _EXPORTS[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'antpath' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS) | {"io"})


if TYPE_CHECKING:  # what the names are, for type checkers and editors
    from . import io
    from .colony.engine import AntColony
    from .colony.presets import preset, preset_names
    from .cost import CostModel, PathCost
    from .errors import AntpathError, InvalidParameterError, InvalidProblemError, MapFormatError
    from .exact import AStar, Dijkstra, cost_to_go
    from .grid import VoxelGrid
    from .io.maps import load_map, load_scene, save_map
    from .planners import make_planner, planner_names
    from .problem import Problem
    from .result import Result
    from .smoothing import SmoothPath, shortcut, smooth, smooth_tour, spline
    from .space import Space
    from .validate import PathInvalid, validate_path

__version__ = "0.1.0"

__all__ = [
    "AStar",
    "AntColony",
    "AntpathError",
    "CostModel",
    "Dijkstra",
    "InvalidParameterError",
    "InvalidProblemError",
    "MapFormatError",
    "PathCost",
    "PathInvalid",
    "Problem",
    "Result",
    "SmoothPath",
    "Space",
    "VoxelGrid",
    "cost_to_go",
    "io",
    "load_map",
    "load_scene",
    "make_planner",
    "planner_names",
    "preset",
    "preset_names",
    "save_map",
    "shortcut",
    "smooth",
    "smooth_tour",
    "spline",
    "validate_path",
]
