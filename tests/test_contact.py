"""Asperity contact (Greenwood–Tripp) and boundary friction through cases, the stepper,
results and figures; the slap indicator; the cases that used to end at the wall.

Coarse grid (24×8) where the physics allows (docs/validation.md has the default grid).
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate

import pistondyn
from conftest import stepper as kernel_stepper
from pistondyn import Case, ContactError, Result, plot, simulate

COARSE = {"numerics.n_theta": 24, "numerics.n_z": 8}
C = Case().piston.clearance


def quiet_simulate(case: Case) -> Result:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pistondyn.PistondynWarning)
        return simulate(case)


# Aluminium piston on a grey cast-iron bore (handbook values).
MATERIALS = {
    "contact.modulus_1": 70e9,
    "contact.poisson_1": 0.33,
    "contact.modulus_2": 110e9,
    "contact.poisson_2": 0.26,
}
HU_FIT = {"contact.asperity_model": "hu_fit"}
"""The Hu et al. fit, for the tests of its properties (the default law is the Gaussian)."""


def hertz_modulus(e1: float, nu1: float, e2: float, nu2: float) -> float:
    """Hertz's contact modulus ``E*`` (Pa): ``1/E* = (1−ν₁²)/E₁ + (1−ν₂²)/E₂``."""
    return 1.0 / ((1 - nu1**2) / e1 + (1 - nu2**2) / e2)


def gt_constant(contact: pistondyn.case.Contact) -> float:
    """Greenwood–Tripp's ``K = (16√2/15) π (ηβσ)² √(σ/β)`` (-), the constant that pairs
    with ``E*`` in ``p_c = K E* F_{5/2}(λ)``."""
    return (
        16
        * math.sqrt(2)
        / 15
        * math.pi
        * contact.asperity_density**2
        * math.sqrt(contact.asperity_ratio)
    )


def f52_exact(lam: float) -> float:
    """Greenwood–Tripp's ``F_{5/2}(λ) = (2π)^{-1/2} ∫_λ^∞ (s − λ)^{5/2} e^{−s²/2} ds`` for
    Gaussian asperity heights, by quadrature."""
    value, _ = integrate.quad(
        lambda s: (s - lam) ** 2.5 * math.exp(-0.5 * s * s),
        lam,
        math.inf,
        epsabs=0.0,
        epsrel=1e-12,
    )
    return float(value) / math.sqrt(2 * math.pi)


def greenwood_tripp_fit(h: np.ndarray, contact: pistondyn.case.Contact) -> np.ndarray:
    """Contact pressure (Pa) with Hu et al.'s (1994) fit ``F ≈ 4.4086e-5 (4 − λ)^6.804``
    for ``λ = h/σ < 4``, and ``E*`` from the two materials by Hertz's formula (not from the
    case's composite modulus)."""
    assert contact.modulus_1 is not None and contact.poisson_1 is not None
    assert contact.modulus_2 is not None and contact.poisson_2 is not None
    e_star = hertz_modulus(
        contact.modulus_1, contact.poisson_1, contact.modulus_2, contact.poisson_2
    )
    lam = np.asarray(h) / contact.roughness
    fit = 4.4086e-5 * np.clip(4 - lam, 0, None) ** 6.804
    return np.where(lam < 4, gt_constant(contact) * e_star * fit, 0.0)


def kernel_contact_pressure(asperity: dict[str, float], gap: float) -> float:
    """The kernel's contact pressure (Pa) on a uniform film of thickness ``gap``: a centred
    piston (``h = C`` on every node) sliding at 1 m/s, so the boundary friction of the step
    is ``−f_b tanh(U/U₀) p_c · 2πR L`` with ``tanh = 1`` in double precision; the film's
    lateral loads vanish by symmetry. ``gap`` is the clearance."""
    p = Case().piston
    stepper = kernel_stepper(
        Case(),
        clearance=gap,
        viscosity=5e-3,
        n_theta=8,
        n_z=4,
        cavitation="none",
        asperity=asperity,
    )
    stepper.set_state(0.0, 0.0)
    out = stepper.step(
        crank_angle=1.0,
        dt=1e-5,
        sliding_speed=1.0,
        band_end=p.length,
        p_top=1e5,
        p_bottom=1e5,
        axial_force=0.0,
        tan_beta=0.0,
    )
    area = 2 * math.pi * p.radius * p.length
    return -out["boundary_friction"] / (asperity["friction_coefficient"] * area)


