"""What the README and the package metadata say, checked against what the code does."""

from __future__ import annotations

import importlib.metadata
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _printed(pattern: str, text: str) -> str:
    return re.search(pattern, text, re.M).group(1)


def test_readme_table_I_numbers_are_the_printed_ones_rounded():
    """README's k, KZ and f_max are ``humanoid-rmpc margins``'s printout, correctly rounded to
    the README's number of decimals."""
    out = subprocess.run(
        [sys.executable, "-m", "humanoid_rmpc.app.cli", "margins",
         str(ROOT / "scenarios/paper_s1_shift.toml")],
        capture_output=True, text=True, cwd=ROOT, timeout=120, check=True,
    ).stdout  # fmt: skip
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    line = _printed(r"(`humanoid-rmpc margins` computes Table I:.*\n.*)", readme)
    claims = {
        "k": (_printed(r"k = ([\d.]+)", line), _printed(r"^k \(22\)\s+([\d.]+)", out)),
        "KZ": (
            _printed(r"KZ = \[−[\d.]+, \+([\d.]+)\]", line),
            _printed(r"^KZ on y \(25\)\s+\[[-+\d.]+, \+([\d.]+)\]", out),
        ),
        "f_max": (
            _printed(r"f_max = ([\d.]+) N", line),
            _printed(r"^f_max \(27\)\s+([\d.]+)", out),
        ),
    }
    for name, (written, printed) in claims.items():
        decimals = len(written.split(".")[1]) if "." in written else 0
        assert f"{float(printed):.{decimals}f}" == written, (name, written, printed)


def test_license_is_an_spdx_expression_with_its_file():
    """pyproject's licence is the SPDX string (setuptools' deprecated table form is gone) and
    the installed metadata carries it and the LICENSE file."""
    meta = importlib.metadata.metadata("humanoid_rmpc")
    assert meta["License-Expression"] == "BSD-3-Clause"
    assert "LICENSE" in meta.get_all("License-File")
    assert "BSD 3-Clause License" in (ROOT / "LICENSE").read_text(encoding="utf-8")
    pyproject = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    assert re.search(r'^license = "BSD-3-Clause"$', pyproject, re.M)
    assert re.search(r'^license-files = \["LICENSE"\]$', pyproject, re.M)
