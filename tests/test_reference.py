"""The scenario reference is the schema: docs/scenarios.md is current, complete, and every
numeric field has a documented range with its unit."""

from __future__ import annotations

import re
from pathlib import Path

from humanoid_rmpc.app.cli import main
from humanoid_rmpc.scenario.reference import reference_markdown
from humanoid_rmpc.scenario.schema import SECTIONS
from humanoid_rmpc.scenario.spec import specs

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "scenarios.md"


def test_docs_scenarios_md_is_current():
    """Fails when a field changes without `humanoid-rmpc fields > docs/scenarios.md`."""
    assert DOC.read_text(encoding="utf-8") == reference_markdown()


def test_fields_command_prints_the_reference(capsys):
    assert main(["fields"]) == 0
    assert capsys.readouterr().out == reference_markdown()


def test_every_field_has_a_row_with_a_meaning_and_numeric_fields_a_range():
    text = reference_markdown()
    for section in SECTIONS:
        for _, spec in specs(section.params):
            assert spec.meaning, spec.key
            assert re.search(rf"^\| `{re.escape(spec.key)}` \|", text, re.M), spec.key
            if spec.kind in ("number", "vector", "interval"):
                for i in range(max(spec.size, 1)):
                    low, high = spec.bounds(i)
                    assert low is not None and high is not None, (section.path, spec.key)
                    assert low < high
            if spec.kind == "integer":
                assert spec.bounds()[0] is not None, spec.key  # seeds have no upper bound
