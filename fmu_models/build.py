"""Build an FMU of a model (the DrillString plant by default): generate, compile against fmpy's
FMI headers, link, zip, cache.

A model is a :class:`fmu_models.spec.ModelSpec` (``fmu_models/<model>/spec.py``: the plant
:data:`fmu_models.drillstring.spec.SPEC`, the observer :data:`fmu_models.observer.spec.SPEC`);
every model is built by the same code with the same FMI layer. Two FMUs from the same model and
variable table: FMI 2.0 Co-Simulation (``<identifier>.fmu``, the default, e.g.
``DrillString.fmu``) and FMI 3.0 Co-Simulation (``<identifier>-fmi3.fmu``).
Each ``.fmu`` holds ``modelDescription.xml``, the shared library for this platform
(``binaries/linux64`` for FMI 2, ``binaries/x86_64-linux`` for FMI 3), ``sources/``
(one C99 file to compile, listed in ``<SourceFiles>`` for FMI 2 and in
``sources/buildDescription.xml`` for FMI 3, which includes the others beside it; it needs
the C library only, not libm), so it is also a source FMU that other platforms can
compile, and ``documentation/`` (``index.html``: variables, limits, how to build; the
licence in ``licenses/``), and ``resources/`` when the caller gives resource files (``resources``,
name -> bytes: every file the model reads, ``model.resources``, must be among them). Nothing from
the FMI standard is vendored: the headers come from the installed ``fmpy`` package (``fmpy/c-code``).

The start values of parameters and inputs are the variable table's placeholders
unless the caller gives the case the FMU should run with no settings
(``start_values``, name -> value): the project's default FMU is built by
:func:`cosim.run.plant.default_fmu` with the paper's case of the default scenario.

The generated ``model_variables.h`` is the same for every build of the model's sources; what differs
between builds (the GUID, the state fingerprint and the start values, the *variant data*) is in the
generated ``model_variant_data.h``, which ``sources/`` compiles as static data of the one unit. The
binary is built in two parts: the unit without the variant data (:func:`unit_files`) compiled once
with ``-DFMU_VARIANT_DATA_EXTERN`` (it then declares them, hidden) into a cached object
(:func:`unit_object`), and ``model_variant_data.h`` compiled alone, the two linked into the shared
library in one call of the compiler (:func:`link_variant`, which a build with other flags, the tests'
baseline loops, calls too). Another set of start values or resources (an Observer for
another well, a plant for another scenario) so compiles a few lines, not the model: 0.04-0.12 s
instead of 0.5-6 s (docs/decisions.md, "The variant data apart from the compiled unit"). The binary
computes what a one-unit build of ``sources/`` with the same compiler and flags computes, to the
last bit (tested), and exports the fmi functions only.

Builds are cached under ``$DRILLCOSIM_CACHE`` (default ``~/.cache/drillcosim``, :func:`cache_root`):
the FMU in ``fmu/``, keyed by a hash of every file of the FMU but its binary (sources, model
description, documentation, resources) and the compiler command; the unit's object in ``obj/``,
keyed by a hash of the unit's files, the compiler, the flags and the FMI headers' path (so the
sanitizer build, DRILLCOSIM_SANITIZE=1, has objects of its own). Both are written atomically, so
concurrent sweep workers and test workers can call :func:`build_fmu` safely; an object is compiled
by one of them, the others wait for it.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import uuid
import zipfile
from collections.abc import Mapping
from pathlib import Path

import fmpy

from fmu_models.documentation import index_html
from fmu_models.drillstring.spec import SPEC as DRILLSTRING
from fmu_models.generate import (
    HEADER_NAME,
    LAYER_FILES,
    SOURCE_FILES,
    VARIANT_HEADER_NAME,
    StartValues,
    build_description_fmi3,
    c_header,
    included_files,
    model_description,
    model_description_fmi3,
    model_guid,
    state_fingerprint,
    variant_data_header,
)
from fmu_models.metadata import LICENSE_PATH, fmu_metadata
from fmu_models.spec import ModelSpec

PACKAGE_DIR = Path(__file__).resolve().parent
#: The FMI layer's files, the same for every model.
LAYER_PATHS = {name: PACKAGE_DIR / name for name in (*LAYER_FILES, *SOURCE_FILES[2], *SOURCE_FILES[3])}
#: Resource files by their name in ``resources/`` (the FMU's ``resources/<name>``).
Resources = Mapping[str, bytes]
FMI_VERSIONS = (2, 3)
#: -fno-trapping-math: the model reads no floating-point exception flag, and without it the compiler may not
#: compute both arms of a select where one could raise one, so the AVX2 and baseline copies of the contact
#: loops stay scalar (with it the same values, twice the speed on a CPU without AVX-512: docs/decisions.md).
CFLAGS = ["-std=c99", "-pedantic", "-O3", "-fno-trapping-math", "-fPIC", "-Wall", "-Wextra", "-Werror"]
#: The binary build's switch: the unit declares the variant data (model_variables.h), which a unit of their own defines.
VARIANT_DATA_EXTERN = "-DFMU_VARIANT_DATA_EXTERN"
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


def fmu_name(fmi_version: int, model: ModelSpec = DRILLSTRING) -> str:
    """The file name of the model's FMU of an FMI version."""
    return f"{model.identifier}.fmu" if fmi_version == 2 else f"{model.identifier}-fmi3.fmu"


