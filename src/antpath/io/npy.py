"""NumPy ``.npy`` boolean occupancy arrays indexed ``[x, y, z]``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import MapFormatError
from ..grid import VoxelGrid
from .atomic import atomic_write

__all__ = ["read_npy", "write_npy"]


def read_npy(path) -> VoxelGrid:
    """Read a 3D ``.npy`` array; nonzero means occupied (bool or 0/1 integers)."""
    path = Path(path)
    if not path.is_file():
        raise MapFormatError("no such file", path=str(path))
    try:
        arr = np.load(path, allow_pickle=False)
    except (ValueError, OSError, EOFError) as exc:
        raise MapFormatError(f"not a valid .npy array: {exc}", path=str(path)) from None
    if not isinstance(arr, np.ndarray) or arr.ndim != 3 or min(arr.shape) < 1:
        raise MapFormatError(f"expected a non-empty 3D array, got shape "
                             f"{getattr(arr, 'shape', None)}", path=str(path))
    if arr.dtype != bool:
        if arr.dtype.kind not in "iuf" or not np.isin(arr, (0, 1)).all():
            raise MapFormatError(f"expected a boolean or 0/1 array, got dtype {arr.dtype}",
                                 path=str(path))
        arr = arr.astype(bool)
    return VoxelGrid(arr, name=path.stem)


def write_npy(grid: VoxelGrid, path) -> Path:
    """Write the occupancy as a boolean ``.npy`` array (cell size and origin are not kept)."""
    def _w(tmp):
        with open(tmp, "wb") as fh:
            np.save(fh, np.asarray(grid.occupancy, dtype=bool))
    return atomic_write(path, _w)
