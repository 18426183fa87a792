"""The mass-conserving film's content transport (``numerics.content_transport``): the order
of the upwind and the limited face oil fraction against the closed-form cavity content of
a steady slider, the full film unchanged, the oil balance and θ in [0, 1] over a cycle,
the case field's errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pistondyn
from conftest import stepper
from pistondyn import Case
from pistondyn.kinematics import drive

R, C, MU, L = 11.5e-3, 4e-6, 5e-3, 22e-3


def barrel_table(height: float, crest: float, n: int) -> list[tuple[float, float]]:
    ell = max(crest, L - crest)
    return [(L * k / n, height * ((L * k / n - crest) / ell) ** 2) for k in range(n + 1)]


def slider_cavity_error(transport: str, n_z: int) -> tuple[float, float, float, float]:
    """The steady, untilted barrelled piston sliding up at 5 m/s, both ends at 1 bar over
    the cavity: the largest error of θ over the middle half of the cavity against the
    closed form ``θ h = 2q/U`` (the flux is carried unchanged by the Couette flow alone),
    ``q`` the Swift–Stieber rupture flux ``min_z (p_in + 6μU I₂)/(12μ I₃)`` by this test's
    own quadrature of the same piecewise-linear gap; also θ's range and the oil balance
    over the flow."""
    table = barrel_table(2e-6, 0.3 * L, 220)
    u, p_in = 5.0, 1.0e5
    zt = np.array([z for z, _ in table])
    dt = np.array([d for _, d in table])
    zf = np.linspace(0.0, L, 200_001)
    hf = C + np.interp(zf, zt, dt)
    dz = np.diff(zf)
    i2 = np.concatenate(([0.0], np.cumsum(0.5 * dz * (hf[:-1] ** -2 + hf[1:] ** -2))))
    i3 = np.concatenate(([0.0], np.cumsum(0.5 * dz * (hf[:-1] ** -3 + hf[1:] ** -3))))
    q = float(np.min((p_in + 6 * MU * u * i2[1:]) / (12 * MU * i3[1:])))
    # n_theta so that the band LU numbers the unknowns θ-major (the limited transport's
    # Newton columns reach two nodes axially; they fit that band).
    sol = pistondyn.FilmSolver(n_theta=2 * (n_z - 2), n_z=n_z, cavitation="jfo").solve(
        radius=R,
        clearance=C,
        viscosity=MU,
        piston_length=L,
        band_end=L,
        pin_z=11e-3,
        e_top=0.0,
        e_bottom=0.0,
        de_top=0.0,
        de_bottom=0.0,
        sliding_speed=-u,
        p_top=p_in,
        p_bottom=p_in,
        profile=table,
        cavity_pressure=0.0,
        content_transport=transport,  # type: ignore[arg-type]
    )
    assert sol.content is not None and sol.mass_residual is not None
    fill = sol.content[0]
    z = np.linspace(0.0, L, n_z)
    cav = np.flatnonzero(fill[1:-1] < 1.0) + 1
    first, last = int(cav[0]), int(cav[-1])
    quarter = (last - first) // 4
    mid = np.arange(first + quarter, last - quarter + 1)
    exact = 2 * q / (u * (C + np.interp(z[mid], zt, dt)))
    err = float(np.max(np.abs(fill[mid] - exact)))
    return (
        err,
        float(np.min(sol.content)),
        float(np.max(sol.content)),
        sol.mass_residual / (sol.flow_top),
    )


def test_limited_transport_is_second_order_where_upwind_is_first() -> None:
    for transport, lo, hi in (("upwind", 0.9, 1.1), ("limited", 1.8, 3.2)):
        runs = [slider_cavity_error(transport, n) for n in (28, 55, 109)]
        for _, tmin, tmax, balance in runs:
            assert tmin >= 0.0 and tmax <= 1.0
            # The steady balance to round-off (achieved ≤ 4e-15 of the flow).
            assert abs(balance) < 1e-13
        orders = [math.log2(runs[k][0] / runs[k + 1][0]) for k in range(2)]
        # Achieved: upwind 1.00, 1.00 (θ error 1.2e-2 → 3.1e-3); limited 2.88, 2.33
        # (5.8e-4 → 1.6e-5).
        assert all(lo < o < hi for o in orders), (transport, orders, runs)
    # The limited error at the finest grid is far below the upwind one (achieved 200×).
    assert slider_cavity_error("limited", 109)[0] < 0.02 * slider_cavity_error("upwind", 109)[0]


def test_full_film_is_the_same_bits() -> None:
    # Nothing cavitates (cavity pressure far below the film's): θ = 1 everywhere, the
    # limited face value is 1 exactly, so the loads and flows are the upwind ones bit for bit.
    kw: dict[str, float] = {
        "radius": R,
        "clearance": C,
        "viscosity": MU,
        "piston_length": L,
        "band_end": 20e-3,
        "pin_z": 11e-3,
        "e_top": 0.3 * C,
        "e_bottom": -0.2 * C,
        "de_top": 3e-6,
        "de_bottom": -5e-6,
        "sliding_speed": -0.1,
        "p_top": 9e5,
        "p_bottom": 1.148e5,
        "cavity_pressure": 0.0,
        "dt": 4.6e-5,
    }
    a, b = (
        pistondyn.FilmSolver(n_theta=48, n_z=16, cavitation="jfo").solve(
            content_transport=t,  # type: ignore[arg-type]
            **kw,  # type: ignore[arg-type]
        )
        for t in ("upwind", "limited")
    )
    assert a.cavitated_fraction == 0.0
    for key in ("force", "moment", "friction_force", "friction_moment", "flow_top"):
        assert getattr(a, key) == getattr(b, key), key


def test_oil_balance_and_bounds_over_a_cycle() -> None:
    case = Case()
    steps = 360
    phi = (np.arange(steps) + 1.0) * 2 * math.pi / steps
    d = drive(case, phi)
    inputs: dict[str, object] = {
        "dt": 1.0 / (case.operating.speed * steps),
        "sliding_speed": d.motion.velocity,
        "band_end": d.band_end,
        "p_top": d.cylinder_pressure,
        "p_bottom": np.full(steps, case.operating.suction_pressure),
        "axial_force": d.axial_force,
        "tan_beta": d.motion.tan_beta,
        "crank_angle": phi,
    }
    runs = {}
    for transport in ("upwind", "limited"):
        s = stepper(case, cavitation="jfo", content_transport=transport)
        s.set_state(0.0, 0.0)
        outs = []
        # In chunks of 20 steps: θ within [0, 1] along the cycle, not only at its end.
        for k in range(0, steps, 20):
            chunk = {
                key: (v[k : k + 20] if isinstance(v, np.ndarray) else v)
                for key, v in inputs.items()
            }
            outs.append(s.run(**chunk))  # type: ignore[arg-type]
            content = s.content()
            assert content is not None
            fill = content[0]
            assert float(np.min(fill)) >= 0.0 and float(np.max(fill)) <= 1.0
        out = {key: np.concatenate([o[key] for o in outs]) for key in outs[0]}
        amplitude = float(np.max(np.abs(out["leakage"])))
        worst = float(np.max(np.abs(out["mass_residual"]))) / amplitude
        if transport == "upwind":
            # The conservative face fluxes and the band's remap close ΔV/Δt − inflow +
            # leakage to round-off: the balance is linear for a fixed split, so the
            # Newton's last step is exact (achieved 1.4e-13 of the amplitude; bound 1e-12).
            assert worst < 1e-12
        else:
            # Limited: the fluxes are as conservative, but the balance is nonlinear in the
            # content, so it closes to the Newton's tolerance (1e-11 of each row's scale),
            # not to round-off: achieved 1.4e-10 of the amplitude at the worst step (a
            # warm-started step of one iteration near 100°), the median 4e-14; bound 1e-9.
            assert worst < 1e-9
        assert float(np.max(out["cavitated_fraction"])) > 0.1
        runs[transport] = out
    # The transport moves the orbit once the film cavitates (the choice is not inert).
    moved = np.max(np.abs(runs["limited"]["e_bottom"] - runs["upwind"]["e_bottom"])) / C
    assert moved > 1e-6


def test_case_field_and_errors() -> None:
    assert Case().numerics.content_transport == "upwind"
    jfo = Case().replace({"numerics.cavitation": "jfo"})
    assert jfo.replace({"numerics.content_transport": "limited"}).numerics.content_transport == (
        "limited"
    )
    with pytest.raises(pistondyn.CaseError, match="content_transport"):
        jfo.replace({"numerics.content_transport": "central"})
    with pytest.raises(pistondyn.CaseError, match=r"numerics\.content_transport.*'jfo'"):
        Case().replace({"numerics.content_transport": "limited"})
    with pytest.raises(pistondyn.CaseError, match="content_transport"):
        stepper(Case(), cavitation="jfo", content_transport="central")
