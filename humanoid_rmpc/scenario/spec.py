"""One declarative description of every scenario field: key, type, unit, default, range, meaning.

A scenario section is a frozen dataclass whose fields are declared with :func:`number`,
:func:`integer`, :func:`vector`, … below: each call is both the dataclass default and the
:class:`Spec` that the readers (:meth:`humanoid_rmpc.scenario.fields.Table.read`) check values
against and that ``docs/scenarios.md`` is generated from (:mod:`humanoid_rmpc.scenario.reference`).
So the default, the range and the documentation of a field cannot drift apart.

Ranges are plausible physical bounds, checked on load with the unit in the message; where a
bound is not obvious its reason is the spec's ``why`` (printed in the reference too).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from humanoid_rmpc.errors import ScenarioError

SPEC = "spec"  # key of a dataclass field's metadata holding its Spec


class _Required:
    def __repr__(self) -> str:
        return "required"


REQUIRED: Any = _Required()
# [s] the longest run: it bounds a run's work (600 s of full body at ~7x real time is ~1.5 min
# of CPU here, the LIPM runs it in seconds) and every time field of the plan.
DURATION_MAX = 600.0
POSITION_MAX = 1000.0  # [m] |x|, |y| of a foot or a CoP: 600 s at a sprinter's speed


@dataclass(frozen=True)
class Spec:
    """What a field accepts. ``low``/``high`` are per element for vectors when given as tuples."""

    key: str  # the TOML key
    kind: str  # "number" | "integer" | "boolean" | "string" | "choice" | "vector" | "interval"
    meaning: str
    default: Any = REQUIRED  # REQUIRED, None (optional: absent means not given), or a value
    unit: str = ""  # "kg", "m/s^2"; per element for vectors: "m, m, rad"
    low: float | tuple[float, ...] | None = None
    high: float | tuple[float, ...] | None = None
    low_open: bool = False  # the range excludes ``low`` (> instead of >=)
    size: int = 0  # elements of a vector
    choices: tuple[str, ...] = ()
    why: str = ""  # reason of the range, where not obvious
    default_text: str = ""  # how the reference prints a default computed elsewhere

    @property
    def required(self) -> bool:
        """Absent is an error (a default computed elsewhere, ``default_text``, is not)."""
        return self.default is REQUIRED and not self.default_text

    def element_unit(self, i: int) -> str:
        units = [u.strip() for u in self.unit.split(",")]
        return units[i] if len(units) == self.size else self.unit

    def bounds(self, i: int = 0) -> tuple[float | None, float | None]:
        def pick(b):
            return b[i] if isinstance(b, tuple) else b

        return pick(self.low), pick(self.high)

    def range_text(self, i: int = 0) -> str:
        """``(0, 600] s``, ``>= 0``, or "" for no range."""
        low, high = self.bounds(i)
        unit = self.element_unit(i) if self.kind in ("vector", "interval") else self.unit
        suffix = f" {unit}" if unit else ""
        if low is not None and high is not None:
            return f"{'(' if self.low_open else '['}{_g(low)}, {_g(high)}]{suffix}"
        if low is not None:
            return f"{'>' if self.low_open else '>='} {_g(low)}{suffix}"
        if high is not None:
            return f"<= {_g(high)}{suffix}"
        return ""

    # ---- checking ------------------------------------------------------------------------------

    def check(self, name: str, value: Any) -> Any:
        """The value as its Python type, or a one-line :class:`ScenarioError` naming ``name``."""
        kind = self.kind
        if kind == "number":
            return self._in_range(name, check_number(name, value, self.unit), 0)
        if kind == "integer":
            if isinstance(value, bool) or not isinstance(value, int):
                raise ScenarioError(name, value, "expected an integer")
            return int(self._in_range(name, value, 0))
        if kind == "boolean":
            if not isinstance(value, bool):
                raise ScenarioError(name, value, "expected true or false")
            return value
        if kind in ("string", "choice"):
            if not isinstance(value, str):
                raise ScenarioError(name, value, "expected a string")
            if kind == "choice" and value not in self.choices:
                raise ScenarioError(name, value, f"expected one of {', '.join(self.choices)}")
            return value
        size = 2 if kind == "interval" else self.size
        if not isinstance(value, list) or len(value) != size:
            unit = f" [{self.unit}]" if self.unit else ""
            raise ScenarioError(name, value, f"expected an array of {size} numbers{unit}")
        out = tuple(
            self._in_range(f"{name}[{i}]", check_number(f"{name}[{i}]", v, self.element_unit(i)), i)
            for i, v in enumerate(value)
        )
        if kind == "interval" and out[0] > out[1]:
            raise ScenarioError(name, list(out), "expected [lo, hi] with lo <= hi")
        return out

    def _in_range(self, name: str, value: float, i: int) -> float:
        low, high = self.bounds(i)
        below = low is not None and (value <= low if self.low_open else value < low)
        above = high is not None and value > high
        if below or above:
            both = low is not None and high is not None
            what = ("an integer " if self.kind == "integer" else "") + ("in " if both else "")
            raise ScenarioError(name, value, f"must be {what}{self.range_text(i)}")
        return value


def check_number(name: str, value: Any, unit: str = "") -> float:
    """A finite int or float (not a boolean) as float."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ScenarioError(name, value, f"expected a number{' in ' + unit if unit else ''}")
    try:
        value = float(value)
    except OverflowError:  # a TOML integer beyond float range cannot occur (64 bits), but be safe
        raise ScenarioError(name, value, "expected a finite number") from None
    if not math.isfinite(value):
        raise ScenarioError(name, value, "expected a finite number")
    return value


