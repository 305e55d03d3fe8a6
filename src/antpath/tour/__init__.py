"""Inspection tours: one flight through many waypoints, in the best order.

==============  ===================================================================
module          owns
==============  ===================================================================
``legs``        the leg-cost matrix (Dijkstra rows, A* per pair, or candidate legs
                made exact when a tour flies them) and the flown legs' A* paths
``leg_search``  the leg searches on threads, a slice at a time (time limit, stop)
``heldkarp``    the exact order for small tours (and brute force, its yardstick)
``colony``      the ordering ant colony (ACS / MAX-MIN from the path colony's rules)
                with 2-opt / Or-opt / segment exchange on every ant's tour
``order``       open / closed / fixed-start tours reduced to one closed tour, the
                choice between Held-Karp and the colony
``ordering``    :class:`Ordering`, the record of a visiting order (every method's)
``api``         :func:`plan_tour`, :class:`TourResult` (its flight a Result),
                :func:`validate_tour`, :func:`smooth_tour` (leg by leg)
==============  ===================================================================
"""

from ..smoothing import smooth_tour
from .api import TourResult, plan_tour, validate_tour
from .colony import TOUR_PRESETS, TourColony
from .heldkarp import brute_force, held_karp
from .legs import LegMatrix, leg_matrix
from .order import solve_order
from .ordering import Ordering

__all__ = ["LegMatrix", "Ordering", "TOUR_PRESETS", "TourColony", "TourResult",
           "brute_force", "held_karp", "leg_matrix", "plan_tour", "smooth_tour",
           "solve_order", "validate_tour"]
