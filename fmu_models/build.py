"""Build the DrillString FMU: generate, compile against fmpy's FMI headers, zip, cache.

The ``.fmu`` holds ``modelDescription.xml``, the ``binaries/linux64`` shared library and
``sources/`` (the C files and the generated header, listed in ``<SourceFiles>``), so it
is also a source FMU that other platforms can compile. Nothing from the FMI standard is
vendored: the headers come from the installed ``fmpy`` package (``fmpy/c-code``).

Builds are cached under ``$DRILLCOSIM_CACHE`` (default ``~/.cache/drillcosim``), keyed
by a hash of every input (sources, variable table, compiler command), and written
atomically, so concurrent sweep workers can call :func:`build_fmu` safely.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import fmpy

from fmu_models.drillstring.variables import MODEL_IDENTIFIER
from fmu_models.generate import SOURCE_FILES, c_header, model_description, model_guid

PACKAGE_DIR = Path(__file__).resolve().parent
_SOURCE_PATHS = {
    "model.c": PACKAGE_DIR / "drillstring" / "model.c",
    "model.h": PACKAGE_DIR / "drillstring" / "model.h",
    "fmi2_slave.c": PACKAGE_DIR / "fmi2_slave.c",
}
HEADER_NAME = "model_variables.h"
CFLAGS = ["-std=c99", "-O3", "-fPIC", "-shared", "-fvisibility=hidden", "-Wall", "-Wextra", "-Werror",
          "-D_DEFAULT_SOURCE"]
LIBS = ["-lm"]  # fmpy's own CMake build does not link libm; the model needs it.


class BuildError(RuntimeError):
    """The C compiler or the packaging failed; the message holds the compiler output."""


def fmi_headers_dir() -> Path:
    """fmpy's copy of the FMI 2/3 headers."""
    return Path(fmpy.__file__).resolve().parent / "c-code"


def platform_dir() -> str:
    if not sys.platform.startswith("linux"):
        raise BuildError(f"building the binary on {sys.platform} is not supported; use the sources/ of the FMU")
    return "linux64"


def generated_sources() -> dict[str, bytes]:
    """The files that go into ``sources/``: the C files and the generated header."""
    sources = {name: path.read_bytes() for name, path in _SOURCE_PATHS.items()}
    guid = model_guid(sources)
    sources[HEADER_NAME] = c_header(guid).encode()
    return sources


def _cache_root() -> Path:
    return Path(os.environ.get("DRILLCOSIM_CACHE", Path.home() / ".cache" / "drillcosim"))


def _compiler() -> str:
    return os.environ.get("CC", "cc")


def build_fmu(output: str | os.PathLike | None = None) -> Path:
    """Return the path of the built ``DrillString.fmu``, building it if its inputs changed.

    With ``output``, the FMU is also copied there (a directory or a file path) and that
    path is returned.
    """
    sources = generated_sources()
    guid = model_guid({k: v for k, v in sources.items() if k != HEADER_NAME})
    xml = model_description(guid)
    key = hashlib.sha256()
    for name in sorted(sources):
        key.update(name.encode() + sources[name])
    key.update(xml.encode())
    key.update(" ".join([_compiler(), *CFLAGS, *LIBS, str(fmi_headers_dir())]).encode())
    cached = _cache_root() / "fmu" / key.hexdigest()[:16] / f"{MODEL_IDENTIFIER}.fmu"
    if not cached.exists():
        _build_into(cached, sources, xml)
    if output is None:
        return cached
    target = Path(output)
    if target.is_dir():
        target = target / cached.name
    target.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(cached, target)
    return target


def _build_into(target: Path, sources: dict[str, bytes], xml: str) -> None:
    target.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="drillcosim-build-") as tmp:
        work = Path(tmp)
        src = work / "sources"
        src.mkdir()
        for name, data in sources.items():
            (src / name).write_bytes(data)
        binary = work / f"{MODEL_IDENTIFIER}.so"
        command = [_compiler(), *CFLAGS, f"-I{fmi_headers_dir()}", f"-I{src}",
                   *[str(src / name) for name in SOURCE_FILES], "-o", str(binary), *LIBS]
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0:
            raise BuildError(f"compiling the FMU failed ({' '.join(command)}):\n{result.stdout}{result.stderr}")
        staged = work / target.name
        with zipfile.ZipFile(staged, "w", zipfile.ZIP_DEFLATED) as fmu:
            fmu.writestr("modelDescription.xml", xml)
            fmu.write(binary, f"binaries/{platform_dir()}/{MODEL_IDENTIFIER}.so")
            for name, data in sorted(sources.items()):
                fmu.writestr(f"sources/{name}", data)
        # Atomic: a concurrent builder either sees no file or a complete one.
        partial = target.with_suffix(f".{os.getpid()}.partial")
        shutil.copyfile(staged, partial)
        os.replace(partial, target)


def validate_fmu_file(path: str | os.PathLike | None = None) -> list[str]:
    """fmpy's validation of the FMU (built if no path is given): a list of problems, empty if none."""
    from fmpy.validation import validate_fmu

    fmu = Path(path) if path is not None else build_fmu()
    if not fmu.exists():
        return [f"{fmu}: no such file"]
    return list(validate_fmu(str(fmu)))
