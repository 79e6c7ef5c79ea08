"""The scenarios shipped in ``scenarios/``: listed by name, and a name or a path resolved to a file.

``humanoid-rmpc run walk_forward`` and ``run scenarios/walk_forward.toml`` are the same run: a
text that names an existing file is that file; otherwise a bare name (no directory, no
``.toml``) is looked up among the shipped scenarios.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from humanoid_rmpc.errors import ScenarioError

SCENARIO_DIR = Path(__file__).resolve().parents[2] / "scenarios"


@dataclass(frozen=True)
class ShippedScenario:
    name: str
    description: str
    path: Path


def shipped() -> list[ShippedScenario]:
    """Every shipped scenario, by name."""
    from humanoid_rmpc.scenario.schema import read_scenario_data

    out = []
    for path in sorted(SCENARIO_DIR.glob("*.toml")):
        data = read_scenario_data(path)
        out.append(ShippedScenario(path.stem, str(data.get("description", "")), path))
    return out


def resolve(text: str | Path) -> Path:
    """The scenario file that ``text`` (a path, or a shipped scenario's name) stands for."""
    path = Path(text)
    if isinstance(text, Path) or _exists(path):
        return path
    bare = "/" not in str(text) and "\\" not in str(text) and path.suffix != ".toml"
    if not bare:
        return path  # reading it reports what is wrong with it
    candidate = SCENARIO_DIR / f"{text}.toml"
    if candidate.is_file():
        return candidate
    names = ", ".join(p.stem for p in sorted(SCENARIO_DIR.glob("*.toml")))
    raise ScenarioError("scenario", str(text), f"a scenario file or a shipped name ({names})")


def _exists(path: Path) -> bool:
    try:
        return path.exists()
    except (OSError, ValueError):  # a name too long, a NUL byte: not an existing file
        return False
