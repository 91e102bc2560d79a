"""The FMU's sources/ as a tool vendor meets them: they compile as strict C99 with only
the FMI headers (no feature macros, no libm), the way fmpy compiles source FMUs, and the
result loads and runs in a host that links nothing but the C library; a plain build
exports the fmi functions only, and two source FMUs link into one program. The project's own
binary (the unit's cached object linked with the variant data compiled apart) runs as sources/
compiled as one unit with the same compiler and flags, to the last bit. The math functions that
replace libm's agree with it to the ulp."""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from repo_paths import TESTS

from cosim.run.plant import default_fmu, scenario_start_values
from cosim.scenarios.loader import load_scenario
from fmu_models.build import PACKAGE_DIR, build_fmu, compile_flags, fmi_headers_dir
from fmu_models.generate import SOURCE_FILES

HOST = TESTS / "fmu_host.c"
STRICT = ["-std=c99", "-pedantic-errors", "-Wall", "-Wextra", "-Werror", "-fPIC"]
#: The ISO C library functions the FMU may call (glibc's fortified __*_chk variants count as their function).
C_LIBRARY = {
    "calloc",
    "malloc",
    "free",
    "memcpy",
    "memmove",
    "memset",
    "memcmp",
    "snprintf",
    "vsnprintf",
    "strcmp",
    "strncmp",
    "strlen",
    "strcpy",
    "strchr",
    "fopen",
    "fread",
    "fseek",
    "ftell",
    "fclose",
}
OUTPUTS = ("top_velocity", "bit_force", "bit_velocity", "string_strain_energy")
STEPS, STEP = 500, 1e-3  # 0.5 s of the default FMU's case
#: The stick-slip scenario on 200 cells from rest at 4 rad/s: with torsion and side friction, the bit sticks and
#: slips within 6 s, long enough for any difference of round-off to grow (tests/fmu_models/drillstring/
#: test_wide_vectors.py runs the same case).
TORSION_FRICTION = {"simulation.cells": 200, "top_drive.speed": 4.0, "simulation.start_at_rest": True}
TORSION_FRICTION_STEPS = 6000
TORSION_FRICTION_OUTPUTS = (
    "top_velocity",
    "bit_force",
    "top_torque",
    "bit_torque",
    "bit_angular_velocity",
    "string_kinetic_energy",
    "side_friction_dissipation",
)


def cc(*args: str, cwd: Path | None = None) -> None:
    result = subprocess.run(["cc", *args], capture_output=True, text=True, cwd=cwd)
    assert result.returncode == 0, f"cc {' '.join(args)}:\n{result.stdout}{result.stderr}"


def observer(fmi_version: int) -> Path:
    """The Observer FMU of the default scenario with torsion (it reads a resource file: stdio)."""
    from cosim.run.observer import observer_fmu
    from cosim.scenarios.loader import load_scenario

    return observer_fmu(load_scenario().with_overrides({"torsion.enabled": True}), fmi_version=fmi_version)


#: Each model's FMU of an FMI version.
MODELS = {"DrillString": lambda fmi_version: default_fmu(fmi_version=fmi_version), "Observer": observer}


def unpacked(tmp_path: Path, fmi_version: int, model: str = "DrillString") -> Path:
    """The FMU unzipped, without its binaries."""
    target = tmp_path / f"fmi{fmi_version}"
    with zipfile.ZipFile(MODELS[model](fmi_version)) as fmu:
        fmu.extractall(target)
    shutil.rmtree(target / "binaries")
    return target


def strict_build(unzipped: Path, fmi_version: int, library: Path, *flags: str) -> Path:
    """sources/ compiled the plain way: strict C99, no -D, no -fvisibility, no -l."""
    sources = unzipped / "sources"
    cc(
        *STRICT,
        "-O2",
        "-shared",
        *flags,
        f"-I{fmi_headers_dir()}",
        f"-I{sources}",
        *[str(sources / name) for name in SOURCE_FILES[fmi_version]],
        "-o",
        str(library),
    )
    return library


def symbols(library: Path, which: str) -> set[str]:
    """Dynamic symbols of a library: which = "--defined-only" or "--undefined-only" (weak ones left out)."""
    result = subprocess.run(["nm", "-D", which, str(library)], capture_output=True, text=True, check=True)
    names = set()
    for line in result.stdout.splitlines():
        parts = line.split()
        if parts[-2] not in ("w", "v"):  # weak: the C runtime's optional hooks
            names.add(parts[-1].split("@")[0])
    return names


@pytest.fixture(scope="module")
def host(tmp_path_factory) -> Path:
    """fmu_host.c built without libm."""
    binary = tmp_path_factory.mktemp("host") / "fmu_host"
    cc("-std=c99", "-O2", f"-I{fmi_headers_dir()}", str(HOST), "-o", str(binary), "-ldl")
    return binary


