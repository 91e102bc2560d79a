"""Build the DrillString FMU: generate, compile against fmpy's FMI headers, zip, cache.

Two FMUs from the same model and variable table: FMI 2.0 Co-Simulation
(``DrillString.fmu``, the default) and FMI 3.0 Co-Simulation (``DrillString-fmi3.fmu``).
Each ``.fmu`` holds ``modelDescription.xml``, the shared library for this platform
(``binaries/linux64`` for FMI 2, ``binaries/x86_64-linux`` for FMI 3), ``sources/``
(one C99 file to compile, listed in ``<SourceFiles>`` for FMI 2 and in
``sources/buildDescription.xml`` for FMI 3, which includes the others beside it; it needs
the C library only, not libm), so it is also a source FMU that other platforms can
compile, and ``documentation/`` (``index.html``: variables, limits, how to build; the
licence in ``licenses/``). Nothing from the FMI standard is vendored: the headers come
from the installed ``fmpy`` package (``fmpy/c-code``).

The start values of parameters and inputs are the variable table's placeholders
unless the caller gives the case the FMU should run with no settings
(``start_values``, name -> value): the project's default FMU is built by
:func:`cosim.run.plant.default_fmu` with the paper's case of the default scenario.

Builds are cached under ``$DRILLCOSIM_CACHE`` (default ``~/.cache/drillcosim``), keyed
by a hash of every file of the FMU but its binary (sources, model description, documentation)
and the compiler command,
and written atomically, so concurrent sweep workers can call :func:`build_fmu` safely.
"""

from __future__ import annotations

import hashlib
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import fmpy

from fmu_models.documentation import index_html
from fmu_models.drillstring.variables import MODEL_IDENTIFIER
from fmu_models.generate import (
    INCLUDED_FILES,
    LAYER_FILES,
    MODEL_FILES,
    SOURCE_FILES,
    StartValues,
    build_description_fmi3,
    c_header,
    model_description,
    model_description_fmi3,
    model_guid,
    state_fingerprint,
)
from fmu_models.metadata import LICENSE_PATH, fmu_metadata

PACKAGE_DIR = Path(__file__).resolve().parent
_SOURCE_PATHS = {
    **{name: PACKAGE_DIR / "drillstring" / name for name in MODEL_FILES},
    **{name: PACKAGE_DIR / name for name in (*LAYER_FILES, *SOURCE_FILES[2], *SOURCE_FILES[3])},
}
HEADER_NAME = "model_variables.h"
FMI_VERSIONS = (2, 3)
#: -fno-trapping-math: the model reads no floating-point exception flag, and without it the compiler may not
#: compute both arms of a select where one could raise one, so the AVX2 and baseline copies of the contact
#: loops stay scalar (with it the same values, twice the speed on a CPU without AVX-512: docs/decisions.md).
CFLAGS = ["-std=c99", "-pedantic", "-O3", "-fno-trapping-math", "-fPIC", "-shared", "-Wall", "-Wextra", "-Werror"]
#: With DRILLCOSIM_SANITIZE=1: a separate build of the same sources under AddressSanitizer and
#: UndefinedBehaviorSanitizer (with float-to-integer overflow, which -fsanitize=undefined leaves
#: out), stopping at the first report. Its cache key differs by these flags. A Python host must
#: preload the ASan runtime (LD_PRELOAD=$(cc -print-file-name=libasan.so), see .ci/run).
SANITIZE_FLAGS = [
    "-fsanitize=address,undefined,float-cast-overflow",
    "-fno-sanitize-recover=all",
    "-fno-omit-frame-pointer",
    "-g",
]


class BuildError(RuntimeError):
    """The C compiler or the packaging failed; the message holds the compiler output."""


def fmi_headers_dir() -> Path:
    """fmpy's copy of the FMI 2/3 headers."""
    return Path(fmpy.__file__).resolve().parent / "c-code"


def platform_dir(fmi_version: int) -> str:
    """The binaries/ folder name of this platform for an FMI version."""
    machine = platform.machine()
    if not sys.platform.startswith("linux") or machine not in ("x86_64", "aarch64"):
        raise BuildError(f"building the binary on {sys.platform}/{machine} is not supported; use the FMU's sources/")
    if fmi_version == 2:
        if machine != "x86_64":
            raise BuildError(f"FMI 2.0 defines no binaries folder for linux on {machine}; build the FMI 3.0 FMU")
        return "linux64"
    return f"{machine}-linux"


def fmu_name(fmi_version: int) -> str:
    return f"{MODEL_IDENTIFIER}.fmu" if fmi_version == 2 else f"{MODEL_IDENTIFIER}-fmi3.fmu"


def generated_sources(start_values: StartValues | None = None) -> dict[str, bytes]:
    """Every C file and header of both FMI versions, and the generated variable header."""
    sources = {name: path.read_bytes() for name, path in _SOURCE_PATHS.items()}
    sources[HEADER_NAME] = c_header(
        model_guid(sources, start_values), state_fingerprint(sources), start_values
    ).encode()
    return sources


