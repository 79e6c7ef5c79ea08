"""Typed errors of humanoid_rmpc, all under :class:`HumanoidRmpcError`."""

from __future__ import annotations

import reprlib

_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxstring, _REPR.maxother = 3, 60, 60
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = 6
FIELD_LIMIT = 120  # [characters] of a field name in a message (a key may be megabytes long)
EXPECTED_LIMIT = 300  # [characters] of the expectation


def one_line(text: str, limit: int) -> str:
    """``text`` on one line, at most ``limit`` characters (an ellipsis marks a cut); whitespace
    runs become one space, other control characters their escapes."""
    text = " ".join(str(text)[: 4 * limit].split())
    text = "".join(c if c.isprintable() else ascii(c)[1:-1] for c in text[: 2 * limit])
    return text if len(text) <= limit else text[: limit - 1] + "…"


def short_repr(value: object) -> str:
    """A bounded repr: nested or huge values (a 10 MB string, arrays 500 deep) stay short."""
    try:
        return one_line(_REPR.repr(value), 100)
    except RecursionError:  # pragma: no cover - reprlib's maxlevel prevents it
        return "<too deeply nested>"


class HumanoidRmpcError(Exception):
    """Base class of every error the package raises on purpose."""


class ScenarioError(HumanoidRmpcError):
    """Bad user input: a malformed scenario, an unknown key, a value out of range.

    The message is one line naming the field, the value and what was expected, of bounded
    length whatever the value.
    """

    def __init__(self, field: str, value: object, expected: str) -> None:
        self.field = one_line(field, FIELD_LIMIT)
        self.value = value
        self.expected = one_line(expected, EXPECTED_LIMIT)
        got = "" if value is None else f", got {short_repr(value)}"
        super().__init__(f"{self.field}: {self.expected}{got}")


class EmptySetError(HumanoidRmpcError):
    """A set operation (e.g. a Pontryagin difference) produced the empty set."""


class SolverError(HumanoidRmpcError):
    """A QP solve failed; keeps the solver's status and the problem for inspection."""

    def __init__(self, message: str, status: str, problem: object | None = None) -> None:
        self.status = status
        self.problem = problem
        super().__init__(f"{message} (status: {status})")


class ModelError(HumanoidRmpcError):
    """A robot model file is missing or inconsistent between MuJoCo and Pinocchio."""
