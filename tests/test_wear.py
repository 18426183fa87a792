"""The Archard wear indicator: the wear load per cycle ``∫∫∫ p_c |U| dA dt``
(``Summary.wear_load``) and where on the skirt it falls (``Result.wear_map``).

Oracles: a centred parallel piston pressed uniformly into the asperities (a clearance of a
few roughnesses, no side load), whose wear load is ``p_c(C) × 2πR L × sliding distance``
with ``p_c`` from an independent quadrature of the Greenwood–Tripp integral (scipy) or the
Hu et al. fit written out, and the sliding distance from the slider-crank kinematics
written out here; on settled cycles in contact, the map against the film written out
(``h = C − e(z) cos θ``) and the fit, zero where the film stays above the onset, the
map's integral against the scalar, and the boundary friction's energy against the wear
load (``f_b`` times it where ``|U| ≫ U₀``).
"""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from pistondyn import Case, PistondynWarning, Result, cli, plot, simulate
from pistondyn.result import wear_map_of
from pistondyn.sweep import SUMMARY_COLUMNS

SIGMA = 0.3e-6
# Greenwood–Tripp's K of the default asperity data (ηβσ = 0.04, σ/β = 0.001) and Hertz's
# E* = E′/2 of the default composite modulus E′ = 1e11 Pa.
K = 16.0 * math.sqrt(2.0) / 15.0 * math.pi * 0.04**2 * math.sqrt(0.001)
E_STAR = 0.5e11


def f52(lam: float) -> float:
    """``F_{5/2}(λ) = (2π)^{-1/2} ∫_λ^∞ (s − λ)^{5/2} e^{−s²/2} ds`` by adaptive quadrature
    (to ``λ + 40``, beyond which the integrand is below 1e-300)."""
    val, err = quad(
        lambda s: (s - lam) ** 2.5 * math.exp(-0.5 * s * s),
        lam,
        lam + 40.0,
        epsabs=0.0,
        epsrel=1e-13,
        limit=200,
    )
    assert err < 1e-11 * val
    return val / math.sqrt(2.0 * math.pi)


def hu_fit(lam: float | np.ndarray) -> np.ndarray:
    """Hu et al. (1994): ``A (4 − λ)^6.804`` below ``λ = 4``, zero above."""
    lam = np.asarray(lam, dtype=np.float64)
    return np.where(lam < 4.0, 4.4086e-5 * np.clip(4.0 - lam, 0.0, None) ** 6.804, 0.0)


def settle(changes: dict[str, object]) -> Result:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PistondynWarning)
        return simulate(Case().replace({"numerics.verdict_check": "off", **changes}))


def sliding_speed(case: Case, phi: np.ndarray) -> np.ndarray:
    """The slider crank without pin offset: ``s = r(1 − cos φ) + l − √(l² − r² sin² φ)``,
    ``U = ds/dt = r ω sin φ (1 + r cos φ/√(l² − r² sin² φ))``."""
    r, rod = case.crank.radius, case.crank.rod_length
    w = 2.0 * math.pi * case.operating.speed
    return r * w * np.sin(phi) * (1.0 + r * np.cos(phi) / np.sqrt(rod**2 - (r * np.sin(phi)) ** 2))


def uniform(clearance: float, model: str) -> dict[str, object]:
    """A piston with no side load: a massless piston, no friction in the rod's force, a
    cylinder pressure 1 Pa above suction, a bore long enough that the band is the whole
    skirt. It stays centred, its gap ``C`` everywhere."""
    return {
        "piston.clearance": clearance,
        "contact.asperity_model": model,
        "contact.roughness": SIGMA,
        "piston.mass": 1e-6,
        "piston.inertia": 1e-12,
        "crank.friction_in_rod_force": False,
        "operating.discharge_pressure": Case().operating.suction_pressure + 1.0,
        "bore.length": 0.05,
    }


