"""The outputs of this tree's DrillString FMU against those of a git revision's, to the last bit.

    python benchmarks/compare_fmu.py --against REVISION [--duration 20] [--step 0.01]

For bench_fmu.py's cases (torsion and the paper's side friction turning at 5 rad/s, the stick_slip
scenario's well sticking and slipping at 4 rad/s from rest, the first without side friction, and the axial
model alone), runs both FMUs
(the revision's built as bench_fmu.py --against builds it) through fmpy in communication steps of --step s
and prints, per case: whether every Real output at every step is the same to the last bit, the largest
difference (absolute, and relative to the output's largest magnitude, with its name), and how the model's
state at the end compares, serialized, past its fingerprint (which names the sources, so it differs between
two trees): "bit for bit", "equal" with the number of its values that are zeros of the other sign (-0 for 0:
equal numbers), or "different". A speed change that keeps the results prints "bit for bit: True".
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
from bench_fmu import STICK_SLIP, TORSION, new_slave, revision_fmu
from fmpy import extract, read_model_description

from cosim.run.plant import default_fmu

CASES = {
    "torsion and side friction": TORSION,
    "stick-slip from rest": STICK_SLIP,
    "torsion without side friction": TORSION | {"side_friction_static": 0.0, "side_friction_kinetic": 0.0},
    "axial": {},
}
#: Bytes of a serialized state before its fields (magic, version, fingerprint) and after them (checksum).
STATE_HEADER, STATE_CHECKSUM = 24, 8


def run(unzipped: str, values: dict, duration: float, step: float) -> tuple[list[str], np.ndarray, bytes]:
    """The Real outputs' names, their values after every communication step, and the serialized state's
    fields at the end."""
    outputs = [
        v for v in read_model_description(unzipped).modelVariables if v.causality == "output" and v.type == "Real"
    ]
    slave, _ = new_slave(unzipped, values)
    rows = []
    for i in range(int(round(duration / step))):
        slave.doStep(i * step, step)
        rows.append(slave.getReal([v.valueReference for v in outputs]))
    state = bytes(slave.serializeFMUstate(slave.getFMUstate()))
    slave.terminate()
    slave.freeInstance()
    return [v.name for v in outputs], np.array(rows), state[STATE_HEADER:-STATE_CHECKSUM]


def state_comparison(ours: bytes, theirs: bytes) -> str:
    """How two serialized states compare (see the module docstring). The state ends with the model's arrays of
    doubles, so 8-byte values read back from its end are those doubles (and, before them, the scalar fields
    read as doubles, which compare by their bits all the same)."""
    if ours == theirs:
        return "bit for bit"
    if len(ours) != len(theirs):
        return "different (sizes)"
    count = len(ours) // 8
    a = np.frombuffer(ours[len(ours) - 8 * count :], dtype=np.float64)
    b = np.frombuffer(theirs[len(theirs) - 8 * count :], dtype=np.float64)
    same_bits = a.view(np.uint64) == b.view(np.uint64)
    if ours[: len(ours) - 8 * count] == theirs[: len(theirs) - 8 * count] and np.all(same_bits | (a == b)):
        return f"equal ({np.count_nonzero(~same_bits)} zeros of the other sign)"
    return "different"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--against", metavar="REVISION", required=True, help="the git revision to compare with")
    parser.add_argument("--duration", type=float, default=20.0, help="simulated seconds (default 20)")
    parser.add_argument("--step", type=float, default=0.01, help="communication step, s (default 0.01)")
    args = parser.parse_args()
    ours = extract(str(default_fmu()))
    with tempfile.TemporaryDirectory(prefix="compare-fmu-") as workspace:
        theirs = revision_fmu(args.against, Path(workspace))
        for label, values in CASES.items():
            names, a, state_a = run(ours, values, args.duration, args.step)
            _, b, state_b = run(theirs, values, args.duration, args.step)
            difference = np.abs(a - b).max(axis=0)
            relative = difference / np.maximum(np.abs(b).max(axis=0), np.finfo(float).tiny)
            worst = int(np.argmax(relative))
            print(
                f"{label}: {a.shape[1]} outputs x {a.shape[0]} steps, bit for bit: {a.tobytes() == b.tobytes()}; "
                f"largest difference {difference.max():.3g} (relative {relative[worst]:.3g}, {names[worst]}); "
                f"state at the end: {state_comparison(state_a, state_b)}"
            )


if __name__ == "__main__":
    main()