def fmu_files(fmi_version: int, start_values: StartValues | None = None) -> dict[str, bytes]:
    """Every file of the FMU but its binary, by its path in the archive."""
    every = generated_sources(start_values)
    guid = model_guid({k: v for k, v in every.items() if k != HEADER_NAME}, start_values)
    names = (*SOURCE_FILES[fmi_version], *INCLUDED_FILES, HEADER_NAME)
    files = {f"sources/{name}": every[name] for name in names}
    if fmi_version == 3:
        files["sources/buildDescription.xml"] = build_description_fmi3().encode()
        files["modelDescription.xml"] = model_description_fmi3(guid, start_values).encode()
    else:
        files["modelDescription.xml"] = model_description(guid, start_values).encode()
    files["documentation/index.html"] = index_html(fmi_version, guid, start_values).encode()
    files[LICENSE_PATH] = fmu_metadata().license_text.encode()
    return files


def cache_root() -> Path:
    return Path(os.environ.get("DRILLCOSIM_CACHE", Path.home() / ".cache" / "drillcosim"))


def compile_flags() -> list[str]:
    """The compiler flags of this build: CFLAGS, plus SANITIZE_FLAGS with DRILLCOSIM_SANITIZE=1."""
    sanitize = os.environ.get("DRILLCOSIM_SANITIZE", "0")
    if sanitize not in ("0", "1"):
        raise BuildError(f"DRILLCOSIM_SANITIZE = {sanitize!r} (allowed: 0 or 1)")
    return CFLAGS + (SANITIZE_FLAGS if sanitize == "1" else [])


def _compiler() -> str:
    return os.environ.get("CC", "cc")


def build_fmu(
    output: str | os.PathLike | None = None, fmi_version: int = 2, start_values: StartValues | None = None
) -> Path:
    """Return the path of the built FMU (FMI 2.0 by default, or 3.0), building it if its inputs changed.

    ``start_values`` (name -> value, parameters and inputs) replace the variable table's
    placeholders as the FMU's start values. With ``output``, the FMU is also copied there
    (a directory or a file path) and that path is returned.
    """
    if fmi_version not in FMI_VERSIONS:
        raise ValueError(f"fmi_version = {fmi_version!r} is not supported: allowed {FMI_VERSIONS}")
    files = fmu_files(fmi_version, start_values)
    flags = compile_flags()
    key = hashlib.sha256()
    for name in sorted(files):
        key.update(name.encode() + files[name])
    key.update(" ".join([_compiler(), *flags, str(fmi_headers_dir())]).encode())
    cached = cache_root() / "fmu" / key.hexdigest()[:16] / fmu_name(fmi_version)
    if not cached.exists():
        _build_into(cached, files, flags, fmi_version)
    if output is None:
        return cached
    target = Path(output)
    if target.is_dir():
        target = target / cached.name
    target.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(cached, target)
    return target


def _build_into(target: Path, files: dict[str, bytes], flags: list[str], fmi_version: int) -> None:
    target.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="drillcosim-build-") as tmp:
        work = Path(tmp)
        for name, data in files.items():
            (work / name).parent.mkdir(parents=True, exist_ok=True)
            (work / name).write_bytes(data)
        src = work / "sources"
        binary = work / f"{MODEL_IDENTIFIER}.so"
        command = [
            _compiler(),
            *flags,
            f"-I{fmi_headers_dir()}",
            f"-I{src}",
            *[str(src / name) for name in SOURCE_FILES[fmi_version]],
            "-o",
            str(binary),
        ]
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0:
            raise BuildError(f"compiling the FMU failed ({' '.join(command)}):\n{result.stdout}{result.stderr}")
        staged = work / target.name
        with zipfile.ZipFile(staged, "w", zipfile.ZIP_DEFLATED) as fmu:
            fmu.writestr("modelDescription.xml", files["modelDescription.xml"])
            fmu.write(binary, f"binaries/{platform_dir(fmi_version)}/{MODEL_IDENTIFIER}.so")
            for name, data in sorted(files.items()):
                if name != "modelDescription.xml":
                    fmu.writestr(name, data)
        # Atomic: a concurrent builder either sees no file or a complete one.
        partial = target.with_suffix(f".{os.getpid()}.partial")
        shutil.copyfile(staged, partial)
        os.replace(partial, target)


def validate_fmu_file(path: str | os.PathLike, fmi_version: int | None = None) -> list[str]:
    """fmpy's validation of the FMU at ``path``, and with ``fmi_version`` (2 or 3) that the FMU is
    of that FMI version (its ``modelDescription.xml``'s ``fmiVersion``): problems, empty if none."""
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    fmu = Path(path)
    if not fmu.exists():
        return [f"{fmu}: no such file"]
    problems = list(validate_fmu(str(fmu)))
    if problems or fmi_version is None:
        return problems
    declared = read_model_description(str(fmu), validate=False).fmiVersion
    if declared.split(".")[0] != str(fmi_version):
        return [f"an FMI {declared} FMU (fmiVersion in its modelDescription.xml), not FMI {fmi_version}.0 as requested"]
    return []
