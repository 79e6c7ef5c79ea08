"""The scenario file (TOML): every parameter of a run, with types, units, defaults and ranges.

A scenario names the robot (``robot.model``) and its LIPM constants (Table I; by default the
model's), the rates, the MPC scheme and weights of (28), the uncertainty sets W and 𝒩, the
footstep plan, the disturbance schedule and the plant.
Units are part of the key names (``_s``, ``_m``, ``_kg``, ``_n``). Each table is declared once,
in :mod:`humanoid_rmpc.scenario.sections` (``docs/scenarios.md`` is generated from them); this
module reads a file, ties the tables together and checks the rules that span several of them.
See ``scenarios/*.toml``.
"""

from __future__ import annotations

import os
import stat
import tomllib
from collections.abc import Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from humanoid_rmpc.errors import ScenarioError
from humanoid_rmpc.scenario.fields import Table, check_multiple
from humanoid_rmpc.scenario.overrides import Path as OverridePath
from humanoid_rmpc.scenario.overrides import apply_overrides, path_name, seed_overrides
from humanoid_rmpc.scenario.sections import disturbance, mpc, plan, plant, robot, timing
from humanoid_rmpc.scenario.sections import uncertainty as uncertainty_section
from humanoid_rmpc.scenario.sections.disturbance import DISTURBANCE_KINDS, DisturbancePhase
from humanoid_rmpc.scenario.sections.mpc import SCHEMES, SOLVERS, MpcParams
from humanoid_rmpc.scenario.sections.plan import SUPPORTS, DesiredOverride, Phase, PlanParams
from humanoid_rmpc.scenario.sections.plant import PLANTS, PlantParams
from humanoid_rmpc.scenario.sections.robot import RobotParams
from humanoid_rmpc.scenario.sections.timing import Timing
from humanoid_rmpc.scenario.sections.uncertainty import Uncertainty
from humanoid_rmpc.scenario.spec import DURATION_MAX, Section, Spec, number, spec_of, string

__all__ = [
    "DISTURBANCE_KINDS",
    "PLANTS",
    "SCHEMES",
    "SOLVERS",
    "SUPPORTS",
    "DesiredOverride",
    "DisturbancePhase",
    "MpcParams",
    "Phase",
    "PlanParams",
    "PlantParams",
    "RobotParams",
    "Scenario",
    "Timing",
    "Uncertainty",
    "load_scenario",
    "parse_scenario",
    "read_scenario_data",
]

FILE_SIZE_LIMIT = 1 << 20  # [bytes] a scenario is a few kB; a 1 MiB file is not one
NESTING_LIMIT = 8  # tables/arrays deep; a scenario needs 4 (disturbance → [i] → force_n → [j])


@dataclass(frozen=True)
class Scenario:
    name: str = string(
        "name", default_text="the file's name", meaning="the run's name in summaries and titles"
    )
    description: str = string("description", meaning="one line: what the scenario shows")
    duration: float = number(
        "duration_s",
        unit="s",
        low=0.0,
        high=DURATION_MAX,
        low_open=True,
        meaning="length of the run, a multiple of the MPC period T",
        why="bounds a run's work: 600 s of full body is ~1.5 min of CPU here",
    )
    robot: RobotParams = RobotParams()
    timing: Timing = Timing()
    mpc: MpcParams = MpcParams()
    uncertainty: Uncertainty = Uncertainty()
    plan: PlanParams = PlanParams()
    disturbances: tuple[DisturbancePhase, ...] = ()
    plant: PlantParams = PlantParams()
    source: Path | None = None

    def with_overrides(self, scheme: str | None = None, plant: str | None = None) -> Scenario:
        """The CLI's --scheme / --plant, validated like the file's values."""
        out = self
        if scheme is not None:
            if scheme not in SCHEMES:
                raise ScenarioError("--scheme", scheme, f"expected one of {', '.join(SCHEMES)}")
            out = replace(out, mpc=replace(out.mpc, scheme=scheme))
        if plant is not None:
            if plant not in PLANTS:
                raise ScenarioError("--plant", plant, f"expected one of {', '.join(PLANTS)}")
            out = replace(out, plant=replace(out.plant, kind=plant))
        return out


