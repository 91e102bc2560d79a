"""The builder caches the .fmu by the hash of its inputs and rebuilds when a source changes; a model's resources
are required, plain file names, shipped in resources/ and part of the GUID."""

from __future__ import annotations

import dataclasses
import shutil

import pytest

from fmu_models import build
from fmu_models.observer.spec import SPEC as OBSERVER
from fmu_models.signal_table import variables as signal_table
from fmu_models.signal_table.spec import SPEC as SIGNAL_TABLE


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
