"""The ant colony: one engine (:mod:`.engine`), the rules it is composed of (:mod:`.rules`)
and the named variants built from them (:mod:`.presets`); the visibility table of eq. 4
(:mod:`.visibility`), the thread count of a run (:mod:`.threads`) and the coarse cost-to-go
guidance of the ``guided`` preset (:mod:`.guidance`).  Its hot loops
live in the private compiled module :mod:`antpath._kernels`."""

from .engine import FLAT_PARAMS, AntColony, resolve_seed
from .presets import PRESETS, preset, preset_names
from .rules import (
    COLONY_PARAMS,
    DEAD_END_POLICIES,
    DEPOSIT_MODELS,
    DEPOSITORS,
    OPTIONAL_RULES,
    RULES,
    Construction,
    GlobalUpdate,
    Guidance,
    LocalSearch,
    LocalUpdate,
    MaxMinBounds,
    Param,
    StopRule,
    Transition,
    flat_params,
)
from .visibility import eta_pow_table, visibility_table

__all__ = [
    "AntColony", "COLONY_PARAMS", "Construction", "DEAD_END_POLICIES", "DEPOSITORS",
    "DEPOSIT_MODELS", "FLAT_PARAMS", "GlobalUpdate", "Guidance", "LocalSearch", "LocalUpdate",
    "MaxMinBounds", "OPTIONAL_RULES", "PRESETS", "Param", "RULES", "StopRule", "Transition",
    "eta_pow_table", "flat_params", "preset", "preset_names", "resolve_seed",
    "visibility_table",
]
