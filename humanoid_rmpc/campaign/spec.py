"""The campaign file (TOML): a base scenario, fixed overrides, the axes to sweep, one push.

```toml
name = "lipm_fmax"                       # optional, default: the file's stem
description = "..."
scenario = "../scenarios/paper_s2_uncertainty.toml"   # the base, relative to this file
samples = 1          # random draws per grid point (needed when an axis is random), default 1
seed = 0             # seed of the random draws

[set]                # scenario overrides for every run: dotted paths, quoted when dotted
duration_s = 6.0
"disturbance" = []

[axes]               # scenario fields swept: a list is a grid axis, a table a random one
"mpc.scheme" = ["ol", "cl", "rcl"]
"disturbance[0].seed" = { integers = [0, 1000000] }   # lo <= n < hi

[push]               # one constant push per run, appended to the scenario's disturbances
magnitude_f_max = [0.0, 0.5, 1.0]        # or magnitude_n = [...]; or { uniform = [lo, hi] }
direction_deg = [90.0]                   # from +x towards +y
onset_s = [1.0]
duration_s = [5.0]
design_w = ["per_push", "fixed"]         # W designed for |f| (push_max_n = |f|) | the file's W

[record]
summary = ["cp_final_m"]                 # extra summary fields, as columns
```

Random axes take ``{ uniform = [lo, hi] }``, ``{ integers = [lo, hi] }`` or ``{ choice = [...] }``.
Every value is checked here or, through the scenario schema, in :mod:`humanoid_rmpc.campaign.grid`;
an error names the campaign field (``axes."mpc.scheme"[1]``, ``push.onset_s``, ...).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from humanoid_rmpc.errors import ScenarioError
from humanoid_rmpc.scenario.fields import Table
from humanoid_rmpc.scenario.overrides import Path as OverridePath
from humanoid_rmpc.scenario.overrides import parse_path
from humanoid_rmpc.scenario.spec import DURATION_MAX, Spec, check_number

DISTRIBUTIONS = ("uniform", "integers", "choice")
DESIGNS = ("fixed", "per_push")  # W: the file's, or designed for each push (push_max_n = |f|)
PUSH_KINDS = ("constant",)


@dataclass(frozen=True)
class Distribution:
    kind: str  # "uniform" | "integers" | "choice"
    values: tuple  # (lo, hi) or the choices


@dataclass(frozen=True)
class Axis:
    key: str  # column of the results table: "mpc.scheme", "push_onset_s", ...
    origin: str  # the campaign field, as errors name it
    path: OverridePath | None  # scenario path; None for the push's axes
    grid: tuple | None = None  # values of a grid axis
    random: Distribution | None = None  # distribution of a random axis


@dataclass(frozen=True)
class Override:
    path: OverridePath
    value: Any
    origin: str  # the campaign field it came from


@dataclass(frozen=True)
class Campaign:
    name: str
    description: str
    source: Path  # the campaign file
    scenario: Path  # the base scenario file
    samples: int  # random draws per grid point
    seed: int  # seed of the random draws
    fixed: tuple[Override, ...]  # [set]
    axes: tuple[Axis, ...]  # [axes] then [push]
    push_unit: str | None  # "n" | "f_max" (magnitude_n / magnitude_f_max); None: no push
    record: tuple[str, ...]  # extra summary fields

    @property
    def random_axes(self) -> tuple[Axis, ...]:
        return tuple(a for a in self.axes if a.random is not None)


def _distribution(origin: str, value: dict) -> Distribution:
    if len(value) != 1 or next(iter(value)) not in DISTRIBUTIONS:
        raise ScenarioError(
            origin, value, f"a list of values or one of {{{', '.join(DISTRIBUTIONS)} = [...]}}"
        )
    kind, args = next(iter(value.items()))
    if not isinstance(args, list) or not args:
        raise ScenarioError(f"{origin}.{kind}", args, "a non-empty array")
    if kind == "choice":
        return Distribution(kind, tuple(args))
    if len(args) != 2:
        raise ScenarioError(f"{origin}.{kind}", args, "[lo, hi]")
    if kind == "integers":
        if not all(isinstance(a, int) and not isinstance(a, bool) for a in args):
            raise ScenarioError(f"{origin}.{kind}", args, "two integers [lo, hi)")
        if args[0] >= args[1]:
            raise ScenarioError(f"{origin}.{kind}", args, "lo < hi (hi excluded)")
    else:
        lo, hi = (check_number(f"{origin}.{kind}[{i}]", a) for i, a in enumerate(args))
        if lo > hi:
            raise ScenarioError(f"{origin}.{kind}", args, "lo <= hi")
    return Distribution(kind, tuple(args))


def _axis(key: str, origin: str, path: OverridePath | None, value: Any) -> Axis:
    if isinstance(value, list):
        if not value:
            raise ScenarioError(origin, value, "at least one value")
        return Axis(key, origin, path, grid=tuple(value))
    if isinstance(value, dict):
        return Axis(key, origin, path, random=_distribution(origin, value))
    raise ScenarioError(origin, value, "a list of values or a distribution table")


def _check_push_values(axis: Axis, check) -> None:
    """Apply ``check(field, value)`` to every grid value, or to a distribution's bounds."""
    if axis.grid is not None:
        for i, v in enumerate(axis.grid):
            check(f"{axis.origin}[{i}]", v)
    else:
        d = axis.random
        for i, v in enumerate(d.values):
            check(f"{axis.origin}.{d.kind}[{i}]", v)


