"""The settled orbit: equations of motion, energy, mass, the paper's Table 2 and Fig. 2."""

from __future__ import annotations

import csv
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pistondyn
from pistondyn import Case, Result, simulate

COARSE = {"numerics.n_theta": 36, "numerics.n_z": 12}
TABLE2 = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "kim2003_table2.csv"


def coarse(**changes: object) -> Case:
    return Case().replace({**COARSE, **changes})


@pytest.fixture(scope="module")
def baseline() -> Result:
    return simulate(coarse())


def test_baseline_settles_to_a_stable_orbit(baseline: Result) -> None:
    r = baseline
    assert r.converged and r.stable
    assert all(abs(m) < 1.0 for m in r.multipliers)
    assert r.cycles < 60
    assert r.distance_history[-1] < Case().numerics.periodic_tol
    assert len(r.crank_angle) == 360
    assert np.all(np.isfinite(r.e_top)) and np.all(r.min_film > 0)
    # Reached from a centred start: the thrust-side state (DESIGN §8).
    assert np.mean(r.e_pin) > 0


def test_equations_of_motion_hold_on_the_settled_cycle(baseline: Result) -> None:
    r = baseline
    p = r.case.piston
    dt = 1.0 / (r.case.operating.speed * len(r.crank_angle))
    # Step k solved m (v_k − v_{k−1})/dt = T_x + F_h; the cycle is periodic so v_{−1} = v_{N−1}.
    s = p.pin_z / p.length
    v_pin = r.v_top * (1 - s) + r.v_bottom * s
    acc = (v_pin - np.roll(v_pin, 1)) / dt
    peak = np.max(np.abs(r.side_force))
    lateral = p.mass * acc - r.side_force - r.force
    assert np.max(np.abs(lateral)[1:]) < 1e-6 * peak
    alpha_acc = ((r.v_bottom - r.v_top) - np.roll(r.v_bottom - r.v_top, 1)) / (p.length * dt)
    rot = p.inertia * alpha_acc - r.moment - r.friction_moment
    assert np.max(np.abs(rot)[1:]) < 1e-6 * peak * p.length


def test_side_force_is_balanced_by_the_film(baseline: Result) -> None:
    # Paper, Fig. 2: T_x is dynamically balanced by F_h (the inertia is negligible).
    r = baseline
    assert np.max(np.abs(r.side_force + r.force)) < 2e-3 * np.max(np.abs(r.side_force))
    assert np.max(np.abs(r.moment + r.friction_moment)) < 2e-3 * np.max(np.abs(r.moment))


def test_friction_power_matches_an_independent_shear_estimate(baseline: Result) -> None:
    # Couette shear of the eccentric film, ∫dθ/(C − e cos θ) = 2π/√(C² − e²), integrated
    # along the band from the recorded orbit, plus the Poiseuille shear πRCΔp of the
    # pressure drop: an estimate built from the orbit alone, not from the film solution.
    r = baseline
    p, mu = r.case.piston, r.case.oil.viscosity
    z = np.linspace(0.0, 1.0, 401)[None, :] * r.band_end[:, None]
    e = r.e_top[:, None] + (r.e_bottom - r.e_top)[:, None] * z / p.length
    inv_h = np.trapezoid(2 * math.pi / np.sqrt(p.clearance**2 - e**2), z, axis=1)
    couette = mu * r.velocity**2 * p.radius * inv_h
    dp = r.cylinder_pressure - r.case.operating.suction_pressure
    poiseuille = -math.pi * p.radius * p.clearance * dp * r.velocity
    estimate = float(np.mean(couette + poiseuille))
    assert r.summary.friction_power == pytest.approx(estimate, rel=0.02)
    assert r.summary.friction_power == pytest.approx(float(np.mean(-r.friction_force * r.velocity)))


def test_oil_bookkeeping_closes(baseline: Result) -> None:
    # Gumbel's loads use the clamped field but its flows the linear one, which conserves
    # mass: over a cycle what enters at the crown leaves at the band's end.
    r = baseline
    assert np.mean(r.inflow) == pytest.approx(r.summary.oil_leakage, rel=2e-3)
    assert r.summary.oil_leakage > 0


def test_crank_step_and_grid_refinement_change_little(baseline: Result) -> None:
    fine = simulate(
        Case().replace(
            {"numerics.n_theta": 72, "numerics.n_z": 24, "numerics.steps_per_cycle": 720}
        )
    )
    a, b = baseline.summary, fine.summary
    for name in ("friction_power", "oil_leakage", "min_film"):
        assert getattr(a, name) == pytest.approx(getattr(b, name), rel=0.01), name


