"""The builder caches the .fmu by the hash of its inputs and rebuilds when a source changes; a variant of the same
sources (other start values and resources) compiles its variant data only and links the cached object of the rest;
a model's resources are required, plain file names, shipped in resources/ and part of the GUID."""

from __future__ import annotations

import dataclasses
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from fmpy import extract

from fmu_harness import open_slave
from fmu_models import build
from fmu_models.observer.spec import SPEC as OBSERVER
from fmu_models.signal_table import variables as signal_table
from fmu_models.signal_table.spec import SPEC as SIGNAL_TABLE
from fmu_models.signal_table.table import build_signal_table


def test_build_is_cached_and_redone_when_a_source_changes(tmp_path, monkeypatch):
    # The cache is the layer's, the same for every model: the small table player builds in a fraction of the
    # plant's compile time.
    monkeypatch.setenv("DRILLCOSIM_CACHE", str(tmp_path / "cache"))
    copy = tmp_path / "model"
    shutil.copytree(SIGNAL_TABLE.directory, copy, ignore=shutil.ignore_patterns("*.py", "__pycache__"))
    model = dataclasses.replace(SIGNAL_TABLE, directory=copy)
    table = {signal_table.TABLE_FILE: b"0,1\n1,2\n"}

    first = build.build_fmu(model=model, resources=table)
    stamp = first.stat().st_mtime_ns
    assert build.build_fmu(model=model, resources=table) == first
    assert first.stat().st_mtime_ns == stamp  # not rebuilt

    (copy / "model.c").write_text((copy / "model.c").read_text() + "\n/* a change */\n")
    second = build.build_fmu(model=model, resources=table)
    assert second != first
    assert second.exists() and first.exists()


@pytest.fixture
def compiler_log(tmp_path, monkeypatch) -> Path:
    """The file where a wrapper of the compiler (CC, the same for every build of the test, as the cache keys want)
    logs the arguments of each call, one line a call; a call that compiles (-c) waits $CC_UNIT_DELAY s first.
    The cache is the test's own, cold."""
    log = tmp_path / "cc.log"
    wrapper = tmp_path / "cc"
    wrapper.write_text(
        f'#!/bin/sh\necho "$@" >> "{log}"\ncase " $* " in *" -c "*) sleep "${{CC_UNIT_DELAY:-0}}";; esac\n'
        f'exec {os.environ.get("CC", "cc")} "$@"\n'
    )
    wrapper.chmod(0o755)
    monkeypatch.setenv("CC", str(wrapper))
    monkeypatch.setenv("DRILLCOSIM_CACHE", str(tmp_path / "cache"))
    return log


def logged_calls(log: Path) -> list[list[str]]:
    """The compiler's calls logged since the log was last removed, each as its arguments."""
    calls = [line.split() for line in log.read_text().splitlines()]
    log.unlink()
    return calls


def given(call: list[str], suffix: str) -> list[str]:
    """The arguments of a call that end with ``suffix``."""
    return [arg for arg in call if arg.endswith(suffix)]


def test_a_variant_compiles_its_variant_data_only_and_links_the_cached_object(tmp_path, compiler_log):
    """The first variant compiles the FMU's unit into the object cache and links it with its variant data; the
    second (other start values, another table) compiles none of the unit's files and links the same object, and
    plays its own table with its own start value (held), so the variant data linked are its own."""

    def calls(build_one):
        fmu = build_one()
        return fmu, logged_calls(compiler_log)

    first, first_calls = calls(lambda: build_signal_table([0.0, 1.0], [0.0, 1.0], held=False))
    second, second_calls = calls(lambda: build_signal_table([0.0, 2.0], [1.0, 3.0], held=True))
    assert second != first
    compile_unit, link_first = first_calls
    assert "-c" in compile_unit and given(compile_unit, "/sources/fmi2_functions.c")
    (link_second,) = second_calls
    assert given(link_second, "/sources/fmi2_functions.c") == [] and "-c" not in link_second
    for link in (link_first, link_second):
        assert given(link, "/sources/model_variant_data.h")
    (cached,) = (tmp_path / "cache" / "obj").glob("*/*.o")
    assert given(link_first, ".o") == given(link_second, ".o") == [str(cached)]
    assert value_after(first, 0.5) == 0.5  # linear between its rows
    assert value_after(second, 1.0) == 1.0  # held at its first row's value


def test_concurrent_builders_of_two_variants_compile_the_unit_once(compiler_log, monkeypatch):
    """Two processes build two variants of the same sources at once on a cold cache, the unit's compile slowed by
    2 s so that both ask for the object while it is being compiled: one compiles it, the other waits for it (the
    lock beside the object) and links it; each gets its own FMU."""
    monkeypatch.setenv("CC_UNIT_DELAY", "2")
    code = (
        "import sys; from fmu_models.signal_table.table import build_signal_table; "
        "print(build_signal_table([0.0, 1.0], [0.0, float(sys.argv[1])]))"
    )
    builders = [
        subprocess.Popen([sys.executable, "-c", code, value], stdout=subprocess.PIPE, text=True) for value in "12"
    ]
    fmus = {builder.communicate(timeout=120)[0].strip() for builder in builders}
    assert [builder.returncode for builder in builders] == [0, 0] and len(fmus) == 2
    calls = logged_calls(compiler_log)
    assert len(calls) == 3 and sum("-c" in call for call in calls) == 1, calls


def value_after(fmu, time):
    """The FMU's value after one step from 0 to ``time``."""
    slave = open_slave(extract(str(fmu)), start_time=0.0)
    slave.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=time)
    value = slave.get("value")[0]
    slave.fmu.terminate()
    slave.fmu.freeInstance()
    return value


def test_build_copies_to_the_output_path(tmp_path):
    target = build.build_fmu(tmp_path / "out" / "My.fmu")
    assert target == tmp_path / "out" / "My.fmu"
    assert target.read_bytes() == build.build_fmu().read_bytes()
    assert build.build_fmu(tmp_path) == tmp_path / "DrillString.fmu"


def test_a_model_is_not_built_without_the_resources_it_reads():
    with pytest.raises(ValueError, match="the Observer FMU reads observer.bin; missing observer.bin"):
        build.fmu_files(2, model=OBSERVER)
    with pytest.raises(ValueError, match=r"file name '../x' \(allowed: a plain file name"):
        build.fmu_files(2, model=OBSERVER, resources={"observer.bin": b"", "../x": b""})


def test_the_resources_go_into_resources_and_the_guid():
    first = build.fmu_files(2, model=OBSERVER, resources={"observer.bin": b"one"})
    second = build.fmu_files(2, model=OBSERVER, resources={"observer.bin": b"two"})
    assert first["resources/observer.bin"] == b"one"
    assert first["modelDescription.xml"] != second["modelDescription.xml"]  # the GUID follows the resource