def _push_axes(t: Table) -> tuple[list[Axis], str]:
    if t.has("magnitude_n") == t.has("magnitude_f_max"):
        raise ScenarioError(
            t.name("magnitude_n"), None, "give exactly one of magnitude_n, magnitude_f_max"
        )
    unit = "n" if t.has("magnitude_n") else "f_max"
    magnitude = f"magnitude_{unit}"
    # the ranges of a scenario's disturbance fields (each run's scenario is validated again)
    magnitude_range = dict(unit="N", high=1e8) if unit == "n" else dict(high=1e6)
    spec = [
        (magnitude, f"push_magnitude_{unit}", dict(low=0.0, **magnitude_range)),
        ("direction_deg", "push_direction_deg", dict(unit="deg", low=-360.0, high=360.0)),
        ("onset_s", "push_onset_s", dict(unit="s", low=0.0, high=DURATION_MAX)),
        (
            "duration_s",
            "push_duration_s",
            dict(unit="s", low=0.0, low_open=True, high=DURATION_MAX),
        ),
    ]
    axes = []
    for field, key, bounds in spec:
        axis = _axis(key, t.name(field), None, t.raw(field))
        check = Spec(field, "number", "", **bounds).check
        _check_push_values(axis, check)
        axes.append(axis)
    design = _axis("push_design_w", t.name("design_w"), None, t.raw("design_w", ["fixed"]))

    def _design(name: str, v: Any) -> None:
        if v not in DESIGNS:
            raise ScenarioError(name, v, f"expected one of {', '.join(DESIGNS)}")

    if design.random is not None and design.random.kind != "choice":
        raise ScenarioError(design.origin, None, "a list or { choice = [...] }")
    _check_push_values(design, _design)
    axes.append(design)
    kind = t.read(Spec("kind", "string", "", "constant"))
    if kind not in PUSH_KINDS:
        raise ScenarioError(
            t.name("kind"),
            kind,
            'constant (sweep random disturbance kinds with an axis such as "disturbance[0].kind")',
        )
    t.finish()
    return axes, unit


# a bound on a campaign's work: 10⁶ draws per grid point (lipm_random has 10⁴)
SAMPLES = Spec("samples", "integer", "", 1, low=1, high=1_000_000)
SEED = Spec("seed", "integer", "", 0, low=0, high=2**32 - 1)


def parse_campaign(data: dict, source: Path) -> Campaign:
    """Validate a campaign given as the dict of its parsed TOML file."""
    top = Table(data, "")
    scenario = (source.parent / top.read(Spec("scenario", "string", ""))).resolve()
    if not scenario.is_file():
        raise ScenarioError("scenario", top.raw("scenario"), f"an existing file ({scenario})")
    fixed = []
    for key, value in top.table("set").data.items():
        fixed.append(Override(parse_path(key, f'set."{key}"'), value, f'set."{key}"'))
    axes = []
    for key, value in top.table("axes").data.items():
        origin = f'axes."{key}"'
        path = parse_path(key, origin)
        if path in {o.path for o in fixed}:
            raise ScenarioError(origin, value, "a field not also in [set]")
        axes.append(_axis(key, origin, path, value))
    push_unit = None
    if top.has("push"):
        push_axes, push_unit = _push_axes(top.table("push"))
        axes.extend(push_axes)
    record = top.table("record")
    fields = record.raw("summary", [])
    if not isinstance(fields, list) or not all(isinstance(f, str) for f in fields):
        raise ScenarioError(record.name("summary"), fields, "an array of summary field names")
    record.finish()
    has_random = any(a.random is not None for a in axes)
    samples = top.read(SAMPLES)
    if samples > 1 and not has_random:
        raise ScenarioError("samples", samples, "1 when no axis is random")
    campaign = Campaign(
        name=top.read(Spec("name", "string", "", source.stem)),
        description=top.read(Spec("description", "string", "", "")),
        source=source,
        scenario=scenario,
        samples=samples,
        seed=top.read(SEED),
        fixed=tuple(fixed),
        axes=tuple(axes),
        push_unit=push_unit,
        record=tuple(fields),
    )
    top.finish()
    return campaign


def load_campaign(path: str | Path) -> Campaign:
    """Read and validate a campaign file; every problem is a one-line :class:`ScenarioError`."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ScenarioError("campaign", str(path), f"a readable file ({exc.strerror})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(path.name, "TOML", f"valid TOML ({exc})") from None
    return parse_campaign(data, path)


def grid_size(campaign: Campaign) -> int:
    """The number of grid points (the runs are grid_size × samples)."""
    return math.prod(len(a.grid) for a in campaign.axes if a.grid is not None)
