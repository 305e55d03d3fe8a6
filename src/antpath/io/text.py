"""Text inputs read with a size limit: a device that never ends (``/dev/zero``) is cut.

Every text file a command reads besides a map -- waypoints, TSPLIB instances, study specs
-- goes through :func:`read_text_limited`: it reads in chunks and stops one byte past the
limit, so memory never grows past it, and it reads a FIFO or a process substitution
(``--waypoints <(…)``) like a file (it waits for the writer, as ``cat`` does).  A text
map (and a waypoint file read back) is read whole by :func:`read_text_file`.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import MapFormatError

__all__ = ["read_text_file", "read_text_limited", "size_text"]

_CHUNK = 1 << 20


def size_text(n: int) -> str:
    """``64 MiB``-style size."""
    for unit, scale in (("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= scale and n % scale == 0:
            return f"{n // scale} {unit}"
    return f"{n} bytes"


def read_text_limited(path, *, limit: int, what: str) -> str:
    """The UTF-8 text of ``path``, at most ``limit`` bytes.

    Raises
    ------
    MapFormatError
        The file cannot be read, is larger than ``limit`` (the message names the limit),
        or is not UTF-8 text -- in one line naming the file.
    """
    p = Path(path)
    chunks: list[bytes] = []
    size = 0
    try:
        with open(p, "rb") as fh:
            while size <= limit:
                chunk = fh.read(min(_CHUNK, limit + 1 - size))
                if not chunk:
                    break
                chunks.append(chunk)
                size += len(chunk)
    except OSError as exc:
        raise MapFormatError(f"cannot read the {what} ({exc.strerror or exc})",
                             path=str(p)) from None
    if size > limit:
        raise MapFormatError(f"larger than {size_text(limit)}, the limit for {what}",
                             path=str(p))
    data = b"".join(chunks)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise MapFormatError(f"not UTF-8 text (byte {exc.start} is 0x{data[exc.start]:02x})",
                             path=str(p), line=line) from None


def read_text_file(path) -> str:
    """The UTF-8 text of a map file, read whole; a missing, unreadable or binary file is a
    one-line MapFormatError naming it."""
    path = Path(path)
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise MapFormatError("no such file", path=str(path)) from None
    except IsADirectoryError:
        raise MapFormatError("is a folder, not a file", path=str(path)) from None
    except UnicodeDecodeError:
        raise MapFormatError("not a text file", path=str(path)) from None
    except OSError as exc:
        raise MapFormatError(f"cannot read: {exc.strerror}", path=str(path)) from None