def test_envelope_following_agrees_with_plain_cycling() -> None:
    changes = {"numerics.n_theta": 24, "numerics.n_z": 8, "numerics.steps_per_cycle": 180}
    env = simulate(Case().replace({**changes, "numerics.settle": "envelope"}))
    plain = simulate(
        Case().replace({**changes, "numerics.settle": "plain", "numerics.max_cycles": 3000})
    )
    assert env.converged and plain.converged
    assert plain.cycles > 5 * env.cycles
    c = Case().piston.clearance
    assert np.max(np.abs(env.e_top - plain.e_top)) < 1e-3 * c
    assert np.max(np.abs(env.e_bottom - plain.e_bottom)) < 1e-3 * c
    assert env.summary.min_film == pytest.approx(plain.summary.min_film, rel=1e-3)
    assert env.multipliers[0] == pytest.approx(plain.multipliers[0], abs=1e-3)


def _table2() -> list[dict[str, float]]:
    with TABLE2.open() as fh:
        rows = csv.DictReader(line for line in fh if not line.startswith("#"))
        return [{k: float(v) for k, v in row.items()} for row in rows]


@pytest.fixture(scope="module")
def table2() -> list[tuple[dict[str, float], Result]]:
    out = []
    for row in _table2():
        case = coarse(
            **{
                "oil.viscosity": row["viscosity_mPa_s"] * 1e-3,
                "piston.clearance": row["clearance_um"] * 1e-6,
            }
        )
        out.append((row, simulate(case)))
    return out


def test_table2_friction_power(table2: list[tuple[dict[str, float], Result]]) -> None:
    for row, r in table2:
        assert r.converged and r.stable
        ratio = r.summary.friction_power / row["power_W"]
        limit = 0.15 if (row["viscosity_mPa_s"], row["clearance_um"]) == (5, 4) else 0.25
        assert abs(ratio - 1) < limit, (row, r.summary)


def _series(
    table2: list[tuple[dict[str, float], Result]], vary: str, fixed: str, value: float
) -> list[tuple[float, Result]]:
    rows = [(row[vary], r) for row, r in table2 if row[fixed] == value]
    return sorted(rows, key=lambda t: t[0])


def test_table2_trends(table2: list[tuple[dict[str, float], Result]]) -> None:
    by_mu = _series(table2, "viscosity_mPa_s", "clearance_um", 4)
    by_c = _series(table2, "clearance_um", "viscosity_mPa_s", 5)
    power_mu = [r.summary.friction_power for _, r in by_mu]
    leak_mu = [r.summary.oil_leakage for _, r in by_mu]
    power_c = [r.summary.friction_power for _, r in by_c]
    leak_c = [r.summary.oil_leakage for _, r in by_c]
    film_c = [r.summary.min_film for _, r in by_c]
    assert power_mu == sorted(power_mu)
    assert leak_mu == sorted(leak_mu, reverse=True)
    assert power_c == sorted(power_c, reverse=True)
    assert leak_c == sorted(leak_c)
    assert film_c == sorted(film_c)


def test_wall_contact_is_reported_with_cycle_and_angle() -> None:
    # A very thin oil cannot carry the side force: the piston reaches the wall.
    with pytest.raises(pistondyn.ContactError, match=r"cycle \d+: wall contact at crank angle"):
        simulate(coarse(**{"oil.viscosity": 2e-5}))


def test_results_are_deterministic_across_thread_counts() -> None:
    code = (
        "import pistondyn as p, numpy as np, sys;"
        "r = p.simulate(p.Case().replace({'numerics.n_theta': 24, 'numerics.n_z': 8}));"
        "sys.stdout.write(np.concatenate([r.e_top, r.e_bottom, r.force]).tobytes().hex())"
    )
    outs = []
    for threads in ("1", "2"):
        env = dict(os.environ, RAYON_NUM_THREADS=threads)
        res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, check=True)
        outs.append(res.stdout)
    assert outs[0] == outs[1] and len(outs[0]) > 1000


def test_full_film_drifts_into_the_wall() -> None:
    # DESIGN §8: what stops the drift is the one-sided (cavitated) film; with the full
    # Sommerfeld film the piston creeps into the wall.
    with pytest.raises(pistondyn.ContactError, match=r"cycle \d+"):
        simulate(
            coarse(**{"numerics.cavitation": "none", "numerics.n_theta": 24, "numerics.n_z": 8})
        )


def test_swift_stieber_film_settles_too() -> None:
    r = simulate(
        coarse(**{"numerics.cavitation": "reynolds", "numerics.n_theta": 24, "numerics.n_z": 8})
    )
    assert r.converged and r.stable
    g = simulate(coarse(**{"numerics.n_theta": 24, "numerics.n_z": 8}))
    # Couette-dominated power is insensitive to the cavitation model; the film is not.
    assert r.summary.friction_power == pytest.approx(g.summary.friction_power, rel=0.05)
    assert r.summary.min_film != pytest.approx(g.summary.min_film, rel=0.01)
