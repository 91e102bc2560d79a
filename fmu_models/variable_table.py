"""What every FMU of this layout shares about its variables: the :class:`Variable` record, the
numbering of value references and the limits of the FMI layer (slave.c).

A model's own table (``fmu_models/<model>/variables.py``) is a tuple of :class:`Variable`; the
generator (:mod:`fmu_models.generate`) turns it into the C header ``model_variables.h`` and the
model descriptions, the same way for every model.

Value references: Reals are numbered from 0, Integers from 1000, Booleans from 2000, in the order
of the table. The FMI 3.0 FMU adds the independent variable ``time`` (3000).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

#: FMI 2 input derivatives: orders 1 to this are accepted (the generated header's FMU_MAX_INPUT_ORDER).
MAX_INPUT_ORDER = 2
#: Most internal steps from the start time, 2^52: beyond it start + m dt and start + (m + 1) dt are no
#: longer distinct doubles (the generated header's FMU_MAX_STEPS).
MAX_INTERNAL_STEPS = 2**52

TYPE_BASE = {"Real": 0, "Integer": 1000, "Boolean": 2000}
#: FMI 3.0 only: the independent variable (time, s) has its own value reference.
TIME_VALUE_REFERENCE = 3000


@dataclass(frozen=True)
class Variable:
    """One scalar FMI variable.

    ``c_name`` is the stem of the model's C macro ``<prefix>_<R|I|B>_<c_name>`` (its index among
    the variables of its type); for array elements it names the array (the macro then gives the
    first element's index).
    """

    name: str
    type: str
    causality: str
    variability: str
    start: float | int | bool | None
    description: str
    c_name: str
    unit: str | None = None
    display_unit: str | None = None
    minimum: float | int | None = None
    maximum: float | int | None = None
    initial: str | None = None
    #: For an array element: the description of the whole array (index written i or j).
    array_description: str | None = None


def value_references(variables: Sequence[Variable]) -> dict[str, int]:
    """The value reference of every variable of the table ``variables``, by name: its position among the
    variables of the same type, plus the type's base (one pass over the table)."""
    counts = dict.fromkeys(TYPE_BASE, 0)
    references = {}
    for v in variables:
        references[v.name] = TYPE_BASE[v.type] + counts[v.type]
        counts[v.type] += 1
    return references
