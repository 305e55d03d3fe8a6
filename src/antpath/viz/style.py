"""The one look shared by every figure and view: colours of obstacles and paths."""

from __future__ import annotations

__all__ = ["COMPARE_FIGURES", "DEFAULT_FIGURE_FORMATS", "FIGURE_FORMATS", "OBSTACLE_COLOR",
           "OBSTACLE_EDGE_COLOR", "PATH_COLORS", "PLAN_FIGURES", "TOUR_FIGURES",
           "figure_files", "path_color"]

#: the formats a figure can be saved in, and those written unless others are asked for
FIGURE_FORMATS = ("png", "svg", "pdf")
DEFAULT_FIGURE_FORMATS = ("png", "svg")
#: the figures (file names without their format) a plan's and a tour's --plot folder and
#: a comparison's folder receive, so that an output named inside that folder is checked
#: against them before any work
PLAN_FIGURES = ("path3d", "top_view", "convergence")
TOUR_FIGURES = ("tour", "tour_convergence")
COMPARE_FIGURES = ("compare_paths", "compare_convergence")


def figure_files(stems, formats) -> list[str]:
    """The file names ``stem.format`` of every stem and format."""
    return [f"{s}.{f}" for s in stems for f in formats]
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
