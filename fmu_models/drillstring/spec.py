"""The DrillString model as the generator and the builder see it (:class:`fmu_models.spec.ModelSpec`)."""

from __future__ import annotations

from pathlib import Path

from fmu_models.drillstring import limits, variables
from fmu_models.spec import ModelSpec

SPEC = ModelSpec(
    identifier=variables.MODEL_IDENTIFIER,
    directory=Path(__file__).resolve().parent,
    model_files=(
        "model.c",
        "model.h",
        "survey.c",
        "checks.c",
        "grid.c",
        "transport.c",
        "friction.c",
        "top.c",
        "bit.c",
        "bodies.c",
        "steady_state.c",
        "step.c",
        "outputs.c",
    ),
    variables=variables.VARIABLES,
    units=variables.UNITS,
    description=(
        "Multi-section drill string in a directional well with a bit-rock law (Auriol, Kazemi, "
        "Niculescu, MSSP 2021): axial waves and, with torsion, torsional waves, a PI top drive, Coulomb "
        "side friction, bit sticking and lift-off, a regenerative bit law; an imposed top force or hook "
        "speed; Riemann invariants on a characteristic grid."
    ),
    c_prefix="DS",
    c_constants=(
        ("MAX_SECTIONS", variables.MAX_SECTIONS, ""),
        ("MAX_SURVEY_POINTS", variables.MAX_SURVEY_POINTS, ""),
        ("MAX_CELLS", variables.MAX_CELLS, ""),
        ("CFL_WARNING", variables.CFL_WARNING, "a section below this CFL is reported"),
    ),
    default_experiment=(0.0, 20.0, 0.001),
    variables_note=(
        "SI units; force positive in compression, velocity positive downward, x = 0 at the top. Arrays "
        f"are shown once (section[1..{variables.MAX_SECTIONS}], survey[1..{variables.MAX_SURVEY_POINTS}]): "
        "only the first n_sections sections and n_survey survey points are used."
    ),
    capabilities=limits.capabilities,
    limits=limits.limits,
)
