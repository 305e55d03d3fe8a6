"""The small exception tree of antpath.

Only bad input raises; a search that finds nothing is a :class:`~antpath.result.Result`
status, not an exception.  Every exception here carries a message that is fit to be
printed as the single line the CLI shows the user.
"""

from __future__ import annotations

import re

__all__ = ["AntpathError", "ExecutorLost", "MapFormatError", "InvalidProblemError",
           "InvalidParameterError", "plain_message"]


def plain_message(exc: BaseException, *, limit: int = 120) -> str:
    """What went wrong in ``exc`` as one short line fit for a user: its first line, with
    Python object reprs (``<ast.Name object at 0x...>``) replaced by "a value", cut at
    ``limit`` characters.  A RecursionError says the input is nested too deeply."""
    if isinstance(exc, RecursionError):
        return "it is nested too deeply"
    try:
        text = str(exc)
    except Exception:  # noqa: BLE001 - a str() that fails says nothing useful
        text = ""
    text = re.sub(r"<[^<>]* at 0x[0-9a-fA-F]+>", "a value", text)
    text = " ".join(text.split()) or type(exc).__name__
    return text if len(text) <= limit else text[:limit - 3] + "..."


class AntpathError(ValueError):
    """Base class of every error antpath raises on bad input."""


class MapFormatError(AntpathError):
    """A map or scene file is missing or malformed.

    Parameters
    ----------
    message : str
        What is wrong.
    path : str, optional
        The file the problem was found in.
    line : int, optional
        1-based line number in that file, when known.
    """

    def __init__(self, message: str, *, path: str | None = None, line: int | None = None):
        self.path = path
        self.line = line
        where = ""
        if path is not None:
            where = f"{path}"
            if line is not None:
                where += f", line {line}"
            where += ": "
        super().__init__(where + message)


class InvalidProblemError(AntpathError):
    """The query is impossible as stated: a start or goal outside the grid or in an obstacle."""


class InvalidParameterError(AntpathError):
    """A parameter is out of its domain (negative, NaN, unknown name, ...)."""


class ExecutorLost(RuntimeError):
    """The executor of a study was lost mid-run (a Dask scheduler stopped, every worker
    holding a map gone): not bad input, and no task's fault.  The message says what was
    lost in one line; every batch finished before it was handed over (a study keeps it,
    and a rerun resumes)."""