# -- the contact pressure from the materials ------------------------------------------------


def test_materials_give_hertz_modulus_and_exclude_the_composite() -> None:
    contact = Case().replace({**MATERIALS, **HU_FIT}).contact
    e_star = hertz_modulus(70e9, 0.33, 110e9, 0.26)
    assert contact.contact_modulus == pytest.approx(e_star, rel=1e-15)
    asperity = contact.asperity()
    assert asperity is not None and asperity["modulus"] == pytest.approx(2 * e_star, rel=1e-15)
    # The composite's convention: the default E′ = 1e11 Pa is E* = 5e10 Pa.
    assert Case().contact.contact_modulus == 0.5 * Case().contact.modulus
    # Giving both is an error naming the fields; so is an incomplete set of materials.
    with pytest.raises(pistondyn.CaseError, match="alternatives") as info:
        Case().replace({**MATERIALS, "contact.modulus": 2e11})
    assert info.value.field == "contact.modulus" and "contact.poisson_2" in info.value.rule
    with pytest.raises(pistondyn.CaseError, match=r"is needed with contact\.modulus_1") as info:
        Case().replace({"contact.modulus_1": 70e9, "contact.poisson_1": 0.33})
    assert info.value.field == "contact.modulus_2"
    with pytest.raises(pistondyn.CaseError) as info:
        Case().replace({**MATERIALS, "contact.poisson_2": 0.7})
    assert info.value.field == "contact.poisson_2"


def test_a_case_file_gives_the_materials_and_a_run_uses_them(tmp_path: Path) -> None:
    # Through a case file (written, read back equal), and into the kernel: a run with the
    # materials is the run with their composite E′ = 2E* given directly, bit for bit.
    case = Case().replace({**COARSE, **MATERIALS, "oil.viscosity": 1e-3})
    path = tmp_path / "materials.toml"
    case.to_toml(path)
    assert Case.from_toml(path) == case
    composite = Case().replace(
        {**COARSE, "oil.viscosity": 1e-3, "contact.modulus": 2 * case.contact.contact_modulus}
    )
    a, b = quiet_simulate(case), quiet_simulate(composite)
    assert a.summary.contact_ranges  # the 1 mPa·s case runs in contact
    assert np.array_equal(a.contact_force, b.contact_force)
    assert np.array_equal(a.e_top, b.e_top)


@pytest.mark.parametrize("lam", [0.0, 0.5, 1.0, 1.5, 2.0])
def test_contact_pressure_from_the_materials_against_the_exact_greenwood_tripp_integral(
    lam: float,
) -> None:
    # Independent of the kernel's convention: p_c = K E* F_{5/2}(λ) with Hertz's E* from
    # the two materials, K from the asperity parameters and the exact Gaussian F_{5/2} by
    # quadrature. The kernel uses Hu et al.'s fit of F_{5/2}, which is below the exact
    # integral by 10.7, 7.7, 3.5, 1.7 and 9.2 % at λ = 0, 0.5, 1, 1.5, 2 (the exact values
    # 0.6166, 0.2404, 0.0806, 0.0229, 0.00542): tolerance 11 % below, none above. A
    # factor-2 error in the modulus convention (K E′ for K E*) would be +100 %.
    contact = Case().replace({**MATERIALS, **HU_FIT}).contact
    asperity = contact.asperity()
    assert asperity is not None
    gap = 4e-6
    asperity["roughness"] = gap / lam if lam > 0 else 1.0  # λ = 4e-6 ≈ 0 for lam = 0
    e_star = hertz_modulus(70e9, 0.33, 110e9, 0.26)
    k = 16 * math.sqrt(2) / 15 * math.pi * 0.04**2 * math.sqrt(1e-3)
    exact = k * e_star * f52_exact(gap / asperity["roughness"])
    ratio = kernel_contact_pressure(asperity, gap) / exact
    assert 0.89 < ratio <= 1.0, ratio


