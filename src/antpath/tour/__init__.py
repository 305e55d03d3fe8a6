"""Inspection tours: one flight through many waypoints, in the best order (issue 12).

==============  ===================================================================
module          owns
==============  ===================================================================
``legs``        the leg-cost matrix (Dijkstra rows, A* per pair, or candidate legs
                made exact when a tour flies them) and the flown legs' A* paths
``leg_search``  the leg searches on threads, a slice at a time (time limit, stop)
``heldkarp``    the exact order for small tours (and brute force, its yardstick)
``colony``      the ordering ant colony (ACS / MAX-MIN from the path colony's rules)
                with 2-opt / Or-opt on every ant's tour
``order``       open / closed / fixed-start tours reduced to one closed tour, the
                choice between Held-Karp and the colony
``api``         :func:`plan_tour`, :class:`TourResult`, :func:`validate_tour`
==============  ===================================================================
"""

from .api import TourResult, plan_tour, validate_tour
from .colony import TOUR_PRESETS, OrderResult, TourColony
from .heldkarp import brute_force, held_karp
from .legs import LegMatrix, leg_matrix
from .order import Ordering, solve_order

__all__ = ["LegMatrix", "OrderResult", "Ordering", "TOUR_PRESETS", "TourColony", "TourResult",
           "brute_force", "held_karp", "leg_matrix", "plan_tour", "solve_order",
           "validate_tour"]
