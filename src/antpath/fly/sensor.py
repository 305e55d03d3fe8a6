"""The UAV's range sensor and the proximity ring it always has.

The model, exactly: from the UAV's cell the sensor sees every cell of the grid whose centre
lies within ``range_m`` metres of the UAV's cell centre, inside the horizontal field of view,
and whose line of sight is clear -- a straight ray from centre to centre that enters no
occupied cell before the target and grazes no occupied cell where it passes exactly through
an edge or a corner (:mod:`antpath._kernels.rays`, an exact integer Amanatides-Woo
traversal).  An occupied target is seen: it is what stops its ray.  Besides, the UAV always
knows its own cell and its 26 neighbours (a proximity ring, as short-range sensors all round
a real airframe give), so no move it makes enters or cuts a cell it has not seen.

The field of view ``fov_deg`` is horizontal, centred on the heading (the direction of the
last move with a horizontal part; before the first, towards the goal): a cell is in view
when the angle between its horizontal offset and the heading is at most ``fov_deg / 2``;
cells straight above or below the UAV are always in view; ``360`` (the default) sees all
round.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import _kernels
from ..errors import InvalidParameterError

__all__ = ["Sensor"]


def _ring_and_ball(radius_cells: float) -> tuple[np.ndarray, np.ndarray]:
    r = int(math.floor(radius_cells + 1e-9))
    r = max(r, 1)
    ax = np.arange(-r, r + 1)
    d = np.stack(np.meshgrid(ax, ax, ax, indexing="ij"), axis=-1).reshape(-1, 3)
    d2 = (d * d).sum(axis=1)
    ring = np.abs(d).max(axis=1) == 1
    keep = ring | ((d2 <= radius_cells * radius_cells + 1e-9) & (d2 > 0))
    d, d2, ring = d[keep], d2[keep], ring[keep]
    order = np.lexsort((d[:, 2], d[:, 1], d[:, 0], d2))   # nearest first, then by axes
    return np.ascontiguousarray(d[order]), ring[order]


@dataclass(frozen=True)
class Sensor:
    """A range sensor of ``range_m`` metres with a horizontal field of view of ``fov_deg``
    degrees (see the module docstring for the exact model).

    Examples
    --------
    >>> s = Sensor(1.5)
    >>> len(s.offsets(1.0)[0])     # the 26 neighbours (the ball of 1.5 cells is inside them)
    26
    """

    range_m: float
    fov_deg: float = 360.0
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self):
        r, f = self.range_m, self.fov_deg
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not math.isfinite(r) \
                or r <= 0:
            raise InvalidParameterError(f"sensor range must be a number above 0, got {r!r}")
        if isinstance(f, bool) or not isinstance(f, (int, float)) or not math.isfinite(f) \
                or not 0 < f <= 360:
            raise InvalidParameterError(f"field of view must be in (0, 360] degrees, "
                                        f"got {f!r}")

    def offsets(self, cell_size: float) -> tuple[np.ndarray, np.ndarray]:
        """The cell offsets in range (``(m, 3)``, nearest first) and which of them are the
        proximity ring."""
        if cell_size not in self._cache:
            self._cache[cell_size] = _ring_and_ball(self.range_m / cell_size)
        return self._cache[cell_size]

    def sense(self, true_blocked: np.ndarray, px: int, pxy: int, where: int,
              heading: tuple[float, float], cell_size: float):
        """What the sensor sees from flat cell ``where`` on the true map ``true_blocked``
        (the padded flat layout): ``(flat cells, occupied flags)``."""
        offsets, ring = self.offsets(cell_size)
        chosen, always = offsets, ring
        if self.fov_deg < 360:
            hx, hy = heading
            norm = math.hypot(hx, hy)
            flat_norm = np.hypot(offsets[:, 0], offsets[:, 1])
            dot = (offsets[:, 0] * hx + offsets[:, 1] * hy) / max(norm, 1e-300)
            view = (flat_norm == 0) | (dot >= math.cos(math.radians(self.fov_deg / 2))
                                       * flat_norm - 1e-12)
            keep = view | ring
            chosen, always = offsets[keep], ring[keep]
        return _kernels.sense(true_blocked, px, pxy, where, chosen, always)

    def to_dict(self) -> dict:
        return {"sensor_range": self.range_m, "fov": self.fov_deg}