def test_the_fit_is_a_smooth_onset_not_a_light_contact_law() -> None:
    # docs/theory.md: beyond λ = 2 the fit falls away from the exact integral, 4× low at
    # λ = 3 (exact F = 1.71e-4, fit 4.41e-5: ratio 0.258), zero from λ = 4.
    contact = Case().replace({**MATERIALS, **HU_FIT}).contact
    asperity = contact.asperity()
    assert asperity is not None
    e_star = hertz_modulus(70e9, 0.33, 110e9, 0.26)
    exact = gt_constant(contact) * e_star * f52_exact(3.0)
    asperity["roughness"] = 4e-6 / 3.0
    assert kernel_contact_pressure(asperity, 4e-6) / exact == pytest.approx(0.258, abs=0.002)
    asperity["roughness"] = 1e-6  # λ = 4
    assert kernel_contact_pressure(asperity, 4e-6) == 0.0


# -- contact off vs on ---------------------------------------------------------------------


def test_contact_changes_nothing_where_the_film_is_thick() -> None:
    # The baseline's film is λ ≈ 7 everywhere (h_min 2.18 µm, σ = 0.3 µm): no asperity
    # touches, so the result is the one without an asperity model, bit for bit.
    on = simulate(Case().replace(COARSE))
    off = simulate(Case().replace({**COARSE, "contact.model": "none"}))
    # λ_min from the orbit itself: the straight skirt's film is thinnest at an end of the
    # wetted band, h = C − |e| at the crown or at z1 (the axis is straight between).
    p = on.case.piston
    e_end = on.e_top + (on.e_bottom - on.e_top) * on.band_end / p.length
    h_min = p.clearance - np.maximum(np.abs(on.e_top), np.abs(e_end))
    assert on.summary.min_lambda == pytest.approx(
        float(np.min(h_min)) / on.case.contact.roughness, rel=1e-12
    )
    assert on.summary.min_lambda > 4
    for name in ("e_top", "e_bottom", "force", "moment", "friction_force", "side_force"):
        assert np.array_equal(getattr(on, name), getattr(off, name)), name
    assert on.summary.friction_power == off.summary.friction_power
    assert on.summary.contact_ranges == () and on.summary.peak_contact_force == 0.0
    assert on.summary.boundary_friction_power == 0.0


def test_a_parallel_piston_pressed_on_the_bore_rests_where_the_asperities_carry_it() -> None:
    # No sliding, no pressure drop, a constant side force T at the pin: once the squeeze
    # film has let the piston down, the asperities alone carry T. Where, independently:
    # bisection on −∫∫ p_c cos θ dA = −T with the fit's pressure and Hertz's E* from the
    # two materials, on the kernel's nodes (rectangle rule around the ring; along the band
    # p_c is constant, so ∫ dz = L).
    p = Case().piston
    contact = Case().replace({**MATERIALS, **HU_FIT}).contact
    side = 40.0  # N toward +x (thrust side)
    stepper = kernel_stepper(
        Case(),
        pin_z=0.5 * p.length,
        cg_z=0.5 * p.length,
        viscosity=5e-3,
        n_z=12,
        cavitation="none",
        asperity=contact.asperity(),
    )
    stepper.set_state(0.0, 0.0)
    n = 400
    steps = {
        "crank_angle": np.ones(n),
        "sliding_speed": np.zeros(n),
        "band_end": np.full(n, p.length),
        "p_top": np.full(n, 1e5),
        "p_bottom": np.full(n, 1e5),
        "axial_force": np.full(n, 100.0),
        "tan_beta": np.full(n, -side / 100.0),  # T_x = −(F_gas − m a) tan β = +40 N
    }
    for dt in (2e-3, 1e-2, 1e-1, 1.0):  # implicit steps, longer as the squeeze slows
        out = stepper.run(dt=dt, **steps)  # type: ignore[arg-type]
    e_t, e_b = stepper.state[:2]
    assert e_t == pytest.approx(e_b, rel=1e-12)  # it stays parallel (the pin is central)
    assert out["contact_force"][-1] == pytest.approx(-side, rel=1e-12)
    assert abs(out["force"][-1]) < 1e-9 * side  # the film carries nothing any more
    theta = 2 * np.pi * np.arange(24) / 24

    def f_c(e: float) -> float:
        h = p.clearance - e * np.cos(theta)
        return float(-np.sum(greenwood_tripp_fit(h, contact) * np.cos(theta)))

    scale = p.radius * (2 * np.pi / 24) * p.length
    lo, hi = 0.5 * p.clearance, 0.99 * p.clearance
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f_c(mid) * scale + side > 0 else (lo, mid)
    # Achieved 1e-15; tolerance 1e-9 (the squeeze has died out to 1e-14 C/s).
    assert e_t == pytest.approx(mid, rel=1e-9)
    assert 1.0 < out["min_film"][-1] / contact.roughness < 2.0  # deep in mixed lubrication
    # With the exact F_{5/2} (continuous ring, quadrature) the same piston position carries
    # more than T, by what the fit is low in 1 < λ < 2: achieved +3.0 %; bounds (0, 11 %).
    # A factor 2 in the modulus would put it at −50 % or +100 %.
    e_star = hertz_modulus(70e9, 0.33, 110e9, 0.26)

    def exact_pressure(t: float) -> float:
        lam = (p.clearance - e_t * math.cos(t)) / contact.roughness
        return gt_constant(contact) * e_star * f52_exact(lam)

    carried, _ = integrate.quad(
        lambda t: -exact_pressure(t) * math.cos(t), -math.pi, math.pi, epsrel=1e-9
    )
    carried *= p.radius * p.length
    assert 0.0 < -carried / side - 1 < 0.11


