"""The total asperity normal load ``W_c = ∫∫ p_c dA`` beside the net lateral contact force
``F_c``: against quadratures of the contact pressure written in this test, and through a
settled case into its series, ``cycle.csv``, the summary and the message."""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate, optimize

import pistondyn
from conftest import stepper as kernel_stepper
from pistondyn import Case, Result, simulate
from pistondyn.cli import summary_dict

SIGMA = 0.4e-6
ASPERITY = {
    "roughness": SIGMA,
    "asperity_density": 0.04,
    "asperity_ratio": 0.001,
    "modulus": 1e11,
    "friction_coefficient": 0.1,
}


def contact_pressure(h: float) -> float:
    """Greenwood–Tripp with Hu et al.'s (1994) fit, ``p_c = K E* 4.4086e-5 (4 − λ)^6.804``
    for ``λ = h/σ < 4`` (Pa), ``K = (16√2/15) π (ηβσ)² √(σ/β)`` and ``E* = E′/2``."""
    lam = h / SIGMA
    if lam >= 4.0:
        return 0.0
    k = (
        16
        * math.sqrt(2)
        / 15
        * math.pi
        * ASPERITY["asperity_density"] ** 2
        * math.sqrt(ASPERITY["asperity_ratio"])
    )
    return float(k * 0.5 * ASPERITY["modulus"] * 4.4086e-5 * (4.0 - lam) ** 6.804)


def held_step(clearance: float, e: float, n_theta: int, model: str = "hu_fit") -> dict[str, float]:
    """One step of a parallel piston held at eccentricity ``e`` (m, both ends, ``+x``) on a
    band over its whole length: the contact loads are those of the held positions, where
    the gap is ``h(θ) = C − e cos θ`` on every axial station."""
    p = Case().piston
    stepper = kernel_stepper(
        Case(),
        clearance=clearance,
        viscosity=5e-3,
        n_theta=n_theta,
        n_z=6,
        cavitation="none",
        asperity={**ASPERITY, "model": model},
    )
    stepper.set_state(e, e)
    return stepper.step(
        crank_angle=1.0,
        dt=1e-6,
        sliding_speed=1.0,
        band_end=p.length,
        p_top=1e5,
        p_bottom=1e5,
        axial_force=0.0,
        tan_beta=0.0,
    )


def test_centred_piston_carries_the_uniform_gap_load_with_no_net_force() -> None:
    # Uniform gap h = C = 1.5 σ: W_c = p_c(1.5) · 2πR L exactly (the quadrature of a
    # constant), and by symmetry no net lateral force at all.
    p = Case().piston
    out = held_step(1.5 * SIGMA, 0.0, 24)
    w = contact_pressure(1.5 * SIGMA) * 2 * math.pi * p.radius * p.length
    assert w > 1.0
    # Round-off of a sum over 24×6 nodes (achieved 2e-16; bound 1e-13).
    assert out["contact_normal_load"] == pytest.approx(w, rel=1e-13)
    assert abs(out["contact_force"]) < 1e-12 * w


def ring_integrals(c: float, e: float) -> tuple[float, float]:
    """``(W_c, F_c)`` of a parallel piston at eccentricity ``e`` on clearance ``c`` by
    adaptive quadrature over the contact arc: ``W_c = R L ∫ p_c dθ``,
    ``F_c = −R L ∫ p_c cos θ dθ`` with ``h = c − e cos θ``."""
    p = Case().piston
    x = (c - 4.0 * SIGMA) / e if e > 0 else -2.0
    edge = math.pi if x <= -1.0 else math.acos(x)

    def quad(g: Callable[[float], float]) -> float:
        value, _ = integrate.quad(g, -edge, edge, epsabs=0.0, epsrel=1e-13, limit=200)
        return float(value) * p.radius * p.length

    w = quad(lambda t: contact_pressure(c - e * math.cos(t)))
    f = -quad(lambda t: contact_pressure(c - e * math.cos(t)) * math.cos(t))
    return w, f


