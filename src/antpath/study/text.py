"""How the studies print numbers: one place for the formats of reports, claims and tables."""

from __future__ import annotations

import math

__all__ = ["fmt", "fmt_ms", "fmt_num", "fmt_p", "fmt_pct"]



def fmt_p(p) -> str:
    """A p-value as the claims quote it."""
    return "p n/a" if p is None else (f"p = {p:.2g}" if p >= 1e-4 else "p < 1e-4")


def fmt_pct(x) -> str:
    """A share as a whole percentage."""
    return "n/a" if x is None else f"{100 * x:.0f}%"


def fmt_num(x) -> str:
    """A number in its shortest form."""
    return "n/a" if x is None else f"{x:g}"


def fmt_ms(x) -> str:
    """Seconds as milliseconds."""
    return "n/a" if x is None else f"{1000 * x:.1f} ms"


def fmt(x, nd: int = 4) -> str:
    """A table cell: ``nd`` decimals for a float, a dash for a missing or non-finite value.

    Examples
    --------
    >>> fmt(1.23456), fmt(None), fmt(float("nan")), fmt(3)
    ('1.2346', '–', '–', '3')
    """
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    if isinstance(x, float):
        return f"{x:.{nd}f}"
    return str(x)