# Every table of a scenario file, in the order of the reference (docs/scenarios.md).
SECTIONS: tuple[Section, ...] = (
    Section(
        "",
        Scenario,
        "Top-level keys. Unknown keys are refused everywhere, with the list of known ones.",
    ),
    robot.SECTION,
    timing.SECTION,
    mpc.SECTION,
    uncertainty_section.SECTION,
    *plan.SECTIONS,
    disturbance.SECTION,
    plant.SECTION,
)


def parse_scenario(data: dict, name: str = "scenario", source: Path | None = None) -> Scenario:
    """Validate a scenario given as the dict of a parsed TOML file."""
    check_nesting(data)
    top = Table(data, "")
    name = top.read(replace(_spec("name"), default=name))
    description = top.read(_spec("description"))
    timing_params = timing.read_timing(top.table("timing"))
    duration = top.read(_spec("duration"))
    check_multiple("duration_s", duration, timing_params.mpc_period, "timing.mpc_period_s")
    robot_params = robot.read_robot(top.table("robot"))
    scenario = Scenario(
        name=name,
        description=description,
        duration=duration,
        robot=robot_params,
        timing=timing_params,
        mpc=mpc.read_mpc(top.table("mpc")),
        uncertainty=uncertainty_section.read_uncertainty(top.table("uncertainty")),
        plan=plan.read_plan(top.table("plan", required=True), timing_params.mpc_period),
        disturbances=tuple(
            disturbance.read_disturbance(t, timing_params.tau) for t in top.tables("disturbance")
        ),
        plant=plant.read_plant(top.table("plant")),
        source=source,
    )
    top.finish()
    return scenario


def _spec(attribute: str) -> Spec:
    return spec_of(Scenario, attribute)


def check_nesting(data: Any, limit: int = NESTING_LIMIT) -> None:
    """Refuse tables/arrays nested deeper than ``limit``, naming the first too deep (iterative:
    no recursion however deep the input)."""
    stack: list[tuple[Any, tuple, int]] = [(data, (), 0)]
    while stack:
        node, where, depth = stack.pop()
        if depth > limit:
            raise ScenarioError(
                path_name(where) or "scenario", None, f"nested deeper than {limit} levels"
            )
        if isinstance(node, dict):
            stack.extend((v, (*where, str(k)), depth + 1) for k, v in node.items())
        elif isinstance(node, list):
            stack.extend((v, (*where, i), depth + 1) for i, v in enumerate(node))


def read_scenario_data(path: str | Path) -> dict:
    """The parsed TOML of a scenario file, not yet validated: a regular file, at most
    FILE_SIZE_LIMIT bytes, UTF-8, valid TOML, not nested beyond NESTING_LIMIT."""
    path = Path(path)
    label = path.name or str(path)
    try:
        info = os.stat(path)
    except (OSError, ValueError) as exc:
        reason = getattr(exc, "strerror", None) or str(exc)
        raise ScenarioError("scenario", str(path), f"a readable file ({reason})") from None
    if not stat.S_ISREG(info.st_mode):
        raise ScenarioError("scenario", str(path), "a regular file (not a directory, pipe, device)")
    if info.st_size > FILE_SIZE_LIMIT:
        raise ScenarioError(
            "scenario", str(path), f"a file of at most {FILE_SIZE_LIMIT} bytes ({info.st_size})"
        )
    try:
        with open(path, "rb") as f:
            raw = f.read(FILE_SIZE_LIMIT + 1)
    except OSError as exc:
        raise ScenarioError("scenario", str(path), f"a readable file ({exc.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(
            label,
            None,
            f"expected UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start} is not)",
        ) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(label, "TOML", f"valid TOML ({exc})") from None
    except RecursionError:
        raise ScenarioError(
            label, None, f"arrays or inline tables nested deeper than {NESTING_LIMIT} levels"
        ) from None
    check_nesting(data)
    return data


def load_scenario(
    path: str | Path,
    overrides: Iterable[tuple[OverridePath, Any]] = (),
    *,
    seed: int | None = None,
) -> Scenario:
    """Read and validate a scenario file, with ``overrides`` (see
    :mod:`humanoid_rmpc.scenario.overrides`) applied first and then ``seed`` (every random
    disturbance phase i gets seed + i, the plant seed + 0); every problem is a one-line
    :class:`ScenarioError`."""
    path = Path(path)
    data = apply_overrides(read_scenario_data(path), overrides)
    if seed is not None:
        data = apply_overrides(data, seed_overrides(data, seed))
    return parse_scenario(data, name=path.stem, source=path)
