"""NumPy ``.npy`` boolean occupancy arrays indexed ``[x, y, z]``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.lib import format as npformat

from ..errors import MapFormatError, plain_message
from ..grid import VoxelGrid, check_grid_shape
from .atomic import atomic_write

__all__ = ["read_npy", "write_npy"]


def read_npy(path) -> VoxelGrid:
    """Read a 3D boolean ``.npy`` array (``True`` occupied); 0/1 integer arrays are accepted
    too.  Float arrays are refused: a float grid is usually a cost or distance field saved
    by mistake, and any threshold would be a guess."""
    path = Path(path)
    if not path.is_file():
        raise MapFormatError("no such file", path=str(path))
    try:
        with open(path, "rb") as fh:
            if fh.read(6) != b"\x93NUMPY":
                raise MapFormatError("not a valid .npy file (it does not start with the NumPy "
                                     "magic bytes)", path=str(path))
            version = tuple(fh.read(2))
            if version not in ((1, 0), (2, 0), (3, 0)):
                raise MapFormatError(f"not a valid .npy array: unknown format version "
                                     f"{'.'.join(map(str, version))}", path=str(path))
            # the header's length, checked against the file before numpy allocates it
            width = 2 if version == (1, 0) else 4
            size = int.from_bytes(fh.read(width), "little")
            if 8 + width + size > path.stat().st_size:
                raise MapFormatError("not a valid .npy array: the header runs past the end "
                                     "of the file", path=str(path))
            fh.seek(0)
            npformat.read_magic(fh)
            read_header = npformat.read_array_header_1_0 if version == (1, 0) else \
                npformat.read_array_header_2_0
            shape, _, dtype = read_header(fh)
    except MapFormatError:
        raise
    except OSError as exc:
        raise MapFormatError(f"cannot read: {exc.strerror}", path=str(path)) from None
    except Exception as exc:  # noqa: BLE001 - numpy's header parser raises many kinds
        raise MapFormatError(f"not a valid .npy array: malformed header "
                             f"({plain_message(exc)})", path=str(path)) from None
    if len(shape) != 3 or min(shape) < 1:
        raise MapFormatError(f"expected a non-empty 3D array, got shape {shape}",
                             path=str(path))
    if dtype.hasobject:
        raise MapFormatError("not a valid .npy array: it holds Python objects",
                             path=str(path))
    if dtype.kind not in "biu":
        kind = "float" if dtype.kind == "f" else f"dtype {dtype}"
        raise MapFormatError(f"expected a boolean or 0/1 integer array, got a {kind} "
                             f"array; save arr.astype(bool) for occupancy", path=str(path))
    check_grid_shape(shape, path=str(path))
    try:
        arr = np.load(path, allow_pickle=False)
    except Exception as exc:  # noqa: BLE001 - a short or corrupt body
        raise MapFormatError(f"not a valid .npy array: {plain_message(exc)}",
                             path=str(path)) from None
    if arr.dtype != bool:
        if not np.isin(arr, (0, 1)).all():
            raise MapFormatError(f"expected a boolean or 0/1 array, got dtype {arr.dtype} "
                                 f"with other values", path=str(path))
        arr = arr.astype(bool)
    return VoxelGrid(arr, name=path.stem)


def write_npy(grid: VoxelGrid, path) -> Path:
    """Write the occupancy as a boolean ``.npy`` array (cell size and origin are not kept)."""
    def _w(tmp):
        with open(tmp, "wb") as fh:
            np.save(fh, np.asarray(grid.occupancy, dtype=bool))
    return atomic_write(path, _w)
