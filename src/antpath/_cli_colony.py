"""Colony options of ``antpath plan``: ``--planner aco --preset NAME`` and every parameter."""

from __future__ import annotations

from . import cli
from .aco_rules import DEAD_END_POLICIES, DEPOSIT_MODELS, DEPOSITORS
from .errors import InvalidParameterError
from .presets import preset_names

#: flag dest -> (flag, type, help)
_FLAGS = {
    "ants": ("--ants", cli.positive_int, "number of ants m (Table 1: 31)"),
    "iterations": ("--iterations", cli.positive_int, "iterations M (Table 1: 50)"),
    "alpha": ("--alpha", cli.nonneg_float, "pheromone weight alpha (eq. 4)"),
    "beta": ("--beta", cli.nonneg_float, "visibility weight beta (eq. 4)"),
    "rho": ("--rho", cli.positive_float, "pheromone persistence rho in (0, 1) (eq. 7)"),
    "q": ("--q", cli.positive_float, "deposit constant Q (eq. 9)"),
    "q0": ("--q0", cli.nonneg_float, "probability of the greedy choice q0 in [0, 1] (eq. 5)"),
    "xi": ("--xi", cli.positive_float, "local update coefficient xi (eq. 6); turns it on"),
    "tau0": ("--tau0", cli.positive_float, "initial pheromone without MAX-MIN bounds"),
    "p_best": ("--p-best", cli.positive_float, "MAX-MIN p_best for tau_min"),
    "branching": ("--branching", cli.positive_float,
                  "MAX-MIN mean number of choices per move, for tau_min (default 5)"),
    "local_tau0": ("--local-tau0", cli.positive_float,
                   "the value eq. 6 pulls crossed edges towards; turns the local update on"),
    "reinit_after": ("--reinit-after", cli.positive_int,
                     "reset pheromone after N iterations without improvement (MAX-MIN)"),
    "max_steps": ("--max-steps", cli.positive_int, "step cap of one ant"),
    "patience": ("--patience", cli.positive_int, "stop after N iterations without improvement"),
    "time_limit": ("--time-limit", cli.positive_float, "stop after this many seconds"),
    "target_cost": ("--target-cost", cli.nonneg_float, "stop once the best W is this low"),
    "local_search_radius": ("--local-search", cli.nonneg_int,
                            "exact re-optimisation of the iteration-best in a corridor of "
                            "radius N cells (beyond the paper)"),
}
_CHOICES = {
    "deposit": ("--deposit", DEPOSIT_MODELS, "deposit model (Dorigo)"),
    "depositors": ("--depositors", DEPOSITORS, "which ants deposit"),
    "dead_end": ("--dead-end", DEAD_END_POLICIES, "what an ant does at a dead end"),
}


def _add_options(plan):
    g = plan.add_argument_group("ant colony (with --planner aco or a preset name)")
    g.add_argument("--preset", choices=preset_names(), default=None,
                   help="colony preset for --planner aco (default paper)")
    for dest, (flag, typ, text) in _FLAGS.items():
        g.add_argument(flag, dest=f"aco_{dest}", type=typ, default=None, metavar="V", help=text)
    for dest, (flag, choices, text) in _CHOICES.items():
        g.add_argument(flag, dest=f"aco_{dest}", choices=choices, default=None, help=text)
    g.add_argument("--bounds", dest="aco_bounds", action="store_true", default=None,
                   help="turn MAX-MIN bounds on")
    g.add_argument("--no-bounds", dest="aco_bounds", action="store_false",
                   help="turn MAX-MIN bounds off")
    g.add_argument("--no-local-update", dest="aco_local_update", action="store_false",
                   default=None, help="turn the local update (eq. 6) off")


def _params(args, name):
    given = {k[4:]: v for k, v in vars(args).items()
             if k.startswith("aco_") and v is not None}
    # ranges are checked by the rule objects themselves when the colony is built
    colony = name == "aco" or name in preset_names()
    if not colony:
        if given or args.preset:
            flags = ", ".join(sorted(_flag(k) for k in given)) or "--preset"
            raise InvalidParameterError(f"{flags}: colony options need --planner aco or a "
                                        f"colony preset, not {name!r}")
        return {}
    if args.preset and name != "aco":
        raise InvalidParameterError(f"--preset needs --planner aco, not {name!r}")
    if name == "aco":
        given["preset_name"] = args.preset or "paper"
    return given


def _flag(dest):
    if dest in _FLAGS:
        return _FLAGS[dest][0]
    if dest in _CHOICES:
        return _CHOICES[dest][0]
    return "--" + dest.replace("_", "-")


cli.PLAN_OPTION_HOOKS.append(_add_options)
cli.PLAN_PLANNER_PARAMS.append(_params)
