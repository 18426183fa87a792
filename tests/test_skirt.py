"""The skirt as machined: barrel, taper, measured profile and ovality, from the case to the
kernel, and the film on a profiled gap against independent numpy integrations."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import pistondyn
from conftest import film_inputs
from pistondyn import Case, CaseError, ContactError, FilmSolver, simulate
from pistondyn.case import BARREL_SEGMENTS
from pistondyn.simulate import make_stepper

COARSE = {"numerics.n_theta": 24, "numerics.n_z": 8}
L = Case().piston.length


# -- the case -------------------------------------------------------------------------------


def test_a_straight_skirt_passes_no_profile_and_gives_todays_result_bit_for_bit() -> None:
    base = Case().replace(COARSE)
    assert base.profile() is None and base.skirt.ovality == 0.0
    zero_table = base.replace({"skirt.profile_table": ((0.0, 0.0), (L, 0.0))})
    zero_barrel = base.replace({"skirt.barrel_height": 0.0, "skirt.barrel_crest": 5e-3})
    assert zero_table.profile() is None and zero_barrel.profile() is None
    ref = simulate(base)
    for case in (zero_table, zero_barrel):
        r = simulate(case)
        for name in ("e_top", "e_bottom", "force", "friction_force", "leakage", "min_film"):
            assert np.array_equal(getattr(r, name), getattr(ref, name)), name
    # And a profile the kernel is given explicitly as zero differs by no more than round-off
    # (the kernel's profiled path evaluates h differently): the bit-for-bit identity above
    # is the adapter passing none.
    s = make_stepper(base)
    assert s.solver == make_stepper(zero_table).solver


def test_barrel_is_tabulated_finely_enough() -> None:
    case = Case().replace({"skirt.barrel_height": 2e-6, "skirt.barrel_crest": 8e-3})
    table = case.profile()
    assert table is not None and len(table) == BARREL_SEGMENTS + 2  # the crest is a node
    z = np.linspace(0.0, L, 20001)
    exact = 2e-6 * ((z - 8e-3) / (L - 8e-3)) ** 2  # 0 at the crest, 2 µm at the far end
    err = float(np.max(np.abs(case.deviation(z) - exact)))
    # The chords' largest deviation h s²/(4 d²), s = L/256, d = 14 mm (case.py says ≤ h/n²).
    bound = 2e-6 * (L / BARREL_SEGMENTS) ** 2 / (4 * (L - 8e-3) ** 2)
    assert err <= bound * (1 + 1e-6) and err > 0.5 * bound
    assert err < 2e-6 / BARREL_SEGMENTS**2
    assert case.deviation(8e-3) == 0.0 and case.deviation(L) == pytest.approx(2e-6)


def test_barrel_and_taper_add_and_a_table_is_passed_as_it_is() -> None:
    both = Case().replace(
        {"skirt.barrel_height": 1e-6, "skirt.taper_crown": 0.5e-6, "skirt.taper_bottom": 0.0}
    )
    z = np.array([0.0, 5.5e-3, 11e-3, 16.5e-3, L])
    barrel = 1e-6 * ((z - 11e-3) / 11e-3) ** 2
    taper = 0.5e-6 * (1 - z / L)
    assert both.deviation(z) == pytest.approx(barrel + taper, abs=1e-6 / BARREL_SEGMENTS**2)
    table = ((0.0, 1e-6), (15e-3, 0.0), (L, 0.3e-6))
    measured = Case().replace({"skirt.profile_table": table})
    assert measured.profile() == [tuple(row) for row in table]


@pytest.mark.parametrize(
    ("changes", "field", "rule"),
    [
        ({"skirt.profile_table": ((0.0, 0.0), (0.02, 1e-6))}, "skirt.profile_table", "to z"),
        ({"skirt.profile_table": ((0.0, 0.0),)}, "skirt.profile_table", "at least two"),
        (
            {"skirt.profile_table": ((0.0, 0.0), (0.01, 0.0), (0.01, 1e-6), (L, 0.0))},
            "skirt.profile_table[2][0]",
            "increase strictly",
        ),
        (
            {"skirt.profile_table": ((0.0, 0.0), (L, 1e-6)), "skirt.barrel_height": 1e-6},
            "skirt.barrel_height",
            "replaces the barrel",
        ),
        ({"skirt.barrel_crest": 0.03}, "skirt.barrel_crest", "must lie on the piston"),
        ({"skirt.taper_crown": -5e-6}, "skirt.taper_crown", "must have a gap"),
        ({"skirt.ovality": 4e-6}, "skirt.ovality", "must have a gap"),
    ],
)
def test_bad_skirts_name_field_value_and_rule(
    changes: dict[str, object], field: str, rule: str
) -> None:
    with pytest.raises(CaseError) as info:
        Case().replace(changes)
    assert info.value.field == field and rule in info.value.rule


def test_skirt_round_trips_through_a_case_file(tmp_path: object) -> None:
    from pathlib import Path

    case = Case().replace(
        {"skirt.profile_table": ((0.0, 1e-6), (15e-3, 0.0), (L, 0.3e-6)), "skirt.ovality": 1e-7}
    )
    path = Path(str(tmp_path)) / "skirt.toml"
    case.to_toml(path)
    assert Case.from_toml(path) == case


# -- the film on a profiled gap: independent integrations ------------------------------


def axial_wedge(h: np.ndarray, z: np.ndarray, mu: float, u: float, dp: float) -> np.ndarray:
    """The axisymmetric film of a centred piston with a profiled gap ``h(z)``, sliding at
    ``u``: ``(h³ p')' = −6 μ u h'`` (docs/theory.md), ``p(0) − p(z1) = dp``; by quadrature
    of ``p' = (−6 μ u h + K)/h³`` (trapezoid on a fine grid), gauge to ``p(z1)``."""

    def cum(f: np.ndarray) -> np.ndarray:
        return np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(z))])

    i2, i3 = cum(h**-2.0), cum(h**-3.0)
    k = (-dp + 6 * mu * u * i2[-1]) / i3[-1]
    p = dp - 6 * mu * u * i2 + k * i3
    return p - p[-1]


