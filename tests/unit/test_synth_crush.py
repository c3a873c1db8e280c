"""Campbell relations run backwards and the synthetic crush profile (pycrash_data.synth.crush)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pycrash_data.synth.crush import (
    crush_profile_m,
    damaged_width_m,
    mean_crush_m,
    stiffness_a_n_per_m,
    stiffness_b1_per_s,
)
from pycrash_data.units import (
    KG_PER_LB,
    M_PER_IN,
    MPS_PER_KMH,
    MPS_PER_MPH,
    N_PER_M2_PER_LBF_PER_IN2,
    N_PER_M_PER_LBF_PER_IN,
)


def test_si_oracle_of_stiffness_md_runs_backwards():
    # Source: docs/stiffness.md SI oracle — m = 1500 kg, V = 56 km/h, uniform C = 0.5 m, L = 1.5 m,
    # b0 = 8 km/h -> b1 = 26.667 1/s, A = 59 259 N/m, B = 711 111 N/m^2 (quoted to 5 figures: rel 1e-4).
    m, length, b0, speed = 1500.0, 1.5, 8.0 * MPS_PER_KMH, 56.0 * MPS_PER_KMH
    assert stiffness_b1_per_s(711_111.0, m, length) == pytest.approx(26.667, rel=1e-4)
    assert damaged_width_m(59_259.0, 711_111.0, m, b0) == pytest.approx(1.5, rel=1e-4)
    assert stiffness_a_n_per_m(711_111.0, m, length, b0) == pytest.approx(59_259.0, rel=1e-4)
    assert mean_crush_m(speed, b0, 26.6667) == pytest.approx(0.5, rel=1e-4)


def test_us_oracle_of_stiffness_md_runs_backwards():
    # Source: docs/stiffness.md US oracle — W = 3000 lb, V = 30 mph, uniform C = 20 in, L = 60 in,
    # b0 = 5 mph -> b1 = 22.00 1/s, A = 250.72 lb/in, B = 62.680 lb/in^2 (5 figures: rel 2e-4).
    m, length = 3000.0 * KG_PER_LB, 60.0 * M_PER_IN
    b0, speed = 5.0 * MPS_PER_MPH, 30.0 * MPS_PER_MPH
    b = 62.680 * N_PER_M2_PER_LBF_PER_IN2
    assert stiffness_b1_per_s(b, m, length) == pytest.approx(22.00, rel=2e-4)
    assert stiffness_a_n_per_m(b, m, length, b0) / N_PER_M_PER_LBF_PER_IN == pytest.approx(250.72,
                                                                                           rel=2e-4)
    assert mean_crush_m(speed, b0, 22.0) / M_PER_IN == pytest.approx(20.0, rel=2e-4)


@given(mean=st.floats(0.2, 0.9), setback=st.floats(0.0, 0.3))
def test_profile_trapezoid_average_is_the_mean_crush(mean, setback):
    # Source: docs/stiffness.md trapezoid average C = (C1/2 + C2 + C3 + C4 + C5 + C6/2)/5 — exact.
    if setback >= mean / 0.64:
        return
    c = crush_profile_m(mean, setback)[0]
    assert (c[0] / 2 + c[1] + c[2] + c[3] + c[4] + c[5] / 2) / 5 == pytest.approx(mean, rel=1e-12)
    np.testing.assert_allclose(c, c[::-1], rtol=1e-12)  # mirror symmetric about the centre
    # corners (u = ±1) set back by `setback` from the centre, C3/C4 (u = ±0.2) by 0.04·setback
    assert c.max() - c.min() == pytest.approx(0.96 * setback, abs=1e-12)


def test_profile_has_the_shape_of_test_10146():
    # Source: NHTSA test 10146 DPD1-6 = 380 466 511 518 489 370 mm: corner set-back about 140 mm and
    # C2/C5 about 50 mm below the centre (parabola u^2 at u = 0.6: 0.36 x 140 = 50), within 15 mm.
    c = crush_profile_m(0.4718, 0.14)[0] * 1000.0
    measured = np.array([380, 466, 511, 518, 489, 370])
    symmetric = 0.5 * (measured + measured[::-1])
    np.testing.assert_allclose(c, symmetric, atol=15.0)


def test_profile_rejects_a_setback_larger_than_the_crush():
    with pytest.raises(ValueError, match="set-back"):
        crush_profile_m(0.1, 0.2)
