"""Figures a test measures (errors, margins, rates), kept for pytest's terminal summary instead of printed.

``report(...)`` takes what ``print`` would; the lines are shown after the run, under the
test that measured them, when output capture is off (``pytest -s``), as the docs' study
commands run.
"""

from __future__ import annotations

import os

#: (test id, line) in the order the tests reported them.
LINES: list[tuple[str, str]] = []


def report(*values: object) -> None:
    """Keep ``values``, joined by spaces, under the running test's id."""
    test = os.environ.get("PYTEST_CURRENT_TEST", "").rsplit(" ", 1)[0]
    LINES.append((test, " ".join(str(v) for v in values).strip("\n")))
