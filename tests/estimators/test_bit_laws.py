"""The bit's law (estimators.well.Bit): the estimators that fit the paper's linear law (8) refuse a bit that cuts by
the regenerative law, naming the field, before they compute anything; the law and the blades are validated."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from estimators.calibration import WellCalibrator
from estimators.direct import DirectEstimator, OnlineDirectEstimator
from estimators.joint_direct import JointDirectEstimator, OnlineJointDirectEstimator
from scenario_helpers import paper_well

DT = 1e-3
T = np.arange(4000) * DT
SIGNAL = np.sin(2 * np.pi * T)
REFUSED = r"bit.law = 'regenerative' is out of range: allowed 'linear' for {}.*, which fits the paper's linear bit law"


def regenerative_well():
    well = paper_well()
    return dataclasses.replace(well, bit=dataclasses.replace(well.bit, law="regenerative"))


@pytest.mark.parametrize(
    "what, run",
    [
        ("Algorithm 2 \\(the bit balance", lambda w: DirectEstimator(w).fit(T, SIGNAL, SIGNAL)),
        ("Algorithm 2 online", lambda w: OnlineDirectEstimator(w, DT).reset()),
        ("Algorithm 2 on both bit balances", lambda w: JointDirectEstimator(w).fit(T, *4 * (SIGNAL,))),
        ("Algorithm 2 on both bit balances", lambda w: OnlineJointDirectEstimator(w, DT).reset()),
        ("the well's calibration", lambda w: WellCalibrator(w).fit(T, SIGNAL, SIGNAL)),
    ],
)
def test_an_estimator_of_the_linear_law_refuses_a_regenerative_bit(what, run):
    with pytest.raises(ValueError, match=REFUSED.format(what)):
        run(regenerative_well())


def test_the_bits_law_and_blades_are_checked():
    bit = paper_well().bit
    assert (bit.law, bit.blades) == ("linear", 4)
    with pytest.raises(ValueError, match=r"bit.law = 'delayed' is out of range: allowed 'linear' or 'regenerative'"):
        dataclasses.replace(bit, law="delayed")
    for blades in (0, 2.0, True):
        with pytest.raises(ValueError, match=r"bit.blades = .* is out of range: allowed an integer >= 1"):
            dataclasses.replace(bit, blades=blades)
