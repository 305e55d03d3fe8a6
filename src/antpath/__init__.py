"""antpath: indoor UAV path planning in 3D voxel maps with ant colony optimisation."""

from . import io
from .cost import CostModel, PathCost
from .errors import (
    AntpathError,
    InvalidParameterError,
    InvalidProblemError,
    MapFormatError,
)
from .exact import AStar, Dijkstra, cost_to_go
from .grid import VoxelGrid
from .problem import Problem
from .result import Result
from .validate import PathInvalid, validate_path

__version__ = "0.1.0"

__all__ = [
    "AStar",
    "io",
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
    "VoxelGrid",
    "cost_to_go",
    "validate_path",
]
