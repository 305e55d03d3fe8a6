"""A mission's record and the files it hands out.

:class:`Mission` is what :func:`~antpath.mission.plan_mission` and
:func:`~antpath.mission.fly_tour` return: the flight as a :class:`~antpath.result.Result`
(a tour's flight, or the planner's path), the options in force, and what the pipeline's
own steps did (the inflation, the flyable waypoints, a Moving AI line's listed optimum).
Nothing is written while a mission is planned; the writers here do it afterwards, each
file whole or not at all: :func:`export_mission` (the waypoint file),
:func:`write_figures` (the figures and the interactive view) and :func:`write_record`
(the JSON record, ``docs/record.md`` and ``docs/tour.md``).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import InvalidParameterError
from ..export import export_waypoints
from ..io.atomic import write_text_atomic
from ..result import Result, to_json
from ..smoothing import SmoothPath
from .options import MissionOptions

if TYPE_CHECKING:  # the tour's record, for the annotations only
    from ..io.movingai import Scenario
    from ..tour.api import TourResult

__all__ = ["Mission", "export_mission", "write_figures", "write_record"]


@dataclass(frozen=True, kw_only=True)
class Mission:
    """One planned mission: a path between two cells, or a tour through many.

    Attributes
    ----------
    flight : Result
        The flight: the planner's result, or a tour's ``flight``.
    options : MissionOptions
        The options in force (a Moving AI scenario's rules applied).
    map_source : str
        The map as the user named it (recorded).
    inflation : dict, optional
        What the UAV's clearance did (radius, margin, measure, cells blocked).
    flyable : SmoothPath, optional
        The waypoints a flight stack gets -- smoothed as ``options.smooth`` says -- when
        there is a path (a tour computes them only to smooth or export).
    scenario : Scenario, optional
        The Moving AI scenario a path was planned for (its listed optimum).
    tour : TourResult, optional
        The tour, for a tour mission: order, legs, stops.
    """

    flight: Result
    options: MissionOptions
    map_source: str
    inflation: dict | None = None
    flyable: SmoothPath | None = None
    scenario: Scenario | None = None
    tour: TourResult | None = None

    @property
    def solved(self) -> bool:
        return self.flight.solved

    def record(self) -> dict[str, Any]:
        """The JSON record: the flight's (or the tour's) own data, with what the pipeline
        did under ``stats`` -- ``map_source``; ``inflation`` and ``smoothing`` when they ran.
        """
        smoothing = None
        if self.flyable is not None and self.options.smooth != "none":
            if self.tour is None:
                smoothing = self.flyable.to_dict()
            else:
                smoothing = {**tour_smoothing(self.flyable),
                             "waypoints_m": self.flyable.waypoints_m.tolist()}
        record = self.flight.to_dict() if self.tour is None else self.tour.to_dict()
        stats = dict(record["stats"])
        stats["map_source"] = str(self.map_source)
        if self.inflation is not None:
            stats["inflation"] = self.inflation
        if smoothing is not None:
            stats["smoothing"] = smoothing
        record["stats"] = stats
        return record


def tour_smoothing(flyable: SmoothPath) -> dict[str, Any]:
    """A tour's smoothing as its record states it (``docs/tour.md``)."""
    f = flyable
    return {"method": f.method, "waypoints": len(f.waypoints_m), "length": f.length,
            "climb": f.climb, "cost": f.cost, "length_before": f.length_before,
            "climb_before": f.climb_before, "cost_before": f.cost_before}


def export_mission(mission: Mission) -> Path:
    """Write the flyable waypoints to ``options.export`` (format by suffix)."""
    o = mission.options
    if mission.flyable is None:
        raise InvalidParameterError("a mission without a path has no waypoints to export")
    return export_waypoints(mission.flyable, o.export, geo=o.geo, firmware=o.firmware_type)


def write_figures(mission: Mission, *,
                  progress: Callable[[int, int], None] | None = None) -> list[Path]:
    """The figures into ``options.plot`` and the interactive view into ``options.html``
    (each when asked for); returns the files written.  ``progress(done, total)`` follows
    a tour's figures."""
    o, flight, written = mission.options, mission.flight, []
    tour = mission.tour
    labels = None if tour is None else stop_labels(tour)
    if o.plot and tour is None:
        from ..viz.plot import save_result_figures
        written += save_result_figures(flight, o.plot, formats=o.figure_formats)
    elif o.plot:
        from ..viz.tour_plots import save_tour_figures
        written += save_tour_figures(flight, tour.stops, labels, o.plot,
                                     formats=o.figure_formats, progress=progress)
    if o.html:
        from ..viz.view3d import scene_figure, write_html
        if tour is None:
            fig = scene_figure(flight.problem.grid, [flight])
        else:
            fig = scene_figure(flight.problem.grid, [flight], labels=["tour"],
                               stops=tour.stops, stop_labels=labels)
        written.append(write_html(fig, o.html))
    return written


def stop_labels(tour: TourResult) -> list[str]:
    """``k: wp i`` for each stop of a tour in flying order (``start`` first when fixed)."""
    names = [f"wp {i}" for i in tour.order]
    if tour.start is not None:
        names = ["start", *names]
    labels = [f"{k}: {n}" for k, n in enumerate(names)]
    if tour.closed and len(labels) > 1:
        labels.append("")  # back at the first stop, already labelled
    return labels


def write_record(record: dict, out) -> Path | None:
    """The JSON record to ``out``: a file written whole or not at all (its path is
    returned), or stdout for ``-``."""
    if str(out) == "-":
        sys.stdout.write(to_json(record).rstrip("\n") + "\n")
        return None
    return write_text_atomic(out, to_json(record))