# -- the edges of the design space ---------------------------------------------------------

EDGE_CASES = {
    "1 mPa·s oil": {"oil.viscosity": 1e-3},
    "120 Hz, 2 mPa·s": {"operating.speed": 120.0, "oil.viscosity": 2e-3},
    "−5 mm pin offset": {"crank.pin_offset": -5e-3},
    "full film": {"numerics.cavitation": "none"},
}
"""Cases that reach the wall without asperities and settle with them, on every grid from
24×8 to 48×16 (docs/validation.md). The 20 µm clearance and the jfo baseline do not:
below."""


@pytest.fixture(scope="module")
def edges() -> dict[str, Result]:
    return {
        name: quiet_simulate(Case().replace({**COARSE, **ch})) for name, ch in EDGE_CASES.items()
    }


@pytest.mark.parametrize("name", list(EDGE_CASES))
def test_a_case_that_reached_the_wall_settles_in_contact(
    edges: dict[str, Result], name: str
) -> None:
    r = edges[name]
    s = r.summary
    assert r.converged and r.stable, r.message
    assert s.contact_ranges and s.peak_contact_force > 0 and s.min_lambda < 4
    assert np.all(r.min_film > 0)
    # The friction power is the film's and the asperities' (boundary) parts.
    assert s.friction_power == pytest.approx(s.film_friction_power + s.boundary_friction_power)
    assert s.boundary_friction_power > 0
    # Boundary friction opposes the sliding at every step (τ_c = −f_b p_c tanh(U/U₀)).
    assert np.all(r.boundary_friction * r.velocity <= 0)
    # Without the asperity model the same case does not settle: it reaches the wall, or
    # drifts into it (the guard that the contact model is what holds it).
    try:
        bare = quiet_simulate(r.case.replace({"contact.model": "none"}))
    except ContactError:
        return
    assert bare.status == "drifting"


@pytest.mark.parametrize(("model", "onset"), [("hu_fit", 4.0), ("gaussian", 7.0)])
def test_the_contact_is_where_the_film_is_thinner_than_the_onset(
    edges: dict[str, Result], model: str, onset: float
) -> None:
    # The onset: 4σ for the fit, 7σ for the Gaussian table (the default law, the edges').
    r = (
        edges["1 mPa·s oil"]
        if model == Case().contact.asperity_model
        else quiet_simulate(
            Case().replace({**COARSE, **EDGE_CASES["1 mPa·s oil"], "contact.asperity_model": model})
        )
    )
    assert r.case.contact.asperity_model == model
    in_contact = (r.contact_force != 0) | (r.boundary_friction != 0)
    # Contact loads come from nodes with h below the onset; the exact minimum film may lie
    # between nodes, so contact implies λ_min below it (not the reverse at every step).
    assert np.any(in_contact)
    assert np.all(r.min_lambda[in_contact] < onset)
    assert r.summary.min_lambda == pytest.approx(float(np.min(r.min_film)) / 0.3e-6)


