"""The output files of ``run``, checked before anything is simulated.

Each path must end in its suffix, be a regular file or not exist yet, and lie where a file can be
written: its nearest existing ancestor is a writable directory (not a regular file). Two outputs
given the same path are refused. Every problem is a one-line :class:`ScenarioError` naming the
option, so a run never ends with some outputs written and another refused.
"""

from __future__ import annotations

import os
from pathlib import Path

from humanoid_rmpc.errors import ScenarioError


def _check_one(option: str, path: Path, suffixes: tuple[str, ...]) -> None:
    if path.suffix.lower() not in suffixes:
        raise ScenarioError(
            option, str(path), f"expected a file name ending in {'/'.join(suffixes)}"
        )
    try:
        if path.exists() and not path.is_file():
            what = "a directory" if path.is_dir() else "not a regular file"
            raise ScenarioError(option, str(path), f"expected a file path ({what})")
        ancestor = path.absolute().parent
        while not ancestor.exists():
            ancestor = ancestor.parent
    except (OSError, ValueError) as exc:
        raise ScenarioError(option, str(path), f"a usable file path ({exc})") from None
    if not ancestor.is_dir():
        raise ScenarioError(option, str(path), f"a path inside a directory ({ancestor} is a file)")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise ScenarioError(option, str(path), f"a writable directory ({ancestor})")
    if path.exists() and not os.access(path, os.W_OK):
        raise ScenarioError(option, str(path), "a writable file")


def check_outputs(outputs: dict[str, tuple[Path | None, tuple[str, ...]]]) -> None:
    """``outputs``: option → (path or None, accepted suffixes)."""
    seen: dict[Path, str] = {}
    for option, (path, suffixes) in outputs.items():
        if path is None:
            continue
        _check_one(option, path, suffixes)
        key = Path(os.path.realpath(path))
        if key in seen:
            raise ScenarioError(option, str(path), f"a path of its own (also given to {seen[key]})")
        seen[key] = option