@pytest.mark.parametrize(
    ("clearance", "model", "law"),
    [
        (0.9e-6, "gaussian", lambda lam: f52(lam)),
        (0.66e-6, "gaussian", lambda lam: f52(lam)),
        (0.75e-6, "hu_fit", lambda lam: float(hu_fit(lam))),
    ],
)
def test_a_uniformly_pressed_piston_wears_pc_times_area_times_sliding_distance(
    clearance: float, model: str, law: object
) -> None:
    r = settle(uniform(clearance, model))
    case = r.case
    p = case.piston
    # Centred: the gap is C to 1e-8 of it (achieved 1.6e-9 at 0.9 µm).
    assert np.max(np.abs(r.e_top)) < 1e-8 * clearance
    assert np.max(np.abs(r.e_bottom)) < 1e-8 * clearance
    assert np.all(r.band_end == p.length)
    p_c = K * E_STAR * law(clearance / SIGMA)  # type: ignore[operator]
    assert p_c > 0
    # The kinematics: the result's speeds are the slider crank's (1e-13 of the peak).
    n = r.steps
    phi = 2.0 * math.pi * (np.arange(n) + 1.0) / n
    u = sliding_speed(case, phi)
    assert np.max(np.abs(r.velocity - u)) < 1e-13 * np.max(u)
    stroke = 2.0 * case.crank.radius
    area = 2.0 * math.pi * p.radius * p.length
    distance = float(np.sum(np.abs(u))) / (case.operating.speed * n)
    # The steps' rectangle rule on |U|: its error is the Euler–Maclaurin term of the kinks
    # of |U| at the dead centres, whose slope jumps add up to 2 stroke ω, so
    # Σ |U_k| Δt = 2 stroke (1 − Δφ²/12) + O(Δφ⁴) (achieved 1.3e-10; the leading term is
    # 2.5e-5 at 360 steps).
    dphi = 2.0 * math.pi / n
    assert distance == pytest.approx(2.0 * stroke * (1.0 - dphi**2 / 12.0), rel=1e-8)
    s = r.summary
    # Against p_c(C) × 2πRL × 2 stroke: the quadrature's 2.5e-5 (3e-5 allowed) …
    assert s.wear_load == pytest.approx(p_c * area * 2.0 * stroke, rel=3e-5)
    # … and with the steps' own sliding distance: the contact law and the skirt's area to
    # the Gaussian table's accuracy (1.4e-11 between its nodes; the gap's 1.6e-9 off C
    # cancels around the ring to first order; achieved 2e-15; 1e-10).
    assert s.wear_load == pytest.approx(p_c * area * distance, rel=1e-10)
    wm = r.wear_map()
    assert wm.load.shape == (case.numerics.n_theta, case.numerics.n_z)
    np.testing.assert_allclose(wm.z, np.linspace(0.0, p.length, case.numerics.n_z), rtol=1e-15)
    # Every node wears p_c × the sliding distance (N/m per cycle): to the first-order
    # effect of the gap's 1.6e-9 off C at each node (achieved 1.6e-8; 1e-7).
    np.testing.assert_allclose(wm.load, p_c * distance, rtol=1e-7)
    assert wm.integral() == pytest.approx(s.wear_load, rel=1e-12)


def test_the_map_where_the_asperities_touch_and_nowhere_else() -> None:
    """A settled cycle in contact on the Hu fit (its law written out): the full film
    (``none``, in contact over the whole cycle), the band the whole skirt all cycle long (a
    long bore): the map node by node against the film written out
    at each step's held positions, zero where the film stayed above the onset."""
    r = settle(
        {"numerics.cavitation": "none", "contact.asperity_model": "hu_fit", "bore.length": 0.04}
    )
    case = r.case
    p = case.piston
    assert r.converged and r.summary.contact_ranges
    assert np.all(r.band_end == p.length)
    n_theta, n_z = case.numerics.n_theta, case.numerics.n_z
    theta = 2.0 * math.pi * np.arange(n_theta) / n_theta
    z = np.linspace(0.0, p.length, n_z)
    # Step k holds the positions of its start: the previous step's end (the cycle's
    # start state for the first).
    assert r.start_state is not None
    e_t = np.concatenate([[r.start_state[0]], r.e_top[:-1]])
    e_b = np.concatenate([[r.start_state[1]], r.e_bottom[:-1]])
    e = e_t[:, None] + (e_b - e_t)[:, None] * z[None, :] / p.length  # (steps, n_z)
    h = p.clearance - e[:, None, :] * np.cos(theta)[None, :, None]  # (steps, n_theta, n_z)
    dt = 1.0 / (case.operating.speed * r.steps)
    w = np.abs(r.velocity) * dt
    expected = np.einsum("k,kij->ij", w, K * E_STAR * hu_fit(h / SIGMA))
    wm = r.wear_map()
    assert float(np.max(expected)) > 0
    # The fit's (4 − λ)^6.8 turns the films' round-off (1e-16 of C) into ~1e-13 (1e-10).
    np.testing.assert_allclose(wm.load, expected, rtol=1e-10, atol=1e-12 * float(expected.max()))
    touched = np.min(h, axis=0) < 4.0 * SIGMA
    assert np.all(wm.load[~touched] == 0.0)
    assert np.all(wm.load[touched] > 0.0)
    assert 0 < np.count_nonzero(touched) < touched.size
    assert wm.integral() == pytest.approx(r.summary.wear_load, rel=1e-12)
    # The peak where the written-out map has it.
    i, j = np.unravel_index(int(np.argmax(expected)), expected.shape)
    assert wm.peak()[1:] == (theta[i], z[j])


