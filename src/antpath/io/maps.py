"""One entry point for every map format: by file suffix, or a built-in scene name."""

from __future__ import annotations

from pathlib import Path

from .. import scenes
from ..errors import MapFormatError
from ..grid import VoxelGrid
from .movingai import read_3dmap, write_3dmap
from .npy import read_npy, write_npy
from .scene import Scene, read_scene, write_scene

__all__ = ["load_map", "load_scene", "register_format", "save_map"]  # and MAP_SUFFIXES

#: suffix -> (reader returning a Scene, writer(grid, path, scene))
_READERS = {
    ".toml": read_scene,
    ".3dmap": lambda p: Scene(read_3dmap(p)),
    ".npy": lambda p: Scene(read_npy(p)),
}
_WRITERS = {
    ".toml": lambda g, p, s: write_scene(g, p, description=s.description if s else "",
                                         pairs=s.pairs if s else None),
    ".3dmap": lambda g, p, s: write_3dmap(g, p),
    ".npy": lambda g, p, s: write_npy(g, p),
}


def __getattr__(name):
    if name == "MAP_SUFFIXES":  # computed on access: formats register after import
        return tuple(_READERS)
    raise AttributeError(name)


def register_format(suffix: str, reader=None, writer=None) -> None:
    """Add a map format: ``reader(path) -> Scene``, ``writer(grid, path, scene)``."""
    suffix = suffix.lower()
    if reader is not None:
        _READERS[suffix] = reader
    if writer is not None:
        _WRITERS[suffix] = writer


def load_scene(source) -> Scene:
    """Load a map file (by suffix) or a built-in scene (by name) as a :class:`Scene`."""
    text = str(source)
    if text in scenes.names():
        return scenes.get(text)
    path = Path(text)
    suffix = path.suffix.lower()
    if suffix not in _READERS:
        if not path.suffix and not path.exists():
            raise MapFormatError(f"unknown scene {text!r}; built-in scenes: "
                                 f"{', '.join(scenes.names())}")
        raise MapFormatError(f"unknown map format {path.suffix!r}; known: "
                             f"{', '.join(_READERS)}", path=text)
    return _READERS[suffix](path)


def load_map(source) -> VoxelGrid:
    """Load a map file (by suffix) or a built-in scene (by name) as a :class:`VoxelGrid`."""
    return load_scene(source).grid


def save_map(grid: VoxelGrid, path, *, scene: Scene | None = None) -> Path:
    """Write ``grid`` to ``path`` in the format its suffix names, whole or not at all."""
    suffix = Path(path).suffix.lower()
    if suffix not in _WRITERS:
        raise MapFormatError(f"cannot write format {Path(path).suffix!r}; writable: "
                             f"{', '.join(_WRITERS)}", path=str(path))
    return _WRITERS[suffix](grid, path, scene)