def _g(x: float) -> str:
    """A bound as the reference prints it: 0.001, 600, 1e+08, 6.283 (2π)."""
    if x == int(x) and abs(x) < 1e6:
        return str(int(x))
    return f"{x:.4g}"


# ---- field declarations (each is the dataclass default and the Spec) -----------------------------


def _field(spec: Spec) -> Any:
    metadata = {SPEC: spec}
    if spec.default is REQUIRED:
        return dataclasses.field(metadata=metadata)
    return dataclasses.field(default=spec.default, metadata=metadata)


def number(key: str, default: Any = REQUIRED, *, meaning: str, unit: str = "", **kw) -> Any:
    return _field(Spec(key, "number", meaning, default, unit, **kw))


def integer(key: str, default: Any = REQUIRED, *, meaning: str, **kw) -> Any:
    return _field(Spec(key, "integer", meaning, default, **kw))


def boolean(key: str, default: Any = REQUIRED, *, meaning: str) -> Any:
    return _field(Spec(key, "boolean", meaning, default))


def string(key: str, default: Any = REQUIRED, *, meaning: str, **kw) -> Any:
    return _field(Spec(key, "string", meaning, default, **kw))


def choice(key: str, choices: Sequence[str], default: Any = REQUIRED, *, meaning: str) -> Any:
    return _field(Spec(key, "choice", meaning, default, choices=tuple(choices)))


def vector(
    key: str, size: int, default: Any = REQUIRED, *, meaning: str, unit: str = "", **kw
) -> Any:
    return _field(Spec(key, "vector", meaning, default, unit, size=size, **kw))


def interval(key: str, default: Any = REQUIRED, *, meaning: str, unit: str = "", **kw) -> Any:
    return _field(Spec(key, "interval", meaning, default, unit, size=2, **kw))


def specs(cls: type) -> list[tuple[str, Spec]]:
    """(attribute, Spec) of every declared field of a section dataclass, in declaration order."""
    return [(f.name, f.metadata[SPEC]) for f in dataclasses.fields(cls) if SPEC in f.metadata]


def spec_of(cls: type, attribute: str) -> Spec:
    return dict(specs(cls))[attribute]


@dataclass(frozen=True)
class Section:
    """A TOML table of the scenario and the dataclass that declares its fields."""

    path: str  # "robot", "plan.walk", "plan.phases[]" (an array of tables), "" (top level)
    params: type
    doc: str  # what the table is, and the rules that tie its fields to others (markdown)