@pytest.mark.parametrize(
    "changes",
    [
        {"oil.viscosity": 1e-3},
        {"crank.pin_offset": -5e-3, "contact.asperity_model": "gaussian"},
        {"operating.speed": 120.0, "oil.viscosity": 2e-3, "contact.asperity_model": "gaussian"},
    ],
)
def test_the_map_integrates_to_the_scalar_on_the_edge_cases(changes: dict[str, object]) -> None:
    """Edge cases of docs/validation.md with contact, the band shorter than the skirt near
    BDC (its nodes remapped onto the map's): the map over the skirt is the scalar, both
    ``>= 0``, and the boundary friction's energy per cycle is ``f_b`` times the wear load
    where ``tanh(|U|/U₀) = 1`` (every step off the dead centres)."""
    r = settle(changes)
    s = r.summary
    assert s.contact_ranges and s.wear_load > 0
    assert float(np.min(r.band_end)) < r.case.piston.length
    wm = r.wear_map()
    assert float(np.min(wm.load)) >= 0.0
    # The remap keeps each step's integral: round-off (achieved 2e-15).
    assert wm.integral() == pytest.approx(s.wear_load, rel=1e-12)
    # Units and sign: −F_fc U = f_b tanh(|U|/U₀) W_c |U| ≥ 0, so the boundary friction's
    # work per cycle (mean power / f) is f_b × the wear load where tanh(|U|/U₀) = 1: every
    # step but the one at TDC, where |U| ≈ 1e-15 m/s carries nothing (achieved 1e-16).
    f_b = r.case.contact.friction_coefficient
    work = s.boundary_friction_power / r.case.operating.speed
    assert work == pytest.approx(f_b * s.wear_load, rel=1e-12)


def test_no_contact_no_wear() -> None:
    """The baseline's film stays above the onset (λ 7.3): no wear load, a zero map; without
    an asperity model the map is zero too."""
    r = settle({})
    assert r.summary.wear_load == 0.0 and not r.summary.contact_ranges
    assert not np.any(r.wear_map().load)
    none = settle({"contact.model": "none", "numerics.n_theta": 24, "numerics.n_z": 8})
    assert none.summary.wear_load == 0.0
    wm = none.wear_map()
    assert wm.load.shape == (24, 8) and not np.any(wm.load)


def test_the_rule_of_the_map_keeps_the_integral_of_a_shorter_band() -> None:
    """``wear_map_of`` on made-up films: a uniform contact over a band 0.6 of the skirt,
    its integral kept (the band's area × p_c × w), uniform where the map's cells lie inside
    the band and zero past it."""
    asperity = Case().replace({"contact.asperity_model": "hu_fit"}).contact.asperity()
    assert asperity is not None
    n_theta, n_z, length = 8, 9, 0.02
    theta = 2.0 * math.pi * np.arange(n_theta) / n_theta
    band = 0.6 * length
    z = np.linspace(0.0, band, n_z)
    h = 2.0 * SIGMA
    film = np.full((n_theta, n_z), h)
    wm = wear_map_of([(z, film)], np.array([0.01]), asperity, theta, 0.01, length)
    p_c = K * E_STAR * float(hu_fit(h / SIGMA))
    assert wm.integral() == pytest.approx(p_c * 0.01 * 2.0 * math.pi * 0.01 * band, rel=1e-12)
    cell = length / (n_z - 1)
    # The map nodes whose cells lie inside the band wear p_c w, those past it nothing.
    assert np.all(wm.load[:, wm.z + 0.5 * cell <= band] == pytest.approx(p_c * 0.01, rel=1e-12))
    assert np.all(wm.load[:, wm.z - 0.5 * cell >= band] == 0.0)


def test_the_figures_the_cli_and_the_records(tmp_path: Path) -> None:
    coarse = {"numerics.n_theta": 24, "numerics.n_z": 8, "numerics.verdict_check": "off"}
    path = tmp_path / "thin.toml"
    Case().replace({**coarse, "oil.viscosity": 1e-3}).to_toml(path)
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["wear_load_N_m"] > 0
    assert summary["wear_load_mN_m"] == pytest.approx(1e3 * summary["wear_load_N_m"], rel=1e-15)
    assert (out / "wear_map.png").stat().st_size > 10_000
    back = Result.load(out / "result.npz")
    assert back.summary.wear_load == summary["wear_load_N_m"]
    fig = plot.wear_map_figure(back)
    ax = fig.axes[0]
    assert "thrust" in [t.get_text().split("\n")[-1] for t in ax.get_xticklabels()]
    assert ax.get_ylabel() == "distance below the crown z (mm)"
    assert "N/m per cycle" in fig.axes[1].get_ylabel()
    # Without contact no wear map, and none left from the run before into the folder.
    Case().replace(coarse).to_toml(path)
    assert cli.main(["run", str(path), "--out", str(out), "--quiet"]) == 0
    assert not (out / "wear_map.png").exists()
    assert json.loads((out / "summary.json").read_text())["wear_load_N_m"] == 0.0
    # Sweeps and the optimiser compare designs on it.
    assert {"wear_load_N_m", "wear_load_mN_m"} <= set(SUMMARY_COLUMNS)
