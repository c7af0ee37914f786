"""The sparse search never contradicts the dense one.

For random parameter sets with any subset of the suspension elements set to
zero and any conicity in [0, 0.06], the two methods must give the same
outcome and, for a critical speed, the same speed to the search tolerance
(0.1 km/h) -- the sparse search either finds it or hands over to the dense
method itself, saying so.  Zero elements give roots at s = 0 (rigid motions)
and odd low-speed instabilities, which is where the sparse search used to
give confident wrong answers.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import railstab as rs
from railstab.cli import main

pytestmark = pytest.mark.slow

SUSPENSION_ELEMENTS = (
    "k_px", "C_px", "k_py", "C_py", "k_pz", "C_pz", "k_sy", "C_sy", "k_sz", "C_sz",
    "k_jtf", "C_jtf", "k_jtm", "C_jtm", "k_cx", "C_cx", "k_cz", "C_cz",
)  # fmt: skip
TOLERANCE_KMH = 0.1

parameter_sets = st.fixed_dictionaries(
    {
        "zero": st.sets(st.sampled_from(SUSPENSION_ELEMENTS), max_size=5),
        "lam": st.floats(0.0, 0.06, allow_nan=False),
    }
)


def _agree(n_cars: int, case: dict) -> None:
    params = rs.baseline().replace(lam=case["lam"], **{name: 0.0 for name in case["zero"]})
    model = rs.Trainset(params, n_cars)
    dense = rs.critical_speed(model, method="dense")
    sparse = rs.critical_speed(model, method="sparse")
    assert sparse.outcome == dense.outcome, (case, dense.outcome, sparse.outcome, sparse.warnings)
    if dense.outcome == "critical":
        # both brackets are verified and each lies within the tolerance below the crossing
        gap = abs(sparse.speed_kmh - dense.speed_kmh)
        assert gap <= TOLERANCE_KMH + 1e-6, (case, dense.speed_kmh, sparse.speed_kmh)


def _settings(examples: int):
    return settings(
        max_examples=examples,
        deadline=None,
        derandomize=True,
        suppress_health_check=[HealthCheck.too_slow],
    )


@_settings(6)
@given(parameter_sets)
def test_agreement_34_cars(case):
    _agree(34, case)


@_settings(4)
@given(parameter_sets)
def test_agreement_40_cars(case):
    _agree(40, case)


@_settings(2)
@given(parameter_sets)
def test_agreement_100_cars(case):
    _agree(100, case)


def test_cli_100_cars_zero_secondary_lateral_stiffness_gives_the_dense_answer(capsys):
    # the case: the sparse search printed "critical speed 50.0 km/h, 0.000 Hz"
    assert main(["critical-speed", "--cars", "100", "--set", "k_sy=0", "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    dense = rs.critical_speed(rs.Trainset(rs.baseline().replace(k_sy=0.0), 100), method="dense")
    assert printed["outcome"] == "critical"
    assert abs(printed["critical_speed_kmh"] - dense.speed_kmh) <= TOLERANCE_KMH + 1e-6
    assert np.isclose(printed["frequency_hz"], dense.frequency_hz, rtol=1e-3)
