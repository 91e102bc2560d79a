"""docs/observer.md's variables table is the Observer FMU's own (generated from its variable table)."""

from __future__ import annotations

from repo_paths import ROOT

from tools.readme_table import OBSERVER_BEGIN, OBSERVER_END, observer_table


def test_the_observer_doc_table_is_generated_from_the_variable_table():
    text = (ROOT / "docs" / "observer.md").read_text(encoding="utf-8")
    block = text.split(OBSERVER_BEGIN, 1)[1].split(OBSERVER_END, 1)[0]
    assert block.strip() == observer_table().strip(), "regenerate with: python -m tools.readme_table docs/observer.md"
