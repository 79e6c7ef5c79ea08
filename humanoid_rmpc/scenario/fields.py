"""Reading one TOML table against its declared fields: every value checked, unknown keys refused.

Each value is read through its :class:`~humanoid_rmpc.scenario.spec.Spec` and the dotted path of
the field, so that an error names it exactly, e.g. ``timing.tau_s: must be in [0.0005, 0.05] s,
got -0.005``.
"""

from __future__ import annotations

from typing import Any

from humanoid_rmpc.errors import ScenarioError
from humanoid_rmpc.scenario.spec import Spec, spec_of, specs


class Table:
    """A TOML table being read: tracks which keys were consumed to refuse the rest."""

    def __init__(self, data: Any, path: str) -> None:
        if not isinstance(data, dict):
            raise ScenarioError(path or "scenario", data, "expected a table")
        self.data = data
        self.path = path
        self.used: set[str] = set()

    def name(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = ...) -> Any:
        self.used.add(key)
        if key in self.data:
            return self.data[key]
        if default is ...:
            raise ScenarioError(self.name(key), None, "is required")
        return default

    def read(self, spec: Spec) -> Any:
        """The checked value of a declared field, its default when absent (None: not given)."""
        self.used.add(spec.key)
        if spec.key not in self.data:
            if spec.required:
                raise ScenarioError(self.name(spec.key), None, "is required")
            return spec.default
        return spec.check(self.name(spec.key), self.data[spec.key])

    def field(self, cls: type, attribute: str) -> Any:
        """:meth:`read` of the field ``attribute`` declared by the section dataclass ``cls``."""
        return self.read(spec_of(cls, attribute))

    def section(self, cls: type, exclude: tuple[str, ...] = ()) -> dict[str, Any]:
        """Every declared field of ``cls`` (but ``exclude``) read, as keyword arguments."""
        return {name: self.read(spec) for name, spec in specs(cls) if name not in exclude}

    def table(self, key: str, required: bool = False) -> Table:
        value = self.raw(key, ... if required else {})
        return Table(value, self.name(key))

    def tables(self, key: str, required: bool = False) -> list[Table]:
        value = self.raw(key, ... if required else [])
        if not isinstance(value, list):
            raise ScenarioError(self.name(key), value, "expected an array of tables")
        return [Table(item, f"{self.name(key)}[{i}]") for i, item in enumerate(value)]

    def finish(self) -> None:
        """Refuse every key that no reader consumed."""
        for key in self.data:
            if key not in self.used:
                known = ", ".join(sorted(self.used)) or "none"
                raise ScenarioError(self.name(key), self.data[key], f"unknown key (known: {known})")


def check_multiple(name: str, value: float, base: float, base_name: str) -> int:
    """``value`` must be a positive integer multiple of ``base``; returns the ratio."""
    ratio = value / base
    count = round(ratio)
    if count < 1 or abs(ratio - count) > 1e-9 * max(1.0, ratio):
        raise ScenarioError(name, value, f"must be an integer multiple of {base_name} = {base} s")
    return count


def check_on_grid(name: str, value: float, base: float, base_name: str) -> int:
    """``value`` >= 0 must be an integer multiple of ``base`` (0 allowed); returns the ratio."""
    ratio = value / base
    count = round(ratio)
    if abs(ratio - count) > 1e-9 * max(1.0, ratio):
        raise ScenarioError(name, value, f"must be a multiple of {base_name} = {base} s")
    return count
