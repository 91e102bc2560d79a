"""What an FMU model of this layout is, for the generator and the builder: :class:`ModelSpec`.

A model is a package ``fmu_models/<model>/``: its variable table (``variables.py``), its C files
(``model.c``, which includes the others, and ``model.h``, which names its state arrays and includes
the FMI layer's ``model_interface.h``), the text of its documentation and the names of the resource
files it reads. The FMI layer (``slave.c``, ``slave_state.c``, ``fmi2_functions.c``,
``fmi3_functions.c``), the generator (:mod:`fmu_models.generate`) and the builder
(:func:`fmu_models.build.build_fmu`) are the same for every model; each model's package defines its
one ``SPEC`` (``fmu_models/<model>/spec.py``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from fmu_models.variable_table import Variable

#: A unit: its base-unit exponents and an optional display unit (name, factor).
Unit = tuple[Mapping[str, int], tuple[str, float] | None]


@dataclass(frozen=True)
class ModelSpec:
    """One FMU model: everything the generator and the builder need besides the FMI layer."""

    #: The FMI model identifier: the shared library's and the FMU file's name.
    identifier: str
    #: The package directory holding the model's C files.
    directory: Path
    #: The model's C files, ``model.c`` (which includes the others) and ``model.h`` first.
    model_files: tuple[str, ...]
    #: The variable table, in value-reference order (:mod:`fmu_models.variable_table`).
    variables: tuple[Variable, ...]
    #: The units its variables use, by name.
    units: Mapping[str, Unit]
    #: One paragraph: what the model computes (the model description's and the documentation's).
    description: str
    #: The stem of the model's own C macros in ``model_variables.h`` (``<prefix>_R_<c_name>``...).
    c_prefix: str
    #: The model's constants as C macros ``<prefix>_<name>``: (name, value, comment), from its table.
    c_constants: tuple[tuple[str, float | int | str, str], ...]
    #: The model description's DefaultExperiment: start time, stop time, step size (s).
    default_experiment: tuple[float, float, float]
    #: The documentation's paragraph before its variables table (conventions, arrays).
    variables_note: str
    #: The documentation's "Capabilities" paragraphs.
    capabilities: Callable[[], Sequence[str]]
    #: The documentation's "Limits": (heading, paragraphs) per part.
    limits: Callable[[], Sequence[tuple[str, Sequence[str]]]]
    #: The files the model reads from the FMU's ``resources/`` (none: it needs no resource directory).
    resources: tuple[str, ...] = ()
    #: FMI 2 input derivatives (canInterpolateInputs): False for a sampled model, which holds its inputs.
    interpolates_inputs: bool = True
    #: Communication steps must end on the model's grid start + k dt (a sampled model's outputs are
    #: those of a sample, never interpolated between two).
    steps_on_grid: bool = False

    def source_paths(self) -> dict[str, Path]:
        """The model's C files by their name in the FMU's ``sources/``."""
        return {name: self.directory / name for name in self.model_files}
