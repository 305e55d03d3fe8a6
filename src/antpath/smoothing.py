"""Path smoothing over Results (the paper's future work): any-angle shortcuts and splines.

Both functions take a solved :class:`~antpath.result.Result` and return a new
:class:`SmoothPath` -- waypoints in world metres plus length, climb and cost before and after;
the Result itself is never modified.  Smoothing lives outside the planners.

* :func:`shortcut` -- line-of-sight shortcutting.  A segment between two cell centres is kept
  only if no occupied cell's closed cube touches it, decided by an exact integer 3D voxel
  traversal (Amanatides-Woo, with ties through edges and corners resolved conservatively:
  every cell meeting the edge or corner is checked).  Replacing a stretch of path by a
  straight segment never lengthens it (triangle inequality) and never adds climb.
* :func:`spline` -- a cubic interpolating spline (C², so curvature-continuous) through the
  shortcut waypoints, chord-length parametrised, sampled at a fine step.  Each chord between
  consecutive samples is checked conservatively (every cell its bounding box touches must be
  free); where the curve would collide the waypoints are refined along the shortcut, and
  what still collides falls back to the straight shortcut segment.  The curve is never longer
  than the planner's cell path: a curve through a waypoint where the path turns is longer
  than the polyline there, so where the spline would exceed the cell path's length the
  intervals that lengthen it most are straightened (to their shortcut segments) until it fits.

Pass the grid the path was planned on (by default ``result.problem.grid`` -- the inflated
grid when ``--uav-radius`` was used), so the smoothed path respects the same clearance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .cost import CostModel
from .errors import InvalidParameterError
from .grid import VoxelGrid

__all__ = ["SMOOTHERS", "SmoothPath", "cell_centres", "shortcut", "smooth", "smooth_tour",
           "spline",
           "segment_cells", "segment_is_free",
           "polyline_length", "polyline_climb"]

SMOOTHERS = ("none", "shortcut", "spline")


# ------------------------------------------------------------------ traversal
def segment_cells(a, b) -> list[tuple[int, int, int]]:
    """Every cell whose closed cube meets the segment between the centres of cells a and b.

    Exact integer Amanatides-Woo traversal: along an axis with ``n = |b - a|`` steps the
    segment crosses a cell face at ``t = (2m + 1) / (2n)``; crossings are ordered by exact
    cross-multiplication, and when several axes cross at once (the segment passes through an
    edge or a corner) every cell around that edge or corner is included.
    """
    a = [int(v) for v in a]
    b = [int(v) for v in b]
    d = [bv - av for av, bv in zip(a, b, strict=True)]
    s = [(v > 0) - (v < 0) for v in d]
    n = [abs(v) for v in d]
    m = [0, 0, 0]
    cur = list(a)
    out = [tuple(cur)]
    while True:
        # next crossing time along axis i is (2 m_i + 1) / (2 n_i): compare exactly
        best: list[int] = []
        for i in range(3):
            if m[i] >= n[i]:
                continue
            if not best:
                best = [i]
                continue
            j = best[0]
            lhs = (2 * m[i] + 1) * n[j]
            rhs = (2 * m[j] + 1) * n[i]
            if lhs < rhs:
                best = [i]
            elif lhs == rhs:
                best.append(i)
        if not best:
            return out
        if len(best) > 1:  # through an edge or a corner: every cell around it is touched
            for mask in range(1, 1 << len(best)):
                c = list(cur)
                for bit, i in enumerate(best):
                    if mask >> bit & 1:
                        c[i] += s[i]
                out.append(tuple(c))
        for i in best:
            cur[i] += s[i]
            m[i] += 1
        if len(best) == 1:
            out.append(tuple(cur))


def segment_is_free(occupancy: np.ndarray, a, b) -> bool:
    """Whether no occupied (or out-of-grid) cell touches the segment between centres a, b."""
    shape = occupancy.shape
    for c in segment_cells(a, b):
        if not (0 <= c[0] < shape[0] and 0 <= c[1] < shape[1] and 0 <= c[2] < shape[2]):
            return False
        if occupancy[c]:
            return False
    return True


# ------------------------------------------------------------------ measures
def polyline_length(points) -> float:
    """Euclidean length of a polyline (same units as ``points``)."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    return float(np.sqrt((np.diff(p, axis=0) ** 2).sum(axis=1)).sum()) if len(p) > 1 else 0.0


