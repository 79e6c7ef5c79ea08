"""``[uncertainty]``: the bounded uncertainty W (Section III) and the model error 𝒩 (5)."""

from __future__ import annotations

from dataclasses import dataclass

from humanoid_rmpc.errors import ScenarioError
from humanoid_rmpc.scenario.fields import Table
from humanoid_rmpc.scenario.spec import Section, boolean, interval, number

OFFSET_WHY = (
    "a CoP-equivalent offset beyond half a metre exceeds any sole; the real bound, "
    "𝒫 ⊖ 𝒩 ⊖ KZ (19) not empty, is checked against every support polygon of the plan"
)


@dataclass(frozen=True)
class Uncertainty:
    w_x: tuple[float, float] = interval(
        "w_x_m",
        (0.0, 0.0),
        unit="m",
        low=-0.5,
        high=0.5,
        why=OFFSET_WHY,
        meaning="W on x, CoP-equivalent (v = −f/(mω²)); contains 0",
    )
    w_y: tuple[float, float] = interval(
        "w_y_m",
        (-0.05, 0.05),
        unit="m",
        low=-0.5,
        high=0.5,
        why=OFFSET_WHY,
        meaning="W on y (Table I); contains 0",
    )
    push_max: float | None = number(
        "push_max_n",
        None,
        unit="N",
        low=0.0,
        high=1e5,
        meaning="instead of w_x_m / w_y_m: W is the 16-gon circumscribing the disc |f| ≤ "
        "push_max_n (pushes of any direction)",
        why="v = f/(mω²) must fit a sole (checked with the plan): 1e5 N is beyond any robot "
        "in the ranges of [robot]",
    )
    model_error_x: tuple[float, float] = interval(
        "model_error_x_m",
        (0.0, 0.0),
        unit="m",
        low=-0.5,
        high=0.5,
        why=OFFSET_WHY,
        meaning="𝒩 on x (−n ∈ 𝒩, (6)): measure it with `humanoid-rmpc model-error`",
    )
    model_error_y: tuple[float, float] = interval(
        "model_error_y_m",
        (0.0, 0.0),
        unit="m",
        low=-0.5,
        high=0.5,
        why=OFFSET_WHY,
        meaning="𝒩 on y",
    )
    model_error_in_tube: bool = boolean(
        "model_error_in_tube",
        True,
        meaning="n is not compensated: the tube Z is built from W ⊕ 𝒩 and (19) is "
        "𝒫 ⊖ 𝒩 ⊖ KB(W ⊕ 𝒩)",
    )


SECTION = Section(
    "uncertainty",
    Uncertainty,
    "Give either push_max_n or w_x_m / w_y_m. W must contain 0. W and 𝒩 must leave "
    "𝒫 ⊖ 𝒩 ⊖ KZ (19) non-empty for every support polygon of the plan; when they do not, the "
    "error names the field at fault (w_x_m, w_y_m, push_max_n, model_error_x_m or "
    "model_error_y_m) and how far it must shrink.",
)


def read_uncertainty(t: Table) -> Uncertainty:
    values = t.section(Uncertainty)
    if values["push_max"] is not None:
        for key in ("w_x_m", "w_y_m"):
            if t.has(key):
                raise ScenarioError(
                    t.name(key), t.raw(key), "give either push_max_n or w_x_m/w_y_m"
                )
        values["w_x"] = values["w_y"] = (0.0, 0.0)
    out = Uncertainty(**values)
    t.finish()
    for key, (lo, hi) in (("w_x_m", out.w_x), ("w_y_m", out.w_y)):
        if not lo <= 0.0 <= hi:
            raise ScenarioError(t.name(key), [lo, hi], "W must contain 0 (no uncertainty)")
    return out