def test_wedge_of_a_profiled_gap_matches_the_1d_integral() -> None:
    # A centred piston (e = 0) whose skirt carries a barrel and a taper: the film is
    # axisymmetric and one-dimensional, p(z) by quadrature. The kernel converges to it at
    # second order.
    case = Case().replace(
        {"skirt.barrel_height": 1.5e-6, "skirt.barrel_crest": 9e-3, "skirt.taper_crown": 0.8e-6}
    )
    table = case.profile()
    assert table is not None
    inputs = film_inputs(sliding_speed=-2.5, p_top=3e5, p_bottom=1e5)
    z_fine = np.linspace(0.0, L, 200_001)
    h_fine = inputs["clearance"] + case.deviation(z_fine)
    exact = axial_wedge(h_fine, z_fine, inputs["viscosity"], -2.5, 2e5)
    scale = float(np.max(np.abs(exact - np.linspace(2e5, 0.0, len(z_fine)))))  # the wedge part
    errors = []
    for n_z in (12, 24, 48):
        sol = FilmSolver(8, n_z, "none").solve(**inputs, profile=table, return_pressure=True)
        assert sol.pressure is not None
        z = np.linspace(0.0, L, n_z)
        p = sol.pressure[0] - inputs["p_bottom"]
        assert np.ptp(sol.pressure, axis=0).max() < 1e-6 * scale  # axisymmetric
        errors.append(float(np.max(np.abs(p - np.interp(z, z_fine, exact)))) / scale)
    # Achieved 7.4e-3, 1.7e-3, 4.0e-4 of the wedge pressure (orders 2.14, 2.05);
    # tolerances: order > 1.8, finest < 6e-4.
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    assert min(orders) > 1.8, errors
    assert errors[-1] < 6e-4
    assert scale > 2e5  # the wedge (1 MPa) is not small against the imposed drop


def squeeze_mode(h: np.ndarray, z: np.ndarray, radius: float, mu: float, de: float) -> np.ndarray:
    """The ``cos θ`` amplitude ``P(z)`` of the squeeze film of a centred piston with gap
    ``h(z)`` moving sideways at ``de``: ``(h³ P')' − h³ P/R² = −12 μ de``, ``P = 0`` at both
    ends (second-order finite differences on a fine grid, dense tridiagonal solve)."""
    n = len(z)
    dz = z[1] - z[0]
    hf3 = (0.5 * (h[1:] + h[:-1])) ** 3  # at the faces
    a = np.zeros((n - 2, n - 2))
    idx = np.arange(n - 2)
    a[idx, idx] = -(hf3[1:] + hf3[:-1]) / dz**2 - h[1:-1] ** 3 / radius**2
    a[idx[:-1], idx[:-1] + 1] = hf3[1:-1] / dz**2
    a[idx[1:], idx[1:] - 1] = hf3[1:-1] / dz**2
    p = np.zeros(n)
    p[1:-1] = np.linalg.solve(a, np.full(n - 2, -12 * mu * de))
    return p