@pytest.mark.parametrize(
    ("c", "e", "n_theta", "tol"),
    [
        # All round the ring in contact (C = 2σ, pressed by 0.5σ: λ from 1.5 to 2.5): a
        # smooth periodic integrand, the rectangle rule in θ is exact to round-off
        # (achieved 2e-16; bound 1e-12). The sides cancel in F_c, not in W_c: W_c/|F_c| = 1.60.
        (2 * SIGMA, 0.5 * SIGMA, 48, 1e-12),
        # Pressed on a 5 µm clearance to a minimum film of 0.8σ: a patch |θ| < 0.66 rad,
        # where W_c/|F_c| = 1.017; the onset (4 − λ)^6.804 is smooth to sixth order, so
        # the rectangle rule converges fast (2e-9 at 96 nodes, 2.3e-13 at 288; bound 2e-12).
        (5e-6, 5e-6 - 0.8 * SIGMA, 288, 2e-12),
    ],
)
def test_pressed_piston_total_normal_load_against_quadrature(
    c: float, e: float, n_theta: int, tol: float
) -> None:
    out = held_step(c, e, n_theta)
    w_exact, f_exact = ring_integrals(c, e)
    w, f = out["contact_normal_load"], out["contact_force"]
    assert w == pytest.approx(w_exact, rel=tol)
    assert f == pytest.approx(f_exact, rel=tol)
    # The net lateral force is not the load carried (and points away from the wall).
    assert w > abs(f) > 0.0 and f < 0.0


@pytest.fixture(scope="module")
def in_contact() -> Result:
    # The 1 mPa·s baseline settles in asperity contact (tests/test_contact.py).
    case = Case().replace({"numerics.n_theta": 24, "numerics.n_z": 8, "oil.viscosity": 1e-3})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pistondyn.PistondynWarning)
        return simulate(case)


def test_settled_case_reports_the_total_normal_load(in_contact: Result) -> None:
    r = in_contact
    s = r.summary
    assert r.converged and s.contact_ranges, r.message
    w, f = r.contact_normal_load, r.contact_force
    touching = w > 0.0
    assert np.any(touching) and np.all(w >= np.abs(f))
    assert np.all((f != 0.0) <= touching)
    # Boundary friction is f_b tanh(U/U₀) times the same load (τ_c = −f_b p_c tanh(U/U₀)):
    # round-off (achieved 4e-16; bound 1e-12).
    fb = r.case.contact.friction_coefficient
    expected = -fb * np.tanh(r.velocity / 1e-3) * w
    assert np.allclose(r.boundary_friction, expected, rtol=1e-12, atol=1e-12 * float(w.max()))
    assert s.peak_contact_normal_load == float(np.max(w)) > s.peak_contact_force
    # cycle.csv's column, summary.json's key, the message and the one-line description.
    df = r.to_dataframe()
    assert np.array_equal(df["contact_normal_load_W_c_N"].to_numpy(), w)
    assert summary_dict(r)["peak_contact_normal_load_N"] == s.peak_contact_normal_load
    assert f"peak total normal contact load {s.peak_contact_normal_load:.3g} N" in r.message
    assert "peak total normal contact load" in repr(r)


def test_the_normal_load_survives_save_and_load(in_contact: Result, tmp_path: Path) -> None:
    path = tmp_path / "r.npz"
    in_contact.save(path)
    back = Result.load(path)
    assert np.array_equal(back.contact_normal_load, in_contact.contact_normal_load)
    assert back.summary.peak_contact_normal_load == in_contact.summary.peak_contact_normal_load


# -- the asperity law: the Hu fit or the exact Gaussian F_5/2 ---------------------------------


def f52_gaussian(lam: float) -> float:
    """Greenwood–Tripp's ``F_{5/2}(λ) = (2π)^{-1/2} ∫_λ^∞ (s − λ)^{5/2} e^{−s²/2} ds`` of
    Gaussian heights, by adaptive quadrature (scipy)."""
    value, _ = integrate.quad(
        lambda s: (s - lam) ** 2.5 * math.exp(-0.5 * s * s),
        lam,
        math.inf,
        epsabs=0.0,
        epsrel=1e-13,
        limit=200,
    )
    return float(value) / math.sqrt(2 * math.pi)


def pressure_law(model: str) -> Callable[[float], float]:
    """``p_c(h)`` (Pa) of ``model``, written apart from the kernel."""
    k_e = contact_pressure(0.0) / (4.4086e-5 * 4.0**6.804)  # K E*

    def p(h: float) -> float:
        lam = h / SIGMA
        if model == "hu_fit":
            return k_e * 4.4086e-5 * (4.0 - lam) ** 6.804 if lam < 4.0 else 0.0
        return k_e * f52_gaussian(lam) if lam < 7.0 else 0.0

    return p