DEFAULT_GRID = {"numerics.n_theta": 48, "numerics.n_z": 16}


@pytest.mark.parametrize(
    ("changes", "side"),
    [({"numerics.cavitation": "jfo"}, "anti-thrust"), ({"piston.clearance": 20e-6}, "thrust")],
    ids=["jfo baseline", "20 µm clearance"],
)
def test_where_the_asperities_cannot_hold_the_piston_it_drifts_in_contact(
    changes: dict[str, object], side: str
) -> None:
    # The Greenwood–Tripp fit saturates where the film vanishes: p_c ≤ K E* A 4^6.804 (6.6
    # MPa for the defaults), so a narrow contact patch carries a bounded load. The jfo
    # baseline's crown and the 20 µm piston need more: on the default grid (and on 72×24)
    # they drift on into the bore, deep in contact — plain cycling of the jfo case touches
    # the wall in cycle 361 at 48×16. (On the coarsest grids the contact patch is
    # integrated on too few nodes and both appear to settle; the edge cases above do not
    # depend on the grid.)
    # (The verdict check off: on the coarser 32×11 grid the jfo case settles, so its status
    # would be grid_dependent, tests/test_verdict.py; here it is the drift on this grid.)
    r = quiet_simulate(
        Case().replace({**DEFAULT_GRID, **changes, **HU_FIT, "numerics.verdict_check": "off"})
    )
    assert r.status == "drifting", r.message
    assert f"toward the {side} wall, crown first" in r.message
    s = r.summary
    # The cycle the solver stops on (where it judges the drift, which depends on its path:
    # λ 0.02 and 0.42 with the exact Jacobian, 0.02 and 0.16 with finite differences) is
    # in contact and still moves toward the wall.
    assert s.contact_ranges and s.peak_contact_force > 5.0 and s.min_lambda < 0.5
    assert s.boundary_friction_power > 0
    assert r.drift is not None
    toward = 1.0 if side == "thrust" else -1.0
    assert toward * (r.drift[0] + r.drift[1]) > 0
    # The saturation, derived apart from the kernel: p_max = K E* A 4^6.804 with
    # E* = E′/2 = 5e10 Pa for the default composite modulus, 6.6 MPa; the kernel's pressure
    # on a vanishing film (λ = 4e-6) is that (achieved 6.8e-6 low, the (4 − λ)^6.804 of
    # λ = 4e-6; tolerance 1e-4). The lateral contact force is then at most
    # p_max ∫∫ |cos θ| dA = 4 R z1 p_max and the total normal load (the boundary friction
    # over f_b) at most 2πR z1 p_max: the patch is narrow, the drifting piston reaches
    # 0.7 % and 0.4 % of these (jfo), 0.08 % and 0.05 % (20 µm).
    c, p = r.case.contact, r.case.piston
    p_max = gt_constant(c) * 0.5 * c.modulus * 4.4086e-5 * 4**6.804
    assert p_max == pytest.approx(6.6e6, rel=0.01)
    asperity = c.asperity()
    assert asperity is not None
    asperity["roughness"] = 1.0
    assert kernel_contact_pressure(asperity, 4e-6) == pytest.approx(p_max, rel=1e-4)
    assert np.all(np.abs(r.contact_force) <= 4 * p.radius * r.band_end * p_max)
    normal = np.abs(r.boundary_friction) / c.friction_coefficient
    assert np.all(normal <= 2 * math.pi * p.radius * r.band_end * p_max)


# -- slap ----------------------------------------------------------------------------------


