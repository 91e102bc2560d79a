"""Record the JSV 2019 code's runs that tests/fmu_models/drillstring/test_jsv2019.py compares our FMU against.

    python benchmarks/jsv2019_records.py CODE_DIR [--work DIR] [--duration 80] [--cells 1000 2000 4000]

CODE_DIR holds the ``Coupled/`` folder of github.com/ulfjakob/AxialTorsionalDrillString (MIT licence;
not part of this repository: fetch it yourself). Each case (20 and 60 rpm on each number of their
cells) is run in Octave by ``benchmarks/jsv2019_driver.m`` into ``WORK/jsv_<rpm>rpm_<cells>.csv`` (a
case whose CSV is already there is not run again: 4000 cells take several minutes per simulated
minute), then every case is stored, decimated to ``--decimate`` of their 3 ms steps and in float32, in
``tests/data/jsv2019/records.npz``. Prints each case's CSV header (their grid, Octave's version).
"""

from __future__ import annotations

import argparse
import subprocess
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DRIVER = ROOT / "benchmarks" / "jsv2019_driver.m"
OUT = ROOT / "tests" / "data" / "jsv2019" / "records.npz"
RPMS = (20, 60)
#: The columns stored (the driver's CSV columns but t, which the file gives by its sampling interval).
COLUMNS = (
    "bit_velocity",
    "bit_angular_velocity",
    "depth_of_cut",
    "bit_contact",
    "bit_force_law",
    "bit_torque_law",
    "bit_force",
    "bit_torque",
    "top_force",
    "top_torque",
)
STEP = 3e-3


def run_case(code_dir: Path, work: Path, rpm: int, cells: int, duration: float) -> Path:
    """The driver's CSV of one case, run in Octave unless it is already in ``work``."""
    csv = work / f"jsv_{rpm}rpm_{cells}.csv"
    if not csv.exists():
        subprocess.run(
            [
                "octave",
                "-q",
                "--no-gui",
                "--no-window-system",
                str(DRIVER),
                str(code_dir),
                str(rpm),
                str(cells),
                str(duration),
                str(csv),
            ],
            check=True,
            stderr=subprocess.DEVNULL,
        )
    return csv


def read_case(csv: Path, decimate: int) -> tuple[str, np.ndarray]:
    """(header line, the COLUMNS of every ``decimate``-th row from row ``decimate`` on, float32)."""
    with csv.open() as f:
        header = f.readline().lstrip("# ").strip()
        names = f.readline().strip().split(",")
    data = np.loadtxt(csv, delimiter=",", skiprows=2)
    if not np.allclose(data[:, 0], STEP * np.arange(1, len(data) + 1)):
        raise ValueError(f"{csv}: column t is not the 3 ms steps 0.003, 0.006, ... s the records assume")
    picked = data[decimate - 1 :: decimate, [names.index(c) for c in COLUMNS]]
    return header, picked.astype(np.float32)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("code_dir", type=Path, help="their Coupled/ folder")
    parser.add_argument(
        "--work", type=Path, default=Path("/tmp/jsv2019"), help="where the CSVs go (default %(default)s)"
    )
    parser.add_argument("--duration", type=float, default=80.0, help="simulated s per case (default %(default)s)")
    parser.add_argument("--cells", type=int, nargs="+", default=[1000, 2000, 4000], help="their p.P values")
    parser.add_argument("--decimate", type=int, default=2, help="keep every n-th 3 ms step (default %(default)s)")
    args = parser.parse_args(argv)
    args.work.mkdir(parents=True, exist_ok=True)
    arrays: dict[str, np.ndarray] = {"columns": np.array(COLUMNS), "interval": np.array(STEP * args.decimate)}
    headers = []
    for cells in args.cells:
        for rpm in RPMS:
            header, values = read_case(run_case(args.code_dir, args.work, rpm, cells, args.duration), args.decimate)
            arrays[f"rpm{rpm}_cells{cells}"] = values
            headers.append(header)
            print(header)
    arrays["headers"] = np.array(headers)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(OUT, **arrays)
    print(f"wrote {OUT.relative_to(ROOT)} ({OUT.stat().st_size / 1e6:.2f} MB)")


if __name__ == "__main__":
    main()
