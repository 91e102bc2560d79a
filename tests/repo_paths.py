"""Where things are, for tests at any depth of ``tests/``: the repository, the tests' folder, their data."""

from __future__ import annotations

from pathlib import Path

#: The tests' folder (its helpers, ``data/``, the C host and the fuzz worker).
TESTS = Path(__file__).resolve().parent
#: The repository's root (README.md, docs/, the packages).
ROOT = TESTS.parent
DATA = TESTS / "data"
