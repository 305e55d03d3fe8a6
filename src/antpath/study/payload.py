"""A map as it travels to a study's workers: its occupancy packed 8 cells a byte and keyed by
a digest of its content (:class:`MapPayload`, :func:`grid_payload`).  The study's maps and
its flights' prior maps travel so, once per worker; a task names its grids by their keys.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass

import numpy as np

from ..grid import VoxelGrid

__all__ = ["MapPayload", "grid_payload"]


@dataclass(frozen=True)
class MapPayload:
    """A grid as it travels to a worker: packed occupancy bits (8 cells a byte)."""

    key: str
    name: str
    shape: tuple[int, int, int]
    cell_size: float
    origin: tuple[float, float, float]
    bits: np.ndarray

    def grid(self) -> VoxelGrid:
        n = int(np.prod(self.shape))
        occ = np.unpackbits(self.bits, count=n).astype(bool).reshape(self.shape, order="F")
        return VoxelGrid(occ, cell_size=self.cell_size, origin=self.origin, name=self.name)


def grid_payload(grid: VoxelGrid) -> MapPayload:
    """The grid packed for shipping, keyed by a digest of its content."""
    bits = np.packbits(grid.occupancy.ravel(order="F"))
    h = hashlib.sha256()
    h.update(json.dumps([list(grid.shape), grid.cell_size, grid.origin.tolist()]).encode())
    h.update(bits.tobytes())
    return MapPayload(h.hexdigest()[:16], grid.name, tuple(grid.shape), grid.cell_size,
                      tuple(float(v) for v in grid.origin), bits)
