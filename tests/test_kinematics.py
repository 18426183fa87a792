"""Crank kinematics and the cylinder pressure against independent numbers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pistondyn.case import Case
from pistondyn.kinematics import (
    bdc_angle,
    cylinder_pressure,
    drive,
    motion,
    stroke,
    tdc_angle,
)

PHI = np.linspace(0.0, 2 * math.pi, 7201)


@pytest.mark.parametrize("offset", [0.0, 1.5e-3, -2e-3, 30e-3])
def test_velocity_and_acceleration_are_derivatives_of_displacement(offset: float) -> None:
    case = Case().replace({"crank.pin_offset": offset})
    w = 2 * math.pi * case.operating.speed
    m = motion(case.crank, case.operating.speed, PHI)
    ds = np.gradient(m.displacement, PHI) * w
    dds = np.gradient(m.velocity, PHI) * w
    assert np.max(np.abs(ds - m.velocity)[1:-1]) < 1e-5 * np.max(np.abs(m.velocity))
    assert np.max(np.abs(dds - m.acceleration)[1:-1]) < 1e-4 * np.max(np.abs(m.acceleration))
    # φ = 0 is top dead centre: the displacement is zero there and never negative.
    assert m.displacement[0] == pytest.approx(0.0, abs=1e-15)
    assert np.min(m.displacement) >= -1e-15
    assert np.max(m.displacement) == pytest.approx(stroke(case.crank), rel=1e-6)


def test_centred_crank_closed_forms() -> None:
    c = Case().crank
    assert tdc_angle(c) == 0.0 and bdc_angle(c) == math.pi
    assert stroke(c) == pytest.approx(2 * c.radius, rel=1e-14)
    m = motion(c, 60.0, np.array([math.pi / 2]))
    # At 90° the piston speed is ω r (1 + 0) and tan β = r / √(l² − r²).
    assert m.velocity[0] == pytest.approx(2 * math.pi * 60 * c.radius, rel=1e-12)
    assert m.tan_beta[0] == pytest.approx(c.radius / math.sqrt(c.rod_length**2 - c.radius**2))


@pytest.mark.parametrize("offset", [2e-3, 30e-3])
def test_offset_pin_moves_dead_centres(offset: float) -> None:
    c = Case().replace({"crank.pin_offset": offset}).crank
    # TDC where the pin is farthest: sin ψ = d/(l + r); BDC: sin ψ = −d/(l − r) past π.
    assert tdc_angle(c) == pytest.approx(
        math.asin(c.pin_offset / (c.rod_length + c.radius)), abs=1e-7
    )
    psi_bdc = math.pi + math.asin(c.pin_offset / (c.rod_length - c.radius))
    assert bdc_angle(c) + tdc_angle(c) == pytest.approx(psi_bdc, abs=1e-7)
    exact = math.sqrt((c.rod_length + c.radius) ** 2 - c.pin_offset**2) - math.sqrt(
        (c.rod_length - c.radius) ** 2 - c.pin_offset**2
    )
    assert stroke(c) == pytest.approx(exact, rel=1e-9)


def test_skirt_leaves_bore_where_the_paper_says() -> None:
    # Kim (2003): the bearing length varies from 80.9° to 278.8° (rod 51.4 mm;
    # docs/validation.md, variable bearing length).
    d = drive(Case(), np.radians(np.arange(0.0, 360.0, 0.01)))
    short = np.degrees(d.phi[d.band_end < Case().piston.length])
    assert short[0] == pytest.approx(80.9, abs=0.3)
    assert short[-1] == pytest.approx(278.8, abs=0.5)


def test_ideal_valve_cycle_matches_design_numbers() -> None:
    case = Case()
    phi = np.radians(np.arange(0.0, 360.0, 0.01))
    p = cylinder_pressure(case, phi)
    deg = np.degrees(phi)
    suction_open = deg[np.argmax(p <= case.suction_pressure)]
    discharge_open = deg[np.argmax((p >= case.discharge_pressure) & (deg > 180))]
    assert suction_open == pytest.approx(59.7, abs=0.2)
    assert discharge_open == pytest.approx(331.0, abs=0.5)
    d = drive(case, phi)
    assert np.max(d.gas_force) == pytest.approx(563.0, rel=0.01)
    # Massless rod, piston inertia included: T_x = −(F_gas − m a) tan β peaks near 37 N
    # (docs/validation.md, ideal valve cycle), at the opening of the discharge valve.
    # (The kernel's T_x = −(F_gas − m a + F_f) tan β; here without the film friction.)
    tx = -d.axial_force * d.motion.tan_beta
    assert np.max(tx) == pytest.approx(37.0, rel=0.03)
    assert deg[np.argmax(tx)] == pytest.approx(discharge_open, abs=0.5)
    # Without the inertia term the gas force alone gives F_gas tan β at 331°, about 40 N.
    gas_only = -d.gas_force * d.motion.tan_beta
    c = case.crank
    q = c.radius * math.sin(math.radians(discharge_open))
    assert np.max(gas_only) == pytest.approx(
        563.0 * -q / math.sqrt(c.rod_length**2 - q**2), rel=0.01
    )


def test_polytropic_compression_law() -> None:
    case = Case()
    c = case.crank
    phi = np.radians(np.array([200.0, 250.0, 300.0]))
    s = motion(c, 60.0, phi).displacement
    v = case.operating.clearance_volume_ratio + s / stroke(c)
    p = cylinder_pressure(case, phi)
    # p V^n is constant along compression (before the discharge valve opens).
    pv = p * v**case.polytropic_exponent
    assert np.ptp(pv) < 1e-9 * pv[0]


def test_pressure_table_is_interpolated_periodically() -> None:
    table = ((0.0, 1.0e6), (math.pi, 2.0e5), (1.5 * math.pi, 6.0e5))
    case = Case().replace({"operating.pressure_table": table})
    p = cylinder_pressure(
        case, np.array([0.5 * math.pi, 1.25 * math.pi, 1.75 * math.pi, 2 * math.pi])
    )
    assert p == pytest.approx([6.0e5, 4.0e5, 8.0e5, 1.0e6])