def polyline_climb(points, climb: str = "ascent") -> float:
    """Climb height of a polyline: total ascent (``"ascent"``) or total ``|dz|`` (``"abs"``)."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    return float(CostModel(climb=climb).step_climb(np.diff(p[:, 2])).sum())


@dataclass(frozen=True)
class SmoothPath:
    """A smoothed path: waypoints in world metres and its measures before and after.

    Attributes
    ----------
    method : str
        ``"shortcut"`` or ``"spline"`` (``"none"`` for the unsmoothed cell path).
    waypoints_m : ndarray, shape (n, 3)
        Waypoints in world metres, start and goal cell centres first and last.
    length, climb, cost : float
        L, h and W = L + k·h of the polyline through the waypoints (metres).
    length_before, climb_before, cost_before : float
        The same for the planner's cell path.
    stats : dict
        Method details (waypoint counts, refinement rounds, fallback segments...).
    """

    method: str
    waypoints_m: np.ndarray
    length: float
    climb: float
    cost: float
    length_before: float
    climb_before: float
    cost_before: float
    stats: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"method": self.method, "waypoints_m": self.waypoints_m.tolist(),
                "length": self.length, "climb": self.climb, "cost": self.cost,
                "length_before": self.length_before, "climb_before": self.climb_before,
                "cost_before": self.cost_before, "stats": dict(self.stats)}


def _make(before_m: np.ndarray, cost: CostModel, method: str, points: np.ndarray,
          stats: dict) -> SmoothPath:
    """The SmoothPath of ``points``, measured against the cell centres ``before_m``."""
    lb, hb = polyline_length(before_m), polyline_climb(before_m, cost.climb)
    la, ha = polyline_length(points), polyline_climb(points, cost.climb)
    pts = np.array(points, dtype=float).reshape(-1, 3)
    pts.setflags(write=False)
    return SmoothPath(method=method, waypoints_m=pts, length=la, climb=ha,
                      cost=la + cost.climb_weight * ha, length_before=lb, climb_before=hb,
                      cost_before=lb + cost.climb_weight * hb, stats=stats)


def _checked(result, grid: VoxelGrid | None) -> VoxelGrid:
    if not getattr(result, "solved", False) or len(result.path) == 0:
        raise InvalidParameterError("only a solved result with a path can be smoothed")
    g = result.problem.grid if grid is None else grid
    if g.shape != result.problem.grid.shape:
        raise InvalidParameterError(f"grid shape {g.shape} differs from the result's "
                                    f"{result.problem.grid.shape}")
    return g


def _centres_of(path, g: VoxelGrid, cost: CostModel, before_m: np.ndarray) -> SmoothPath:
    return _make(before_m, cost, "none", before_m, {"waypoints": len(path)})


def cell_centres(result, *, grid: VoxelGrid | None = None) -> SmoothPath:
    """The planner's cell path as a :class:`SmoothPath` (no smoothing); a flight through
    several stops (``result.leg_ends``) leg by leg, as :func:`smooth_tour`."""
    return _one_or_legs(result, grid, "none", _centres_of)


def _one_or_legs(result, grid, method: str, fn, **kw) -> SmoothPath:
    """``fn(path, grid, cost, before_m)`` over the whole path, or leg by leg when the result
    records where its legs end (a tour's flight): a smoother never cuts a waypoint off.
    ``before_m``: the cells' centres where the result's own grid places them."""
    result = getattr(result, "flight", result)  # a TourResult: its flight
    g = _checked(result, grid)
    if getattr(result, "leg_ends", ()):
        return _by_legs(result, g, method, fn, **kw)
    return fn(np.asarray(result.path), g, result.problem.cost, result.path_m, **kw)


def _by_legs(result, g: VoxelGrid, method: str, fn, **kw) -> SmoothPath:
    """Each leg smoothed alone, joined at the stops (a leg's waypoints after its first);
    length and climb summed leg by leg and measured against the flight's own L, h, W.
    ``stats["stop_index"]``: where each stop is in ``waypoints_m``."""
    home, cost = result.problem.grid, result.problem.cost
    path = np.asarray(result.path)
    ends = [0, *(int(e) for e in result.leg_ends)]
    pieces = [home.cell_to_world(path[:1]).reshape(-1, 3)]
    length = climb = 0.0
    n_points, stop_index = 1, [0]
    for a, b in zip(ends[:-1], ends[1:], strict=True):
        if b > a:
            cells = path[a:b + 1]
            sp = fn(cells, g, cost, home.cell_to_world(cells).reshape(-1, 3), **kw)
            pieces.append(sp.waypoints_m[1:])
            n_points += len(sp.waypoints_m) - 1
            length += sp.length
            climb += sp.climb
        stop_index.append(n_points - 1)
    pts = np.concatenate(pieces)
    pts.setflags(write=False)
    return SmoothPath(method=method, waypoints_m=pts, length=length, climb=climb,
                      cost=length + cost.climb_weight * climb, length_before=result.length,
                      climb_before=result.climb, cost_before=result.cost,
                      stats={"legs": len(ends) - 1, "waypoints": len(pts),
                             "stop_index": stop_index})


def smooth_tour(tour, method: str, *, grid: VoxelGrid | None = None) -> SmoothPath:
    """A flight through several stops -- a :class:`~antpath.tour.TourResult` or its
    ``flight`` -- smoothed leg by leg by the smoother named ``method``, so that every stop
    stays a waypoint (``stats["stop_index"]`` says where each is).  Length and climb are
    summed leg by leg; the measures before are the flight's own L, h and W.

    :func:`smooth` does the same when handed a tour; this is its explicit name.
    """
    return smooth(getattr(tour, "flight", tour), method, grid=grid)


# ------------------------------------------------------------------ shortcut
def shortcut_cells(path, occupancy: np.ndarray) -> np.ndarray:
    """Indices into ``path`` of the waypoints kept by line-of-sight shortcutting.

    From each kept waypoint the next one is the farthest path cell reached before the first
    cell without a free line of sight; passes repeat over the kept waypoints until nothing
    changes.  A unit move without free line of sight (possible only under the loose corner
    rule) is kept as the planner made it.
    """
    cells = np.asarray(path, dtype=np.int64).reshape(-1, 3)
    keep = list(range(len(cells)))
    while True:
        new = [keep[0]]
        i = 0
        while i < len(keep) - 1:
            j = i + 1
            while j + 1 < len(keep) and segment_is_free(occupancy, cells[keep[i]],
                                                        cells[keep[j + 1]]):
                j += 1
            new.append(keep[j])
            i = j
        if len(new) == len(keep):
            return np.asarray(new, dtype=np.int64)
        keep = new


def shortcut(result, *, grid: VoxelGrid | None = None) -> SmoothPath:
    """Any-angle waypoints by line-of-sight shortcutting of a solved result's cell path.

    Parameters
    ----------
    result : Result
        A solved result; not modified.  A flight through several stops (a tour's,
        ``result.leg_ends``) is shortcut leg by leg, so every stop stays a waypoint.
    grid : VoxelGrid, optional
        The occupancy to respect (default: the result's problem grid).

    Returns
    -------
    SmoothPath
        Waypoints (a subset of the path's cell centres, in metres) whose segments touch no
        occupied cube; start and goal kept; never longer and never more climb than before.
    """
    return _one_or_legs(result, grid, "shortcut", _shortcut_of)


def _shortcut_of(path, g: VoxelGrid, cost: CostModel, before_m: np.ndarray) -> SmoothPath:
    idx = shortcut_cells(path, g.occupancy)
    pts = g.cell_to_world(np.asarray(path)[idx]).reshape(-1, 3)
    return _make(before_m, cost, "shortcut", pts,
                 {"waypoints_before": len(path), "waypoints": len(idx),
                  "path_index": idx.tolist()})


# ------------------------------------------------------------------ spline
def _chords_free(grid: VoxelGrid, pts: np.ndarray) -> np.ndarray:
    """Per chord ``pts[i] -> pts[i+1]``: True iff every cell its bounding box meets is free.

    Conservative: a chord spanning more than 2 cells along an axis counts as colliding.
    """
    cs = grid.cell_size
    u = (pts - grid.origin) / cs
    eps = 1e-9
    lo = np.floor(np.minimum(u[:-1], u[1:]) - eps).astype(np.int64)
    hi = np.floor(np.maximum(u[:-1], u[1:]) + eps).astype(np.int64)
    shape = np.asarray(grid.shape)
    ok = np.all(hi - lo <= 1, axis=1)  # a longer chord is not judged: count it as a collision
    occ = grid.occupancy
    for corner in range(8):
        pick = np.array([(corner >> a) & 1 for a in range(3)], dtype=bool)
        c = np.where(pick, hi, lo)
        inside = np.all((c >= 0) & (c < shape), axis=1)
        cc = np.clip(c, 0, shape - 1)
        ok &= inside & ~occ[cc[:, 0], cc[:, 1], cc[:, 2]]
    return ok


def _fit(points: np.ndarray, step: float):
    """Sample a natural cubic spline through ``points``; returns samples and the interval
    (0-based, between points k and k+1) each chord of the samples belongs to."""
    from scipy.interpolate import CubicSpline

    seg = np.sqrt((np.diff(points, axis=0) ** 2).sum(axis=1))
    u = np.concatenate([[0.0], np.cumsum(seg)])
    curve = CubicSpline(u, points, axis=0, bc_type="natural")
    samples = [points[:1]]
    owner = []
    for k in range(len(points) - 1):
        # the curve can be longer than its chord: sample generously, then check chord sizes
        count = max(2, int(math.ceil(seg[k] / step)) * 2)
        t = np.linspace(u[k], u[k + 1], count + 1)[1:]
        s = curve(t)
        s[-1] = points[k + 1]  # exactly through the waypoint
        samples.append(s)
        owner.extend([k] * len(t))
    return np.concatenate(samples, axis=0), np.asarray(owner, dtype=np.int64)


def spline(result, *, grid: VoxelGrid | None = None, step: float | None = None,
           max_rounds: int = 6) -> SmoothPath:
    """A curvature-continuous path: a cubic spline through the shortcut waypoints.

    Parameters
    ----------
    result : Result
        A solved result; not modified.
    grid : VoxelGrid, optional
        The occupancy to respect (default: the result's problem grid).
    step : float, optional
        Sampling step in metres (default a quarter cell); at most half a cell.
    max_rounds : int, default 6
        Refinement rounds: an interval whose curve collides gets the midpoint of its
        shortcut chord as an extra waypoint, and the spline is fitted again.

    Returns
    -------
    SmoothPath
        Dense samples of the curve in metres.  Every chord between consecutive samples is
        collision-free: spline chords by the conservative bounding-box check, and intervals
        that still collided after ``max_rounds`` by falling back to the straight shortcut
        segment (``stats["fallback_intervals"]``), which the exact traversal proved free.
        Never longer than the planner's cell path (``length <= length_before``, up to float
        rounding): where the spline would be, the intervals whose curve exceeds its chord the
        most are replaced by their shortcut segments, largest excess first, until it is not
        (``stats["tightened_intervals"]``; all of them gives the shortcut path, which the
        triangle inequality keeps within the cell path).  Curvature is continuous except at
        the joins of straightened or fallback intervals.
    """
    g = _checked(getattr(result, "flight", result), grid)
    cs = g.cell_size
    step = cs / 4 if step is None else float(step)
    if not (math.isfinite(step) and 0 < step <= cs / 2):
        raise InvalidParameterError(f"spline step must be in (0, {cs / 2:g}] m, got {step!r}")
    return _one_or_legs(result, grid, "spline", _spline_of, step=step, max_rounds=max_rounds)


def _spline_of(path, g: VoxelGrid, cost: CostModel, before_m: np.ndarray, *, step: float,
               max_rounds: int) -> SmoothPath:
    sc = _shortcut_of(path, g, cost, before_m)
    pts = np.array(sc.waypoints_m, dtype=float)
    stats: dict[str, Any] = {"shortcut_waypoints": len(pts), "rounds": 0,
                             "fallback_intervals": 0}
    if len(pts) < 3:  # a straight line is already as smooth as it gets
        samples = _line_samples(pts, step)
        stats["samples"] = len(samples)
        return _make(before_m, cost, "spline", samples, stats)
    for rnd in range(max_rounds + 1):
        samples, owner = _fit(pts, step)
        bad_chord = ~_chords_free(g, samples)
        bad = np.unique(owner[bad_chord])
        stats["rounds"] = rnd
        if bad.size == 0 or rnd == max_rounds:
            break
        mids = (pts[bad] + pts[bad + 1]) / 2  # on the (free) shortcut segment
        pts = np.insert(pts, bad + 1, mids, axis=0)
    # intervals that still collide fall back to their straight shortcut segment
    curve = [samples[1:][owner == k] for k in range(len(pts) - 1)]
    straight = set(bad.tolist())
    stats["fallback_intervals"] = len(straight)
    samples, tightened = _within_length(pts, curve, straight, step, sc.length_before)
    stats.update(tightened_intervals=tightened, samples=len(samples), waypoints=len(pts))
    return _make(before_m, cost, "spline", samples, stats)


def _within_length(pts, curve, straight: set, step: float, limit: float):
    """The samples, never longer than the planner's cell path (``limit``), and how many
    intervals were straightened for it.

    A curve through a waypoint where the path turns is longer than the two segments meeting
    there, and around a single corner the shortcut can be as long as the cell path itself.
    The intervals whose curve exceeds its chord the most are straightened until the whole
    path fits (all straight is the shortcut, which the triangle inequality keeps within the
    cell path); ``straight`` starts with the fallback intervals."""
    n = len(pts) - 1
    lines = [_line_samples(pts[k:k + 2], step)[1:] for k in range(n)]
    curve_len = [_piece_length(pts[k], curve[k]) for k in range(n)]
    line_len = [_piece_length(pts[k], lines[k]) for k in range(n)]
    total = sum(line_len[k] if k in straight else curve_len[k] for k in range(n))
    tightened = 0
    for k in sorted(range(n), key=lambda k: line_len[k] - curve_len[k]):  # most excess first
        if total <= limit:
            break
        if k not in straight:
            straight.add(k)
            total += line_len[k] - curve_len[k]
            tightened += 1
    samples = np.concatenate([pts[:1]] + [lines[k] if k in straight else curve[k]
                                          for k in range(n)], axis=0)
    return samples, tightened


def _piece_length(first: np.ndarray, piece: np.ndarray) -> float:
    return polyline_length(np.concatenate([first[None, :], piece], axis=0))


def _line_samples(pts: np.ndarray, step: float) -> np.ndarray:
    out = [pts[:1]]
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        n = max(1, int(math.ceil(np.linalg.norm(b - a) / step)))
        t = np.linspace(0.0, 1.0, n + 1)[1:, None]
        seg = a + t * (b - a)
        seg[-1] = b
        out.append(seg)
    return np.concatenate(out, axis=0)


def smooth(result, method: str, *, grid: VoxelGrid | None = None) -> SmoothPath:
    """Apply the smoother named ``method`` (one of :data:`SMOOTHERS`).

    A flight through several stops -- a tour, or its ``flight`` Result, whose
    ``leg_ends`` say where each leg ends -- is smoothed leg by leg (:func:`smooth_tour`):
    every waypoint stays a point of the smoothed path.
    """
    if method not in SMOOTHERS:
        raise InvalidParameterError(
            f"smoothing must be one of {', '.join(SMOOTHERS)}, got {method!r}")
    return _SMOOTHER_OF[method](result, grid=grid)


#: method name (the ``--smooth`` value) -> smoother; ``"none"`` keeps the cell centres
_SMOOTHER_OF = {"none": cell_centres, "shortcut": shortcut, "spline": spline}
