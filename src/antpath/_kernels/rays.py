"""The flight's range sensor: which cells around the UAV it sees, by exact integer rays.

A ray runs from the centre of the UAV's cell ``p`` to the centre of a target cell ``p + d``
(``d`` integer).  Its parameter ``t`` in [0, 1] crosses the cell faces normal to axis ``i``
at ``t = (2k + 1) / (2 |d_i|)``, ``k = 0 .. |d_i| - 1``; comparing those fractions by cross
multiplication walks the cells in order (Amanatides & Woo's traversal, here exact).  Where
the ray passes exactly through an edge or corner (two or three axes cross at the same
``t``), the cells that meet it there and that it does not enter are "grazed": the ray is
stopped if any of them is occupied (light does not pass a gap of zero width).  The target
is seen when no cell before it stops the ray; an occupied target is seen (it is what
stops the ray).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _ray_clear(blocked, p, dx, dy, dz, px, pxy):
    """Whether the ray from flat cell ``p`` to ``p + (dx, dy, dz)`` reaches the target."""
    ax, ay, az = abs(dx), abs(dy), abs(dz)
    sx = 1 if dx > 0 else -1
    sy = px if dy > 0 else -px
    sz = pxy if dz > 0 else -pxy
    kx = ky = kz = 0          # faces crossed so far on each axis
    cur = p
    target = p + dx + dy * px + dz * pxy
    while cur != target:
        # the next crossing on each axis with faces left: (2k + 1) / (2a), compared exactly
        best_n, best_d = 0, 0
        for axis in range(3):
            a = ax if axis == 0 else ay if axis == 1 else az
            k = kx if axis == 0 else ky if axis == 1 else kz
            if k >= a:
                continue
            num = 2 * k + 1
            if best_d == 0 or num * best_d < best_n * a:
                best_n, best_d = num, a
        mx = kx < ax and (2 * kx + 1) * best_d == best_n * ax
        my = ky < ay and (2 * ky + 1) * best_d == best_n * ay
        mz = kz < az and (2 * kz + 1) * best_d == best_n * az
        if int(mx) + int(my) + int(mz) > 1:  # through an edge or a corner: the grazed cells
            for m in range(1, 7):
                bx, by, bz = m & 1, (m >> 1) & 1, (m >> 2) & 1
                if (bx and not mx) or (by and not my) or (bz and not mz):
                    continue
                if bx + by + bz == int(mx) + int(my) + int(mz):
                    continue   # all crossing axes: the cell the ray enters
                if blocked[cur + bx * sx + by * sy + bz * sz]:
                    return False
        if mx:
            cur += sx
            kx += 1
        if my:
            cur += sy
            ky += 1
        if mz:
            cur += sz
            kz += 1
        if cur != target and blocked[cur]:
            return False
    return True


@njit(cache=True, nogil=True)
def sense(blocked, px, pxy, p, offsets, always):
    """The cells seen from flat cell ``p``: each offset ``offsets[i]`` (``(m, 3)``, within
    range and field of view, chosen by the caller) whose target lies in the grid (not on
    the blocked border) and whose ray is clear, and every offset with ``always[i]`` (the
    proximity ring) whatever the rays.  Returns ``(flat cells, occupied flags)``."""
    n = offsets.shape[0]
    out = np.empty(n, np.int64)
    occ = np.empty(n, np.uint8)
    shape_y = pxy // px
    shape_z = blocked.shape[0] // pxy
    x, y, z = p % px, (p // px) % shape_y, p // pxy
    k = 0
    for i in range(n):
        dx, dy, dz = offsets[i, 0], offsets[i, 1], offsets[i, 2]
        tx, ty, tz = x + dx, y + dy, z + dz
        if tx < 1 or ty < 1 or tz < 1 or tx > px - 2 or ty > shape_y - 2 or tz > shape_z - 2:
            continue
        if always[i] or _ray_clear(blocked, p, dx, dy, dz, px, pxy):
            t = p + dx + dy * px + dz * pxy
            out[k] = t
            occ[k] = blocked[t]
            k += 1
    return out[:k].copy(), occ[:k].copy()
