"""docs/ssp.md's table of the SignalTable FMU's variables is generated from its variable table."""

from __future__ import annotations

from repo_paths import ROOT

from tools.readme_table import SIGNAL_TABLE_BEGIN, SIGNAL_TABLE_END, signal_table_table


def test_the_ssp_doc_table_is_generated_from_the_variable_table():
    text = (ROOT / "docs" / "ssp.md").read_text(encoding="utf-8")
    block = text.split(SIGNAL_TABLE_BEGIN, 1)[1].split(SIGNAL_TABLE_END, 1)[0]
    assert block.strip() == signal_table_table().strip(), "regenerate with: python -m tools.readme_table docs/ssp.md"
