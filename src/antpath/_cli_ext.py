"""Modules that extend the CLI.  Each registers its options, hooks and commands on import
through :mod:`antpath.cli` (``PLAN_OPTION_HOOKS``, ``PLAN_PLANNER_PARAMS``,
``PLAN_RESULT_HOOKS``, ``register_command``), which keeps ``cli.py`` a thin layer."""

from . import _cli_colony, _cli_mission, _cli_report  # noqa: F401
