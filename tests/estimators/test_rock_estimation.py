"""FMU -> reconstruction -> Algorithms 1 and 2 on noise-free simulator data, and the SWD start fusion.

Truths: Algorithm 2 against the simulated eps; Algorithm 1 against (31) of the rock's
true Vp (its own target, cosim.run.geophones), and its Vp, Vs against the rock's. Measured
(20 s, 500 cells, Wiener smoother, interpolated input), error of eps in %:
direct +0.02 / +0.01 / +0.00, SWD +0.3 / +0.1 / +0.0 (sand, sandstone, granite);
Vp, Vs within 0.05 %. With held inputs (centred) direct was -1.5 / -0.9 / -0.7.
"""

from __future__ import annotations

import numpy as np
import pytest
from figures import report

from cosim.run.geophones import GeophoneArray, scenario_record
from cosim.run.simulation import simulate
from cosim.scenarios.loader import load_scenario, paper_case, paper_rocks
from cosim.studies.noisy_trials import rock_scenario
from estimators.pipelines import estimate_direct, estimate_swd, reconstruct, record_span
from estimators.reconstruction import BitReconstructor
from estimators.rock_relations import intrinsic_energy_from_vp, vp_from_intrinsic_energy

DT = 1e-3


@pytest.fixture(scope="module")
def reconstructor():
    return BitReconstructor(load_scenario().well, smoother="wiener").fit(np.arange(2) * DT)  # records of step DT


@pytest.fixture(scope="module")
def cases(fmu_path, reconstructor):
    """rock name -> (scenario, rock, bit estimate, noise-free SWD record)."""
    out = {}
    for name, rock in paper_rocks().items():
        scenario = rock_scenario(paper_case(), rock)
        result = simulate(scenario, fmu_path, progress=False)
        s, sampled = result.signals, result.sampled
        bit, _ = reconstruct(reconstructor, s["t"], sampled["top_force"], sampled["top_velocity"])
        out[name] = scenario, rock, bit, scenario_record(scenario, s["t"], s["bit_force"], GeophoneArray())
    return out


@pytest.mark.parametrize("name", list(paper_rocks()))
def test_direct_recovers_the_simulated_eps(cases, name):
    scenario, rock, bit, _ = cases[name]
    result = estimate_direct(scenario.well, bit)
    error = result.intrinsic_energy / rock.intrinsic_energy - 1.0
    report(f"{rock.name}: direct eps {result.intrinsic_energy / 1e6:.3f} MPa, error {100 * error:+.2f} %")
    assert abs(error) < 0.02


@pytest.mark.parametrize("name", list(paper_rocks()))
def test_swd_recovers_vp_vs_and_eq31_of_vp(cases, name):
    scenario, rock, bit, record = cases[name]
    result = estimate_swd(scenario.well, bit, record)
    target = float(intrinsic_energy_from_vp(rock.vp))
    report(
        f"{rock.name}: SWD eps {result.intrinsic_energy / 1e6:.3f} MPa ((31) of Vp {target / 1e6:.3f}, "
        f"simulated {rock.intrinsic_energy / 1e6:g}), Vp {result.vp:.2f}, Vs {result.vs:.2f} m/s"
    )
    assert result.intrinsic_energy == pytest.approx(target, rel=0.02)
    assert result.vp == pytest.approx(rock.vp, rel=0.01)
    assert result.vs == pytest.approx(rock.vs, rel=0.01)


def test_swd_started_from_the_direct_estimate(cases):
    """The start is Algorithm 2 on the bit force Algorithm 1 reads: the estimate over the record's span."""
    scenario, _, bit, record = cases["sandstone"]
    direct = estimate_direct(scenario.well, record_span(scenario.well, bit, record)[0])
    fused = estimate_swd(scenario.well, bit, record, vp_init_from="direct")
    assert fused.vp_init == pytest.approx(float(vp_from_intrinsic_energy(direct.intrinsic_energy)), rel=1e-12)
    assert fused.vp == pytest.approx(estimate_swd(scenario.well, bit, record).vp, rel=1e-6)


def test_ml_start_needs_an_estimate(cases):
    scenario, _, bit, record = cases["sandstone"]
    with pytest.raises(ValueError, match="needs the network's estimate"):
        estimate_swd(scenario.well, bit, record, vp_init_from="ml")
    fused = estimate_swd(scenario.well, bit, record, vp_init_from="ml", ml_intrinsic_energy=lambda: 1e12)
    assert fused.vp_init == 8000.0  # (31)^-1 of an absurd eps is clipped into the search range
