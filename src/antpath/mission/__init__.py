"""Missions: the steps from a map to a flyable, validated flight, as library calls.

``antpath plan``, ``antpath tour`` and ``antpath compare`` are each one call here and its
printing; a program does the same without the command line::

    from antpath.mission import Endpoints, MissionOptions, plan_mission, export_mission
    m = plan_mission("lab", Endpoints(pair="case2"),
                     MissionOptions(uav_radius=0.2, smooth="shortcut", export="m.csv"))
    export_mission(m)

=============  ===================================================================
module         owns
=============  ===================================================================
``options``    :class:`MissionOptions` (shared by a path and a tour, checked when
               made) and :class:`Endpoints` (a path's start and goal, a pair or a
               Moving AI scenario)
``targets``    the output checks made before any work
``path``       :func:`plan_mission`: clearance, query, planner, validation,
               smoothing; :func:`clear_for_uav`, the clearance step both share
``tour``       :func:`fly_tour`: the same steps leg by leg; :func:`order_tsplib`
``compare``    :func:`compare_on_map`: several planners against the exact optimum
``record``     :class:`Mission` and its writers -- export, figures, the JSON record
=============  ===================================================================

Planning writes no file: the writers of :mod:`.record` do, from the Mission returned.
"""

from .compare import Comparison, compare_on_map
from .options import Endpoints, MissionOptions
from .path import DEFAULT_PLANNER, clear_for_uav, plan_mission
from .record import Mission, export_mission, write_figures, write_record
from .targets import check_targets
from .tour import fly_tour, order_tsplib, read_waypoints

__all__ = ["Comparison", "DEFAULT_PLANNER", "Endpoints", "Mission", "MissionOptions",
           "check_targets", "clear_for_uav", "compare_on_map", "export_mission", "fly_tour",
           "order_tsplib", "plan_mission", "read_waypoints", "write_figures",
           "write_record"]
