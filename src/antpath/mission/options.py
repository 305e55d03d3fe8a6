"""What a mission is asked to do: :class:`MissionOptions`, shared by a path and a tour, and
:class:`Endpoints`, a path's start and goal as a user names them.

Both are frozen and checked when made, with errors that name the command-line flag of the
option at fault (the CLI shows them as they are).  An option left ``None`` was not given:
a mission tells "not given" from "given as the default" where that matters -- a Moving AI
scenario sets the rules it runs under unless the user gave others, and an option that
modifies another (``home`` modifies ``export``) is refused without it.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, replace

from ..cost import CLIMB_MODES, CostModel
from ..errors import InvalidParameterError
from ..export import FIRMWARE_TYPES, GeoReference
from ..inflate import MEASURES
from ..io.maps import UNKNOWN_MODES
from ..problem import CORNER_RULES
from ..smoothing import SMOOTHERS
from ..viz.style import DEFAULT_FIGURE_FORMATS, FIGURE_FORMATS

__all__ = ["Endpoints", "MissionOptions"]

#: a path-like option: a file name, ``"-"`` for stdout (``out`` only), or None
Target = str | os.PathLike | None


def _choice(name: str, value, choices, *, optional: bool = True) -> None:
    if (value is None and optional) or value in choices:
        return
    raise InvalidParameterError(f"{name} must be one of {', '.join(choices)}, got {value!r}")


def _number(name: str, value, *, minimum: float | None = 0.0, strict: bool = False,
            optional: bool = False) -> None:
    if value is None and optional:
        return
    ok = isinstance(value, int | float) and not isinstance(value, bool) \
        and math.isfinite(value)
    if ok and minimum is not None:
        ok = value > minimum if strict else value >= minimum
    if not ok:
        bound = "" if minimum is None else f" {'>' if strict else '>='} {minimum:g}"
        raise InvalidParameterError(f"{name} must be a finite number{bound}, got {value!r}")


@dataclass(frozen=True, kw_only=True)
class MissionOptions:
    """How a mission is flown and what it hands out (``antpath plan`` and ``antpath tour``).

    Parameters
    ----------
    corner : {"strict", "loose"}, optional
        The corner rule; default strict.
    climb_weight : float, optional
        k in W = L + k·h (paper eq. 10); default 1 (0 under a Moving AI scenario's rules).
    climb : {"ascent", "abs"}
        The climb height h: total ascent or total |Δz|.
    uav_radius, margin : float
        Obstacles are inflated by their sum, the clearance (metres; 0: no inflation).
    clearance_measure : {"centre", "cell"}, optional
        What keeps the clearance; default centre.  Needs a clearance above 0.
    smooth : {"none", "shortcut", "spline"}
        The flyable path: the cell centres, line-of-sight shortcuts, or a spline.
    export : path, optional
        The waypoint file to write (``.csv``, ``.npy``, ``.plan``, ``.waypoints``).
    home : GeoReference, optional
        The map origin on Earth (a ``.plan``/``.waypoints`` export needs it).  Needs
        ``export``; so do ``heading_deg`` and ``firmware``.
    heading_deg : float, optional
        Bearing of the map's +x axis; default 0.
    firmware : {"generic", "ardupilot", "px4"}, optional
        ``firmwareType`` of a ``.plan``; default px4.
    out : path or "-", optional
        The JSON record (``-``: stdout).
    plot : folder, optional
        Figures are written there, in ``plot_formats`` (default png, svg; needs ``plot``).
    html : path, optional
        An interactive 3D view.
    resolution : float, optional
        Cell size to voxelise an OctoMap or a point cloud; ``unknown``: what OctoMap space no
        leaf covers is (free or occupied).

    Raises
    ------
    InvalidParameterError
        A value out of its domain, or a modifier without what it modifies.
    """

    corner: str | None = None
    climb_weight: float | None = None
    climb: str = "ascent"
    uav_radius: float = 0.0
    margin: float = 0.0
    clearance_measure: str | None = None
    smooth: str = "none"
    export: Target = None
    home: GeoReference | None = None
    heading_deg: float | None = None
    firmware: str | None = None
    out: Target = None
    plot: Target = None
    plot_formats: tuple[str, ...] | None = None
    html: Target = None
    resolution: float | None = None
    unknown: str = "free"

    def __post_init__(self):
        _choice("corner", self.corner, CORNER_RULES)
        _number("climb_weight", self.climb_weight, optional=True)
        _choice("climb", self.climb, CLIMB_MODES, optional=False)
        _number("uav_radius", self.uav_radius)
        _number("margin", self.margin)
        _choice("clearance_measure", self.clearance_measure, MEASURES)
        _choice("smooth", self.smooth, SMOOTHERS, optional=False)
        if self.home is not None and not isinstance(self.home, GeoReference):
            raise InvalidParameterError(f"home must be a GeoReference, got {self.home!r}")
        _number("heading_deg", self.heading_deg, minimum=None, optional=True)
        _choice("firmware", self.firmware, tuple(FIRMWARE_TYPES))
        for f in self.plot_formats or ():
            _choice("plot_formats", f, FIGURE_FORMATS, optional=False)
        _number("resolution", self.resolution, strict=True, optional=True)
        _choice("unknown", self.unknown, UNKNOWN_MODES, optional=False)
        self._check_modifiers()

    def _check_modifiers(self) -> None:
        """An option that modifies another is refused when that other one is off."""
        rules = (("--home", self.home, self.export, "--export"),
                 ("--heading", self.heading_deg, self.export, "--export"),
                 ("--firmware", self.firmware, self.export, "--export"),
                 ("--plot-formats", self.plot_formats, self.plot, "--plot"),
                 ("--clearance-measure", self.clearance_measure, self.clearance > 0,
                  "--uav-radius (or --margin) above 0"))
        for flag, given, base, needs in rules:
            if given is not None and not base:
                raise InvalidParameterError(f"{flag} needs {needs}")

    # ---------------------------------------------------------------- what is in force
    @property
    def clearance(self) -> float:
        """The UAV's radius plus the margin: how far obstacles grow (metres)."""
        return self.uav_radius + self.margin

    @property
    def measure(self) -> str:
        return self.clearance_measure or "centre"

    @property
    def corner_rule(self) -> str:
        return self.corner or "strict"

    @property
    def cost(self) -> CostModel:
        """W = L + k·h under these options (k = 1 unless given)."""
        k = 1.0 if self.climb_weight is None else self.climb_weight
        return CostModel(climb_weight=k, climb=self.climb)

    @property
    def geo(self) -> GeoReference | None:
        """Where the exported mission sits on Earth: ``home`` turned by ``heading_deg``."""
        if self.home is None:
            return None
        return replace(self.home, heading_deg=self.heading_deg or 0.0)

    @property
    def firmware_type(self) -> str:
        return self.firmware or "px4"

    @property
    def figure_formats(self) -> tuple[str, ...]:
        return tuple(self.plot_formats or DEFAULT_FIGURE_FORMATS)

    def under_movingai_rules(self) -> MissionOptions:
        """These options under a Moving AI scenario's rules (strict corners, climb weight
        0); refused when the user gave other rules."""
        for flag, value, rule in (("--climb-weight", self.climb_weight, 0.0),
                                  ("--corner", self.corner, "strict")):
            if value is not None and value != rule:
                raise InvalidParameterError(
                    f"{flag} {value} differs from the Moving AI rules (--corner strict, "
                    f"--climb-weight 0) --scen runs under")
        return replace(self, climb_weight=0.0, corner="strict")


@dataclass(frozen=True, kw_only=True)
class Endpoints:
    """A path's start and goal as a user names them: 0-based cells, the paper's 1-based
    cell numbers, a pair named in the scene (the others replace its ends), or the
    ``line``-th (0-based) scenario of a Moving AI ``.3dscen`` file ``scen``."""

    start: tuple[int, int, int] | None = None
    goal: tuple[int, int, int] | None = None
    start_cell: int | None = None
    goal_cell: int | None = None
    pair: str | None = None
    scen: str | os.PathLike | None = None
    line: int | None = None

    @property
    def is_scenario(self) -> bool:
        return self.scen is not None or self.line is not None

    def resolve(self, scene, *, map_source, command: str) -> tuple[tuple, tuple]:
        """Start and goal in ``scene`` from ``pair`` and the cells (the cells win);
        ``command`` names who asks in the error for a missing end."""
        grid = scene.grid
        start = goal = None
        if self.pair:
            if self.pair not in scene.pairs:
                known = ", ".join(scene.pairs) or "none"
                raise InvalidParameterError(f"no pair {self.pair!r} in map {map_source!r} "
                                            f"(pairs: {known})")
            start, goal = scene.pairs[self.pair]
        if self.start is not None:
            start = self.start
        elif self.start_cell is not None:
            start = grid.number_to_cell(self.start_cell)
        if self.goal is not None:
            goal = self.goal
        elif self.goal_cell is not None:
            goal = grid.number_to_cell(self.goal_cell)
        if start is None or goal is None:
            missing = "start" if start is None else "goal"
            raise InvalidParameterError(
                f"antpath {command}: a {missing} is needed: --{missing} X,Y,Z, "
                f"--{missing}-cell G or --pair NAME")
        return start, goal

    def scenario(self, options: MissionOptions):
        """``(scenario, options)``: the Moving AI scenario named by ``scen`` and ``line``
        (the file is read) and ``options`` under its rules
        (:meth:`MissionOptions.under_movingai_rules`)."""
        from ..io.movingai import load_scenarios

        if self.scen is None or self.line is None:
            raise InvalidParameterError("--scen and --line go together: --scen FILE.3dscen "
                                        "--line N")
        clash = [f for f, v in (("--start", self.start), ("--start-cell", self.start_cell),
                                ("--goal", self.goal), ("--goal-cell", self.goal_cell),
                                ("--pair", self.pair)) if v is not None]
        if clash:
            raise InvalidParameterError(f"{clash[0]} cannot be combined with --scen: the "
                                        f"scenario gives the start and goal")
        options = options.under_movingai_rules()
        scens = load_scenarios(self.scen)
        if not 0 <= self.line < len(scens):
            raise InvalidParameterError(f"--line {self.line}: {self.scen} has scenarios "
                                        f"0..{len(scens) - 1}")
        return scens[self.line], options