@pytest.mark.parametrize("model", ["hu_fit", "gaussian"])
@pytest.mark.parametrize("lam_target", [0.05, 0.5])
def test_a_pressed_parallel_piston_rests_where_the_quadrature_of_the_load_says(
    model: str, lam_target: float
) -> None:
    # No sliding, no pressure drop, a constant side force T at the central pin: when the
    # squeeze film has let the piston down, the asperities alone carry T. Where,
    # independently: the root of R L ∫ p_c(C − e cos θ) cos θ dθ = T (scipy quadrature and
    # brentq) with the law written in this test. T is chosen so the rest is at a minimum
    # film of lam_target σ (0.05σ: the Gaussian law's 0.58 against the fit's 0.53 of K E*).
    p = Case().piston
    c = p.clearance
    law = pressure_law(model)

    def lateral(e: float) -> float:
        x = (c - (4.0 if model == "hu_fit" else 7.0) * SIGMA) / e
        edge = math.pi if x <= -1.0 else math.acos(x)
        value, _ = integrate.quad(
            lambda t: law(c - e * math.cos(t)) * math.cos(t), -edge, edge, epsrel=1e-13, limit=200
        )
        return float(value) * p.radius * p.length

    side = lateral(c - lam_target * SIGMA)
    stepper = kernel_stepper(
        Case(),
        pin_z=0.5 * p.length,
        cg_z=0.5 * p.length,
        clearance=c,
        viscosity=5e-3,
        n_theta=288,
        n_z=4,
        cavitation="none",
        asperity={**ASPERITY, "model": model},
    )
    stepper.set_state(0.0, 0.0)
    n = 200
    steps = {
        "crank_angle": np.ones(n),
        "sliding_speed": np.zeros(n),
        "band_end": np.full(n, p.length),
        "p_top": np.full(n, 1e5),
        "p_bottom": np.full(n, 1e5),
        "axial_force": np.full(n, 100.0),
        "tan_beta": np.full(n, -side / 100.0),  # T_x = −(F_gas − m a) tan β = side
    }
    # Implicit steps, longer as the squeeze slows, until the asperities carry T; not
    # longer (the contact force is explicit in the step: with steps much longer than the
    # squeeze film's time constant the tilt mode goes unstable).
    for dt in (1e-3, 1e-2, 1e-1, 1.0):
        out = stepper.run(dt=dt, **steps)  # type: ignore[arg-type]
        if abs(out["contact_force"][-1] + side) < 1e-6 * side:
            break
    e_t, e_b = stepper.state[:2]
    assert e_t == pytest.approx(e_b, rel=1e-12)
    e_rest = 0.5 * (e_t + e_b)
    root = optimize.brentq(
        lambda e: lateral(e) - side, c - 3.9 * SIGMA, c - 1e-3 * SIGMA, xtol=1e-18
    )
    # The rest against the quadrature's root, in roughnesses: the kernel's rectangle rule
    # in θ on 288 nodes and a squeeze film not quite at rest (achieved 3.5e-8 σ at most,
    # force balance 6.6e-8; bounds 1e-6).
    assert abs(e_rest - root) < 1e-6 * SIGMA, (e_rest - root) / SIGMA
    assert out["contact_force"][-1] == pytest.approx(-side, rel=1e-6)
    assert out["contact_normal_load"][-1] > side


def test_the_laws_differ_by_the_fit_error_and_the_field_is_checked() -> None:
    # On a uniform film (a centred piston), the kernel's pressure is K E* F(λ) of each
    # law: the Gaussian one against scipy's F_5/2 to 1e-10 (the table's accuracy;
    # achieved 2.5e-13), the fit 10.7 % below it at λ = 0 and 3.5 % at λ = 1 (Hu et al.'s
    # fit error), none at λ = 5 where the Gaussian asperities still touch.
    p = Case().piston
    area = 2 * math.pi * p.radius * p.length
    for lam in (0.0, 1.0, 2.0, 5.0):
        got = {
            m: held_step(lam * SIGMA if lam > 0 else 1e-3 * SIGMA, 0.0, 8, model=m)[
                "contact_normal_load"
            ]
            / area
            for m in ("hu_fit", "gaussian")
        }
        h = lam * SIGMA if lam > 0 else 1e-3 * SIGMA
        assert got["gaussian"] == pytest.approx(pressure_law("gaussian")(h), rel=1e-10)
        assert got["hu_fit"] == pytest.approx(pressure_law("hu_fit")(h), rel=1e-13)
    with pytest.raises(pistondyn.CaseError) as info:
        Case().replace({"contact.asperity_model": "exact"})
    assert info.value.field == "contact.asperity_model"
    assert Case().contact.asperity_model == "gaussian"
    asp = Case().replace({"contact.asperity_model": "hu_fit"}).contact.asperity()
    assert asp is not None and asp["model"] == "hu_fit"
