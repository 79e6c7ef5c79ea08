"""``docs/scenarios.md``: the scenario reference, generated from the declared fields.

Every row comes from a field's :class:`~humanoid_rmpc.scenario.spec.Spec` (type, unit, default,
range, meaning, the range's reason) and every table's rules from its
:class:`~humanoid_rmpc.scenario.spec.Section`, so the reference is the schema. ``humanoid-rmpc
fields`` prints it; a test fails when the file in the repository differs from it.
"""

from __future__ import annotations

from humanoid_rmpc.scenario.schema import FILE_SIZE_LIMIT, NESTING_LIMIT, SECTIONS
from humanoid_rmpc.scenario.spec import Section, Spec, specs

HEADER = f"""# Scenario reference

Generated from the schema (`humanoid_rmpc/scenario/sections/`, `humanoid_rmpc/scenario/schema.py`)
by `humanoid-rmpc fields`; `tests/test_reference.py` fails when this file is out of date
(`humanoid-rmpc fields > docs/scenarios.md` rewrites it).

A scenario is a TOML file: a regular file of at most {FILE_SIZE_LIMIT} bytes, UTF-8, tables and
arrays nested at most {NESTING_LIMIT} deep. Units are part of the key names. Every value is
checked on load against the type and range below; unknown keys are refused. A bad value is one
line on stderr naming the field, the value and what was expected, exit code 2, nothing written.

Rules that tie fields together (each is checked, or is the documented behaviour):

- **Time grid.** `timing.sim_dt_s` divides `timing.tau_s`, which divides `timing.mpc_period_s`
  (T). `duration_s` and every phase duration are multiples of T; disturbance starts and ends are
  on the τ grid. Off-grid values are errors, never rounded.
- **Plan and run length.** The last phase of the plan is held until the end of the run, so a plan
  shorter than `duration_s` ends standing in its last phase. What the file schedules after
  `duration_s` — later plan phases, disturbance phases, desired-CoP overrides — never acts on
  the plant (a run shortened with `--duration` keeps them in the file); phases and overrides
  less than the preview N·T after the end are seen by the MPC's last horizons, as they would be
  in a longer run.
- **Margins.** W ⊕ 𝒩 must leave 𝒫 ⊖ 𝒩 ⊖ KZ (19) non-empty for every support polygon of the plan,
  and the desired CoP at t = 0 must lie in it: the LIPM starts at rest above it.
- **Work.** A run is `duration_s` / τ ticks and `duration_s` / T MPC periods, each one QP whose
  size grows with N: bounded by `duration_s` ≤ 600 s, τ ≥ 0.5 ms, T ≥ 1 ms, N ≤ 100 and the
  preview N·T ≤ 10 s (the QP's conditioning does not depend on N·T).

Overrides (`humanoid-rmpc run NAME --set key.path=value`, repeatable; `disturbance[0].seed=4`
names an element of an array of tables) are applied to the parsed file before it is validated,
so they are checked exactly like the file. `--seed S` sets `disturbance[i].seed = S + i` for
every random phase i (distinct seeds keep two phases' draws independent) and `plant.seed = S`;
`--duration D` sets `duration_s`. Both are applied after the `--set` overrides.
"""

KINDS = {
    "number": "float",
    "integer": "integer",
    "boolean": "boolean",
    "string": "string",
    "interval": "[lo, hi]",
}


def _value(v) -> str:
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, tuple | list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    return repr(v)


def _type(spec: Spec) -> str:
    if spec.kind == "choice":
        return "one of " + ", ".join(f'"{c}"' for c in spec.choices)
    if spec.kind == "vector":
        return f"array of {spec.size} floats"
    return KINDS[spec.kind]


def _default(spec: Spec) -> str:
    if spec.default_text:
        return spec.default_text
    if spec.required:
        return "**required**"
    if spec.default is None:
        return "— (not given)"
    return f"`{_value(spec.default)}`"


def _range(spec: Spec) -> str:
    if spec.kind not in ("vector", "interval"):
        return spec.range_text()
    texts = [spec.range_text(i) for i in range(spec.size)]
    if len(set(texts)) == 1:
        return f"each {texts[0]}" if texts[0] else ""
    return "; ".join(f"[{i}] {t}" for i, t in enumerate(texts))


def _title(path: str) -> str:
    if not path:
        return "Top level"
    if path.endswith("[]"):
        return f"`[[{path[:-2]}]]`"
    return f"`[{path}]`"


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def section_markdown(section: Section) -> str:
    rows = [
        f"## {_title(section.path)}",
        "",
        section.doc,
        "",
        "| key | type | unit | default | range | meaning |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for _, spec in specs(section.params):
        meaning = spec.meaning + (f" *Range: {spec.why}.*" if spec.why else "")
        cells = (f"`{spec.key}`", _type(spec), spec.unit, _default(spec), _range(spec), meaning)
        rows.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    return "\n".join(rows)


def reference_markdown() -> str:
    """The whole reference, as ``docs/scenarios.md`` holds it."""
    return HEADER + "\n" + "\n\n".join(section_markdown(s) for s in SECTIONS) + "\n"
