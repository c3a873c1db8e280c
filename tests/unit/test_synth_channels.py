"""Synthetic barrier-cell and accelerometer channels and their defects (pycrash_data.synth.channels)."""

from __future__ import annotations

import numpy as np
import pytest

from pycrash_data.stiffness.barrier import decode_cell
from pycrash_data.synth.channels import (
    ACCEL_NOISE_G,
    CELL_NOISE_N,
    DEFECT_KINDS,
    NFP,
    NLP,
    accelerometer_channels,
    apply_defects,
    barrier_channels,
    finish_channel,
    sample_times_s,
)
from pycrash_data.synth.pulse import fit_loading_law, simulate_impact
from pycrash_data.synth.wall import WALLS, footprint_patterns
from pycrash_data.units import G_MPS2

MASS, SPEED = 1600.0, 56.0 / 3.6


@pytest.fixture(scope="module")
def impact():
    law = fit_loading_law(MASS, SPEED, 0.12, 1.2, 80_000.0, 1.0e6, 0.5)
    return law, simulate_impact(law, MASS, SPEED, sample_times_s())


def _channels(impact, wall="11x16", seed=0):
    law, history = impact
    early, late = footprint_patterns(WALLS[wall], 1.2, 0.45)
    rng = np.random.default_rng(seed)
    return [finish_channel(c) for c in (
        accelerometer_channels(history, MASS, 56.0, rng)
        + barrier_channels(WALLS[wall], early, late, history, law.max_crush_m, rng))]


def test_time_axis_is_that_of_test_10146():
    # Source: NHTSA test 10146 channels — NFP -500, NLP 2999, DELT 100 us: 3500 samples from -0.05 s
    # to 0.2999 s.
    t = sample_times_s()
    assert (NFP, NLP, t.size) == (-500, 2999, 3500)
    assert t[0] == pytest.approx(-0.05) and t[-1] == pytest.approx(0.2999)


def test_cells_sum_to_the_barrier_force_with_compression_negative(impact):
    # Source: docs/nhtsa-format.md — Fx compression is negative; bias removed by the pre-trigger mean,
    # the cells sum to -F within 6 sigma of the summed noise (sqrt(176) x 60 N) plus its bias error.
    _, history = impact
    cells = [c for c in _channels(impact) if c.fields["SENTYP"] == "LC"]
    assert len(cells) == 176
    pre = history.time_s < 0
    total = sum(c.values - c.values[pre].mean() for c in cells)
    sigma = np.sqrt(len(cells)) * CELL_NOISE_N * (1 + 1 / np.sqrt(pre.sum()))
    assert np.max(np.abs(total + history.force_n)) < 6 * sigma
    assert total.min() < -0.9 * history.force_n.max()


def test_accelerometers_read_minus_force_over_mass(impact):
    # Source: Newton's second law on a rigid vehicle, a = -F/m, in g (g0 = 9.80665 m/s^2); within 6
    # sigma of the noise.
    _, history = impact
    accels = [c for c in _channels(impact) if c.fields["SENTYP"] == "AC"]
    assert [c.fields["SENATT"] for c in accels] == ["FLLR", "FLRR"]
    pre = history.time_s < 0
    for c in accels:
        assert (c.fields["AXIS"], c.fields["YUNITS"], c.fields["INIVEL"]) == ("XG", "G'S", 56.0)
        residual = c.values - c.values[pre].mean() + history.force_n / (MASS * G_MPS2)
        assert np.max(np.abs(residual)) < 6 * ACCEL_NOISE_G * 1.05


@pytest.mark.parametrize("wall", sorted(WALLS))
def test_cells_are_named_as_nhtsa_names_them(impact, wall):
    # Source: docs/nhtsa-format.md and test 10146 — SENATT LCrrcc, INSCOM "BARRIER C-04 Fx", row A the
    # top; decoded with the project's barrier-cell decoder.
    cells = [c for c in _channels(impact, wall) if c.fields["SENTYP"] == "LC"]
    geometry = WALLS[wall]
    decoded = [decode_cell(c.fields["SENATT"], c.fields["INSCOM"], c.fields["YUNITS"],
                           c.fields["AXIS"]) for c in cells]
    assert {(d.row, d.column) for d in decoded} == {(r, k) for r in range(geometry.rows)
                                                    for k in range(geometry.columns)}
    assert all(d.quantity == "Fx" for d in decoded)
    assert cells[0].fields["INSCOM"] == "BARRIER A-01 Fx"


def test_every_defect_kind_at_rate_one(impact):
    _, history = impact
    channels = _channels(impact)
    out, defects = apply_defects(channels, 1.0, history, MASS, 56.0, np.random.default_rng(3))
    kinds = {d["kind"] for d in defects}
    assert kinds == set(DEFECT_KINDS)
    for d in defects:
        c = out[d["index"]]
        if d["kind"] == "failed_cells":
            assert c.fields["DASTAT"] == "CF" and np.ptp(c.values) == 0.0
        elif d["kind"] == "missing_file":
            assert c.fields["DASTAT"] == "NO" and c.values is None
        elif d["kind"] == "redundant":
            assert c.fields["CHSTAT"] == "R" and c.fields["INSCOM"].endswith("XR")
        else:
            assert c.fields["DASTAT"] == "CF" and "No valid data after" in c.fields["INSCOM"]
            assert c.values.size == c.fields["NLP"] - c.fields["NFP"] + 1 < history.time_s.size
    assert len(out) == len(channels) + 2


def test_no_defects_at_rate_zero(impact):
    _, history = impact
    channels = _channels(impact)
    out, defects = apply_defects(channels, 0.0, history, MASS, 56.0, np.random.default_rng(3))
    assert defects == [] and all(c.fields["DASTAT"] == "AM" for c in out)
