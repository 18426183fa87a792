"""The mass-conserving film through the bindings: the oil balance at every crank step
(the remap of a changing band included), the full-film limit, the content's round trip."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pistondyn
from conftest import stepper
from pistondyn import Case
from pistondyn.kinematics import drive

STEPS = 360


def cycle_inputs(case: Case) -> dict[str, object]:
    phi = (np.arange(STEPS) + 1.0) * 2 * math.pi / STEPS
    d = drive(case, phi)
    return {
        "crank_angle": phi,
        "dt": 1.0 / (case.operating.speed * STEPS),
        "sliding_speed": d.motion.velocity,
        "band_end": d.band_end,
        "p_top": d.cylinder_pressure,
        "p_bottom": np.full(STEPS, case.operating.suction_pressure),
        "axial_force": d.axial_force,
        "tan_beta": d.motion.tan_beta,
    }


@pytest.fixture(scope="module")
def jfo_cycle() -> dict[str, np.ndarray]:
    case = Case()
    s = stepper(case, cavitation="jfo")
    s.set_state(0.0, 0.0)
    return s.run(**cycle_inputs(case))  # type: ignore[arg-type]


def test_oil_balance_closes_at_every_step(jfo_cycle: dict[str, np.ndarray]) -> None:
    out = jfo_cycle
    amplitude = float(np.max(np.abs(out["leakage"])))
    # ΔV/Δt − inflow + leakage: the conservative face flows and the remap of the band
    # (the skirt leaves the bore from 80.9° to 278.8°) close it to round-off of ΔV/Δt.
    # Achieved 1.4e-13 of the amplitude; tolerance 1e-12 (7×).
    assert float(np.max(np.abs(out["mass_residual"]))) < 1e-12 * amplitude
    band = cycle_inputs(Case())["band_end"]
    assert np.ptp(band) > 5e-3  # the band does change
    # Over the cycle what enters at the crown leaves at the band's end (the band's volume
    # depends on the crank angle only): equal to the balance's round-off.
    # Achieved 1.0e-14; tolerance 1e-13 (10×).
    assert np.mean(out["inflow"]) == pytest.approx(np.mean(out["leakage"]), rel=1e-13)
    assert np.all(np.isfinite(out["oil_volume"])) and np.all(out["oil_volume"] > 0)
    # The suction stroke cavitates the film (both ends at the cavity pressure).
    assert float(np.max(out["cavitated_fraction"])) > 0.1
    assert float(np.max(out["cavitation_violation"])) <= 1e-3


def test_without_cavitation_the_stepper_is_the_full_film() -> None:
    # A compression-stroke drive with the cavity far below every film pressure: no node
    # cavitates, so the mass-conserving stepper is the full-film stepper.
    case = Case()
    inputs = {
        k: v[290:300] if isinstance(v, np.ndarray) else v for k, v in cycle_inputs(case).items()
    }
    inputs["sliding_speed"] = inputs["sliding_speed"] * 0.02  # type: ignore[operator]
    runs = []
    for kw in ({"cavitation": "none"}, {"cavitation": "jfo", "cavity_pressure": 0.0}):
        s = stepper(case, **kw)
        s.set_state(0.3 * 4e-6, -0.2 * 4e-6)
        runs.append(s.run(**inputs))  # type: ignore[arg-type]
    a, b = runs
    assert np.all(b["cavitated_fraction"] == 0.0)
    for key in ("e_top", "e_bottom", "force", "moment", "friction_force", "friction_moment"):
        np.testing.assert_allclose(b[key], a[key], rtol=1e-9, err_msg=key)


def test_content_round_trip_and_errors() -> None:
    case = Case()
    s = stepper(case, cavitation="jfo")
    s.set_state(0.0, 0.0)
    assert s.content() is None
    inputs = cycle_inputs(case)
    first = {k: v[:120] if isinstance(v, np.ndarray) else v for k, v in inputs.items()}
    s.run(**first)  # type: ignore[arg-type]
    got = s.content()
    assert got is not None
    fill, band = got
    assert fill.shape == (24, 8) and 0.0 <= fill.min() <= fill.max() <= 1.0
    assert band == pytest.approx(float(first["band_end"][-1]))  # type: ignore[index]
    s.set_content(fill, band)
    again = s.content()
    assert again is not None
    np.testing.assert_allclose(again[0], fill, atol=1e-15)
    with pytest.raises(pistondyn.CaseError, match="content"):
        s.set_content(fill[:, :4], band)
    bad = fill.copy()
    bad[1, 3] = 0.5 * bad[1, 3]
    with pytest.raises(pistondyn.CaseError, match="even in θ"):
        s.set_content(bad, band)
    with pytest.raises(pistondyn.CaseError, match="cavity_pressure"):
        stepper(case, cavitation="jfo", cavity_pressure=-1.0)
    with pytest.raises(pistondyn.CaseError, match="crown_fraction"):
        stepper(case, cavitation="jfo", crown_fraction=1.5)
    with pytest.raises(pistondyn.CaseError, match="skirt_fraction"):
        stepper(case, cavitation="jfo", skirt_fraction=-0.5)
    # The other models' ends are full: a starved end is refused, not ignored.
    with pytest.raises(pistondyn.CaseError, match=r"skirt_fraction.*mass-conserving"):
        stepper(case, cavitation="gumbel", skirt_fraction=0.5)


def test_film_solver_jfo_needs_dt_for_squeeze() -> None:
    s = pistondyn.FilmSolver(24, 8, "jfo")
    kw = {
        "radius": 11.5e-3,
        "clearance": 4e-6,
        "viscosity": 5e-3,
        "piston_length": 22e-3,
        "band_end": 22e-3,
        "pin_z": 11e-3,
        "e_top": 1e-6,
        "e_bottom": -1e-6,
        "sliding_speed": -2.0,
        "p_top": 2e5,
        "p_bottom": 1.148e5,
    }
    with pytest.raises(pistondyn.CaseError, match="dt"):
        s.solve(de_top=1e-6, de_bottom=0.0, **kw)
    sol = s.solve(de_top=0.0, de_bottom=0.0, **kw)
    assert sol.content is not None and sol.mass_residual is not None
    assert abs(sol.mass_residual) < 1e-12 * abs(sol.flow_top)
    with pytest.raises(pistondyn.CaseError, match="belong to cavitation='jfo'"):
        pistondyn.FilmSolver(24, 8, "gumbel").solve(de_top=0.0, de_bottom=0.0, dt=1e-5, **kw)


def test_a_constant_threshold_replaces_the_gas_line() -> None:
    kw = {
        "radius": 11.5e-3,
        "clearance": 4e-6,
        "viscosity": 5e-3,
        "piston_length": 22e-3,
        "band_end": 22e-3,
        "pin_z": 11e-3,
        "e_top": 1e-6,
        "e_bottom": -1e-6,
        "de_top": 0.0,
        "de_bottom": 0.0,
        "sliding_speed": -2.0,
        "p_top": 8e5,
        "p_bottom": 1.148e5,
        "return_pressure": True,
    }
    for model in ("gumbel", "reynolds"):
        s = pistondyn.FilmSolver(24, 8, model)
        line = s.solve(**kw)  # type: ignore[arg-type]
        const = s.solve(
            cavity_pressure=1.148e5,
            cavitation_threshold="cavity_pressure",
            **kw,  # type: ignore[arg-type]
        )
        assert line.pressure is not None and const.pressure is not None
        # Below the gas line but above the suction pressure is cavitated only with the line.
        assert const.cavitated_fraction < line.cavitated_fraction
        assert const.pressure[:, 1:-1].min() >= 1.148e5 - 1e-6
        assert const.force != pytest.approx(line.force, rel=1e-3)
    case = Case()
    runs = []
    for threshold in ("gas_line", "cavity_pressure"):
        s = stepper(case, cavitation="gumbel", cavitation_threshold=threshold)
        s.set_state(0.0, 0.0)
        runs.append(s.run(**cycle_inputs(case)))  # type: ignore[arg-type]
    # The film force balances the rod either way; the orbit (how the film gets there) moves.
    moved = float(np.max(np.abs(runs[0]["e_bottom"] - runs[1]["e_bottom"]))) / 4e-6
    assert moved > 1e-3  # 1.75e-3 C over the first cycle from the centre
    with pytest.raises(pistondyn.CaseError, match="cavitation_threshold"):
        stepper(case, cavitation_threshold="line")


# The steady state of the defects issue (the piston tilted across the clearance at
# mid-stroke speed, 39 % of the band cavitated) failed at 288x96 with "did not converge
# after 500 iterations (residual NaN)" while it solved on coarser grids.
FINE_STATE: dict[str, float] = {
    "radius": 0.0115,
    "clearance": 5e-6,
    "viscosity": 0.01,
    "piston_length": 0.022,
    "band_end": 0.0140999,
    "pin_z": 0.011,
    "e_top": 2.18159e-6,
    "e_bottom": -2.13104e-6,
    "de_top": 0.0,
    "de_bottom": 0.0,
    "sliding_speed": 2.46178,
    "p_top": 145473.5,
    "p_bottom": 114800.0,
}


def test_steady_split_solves_at_288x96_and_converges_at_the_expected_order() -> None:
    from scipy.integrate import trapezoid

    force: list[float] = []
    flow: list[float] = []
    for n_theta, n_z in [(72, 24), (144, 48), (288, 96)]:
        r = pistondyn.FilmSolver(n_theta=n_theta, n_z=n_z, cavitation="jfo").solve(
            return_pressure=True, **FINE_STATE
        )
        assert r.pressure is not None and r.content is not None
        p, fill = r.pressure, r.content
        p_cav = FINE_STATE["p_bottom"]
        cavitated = fill < 1.0
        assert 0.3 < np.mean(cavitated[:, 1:-1]) < 0.5
        # The complementarity of the mass-conserving film, exactly: the cavity sits at
        # the cavity pressure, the full film above it.
        assert np.all(p[cavitated] == p_cav) and np.all(p >= p_cav)
        assert np.all((fill > 0.0) & (fill <= 1.0))
        # The lateral force from the returned pressure by this test's own quadrature
        # (trapezoid in z, the periodic rectangle rule in θ): round-off (achieved 3e-16).
        th = 2 * np.pi * np.arange(n_theta) / n_theta
        z = np.linspace(0.0, FINE_STATE["band_end"], n_z)
        f = (
            -FINE_STATE["radius"]
            * (2 * np.pi / n_theta)
            * np.sum(np.cos(th) * trapezoid(p, z, axis=1))
        )
        assert r.force == pytest.approx(f, rel=1e-12)
        # Steady: the oil entering at the crown leaves at the band's end, to round-off
        # (achieved 1.1e-15 of the flow; bound 100 round-offs).
        assert abs(r.mass_residual) < 1e-13 * abs(r.flow_top)
        assert r.flow_bottom == pytest.approx(r.flow_top, rel=1e-13)
        force.append(r.force)
        flow.append(r.flow_top)

    def order(v: list[float]) -> float:
        return math.log2(abs((v[0] - v[1]) / (v[1] - v[2])))

    # Second order for the pressure's force (the Reynolds stencil of the full film), first
    # for the flow the upwinded content carries; observed 2.04 and 1.07, bound ±0.25.
    assert order(force) == pytest.approx(2.0, abs=0.25)
    assert order(flow) == pytest.approx(1.0, abs=0.25)