def source_paths(model: ModelSpec = DRILLSTRING) -> dict[str, Path]:
    """Every C file and header of the model's FMUs (both FMI versions) by its name in ``sources/``."""
    return {**model.source_paths(), **LAYER_PATHS}


def _checked_resources(model: ModelSpec, resources: Resources | None) -> dict[str, bytes]:
    given = dict(resources or {})
    missing = [name for name in model.resources if name not in given]
    if missing:
        raise ValueError(
            f"resources: the {model.identifier} FMU reads {', '.join(model.resources)}; "
            f"missing {', '.join(missing)} (given: {', '.join(sorted(given)) or 'none'})"
        )
    for name in given:
        if not name or "/" in name or "\\" in name or name.startswith("."):
            raise ValueError(f"resources: file name {name!r} (allowed: a plain file name, no directory)")
    return given


def _hashed(sources: Mapping[str, bytes], resources: Resources) -> dict[str, bytes]:
    """What the GUID and the state fingerprint follow: the C files and the resources."""
    return {**sources, **{f"resources/{name}": data for name, data in resources.items()}}


def generated_sources(
    model: ModelSpec = DRILLSTRING, start_values: StartValues | None = None, resources: Resources | None = None
) -> dict[str, bytes]:
    """Every C file and header of both FMI versions, the generated variable header and the generated
    variant data (whose GUID and state fingerprint follow the resources too)."""
    sources = {name: path.read_bytes() for name, path in source_paths(model).items()}
    hashed = _hashed(sources, resources or {})
    sources[HEADER_NAME] = c_header(model).encode()
    sources[VARIANT_HEADER_NAME] = variant_data_header(
        model, model_guid(model, hashed, start_values), state_fingerprint(model, hashed), start_values
    ).encode()
    return sources


def unit_files(fmi_version: int, model: ModelSpec = DRILLSTRING) -> tuple[str, ...]:
    """The files of the FMU's one translation unit without the variant data, by their name in ``sources/``:
    the same for every set of start values and resources, so the binary build compiles them once."""
    return (*SOURCE_FILES[fmi_version], *included_files(model), HEADER_NAME)


def fmu_files(
    fmi_version: int,
    start_values: StartValues | None = None,
    model: ModelSpec = DRILLSTRING,
    resources: Resources | None = None,
) -> dict[str, bytes]:
    """Every file of the FMU but its binary, by its path in the archive."""
    resources = _checked_resources(model, resources)
    every = generated_sources(model, start_values, resources)
    written = {k: v for k, v in every.items() if k not in (HEADER_NAME, VARIANT_HEADER_NAME)}
    guid = model_guid(model, _hashed(written, resources), start_values)
    files = {f"sources/{name}": every[name] for name in (*unit_files(fmi_version, model), VARIANT_HEADER_NAME)}
    if fmi_version == 3:
        files["sources/buildDescription.xml"] = build_description_fmi3(model).encode()
        files["modelDescription.xml"] = model_description_fmi3(model, guid, start_values).encode()
    else:
        files["modelDescription.xml"] = model_description(model, guid, start_values).encode()
    files["documentation/index.html"] = index_html(model, fmi_version, guid, start_values).encode()
    files[LICENSE_PATH] = fmu_metadata().license_text.encode()
    files.update({f"resources/{name}": data for name, data in resources.items()})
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
    output: str | os.PathLike | None = None,
    fmi_version: int = 2,
    start_values: StartValues | None = None,
    model: ModelSpec = DRILLSTRING,
    resources: Resources | None = None,
) -> Path:
    """Return the path of the built FMU of ``model`` (the plant by default; FMI 2.0 by default, or
    3.0), building it if its inputs changed.

    ``start_values`` (name -> value, parameters and inputs) replace the variable table's
    placeholders as the FMU's start values; ``resources`` (name -> bytes) go into its
    ``resources/`` (every file ``model.resources`` names must be there). With ``output``, the
    FMU is also copied there (a directory or a file path) and that path is returned.
    """
    if fmi_version not in FMI_VERSIONS:
        raise ValueError(f"fmi_version = {fmi_version!r} is not supported: allowed {FMI_VERSIONS}")
    files = fmu_files(fmi_version, start_values, model, resources)
    flags = compile_flags()
    key = hashlib.sha256()
    for name in sorted(files):
        key.update(name.encode() + files[name])
    key.update(" ".join([_compiler(), *flags, str(fmi_headers_dir())]).encode())
    cached = cache_root() / "fmu" / key.hexdigest()[:16] / fmu_name(fmi_version, model)
    if not cached.exists():
        _build_into(cached, files, flags, fmi_version, model)
    if output is None:
        return cached
    target = Path(output)
    if target.is_dir():
        target = target / cached.name
    target.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(cached, target)
    return target


