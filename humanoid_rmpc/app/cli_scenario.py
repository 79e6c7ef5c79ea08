"""The CLI's scenario selection and reference: ``run NAME|PATH --set/--seed/--duration``,
``humanoid-rmpc list`` and ``humanoid-rmpc fields``.

Kept apart from :mod:`humanoid_rmpc.app.cli` (which wires the subcommands): a scenario is chosen
here exactly as :func:`humanoid_rmpc.api.load` chooses it.
"""

from __future__ import annotations

import argparse

from humanoid_rmpc.scenario.schema import Scenario

SEED_HELP = (
    "seed every random disturbance phase (phase i of [[disturbance]] gets SEED + i) and the "
    "plant (plant.seed = SEED); applied after --set"
)


def add_scenario_argument(parser: argparse.ArgumentParser, nargs: str | None = None) -> None:
    kwargs = {"nargs": nargs} if nargs else {}
    parser.add_argument(
        "scenario",
        metavar="SCENARIO",
        help="a scenario file, or the name of a shipped one (humanoid-rmpc list)",
        **kwargs,
    )


def add_override_options(parser: argparse.ArgumentParser) -> None:
    """``--set key.path=value`` (repeatable), ``--seed``, ``--duration``."""
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a field before validation, e.g. uncertainty.push_max_n=30 or "
        "disturbance[0].seed=4 (repeatable; docs/scenarios.md lists the fields)",
    )
    parser.add_argument("--seed", type=int, help=SEED_HELP)
    parser.add_argument(
        "--duration", type=float, metavar="SECONDS", help="override duration_s; after --set"
    )


def scenario_from_args(args: argparse.Namespace) -> Scenario:
    """The validated scenario of ``run``'s arguments (name or path, overrides, scheme, plant)."""
    from humanoid_rmpc.api import load

    return load(
        args.scenario,
        args.set,
        seed=args.seed,
        duration=args.duration,
        scheme=args.scheme,
        plant=args.plant,
    )


def list_scenarios(args: argparse.Namespace) -> int:
    """``humanoid-rmpc list``: every shipped scenario with its description."""
    from humanoid_rmpc.scenario.library import shipped

    scenarios = shipped()
    width = max(len(s.name) for s in scenarios)
    for s in scenarios:
        print(f"{s.name:{width}}  {s.description}")
    return 0


def print_fields(args: argparse.Namespace) -> int:
    """``humanoid-rmpc fields``: the scenario reference (docs/scenarios.md), from the schema."""
    from humanoid_rmpc.scenario.reference import reference_markdown

    print(reference_markdown(), end="")
    return 0


def add_reference_commands(sub) -> None:
    sub.add_parser("list", help="list the shipped scenarios with their descriptions")
    sub.add_parser("fields", help="print the scenario reference (every field, docs/scenarios.md)")


REFERENCE_COMMANDS = {"list": list_scenarios, "fields": print_fields}
