"""Changing fields of a scenario before it is validated: ``key.path=value`` overrides.

An override names a field by its dotted TOML path, with ``[i]`` for an element of an array of
tables, and gives the value as a TOML value: ``uncertainty.push_max_n=30``,
``disturbance[0].seed=4``, ``plan.walk.stride_m=[0.2, 0.0]``, ``mpc.scheme="ol"`` (a bare word
that is not a TOML value is taken as a string: ``mpc.scheme=ol``). Overrides are applied to the
parsed TOML dict, so the result is validated exactly like a file (:func:`parse_scenario`).
"""

from __future__ import annotations

import copy
import re
import tomllib
from collections.abc import Iterable, Mapping
from typing import Any

from humanoid_rmpc.errors import ScenarioError

_PART = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)$")
_INDEX = re.compile(r"\[(\d+)\]")

Path = tuple[str | int, ...]  # dict keys and list indices from the top of the scenario


def parse_path(text: str, field: str = "--set") -> Path:
    """``"disturbance[0].seed"`` → ``("disturbance", 0, "seed")``."""
    parts: list[str | int] = []
    for part in text.strip().split("."):
        match = _PART.match(part)
        if match is None:
            raise ScenarioError(field, text, "a dotted field path such as disturbance[0].seed")
        parts.append(match.group(1))
        parts.extend(int(i) for i in _INDEX.findall(match.group(2)))
    return tuple(parts)


def parse_value(text: str, field: str = "--set") -> Any:
    """A TOML value (number, boolean, string, array, inline table); a bare word is a string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except RecursionError:
        raise ScenarioError(field, text, "a TOML value nested less deeply") from None
    except tomllib.TOMLDecodeError:
        if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_\-]*", text.strip()):
            return text.strip()
        raise ScenarioError(
            field, text, "a TOML value (number, true/false, string, array)"
        ) from None


def parse_override(text: str) -> tuple[Path, Any]:
    """``"key.path=value"`` → (path, value)."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise ScenarioError("--set", text, "key.path=value")
    return parse_path(key), parse_value(value)


def seed_overrides(data: Mapping[str, Any], seed: int) -> list[tuple[Path, Any]]:
    """The overrides of ``--seed``: ``disturbance[i].seed = seed + i`` for every random phase i
    (constant phases have no seed; distinct seeds keep two random phases' draws independent)
    and ``plant.seed = seed``. Validated like the file afterwards."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ScenarioError("--seed", seed, "expected an integer >= 0")
    out: list[tuple[Path, Any]] = [(("plant", "seed"), seed)]
    phases = data.get("disturbance", [])
    if isinstance(phases, list):
        for i, phase in enumerate(phases):
            if isinstance(phase, dict) and phase.get("kind") != "constant":
                out.append((("disturbance", i, "seed"), seed + i))
    return out


def path_name(path: Path) -> str:
    """The dotted name of a path, as error messages print it."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else part)
    return out


def apply_overrides(data: Mapping[str, Any], overrides: Iterable[tuple[Path, Any]]) -> dict:
    """A deep copy of ``data`` with each (path, value) set; missing tables are created, an array
    element must exist (``disturbance[3]`` of a two-element array is an error naming it)."""
    out = copy.deepcopy(dict(data))
    for path, value in overrides:
        node: Any = out
        for depth, part in enumerate(path[:-1]):
            nxt = path[depth + 1]
            if isinstance(part, int):
                if not isinstance(node, list) or part >= len(node):
                    raise ScenarioError(
                        path_name(path[: depth + 1]),
                        None,
                        f"no such element ({len(node) if isinstance(node, list) else 0} given)",
                    )
                node = node[part]
                continue
            if not isinstance(node, dict):
                raise ScenarioError(path_name(path[:depth]), None, "is not a table")
            if part not in node:
                node[part] = [] if isinstance(nxt, int) else {}
            node = node[part]
        last = path[-1]
        if isinstance(last, int):
            if not isinstance(node, list) or last >= len(node):
                raise ScenarioError(path_name(path), None, "no such element")
            node[last] = value
        elif isinstance(node, dict):
            node[last] = value
        else:
            raise ScenarioError(path_name(path[:-1]), None, "is not a table")
    return out
