"""Flying into the unknown: replanning while the map is discovered or changes.

:func:`fly` simulates one flight: the true map, what the UAV knows (:class:`KnownMap`),
its :class:`Sensor`, scripted :class:`Event` changes (:func:`read_events`) and a replanner
-- :class:`DStarLite` (incremental), :class:`RepeatedAStar` (from scratch) or a colony
preset (:class:`ColonyReplanner` with a repair rule: :class:`Restart`, :class:`Reset`
or :class:`Keep`).  It returns a
:class:`Flight` record, every step of which was checked on the true map.
"""

from .colony import (
    COLONY_PLANNERS,
    DEFAULT_REPAIR,
    REPAIRS,
    ColonyReplanner,
    Keep,
    Repair,
    Reset,
    Restart,
    repair_rule,
)
from .events import Event, read_events
from .flight import FLY_PLANNERS, REPLAN_RULES, STATUSES, Flight, fly
from .known import UNKNOWN_RULES, KnownMap, check_prior, load_prior
from .replan import DStarLite, Plan, RepeatedAStar
from .sensor import Sensor

__all__ = ["COLONY_PLANNERS", "DEFAULT_REPAIR", "FLY_PLANNERS", "REPAIRS", "REPLAN_RULES",
           "STATUSES", "UNKNOWN_RULES", "ColonyReplanner", "DStarLite", "Event", "Flight", "Keep",
           "KnownMap", "Plan",
           "Repair", "RepeatedAStar", "Reset", "Restart", "Sensor", "check_prior", "fly",
           "load_prior", "read_events", "repair_rule"]