def run_host(
    host: Path,
    library: Path,
    prefix: str = "-",
    fmu: Path | None = None,
    outputs: tuple[str, ...] = OUTPUTS,
    steps: int = STEPS,
) -> np.ndarray:
    """The ``outputs`` of ``library`` (the binary of ``fmu``, the default FMU if None) after ``steps`` steps."""
    md = read_model_description(str(fmu or default_fmu()))
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    result = subprocess.run(
        [str(host), str(library), md.guid, prefix, str(steps), repr(STEP), *[str(vrs[name]) for name in outputs]],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    return np.array([float(line) for line in result.stdout.split()])


@pytest.fixture(scope="module")
def shipped(host, tmp_path_factory) -> np.ndarray:
    """The outputs of the FMU's own binary after 0.5 s, from the host."""
    with zipfile.ZipFile(default_fmu()) as fmu:
        path = tmp_path_factory.mktemp("shipped") / "DrillString.so"
        path.write_bytes(fmu.read("binaries/linux64/DrillString.so"))
    return run_host(host, path)


@pytest.fixture(scope="module")
def strict_library(tmp_path_factory):
    """strict_build of a model's FMU of an FMI version, compiled once in this module: (fmi_version, model) -> path."""
    built: dict[tuple[int, str], Path] = {}

    def library(fmi_version: int, model: str = "DrillString") -> Path:
        if (fmi_version, model) not in built:
            tmp = tmp_path_factory.mktemp(f"strict-{model}-{fmi_version}")
            unzipped = unpacked(tmp, fmi_version, model)
            built[fmi_version, model] = strict_build(unzipped, fmi_version, tmp / f"{model}.so")
        return built[fmi_version, model]

    return library


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("fmi_version", [2, 3])
def test_sources_compile_as_strict_c99_and_call_only_the_c_library(strict_library, fmi_version, model):
    library = strict_library(fmi_version, model)
    exported = symbols(library, "--defined-only")
    assert exported and all(name.startswith(f"fmi{fmi_version}") for name in exported), sorted(exported)
    called = {name.removeprefix("__").removesuffix("_chk") for name in symbols(library, "--undefined-only")}
    assert called <= C_LIBRARY, f"outside the C library (libm, POSIX): {sorted(called - C_LIBRARY)}"


def test_plain_build_loads_and_runs_in_a_host_without_libm(strict_library, host, shipped):
    np.testing.assert_allclose(run_host(host, strict_library(2)), shipped, rtol=1e-12)
    assert np.all(np.isfinite(shipped))


def test_the_linked_binary_runs_as_a_one_unit_build_of_its_sources_to_the_last_bit(tmp_path, host):
    """The build compiles the unit once with the variant data extern and links the variant data compiled apart;
    the FMU's own sources/ compiled as one unit (the variant data static, as before the split) by the build's
    compiler (CC or cc) with its flags give the same outputs to the last bit: moving the data out of the unit
    changes nothing the model computes."""
    fmu = build_fmu(start_values=scenario_start_values(load_scenario("stick_slip").with_overrides(TORSION_FRICTION)))
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(tmp_path / "fmu")
    sources, one_unit = tmp_path / "fmu" / "sources", tmp_path / "one_unit.so"
    command = [
        os.environ.get("CC", "cc"),
        *compile_flags(),
        "-shared",
        f"-I{fmi_headers_dir()}",
        f"-I{sources}",
        *[str(sources / name) for name in SOURCE_FILES[2]],
        "-o",
        str(one_unit),
    ]
    subprocess.run(command, check=True)

    def outputs(library: Path) -> np.ndarray:
        return run_host(host, library, fmu=fmu, outputs=TORSION_FRICTION_OUTPUTS, steps=TORSION_FRICTION_STEPS)

    linked = outputs(tmp_path / "fmu" / "binaries" / "linux64" / "DrillString.so")
    assert np.all(np.isfinite(linked)) and linked[TORSION_FRICTION_OUTPUTS.index("side_friction_dissipation")] > 0
    np.testing.assert_array_equal(linked, outputs(one_unit))


@pytest.mark.skipif(shutil.which("cmake") is None, reason="fmpy's compile needs cmake (.ci/run installs it)")
def test_fmpy_compile_of_the_sources_loads_in_a_host_without_libm(tmp_path, host, shipped):
    """What `fmpy compile` does: its CMake project on sources/ (no libm, no flags of ours)."""
    from fmpy.build import build_platform_binary

    unzipped = unpacked(tmp_path, 2)
    (tmp_path / "build").mkdir()
    build_platform_binary(str(unzipped.resolve()), build_dir=str(tmp_path / "build"))
    library = unzipped / "binaries" / "linux64" / "DrillString.so"
    np.testing.assert_allclose(run_host(host, library), shipped, rtol=1e-12)


def global_symbols(objects: list[Path]) -> set[str]:
    result = subprocess.run(
        ["nm", "--defined-only", "--extern-only", *map(str, objects)], capture_output=True, text=True, check=True
    )
    return {line.split()[-1] for line in result.stdout.splitlines() if len(line.split()) == 3}


@pytest.mark.parametrize("fmi_version", [2, 3])
def test_object_file_defines_no_global_but_the_fmi_functions(tmp_path, fmi_version):
    sources = unpacked(tmp_path, fmi_version) / "sources"
    cc(
        *STRICT,
        "-O0",  # the symbols do not depend on the optimisation (the -O2 build is the test above's)
        "-c",
        f"-I{fmi_headers_dir()}",
        f"-I{sources}",
        str(sources / SOURCE_FILES[fmi_version][0]),
        "-o",
        str(tmp_path / "fmu.o"),
    )
    names = global_symbols([tmp_path / "fmu.o"])
    assert names and all(name.startswith(f"fmi{fmi_version}") for name in names), sorted(names)


def test_two_source_fmus_link_into_one_library(tmp_path):
    """Static linking of source FMUs: two copies with their own FMI3_FUNCTION_PREFIX (fmpy's
    FMI 2 header ignores FMI2_FUNCTION_PREFIX) link into one library without a clash (at -O0: the symbols
    are those of any optimisation)."""
    sources = unpacked(tmp_path, 3) / "sources"
    objects = []
    for prefix in ("A_", "B_"):
        objects.append(tmp_path / f"{prefix}fmu.o")
        cc(
            *STRICT,
            "-O0",
            "-c",
            f"-DFMI3_FUNCTION_PREFIX={prefix}",
            f"-I{fmi_headers_dir()}",
            f"-I{sources}",
            str(sources / SOURCE_FILES[3][0]),
            "-o",
            str(objects[-1]),
        )
    cc("-shared", *map(str, objects), "-o", str(tmp_path / "both.so"))
    names = global_symbols(objects)
    assert {"A_fmi3DoStep", "B_fmi3DoStep"} <= names
    assert all(name.startswith(("A_fmi3", "B_fmi3")) for name in names), sorted(names)


MATH_DRIVER = r"""
#include <stdio.h>
#include "fmu_math.h"
int main(void) {
    double x;
    while (scanf("%lf", &x) == 1) printf("%a %a %a %a\n", fmu_sin(x), fmu_cos(x), fmu_sqrt(x), fmu_floor(x));
    return fmu_fabs(-1.0) == 1.0 ? 0 : 1;
}
"""


def test_math_functions_agree_with_the_c_library(tmp_path):
    """fmu_math.h (the FMU's replacement of libm) against numpy's libm: as documented there."""
    (tmp_path / "driver.c").write_text(MATH_DRIVER)
    cc(*STRICT, "-O2", f"-I{PACKAGE_DIR}", "driver.c", "-o", "driver", cwd=tmp_path)
    rng = np.random.default_rng(0)
    angles = rng.uniform(0.0, math.pi, 20_000)
    wide = rng.uniform(-1e6, 1e6, 20_000)
    positive = 10.0 ** rng.uniform(-320, 308, 20_000)
    special = np.array(
        [
            0.0,
            -0.0,
            -1.0,
            -0.5,
            0.5,
            1.0,
            4.0,
            math.pi,
            math.pi / 2,
            5e-324,
            1.7976931348623157e308,
            math.inf,
            -math.inf,
            math.nan,
        ]
    )
    x = np.concatenate([angles, wide, positive, special])
    result = subprocess.run(
        [str(tmp_path / "driver")], input="\n".join(map(repr, x.tolist())), capture_output=True, text=True, check=True
    )
    sin, cos, sqrt, floor = np.array(
        [[float.fromhex(v) for v in line.split()] for line in result.stdout.splitlines()]
    ).T

    def ulps(a, b):
        return np.abs(a - b) / np.spacing(np.abs(b))

    inclinations, moderate = slice(0, 20_000), slice(0, 40_000)
    assert ulps(sin[inclinations], np.sin(angles)).max() <= 1
    assert ulps(cos[inclinations], np.cos(angles)).max() <= 1
    assert ulps(sin[moderate], np.sin(x[moderate])).max() <= 2
    assert ulps(cos[moderate], np.cos(x[moderate])).max() <= 2
    roots = slice(40_000, 60_000)
    assert ulps(sqrt[roots], np.sqrt(positive)).max() <= 1
    assert np.mean(sqrt[roots] == np.sqrt(positive)) > 0.999  # correctly rounded but in rare near-ties
    with np.errstate(invalid="ignore"):
        expected = np.sqrt(special)
    finite = np.isfinite(expected) & (special > 0)
    assert ulps(sqrt[-14:][finite], expected[finite]).max() <= 1
    np.testing.assert_array_equal(sqrt[-14:][~finite], expected[~finite])  # 0, -0, inf; nan for x < 0 and nan
    np.testing.assert_array_equal(sin[-3:], [math.nan] * 3)
    np.testing.assert_array_equal(floor, np.floor(x))


if sys.platform != "linux":  # nm, dlopen and the linux64 binary are what these tests read
    pytestmark = pytest.mark.skip(reason="Linux only")
