"""The one look shared by every figure and view: colours of obstacles and paths."""

from __future__ import annotations

__all__ = ["DEFAULT_FIGURE_FORMATS", "FIGURE_FORMATS", "OBSTACLE_COLOR", "OBSTACLE_EDGE_COLOR",
           "PATH_COLORS", "path_color"]

#: the formats a figure can be saved in, and those written unless others are asked for
FIGURE_FORMATS = ("png", "svg", "pdf")
DEFAULT_FIGURE_FORMATS = ("png", "svg")
#: the paper draws its obstacles yellow (its Fig. 2)
OBSTACLE_COLOR = "#e8c547"
OBSTACLE_EDGE_COLOR = "#9a7d1e"
#: one colour per path, in order; the 9th path takes the 1st colour again
PATH_COLORS = ("#1f5fbf", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf",
               "#8c564b", "#e377c2")


def path_color(i: int) -> str:
    """The colour of the ``i``-th path of a figure.

    Examples
    --------
    >>> path_color(0) == path_color(len(PATH_COLORS))
    True
    """
    return PATH_COLORS[i % len(PATH_COLORS)]