def test_squeeze_of_a_profiled_gap_matches_the_1d_mode() -> None:
    # A centred barrelled piston moving sideways without tilt: p = P(z) cos θ, a 1-D
    # problem for P; F_h = −π R ∫ P dz. The kernel converges to it at second order (the θ
    # discretisation's own O(Δθ²) included).
    case = Case().replace({"skirt.barrel_height": 2e-6, "skirt.barrel_crest": 11e-3})
    table = case.profile()
    assert table is not None
    de = 2e-4
    inputs = film_inputs(de_top=de, de_bottom=de)
    z_fine = np.linspace(0.0, L, 4001)
    h_fine = inputs["clearance"] + case.deviation(z_fine)
    mode = squeeze_mode(h_fine, z_fine, inputs["radius"], inputs["viscosity"], de)
    exact = -math.pi * inputs["radius"] * float(np.trapezoid(mode, z_fine))
    straight = squeeze_mode(
        np.full_like(z_fine, inputs["clearance"]), z_fine, inputs["radius"], inputs["viscosity"], de
    )
    # The barrel matters: it halves the squeeze force of the straight skirt (0.54).
    assert abs(exact) < 0.7 * abs(math.pi * inputs["radius"] * np.trapezoid(straight, z_fine))
    errors = []
    for n_theta, n_z in ((24, 12), (48, 24), (96, 48)):
        sol = FilmSolver(n_theta, n_z, "none").solve(**inputs, profile=table)
        errors.append(abs(sol.force / exact - 1))
    # Achieved 9.0e-4, 1.9e-4, 4.2e-5 (orders 2.26, 2.15; the 1-D mode on 4001 points is
    # exact to 6e-8); tolerances: order > 1.8, finest < 6e-5.
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    assert min(orders) > 1.8, errors
    assert errors[-1] < 6e-5


# -- the settled orbit with a barrel -------------------------------------------------------


def test_a_barrel_settles_and_its_wedge_carries_the_piston_more_centrally() -> None:
    straight = simulate(Case().replace(COARSE))
    with warnings.catch_warnings():
        warnings.simplefilter("error", pistondyn.PlausibilityWarning)
        barrel = simulate(Case().replace({**COARSE, "skirt.barrel_height": 2e-6}))
    assert barrel.converged and barrel.stable
    s, b = straight.summary, barrel.summary
    # More clearance at the skirt's ends: less Couette shear (power ∝ ∫ dz/h) and more
    # leakage (∝ h³); see docs/validation.md for the numbers.
    assert b.film_friction_power < s.film_friction_power
    assert b.oil_leakage > s.oil_leakage


def test_a_barrel_gives_the_skirt_bottom_room_beyond_the_clearance() -> None:
    """The wall at the skirt bottom is where C + δ(L) closes, not C: a 2 µm barrel lets
    e_bottom reach 1.4 C (5.6 µm of a 6 µm gap) and stops a start beyond 6 µm, naming where."""
    from pistondyn.cycle_map import CaseMap

    case = Case().replace({"skirt.barrel_height": 2e-6, "numerics.n_theta": 24, "numerics.n_z": 8})
    gap = case.piston.clearance + 2e-6
    out = CaseMap(case).run((0.0, 0.93 * gap, 0.0, 0.0), steps=2)
    assert np.all(np.isfinite(out["e_bottom"]))
    with pytest.raises(ContactError) as info:
        CaseMap(case).run((0.0, 1.001 * gap, 0.0, 0.0), steps=2)
    # Where the axis comes nearest the barrel, written out: e(z) = 1.001 gap z/L against
    # C + 2 µm ((z − L/2)/(L/2))², on a fine grid (the table's chords are L/256 apart).
    length = case.piston.length
    z = np.linspace(0.0, length, 100001)
    e = 1.001 * gap * z / length
    room = case.piston.clearance + 2e-6 * ((z - length / 2) / (length / 2)) ** 2
    k = int(np.argmax(e / room))
    assert info.value.z == pytest.approx(z[k], abs=length / 256)
    # The kernel's gap is the tabulated barrel, sampled at the table's nodes: 0.2 nm here.
    assert info.value.h_min == pytest.approx(room[k] - e[k], abs=5e-10)
    assert info.value.h_min < 0.0
