"""Built-in scenes shipped with antpath (TOML files in ``antpath/scenes/``)."""

from __future__ import annotations

from functools import cache
from importlib import resources

from ..errors import MapFormatError

__all__ = ["names", "get", "describe"]


def names() -> list[str]:
    """Names of the built-in scenes."""
    files = resources.files("antpath.io").joinpath("scenes")
    return sorted(f.name[:-5] for f in files.iterdir() if f.name.endswith(".toml"))


@cache
def _text(name: str) -> str:
    return resources.files("antpath.io").joinpath("scenes", f"{name}.toml").read_text("utf-8")


def get(name: str):
    """The built-in scene ``name`` as a :class:`antpath.io.scene.Scene`."""
    from .scene import parse_scene

    if name not in names():
        raise MapFormatError(f"unknown scene {name!r}; built-in scenes: {', '.join(names())}")
    return parse_scene(_text(name), path=f"<scene {name}>", name=name)


def describe(name: str) -> str:
    """The first line of the scene's description."""
    text = get(name).description.strip()
    return text.splitlines()[0] if text else ""