def _run_compiler(command: list[str], what: str) -> None:
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise BuildError(f"{what} failed ({' '.join(command)}):\n{result.stdout}{result.stderr}")


def unit_object(sources: Path, fmi_version: int, model: ModelSpec, flags: list[str]) -> Path:
    """The object of the FMU's translation unit without its variant data (:func:`unit_files`, in the
    directory ``sources``), compiled with ``FMU_VARIANT_DATA_EXTERN`` unless the cache has it.

    Cached under ``<cache root>/obj``, keyed by a hash of those files (names and contents), the compiler,
    the flags and the FMI headers' path, so every variant of the same sources (other start values, other
    resources) links the same object. One builder compiles it, under a lock beside it (a concurrent builder of
    the same object waits, then links it), into a file of its own renamed onto the object: a builder that
    finds it without the lock sees either no object or a whole one.
    """
    names = unit_files(fmi_version, model)
    key = hashlib.sha256()
    for name in sorted(names):
        key.update(name.encode() + b"\0" + (sources / name).read_bytes())
    key.update(" ".join([_compiler(), *flags, VARIANT_DATA_EXTERN, str(fmi_headers_dir())]).encode())
    target = cache_root() / "obj" / key.hexdigest()[:16] / f"{Path(SOURCE_FILES[fmi_version][0]).stem}.o"
    if target.exists():
        return target
    target.parent.mkdir(parents=True, exist_ok=True)
    with target.with_name(f"{target.name}.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        if target.exists():  # a concurrent builder compiled it meanwhile
            return target
        # A name no other builder uses (process and a random part), which the compiler creates with the usual mode.
        partial = target.with_name(f"{target.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.partial")
        try:
            _run_compiler(
                [
                    _compiler(),
                    *flags,
                    VARIANT_DATA_EXTERN,
                    f"-I{fmi_headers_dir()}",
                    f"-I{sources}",
                    "-c",
                    *[str(sources / name) for name in SOURCE_FILES[fmi_version]],
                    "-o",
                    str(partial),
                ],
                "compiling the FMU",
            )
            os.replace(partial, target)
        finally:
            partial.unlink(missing_ok=True)
    return target


def link_variant(sources: Path, fmi_version: int, model: ModelSpec, flags: list[str], binary: Path) -> Path:
    """The FMU's shared library at ``binary``: the cached :func:`unit_object` of ``sources`` (compiled with
    ``flags`` if the cache lacks it) linked with the variant data of ``sources``, compiled alone."""
    _run_compiler(
        [
            _compiler(),
            *flags,
            VARIANT_DATA_EXTERN,
            f"-I{sources}",
            "-shared",
            str(unit_object(sources, fmi_version, model, flags)),
            "-x",
            "c",
            str(sources / VARIANT_HEADER_NAME),
            "-o",
            str(binary),
        ],
        "linking the FMU",
    )
    return binary


def _build_into(target: Path, files: dict[str, bytes], flags: list[str], fmi_version: int, model: ModelSpec) -> None:
    """Compile the FMU's binary (the cached :func:`unit_object` linked with its variant data compiled alone),
    zip it with ``files`` and write the FMU at ``target`` atomically."""
    target.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="drillcosim-build-") as tmp:
        work = Path(tmp)
        for name, data in files.items():
            (work / name).parent.mkdir(parents=True, exist_ok=True)
            (work / name).write_bytes(data)
        binary = link_variant(work / "sources", fmi_version, model, flags, work / f"{model.identifier}.so")
        staged = work / target.name
        with zipfile.ZipFile(staged, "w", zipfile.ZIP_DEFLATED) as fmu:
            fmu.writestr("modelDescription.xml", files["modelDescription.xml"])
            fmu.write(binary, f"binaries/{platform_dir(fmi_version)}/{model.identifier}.so")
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