def test_lateral_energy_balance_on_the_settled_cycle(edges: dict[str, Result]) -> None:
    # With the centre of mass at the pin the step solves m Δv_pin/Δt = T_x + F_h + F_c and
    # I Δα̇/Δt = M_h + M_f + M_c + M_fc. Multiplied by the step's velocities and summed over
    # the cycle: the work of all lateral loads is the kinetic energy's change plus the
    # implicit step's own dissipation ½ Σ m Δv² + ½ Σ I Δα̇² — an identity of the record,
    # independent of how the kernel solved it. The film's share is what the result calls
    # the film's dissipation.
    r = edges["1 mPa·s oil"]
    p = r.case.piston
    assert r.start_state is not None and p.cg == p.pin_z
    dt = 1.0 / (r.case.operating.speed * r.steps)
    s_pin = p.pin_z / p.length
    v_pin = r.v_top + (r.v_bottom - r.v_top) * s_pin
    rate = (r.v_bottom - r.v_top) / p.length
    v0 = r.start_state[2] + (r.start_state[3] - r.start_state[2]) * s_pin
    rate0 = (r.start_state[3] - r.start_state[2]) / p.length
    prev_v, prev_rate = np.r_[v0, v_pin[:-1]], np.r_[rate0, rate[:-1]]
    kinetic = 0.5 * p.mass * v_pin**2 + 0.5 * p.inertia * rate**2
    assert kinetic == pytest.approx(r.lateral_kinetic_energy, rel=1e-12)
    film = r.force * v_pin + (r.moment + r.friction_moment) * rate
    others = (r.side_force + r.contact_force) * v_pin
    others += (r.contact_moment + r.boundary_friction_moment) * rate
    numerical = 0.5 * p.mass * (v_pin - prev_v) ** 2 + 0.5 * p.inertia * (rate - prev_rate) ** 2
    change = kinetic[-1] - (0.5 * p.mass * v0**2 + 0.5 * p.inertia * rate0**2)
    work = float(np.sum(film + others)) * dt
    scale = float(np.sum(np.abs(film))) * dt
    # Achieved 3e-16 of the film's absolute work (the steps solve the equations to
    # round-off); tolerance 1e-12.
    assert abs(work - change - float(np.sum(numerical))) < 1e-12 * scale
    # The implicit step's own dissipation is negligible against what the film does (3e-6).
    assert float(np.sum(numerical)) < 1e-4 * scale
    assert r.summary.lateral_work_film_pressure + r.summary.lateral_work_friction_moment == (
        pytest.approx(float(np.sum(film)) * dt)
    )
    assert r.summary.peak_lateral_energy == pytest.approx(float(np.max(kinetic)))


def test_a_looser_piston_slaps_harder() -> None:
    # The slap indicator grows with the clearance: a 10 µm piston's lateral energy dwarfs
    # the baseline's (it crosses the bore each stroke).
    base = simulate(Case().replace(COARSE))
    loose = quiet_simulate(Case().replace({**COARSE, "piston.clearance": 10e-6}))
    # Achieved 137×; tolerance 50×.
    assert loose.summary.peak_lateral_energy > 50 * base.summary.peak_lateral_energy


# -- results, figures ----------------------------------------------------------------------


def test_summary_and_figures_report_contact(edges: dict[str, Result], tmp_path: object) -> None:
    from pathlib import Path

    # The fit's contact is over part of the cycle (the Gaussian law's, from λ = 7, over the
    # whole of it): the ranges in degrees.
    r = quiet_simulate(Case().replace({**COARSE, **EDGE_CASES["−5 mm pin offset"], **HU_FIT}))
    s = r.summary
    text = s.contact_text()
    assert "°" in text and "asperity contact at" in str(s)
    assert "peak contact force" in repr(r)
    fig = plot.loads_figure(r)
    (ax,) = fig.axes
    labels = [line.get_label() for line in ax.get_lines()]
    assert "asperity contact force $F_c$" in labels
    assert any(patch.get_label() == "asperity contact" for patch in ax.patches)
    orbit = plot.orbit_figure(r)
    assert any(patch.get_label() == "asperity contact" for patch in orbit.axes[0].patches)
    path = Path(str(tmp_path)) / "r.npz"
    r.save(path)
    back = Result.load(path)
    assert back == r and back.summary.contact_ranges == s.contact_ranges


def test_contact_fields_are_validated() -> None:
    with pytest.raises(pistondyn.CaseError, match=r"must be >= 1e-10 \(the range is") as info:
        Case().replace({"contact.roughness": 0.0})
    assert info.value.field == "contact.roughness"
    with pytest.raises(pistondyn.CaseError, match="must be one of") as info:
        Case().replace({"contact.model": "hertz"})
    assert info.value.field == "contact.model"
    assert Case().replace({"contact.model": "none"}).contact.asperity() is None
