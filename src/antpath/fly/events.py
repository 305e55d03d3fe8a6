"""Scripted changes of the true map: the ``events.csv`` file of ``antpath fly``.

The file has the header ``step,x,y,z,state`` and one change a line: at step ``step`` (0 is
take-off, before the first sensing) the 0-based cell ``x,y,z`` of the true map becomes
``occupied`` or ``free``.  Blank lines are skipped.  A malformed line, a cell outside the
grid, a negative step or a change that would occupy the goal is refused, naming the file,
the line and the value.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import InvalidParameterError

__all__ = ["Event", "read_events", "HEADER"]

HEADER = "step,x,y,z,state"
STATES = ("occupied", "free")


@dataclass(frozen=True)
class Event:
    """At ``step`` the true map's ``cell`` becomes occupied (``occupied=True``) or free."""

    step: int
    cell: tuple[int, int, int]
    occupied: bool

    def to_dict(self) -> dict:
        return {"step": self.step, "cell": list(self.cell),
                "state": "occupied" if self.occupied else "free"}


def _line_event(text: str, where: str, shape, goal) -> Event:
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 5:
        raise InvalidParameterError(f"{where}: expected {HEADER}, got {text.strip()!r}")
    try:
        step, x, y, z = (int(p) for p in parts[:4])
    except ValueError:
        raise InvalidParameterError(f"{where}: step and cell must be whole numbers, got "
                                    f"{text.strip()!r}") from None
    if step < 0:
        raise InvalidParameterError(f"{where}: step {step} is negative")
    if parts[4] not in STATES:
        raise InvalidParameterError(f"{where}: state must be occupied or free, got "
                                    f"{parts[4]!r}")
    cell = (x, y, z)
    if not all(0 <= c < s for c, s in zip(cell, shape, strict=True)):
        dims = "x".join(map(str, shape))
        raise InvalidParameterError(f"{where}: cell {x},{y},{z} is outside the {dims} grid")
    if parts[4] == "occupied" and goal is not None and cell == tuple(goal):
        raise InvalidParameterError(f"{where}: cell {x},{y},{z} is the goal, which must "
                                    f"stay free")
    return Event(step, cell, parts[4] == "occupied")


def read_events(path, shape, *, goal=None) -> list[Event]:
    """The events of ``path``, in file order, checked against a grid of ``shape``.

    Raises
    ------
    InvalidParameterError
        On a missing or wrong header, a malformed line, a cell outside the grid, a negative
        step, or an event occupying ``goal``.
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidParameterError(f"--events {path}: cannot be read "
                                    f"({getattr(exc, 'strerror', None) or exc})") from None
    lines = text.splitlines()
    if not lines or lines[0].strip().replace(" ", "") != HEADER:
        got = lines[0].strip() if lines else ""
        raise InvalidParameterError(f"{path} line 1: the header must be {HEADER}, got {got!r}")
    events = []
    for n, line in enumerate(lines[1:], start=2):
        if line.strip():
            events.append(_line_event(line, f"{path} line {n}", shape, goal))
    return events
