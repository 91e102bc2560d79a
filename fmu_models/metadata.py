"""The FMU's identity beyond its variables: version, author, copyright, licence, the tool
that generated it and when (``modelDescription.xml``, ``documentation/``).

One source each: the version, author and licence expression are the installed
``drillcosim`` distribution's (``pyproject.toml``), the licence text and the copyright
line its ``LICENSE`` file (at the root of a source checkout; in the metadata of an
installed wheel). The generation
time is never the time of the build, so that builds are reproducible and their cache
keys stable: it is ``SOURCE_DATE_EPOCH`` when set (the reproducible-builds convention),
else the commit time of the last git commit that changed ``fmu_models/`` (the FMU's
sources, variable table and generator), and absent outside a git checkout.
"""

from __future__ import annotations

import datetime
import functools
import os
import subprocess
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

DISTRIBUTION = "drillcosim"
#: Where the licence text goes in the FMU (FMI 3.0 section 2.5: documentation/licenses/).
LICENSE_PATH = "documentation/licenses/license.txt"


@dataclass(frozen=True)
class FmuMetadata:
    version: str
    author: str
    copyright: str  # the LICENSE file's copyright line
    license: str  # SPDX expression and where the text is
    license_text: str
    generation_tool: str
    generation_time: str | None  # xs:dateTime in UTC, or None when unknown


def _source_time() -> datetime.datetime | None:
    """SOURCE_DATE_EPOCH, else the time of the last commit that changed fmu_models/."""
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if epoch is None:
        package = Path(__file__).resolve().parent
        try:
            result = subprocess.run(
                ["git", "log", "-1", "--format=%ct", "--", "."], cwd=package, capture_output=True, text=True, timeout=30
            )
        except (OSError, subprocess.SubprocessError):
            return None
        epoch = result.stdout.strip() if result.returncode == 0 else ""
        if not epoch:
            return None
    try:
        return datetime.datetime.fromtimestamp(int(epoch), tz=datetime.UTC)
    except ValueError as error:
        raise ValueError(f"SOURCE_DATE_EPOCH = {epoch!r} (allowed: whole seconds since 1970)") from error


@functools.cache
def fmu_metadata() -> FmuMetadata:
    """The metadata of the FMUs this installation builds."""
    distribution = metadata.distribution(DISTRIBUTION)
    fields = distribution.metadata
    checkout = Path(__file__).resolve().parents[1] / "LICENSE"  # a source checkout (pip install -e .)
    text = checkout.read_text(encoding="utf-8") if checkout.exists() else distribution.read_text("licenses/LICENSE")
    if text is None:
        raise FileNotFoundError(f"no LICENSE beside fmu_models/ nor in the {DISTRIBUTION} distribution: reinstall it")
    copyright_line = next(line.strip() for line in text.splitlines() if line.strip().startswith("Copyright"))
    version = distribution.version
    time = _source_time()
    return FmuMetadata(
        version=version,
        author=fields["Author"],
        copyright=copyright_line,
        license=f"{fields['License-Expression']} (the text: {LICENSE_PATH})",
        license_text=text,
        generation_tool=f"{DISTRIBUTION} {version} (fmu_models)",
        generation_time=None if time is None else time.strftime("%Y-%m-%dT%H:%M:%SZ"),
    )
