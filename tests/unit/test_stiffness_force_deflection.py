"""Force–deflection kernels against closed-form impacts: constant force and a linear spring."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pycrash_data.stiffness.force_deflection import crush_from_acceleration, crush_from_force, force_deflection

DT = 1e-5


def _spring_pulse(mass_kg, k_n_per_m, v0_mps, t_end_s):
    """Barrier force of a vehicle on a linear spring: F = V0·√(mk)·sin(ωt) while in contact."""
    omega = math.sqrt(k_n_per_m / mass_kg)
    t = np.arange(-200, int(t_end_s / DT) + 1) * DT
    force = np.where((t >= 0) & (t <= math.pi / omega), v0_mps * math.sqrt(mass_kg * k_n_per_m)
                     * np.sin(omega * t), 0.0)
    return t, force, omega


def test_linear_spring_closed_form():
    # Source: undamped linear oscillator x = (V0/ω)·sin ωt, ω = √(k/m): x_max = V0/ω at t = π/(2ω),
    # F_peak = V0·√(mk), energy ½mV0², secant stiffness k, elastic rebound e = 1.
    # Tolerances 1e-4 relative (trapezoid rule, dt = 10 µs against ω⁻¹ ≈ 19 ms).
    m, k, v0 = 1500.0, 4.0e6, 15.0
    t, force, omega = _spring_pulse(m, k, v0, 0.2)
    fd = force_deflection(crush_from_force(t, force, v0, m), force, t_s=t, mass_kg=m, speed_mps=v0)
    s = fd.summary
    assert s.max_crush_m == pytest.approx(v0 / omega, rel=1e-4)
    assert s.t_max_crush_s == pytest.approx(math.pi / (2 * omega), abs=2 * DT)
    assert s.peak_force_n == pytest.approx(v0 * math.sqrt(m * k), rel=1e-4)
    assert s.energy_j == pytest.approx(0.5 * m * v0**2, rel=1e-4)
    assert s.secant_k_n_per_m == pytest.approx(k, rel=2e-4)
    assert s.restitution == pytest.approx(1.0, rel=1e-3) and s.separated
    x, f = fd.phase("loading")
    np.testing.assert_allclose(f, k * x, atol=1e-3 * s.peak_force_n)
    xu, fu = fd.phase("unloading")
    assert xu[0] == pytest.approx(s.max_crush_m) and np.all(np.diff(xu) <= 0)


def test_constant_force_closed_form():
    # Source: uniform deceleration a = F/m: stop after t = mV0/F having travelled mV0²/(2F).
    m, v0, f0 = 1200.0, 12.0, 3.0e5
    t = np.arange(0, 8001) * DT
    force = np.where(t <= m * v0 / f0 + 5e-3, f0, 0.0)
    fd = force_deflection(crush_from_force(t, force, v0, m), force, t_s=t, mass_kg=m, speed_mps=v0)
    assert fd.summary.max_crush_m == pytest.approx(m * v0**2 / (2 * f0), rel=1e-4)
    assert fd.summary.t_max_crush_s == pytest.approx(m * v0 / f0, abs=1.5 * DT)
    # after the stop the force keeps pushing for 5 ms: rebound speed = F·5 ms / m.
    assert fd.summary.rebound_speed_mps == pytest.approx(f0 * 5e-3 / m, rel=1e-2)


def test_accelerometer_method_agrees_with_a_rigid_vehicle():
    # Source: Newton's second law — a rigid vehicle's acceleration is −F/m, so both methods must
    # give the same crush (to the integration round-off).
    m, k, v0 = 1719.0, 9.0e5, 57.09 / 3.6
    t, force, _ = _spring_pulse(m, k, v0, 0.25)
    by_force = crush_from_force(t, force, v0, m)
    by_accel = crush_from_acceleration(t, -force / m, v0)
    assert by_accel.method == "accelerometer" and by_force.method == "force"
    np.testing.assert_allclose(by_accel.crush_m, by_force.crush_m, atol=1e-12)


@settings(max_examples=25, deadline=None)
@given(st.floats(800, 3000), st.floats(2e5, 3e6), st.floats(3, 25), st.floats(0.0, 0.9))
def test_force_method_energy_equals_kinetic_energy(m, k, v0, damping):
    # Invariant (stiffness.md): with the force-based crush, ∫F dx to maximum crush = ½mV0² (here
    # within 1e-3), whatever the pulse shape; rebound energy never exceeds the impact energy.
    omega = math.sqrt(k / m)
    t = np.arange(int(1.2 * math.pi / omega / DT)) * DT
    force = np.clip(v0 * math.sqrt(m * k) * np.sin(omega * t) * np.exp(-damping * omega * t), 0, None)
    force[t > math.pi / omega] = 0.0
    kin = crush_from_force(t, force, v0, m)
    if not np.any(kin.velocity_mps <= 0):
        return  # the damped pulse is too weak to stop this vehicle: no maximum crush
    s = force_deflection(kin, force, t_s=t, mass_kg=m, speed_mps=v0).summary
    assert s.energy_j == pytest.approx(0.5 * m * v0**2, rel=1e-3)
    assert 0.0 <= s.restitution <= 1.0 + 1e-3


def test_never_stopping_is_an_error():
    t = np.arange(100) * DT
    with pytest.raises(ValueError, match="never stops"):
        force_deflection(crush_from_force(t, np.ones(100), 10.0, 1000.0), np.ones(100), t_s=t,
                         mass_kg=1000.0, speed_mps=10.0)
