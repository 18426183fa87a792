"""The settled orbit: equations of motion, energy, mass, the paper's Table 2 and Fig. 2."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import warnings

import numpy as np
import pytest

import pistondyn
from pistondyn import Case, Result, simulate
from pistondyn.kinematics import drive
from pistondyn.paper import Table2Row, table2
from pistondyn.simulate import CaseMap

COARSE = {"numerics.n_theta": 36, "numerics.n_z": 12}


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
    # Reached from a centred start: the thrust-side state (docs/validation.md, Table 2).
    assert np.mean(r.e_pin) > 0


def test_the_tangent_and_finite_differences_settle_on_the_same_orbit(baseline: Result) -> None:
    # numerics.jacobian: the steps' tangent (default) or forward-difference probes. Both
    # stop within periodic_tol·C of the fixed point, so their orbits agree to that
    # (achieved 5e-6 C and 2e-6 of the power at 36×12, multipliers 3e-5 apart); the
    # tangent needs fewer cycles (14 against 21).
    fd = simulate(coarse(**{"numerics.jacobian": "differences"}))
    assert fd.converged and baseline.converged
    c = Case().piston.clearance
    tol = Case().numerics.periodic_tol
    gap = max(abs(a - b) for a, b in zip(fd.start_state[:2], baseline.start_state[:2], strict=True))
    assert gap < 2 * tol * c
    assert fd.summary.friction_power == pytest.approx(baseline.summary.friction_power, rel=1e-4)
    assert baseline.cycles < fd.cycles
    mu_fd = sorted(fd.multipliers, key=lambda m: m.imag)
    mu = sorted(baseline.multipliers, key=lambda m: m.imag)
    assert np.allclose(mu, mu_fd, atol=2e-4)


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
    # A consistency check of the record (the stepper solves exactly these equations):
    # achieved 1.8e-14 and 2.2e-15 of the peak load; tolerance 1e-11.
    assert np.max(np.abs(lateral)[1:]) < 1e-11 * peak
    alpha_acc = ((r.v_bottom - r.v_top) - np.roll(r.v_bottom - r.v_top, 1)) / (p.length * dt)
    rot = p.inertia * alpha_acc - r.moment - r.friction_moment
    assert np.max(np.abs(rot)[1:]) < 1e-11 * peak * p.length


def test_side_force_is_balanced_by_the_film(baseline: Result) -> None:
    # Paper, Fig. 2: T_x is dynamically balanced by F_h (the inertia is negligible).
    # Achieved at 36×12: 1.9e-5 (forces), 2.5e-4 (moments) of the peak; tolerances 5e-5,
    # 5e-4.
    r = baseline
    assert np.max(np.abs(r.side_force + r.force)) < 5e-5 * np.max(np.abs(r.side_force))
    assert np.max(np.abs(r.moment + r.friction_moment)) < 5e-4 * np.max(np.abs(r.moment))


def test_friction_power_matches_an_independent_shear_estimate(baseline: Result) -> None:
    # Couette shear of the eccentric film, ∫dθ/(C − e cos θ) = 2π/√(C² − e²), integrated
    # along the band from the recorded orbit, plus the Poiseuille shear πRCΔp of the
    # pressure drop: an estimate built from the orbit alone, not from the film solution.
    # It is exact for a film whose pressure is linear along the band; the eccentric
    # film's wedge pressures change the power by ~1e-5.
    r = baseline
    p, mu = r.case.piston, r.case.oil.viscosity
    z = np.linspace(0.0, 1.0, 401)[None, :] * r.band_end[:, None]
    e = r.e_top[:, None] + (r.e_bottom - r.e_top)[:, None] * z / p.length
    inv_h = np.trapezoid(2 * math.pi / np.sqrt(p.clearance**2 - e**2), z, axis=1)
    couette = mu * r.velocity**2 * p.radius * inv_h
    dp = r.cylinder_pressure - r.case.suction_pressure
    poiseuille = -math.pi * p.radius * p.clearance * dp * r.velocity
    estimate = float(np.mean(couette + poiseuille))
    # Achieved 6.8e-6 at 36×12 (1.1e-5 at 72×24); tolerance 1e-4.
    assert r.summary.friction_power == pytest.approx(estimate, rel=1e-4)
    # The tolerance sees the pressure-gradient term (0.4 % of the power): without it the
    # estimate misses by 40× the tolerance.
    assert abs(float(np.mean(couette)) / r.summary.friction_power - 1) > 10 * 1e-4


def test_oil_bookkeeping_closes(baseline: Result) -> None:
    # Gumbel's loads use the clamped field but its flows the linear one, which conserves
    # mass: over a cycle what enters at the crown leaves at the band's end (more offsets
    # and the full film: tests/test_leakage.py).
    r = baseline
    # Achieved 6e-4 at 36×12; tolerance 1e-3.
    assert np.mean(r.inflow) == pytest.approx(r.summary.oil_leakage, rel=1e-3)
    assert r.summary.oil_leakage > 0


def test_crank_step_and_grid_refinement_change_little(baseline: Result) -> None:
    fine = simulate(
        Case().replace(
            {"numerics.n_theta": 72, "numerics.n_z": 24, "numerics.steps_per_cycle": 720}
        )
    )
    a, b = baseline.summary, fine.summary
    # Achieved 1.4e-4 (power), 5.0e-4 (leakage), 1.5e-3 (minimum film) between 36×12/360
    # and 72×24/720 (docs/validation.md, convergence); tolerance 3e-3.
    for name in ("friction_power", "oil_leakage", "min_film"):
        assert getattr(a, name) == pytest.approx(getattr(b, name), rel=3e-3), name


def test_envelope_following_agrees_with_plain_cycling() -> None:
    changes = {"numerics.n_theta": 24, "numerics.n_z": 8, "numerics.steps_per_cycle": 180}
    env = simulate(Case().replace({**changes, "numerics.settle": "envelope"}))
    plain = simulate(
        Case().replace({**changes, "numerics.settle": "plain", "numerics.max_cycles": 3000})
    )
    assert env.converged and plain.converged
    assert plain.cycles > 5 * env.cycles
    # Each stops within periodic_tol·C (1e-4 C) of the fixed point, so the orbits agree to
    # 2e-4 C (achieved 3.5e-5 C); the minimum film to 2e-4 C/h_min ≈ 4e-4 (achieved
    # 4.4e-5); the multipliers (finite differences of 1e-3 C) to 1e-4 (achieved 2e-6).
    c = Case().piston.clearance
    tol = Case().numerics.periodic_tol
    assert np.max(np.abs(env.e_top - plain.e_top)) < 2 * tol * c
    assert np.max(np.abs(env.e_bottom - plain.e_bottom)) < 2 * tol * c
    assert env.summary.min_film == pytest.approx(plain.summary.min_film, rel=4e-4)
    assert env.multipliers[0] == pytest.approx(plain.multipliers[0], abs=1e-4)


@pytest.fixture(scope="module")
def table2_results() -> list[tuple[Table2Row, Result]]:
    return [(row, simulate(coarse(**row.changes()))) for row in table2()]


def test_table2_is_the_papers(table2_results: list[tuple[Table2Row, Result]]) -> None:
    # The shipped table (pistondyn/data/kim2003_table2.csv): eight cases, SI units.
    rows = [row for row, _ in table2_results]
    assert len(rows) == 8
    assert (Case().oil.viscosity, Case().piston.clearance) in [
        (r.viscosity, r.clearance) for r in rows
    ]
    baseline = next(r for r in rows if (r.viscosity, r.clearance) == (5e-3, 4e-6))
    assert baseline.friction_power == 8.393
    assert baseline.oil_leakage * 3.6e9 == pytest.approx(8.701, rel=1e-12)
    assert baseline.min_film == pytest.approx(2.739e-6, rel=1e-12)


def test_table2_friction_power(table2_results: list[tuple[Table2Row, Result]]) -> None:
    # Achieved at 36×12: −5.0 % at the baseline, worst −14.9 % (μ = 4 mPa·s) on the other
    # rows (docs/validation.md explains the spread); tolerances 6 % and 16 %.
    for row, r in table2_results:
        assert r.converged and r.stable
        ratio = r.summary.friction_power / row.friction_power
        limit = 0.06 if (row.viscosity, row.clearance) == (5e-3, 4e-6) else 0.16
        assert abs(ratio - 1) < limit, (row, r.summary)


def _series(
    table2_results: list[tuple[Table2Row, Result]], vary: str, fixed: str, value: float
) -> list[tuple[float, Result]]:
    rows = [(getattr(row, vary), r) for row, r in table2_results if getattr(row, fixed) == value]
    return sorted(rows, key=lambda t: t[0])


def test_table2_trends(table2_results: list[tuple[Table2Row, Result]]) -> None:
    by_mu = _series(table2_results, "viscosity", "clearance", 4e-6)
    by_c = _series(table2_results, "clearance", "viscosity", 5e-3)
    assert len(by_mu) == 5 and len(by_c) == 4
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
    # A very thin oil cannot carry the side force: without an asperity model the piston
    # reaches the wall in cycle 2.
    with pytest.raises(
        pistondyn.ContactError, match=r"cycle \d+: wall contact at crank angle"
    ) as info:
        simulate(coarse(**{"oil.viscosity": 2e-5, "contact.model": "none"}))
    err = info.value
    assert isinstance(err.cycle, int) and err.cycle >= 1
    assert str(err).startswith(f"cycle {err.cycle}: ")
    assert err.crank_angle is not None and 0.0 < err.crank_angle <= 2 * math.pi
    assert f"{err.crank_angle_deg:.2f}°" in str(err)
    assert err.z is not None and 0.0 <= err.z <= Case().piston.length
    assert err.h_min is not None and err.h_min <= 0.0
    # After the first cycle the message says where the orbit was going: the drift of the
    # last cycle on the trajectory (the first: from the centre, at rest), in µm per cycle.
    assert err.cycle == 2
    drift = err.drift  # type: ignore[attr-defined]
    first = CaseMap(coarse(**{"oil.viscosity": 2e-5, "contact.model": "none"}))(
        (0.0, 0.0, 0.0, 0.0)
    )
    assert drift.per_cycle == pytest.approx(first.end[:2], rel=1e-12)
    assert "the piston was moving toward the anti-thrust wall, crown first" in str(err)
    assert f"at {abs(first.end[0]) * 1e6:.4g} µm per cycle" in str(err)


def test_located_errors_keep_their_place_through_notes_and_pickling() -> None:
    import pickle

    err = pistondyn.ContactError("wall contact at crank angle 12.00°", crank_angle=0.2, z=0.01)
    err.h_min = -1e-9
    noted = err.with_cycle(3).with_note("it was drifting")
    assert str(noted) == "cycle 3: wall contact at crank angle 12.00°; it was drifting"
    assert (noted.cycle, noted.crank_angle, noted.z, noted.h_min) == (3, 0.2, 0.01, -1e-9)
    back = pickle.loads(pickle.dumps(noted))
    assert type(back) is pistondyn.ContactError and str(back) == str(noted)
    assert (back.cycle, back.crank_angle, back.h_min) == (3, 0.2, -1e-9)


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


def test_full_film_has_no_settled_state_it_drifts_into_the_anti_thrust_wall() -> None:
    # What stops the drift is the one-sided (cavitated) film (docs/validation.md,
    # cavitation models); with the full Sommerfeld film the piston creeps into the
    # anti-thrust wall, crown first (plain cycling at 24×8 touches it at cycle 2826). The
    # result says so in words instead of failing.
    case = coarse(
        **{
            "numerics.cavitation": "none",
            "numerics.n_theta": 24,
            "numerics.n_z": 8,
            "contact.model": "none",  # the film alone (with asperities it settles: contact)
        }
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pistondyn.PlausibilityWarning)  # 0.02 µm, 0.995 C
        with pytest.warns(pistondyn.NotSettledWarning, match="no settled state"):
            r = simulate(case)
    assert r.status == "drifting" and not r.converged and not r.stable
    assert "toward the anti-thrust wall, crown first" in r.message
    assert r.start_state is not None and r.drift is not None
    # The drift is the last cycle's own change of the positions, and the message gives it.
    assert r.drift == (r.e_top[-1] - r.start_state[0], r.e_bottom[-1] - r.start_state[1])
    assert f"then {abs(r.drift[0]) * 1e6:.4g} µm per cycle at e = " in r.message
    c = case.piston.clearance
    assert r.start_state[0] < -(1 - 0.02) * c  # within 2 % of the wall, crown first
    # Independently of the solver: plain cycles from where it stopped keep carrying the
    # crown toward the anti-thrust wall, every cycle.
    cmap = CaseMap(case)
    state = (r.e_top[-1], r.e_bottom[-1], r.v_top[-1], r.v_bottom[-1])
    crown = [state[0]]
    for _ in range(20):
        try:
            state = cmap(state).end
        except pistondyn.ContactError:
            break
        crown.append(state[0])
    steps = np.diff(crown)
    assert len(steps) >= 5 and np.all(steps < 0)
    # The first continuation cycle drifts as the reported one did: achieved 5e-4 (the map
    # changes slowly there; 1 % after 20 cycles); tolerance 5e-3.
    assert steps[0] == pytest.approx(r.drift[0], rel=5e-3)


def test_swift_stieber_film_settles_too() -> None:
    r = simulate(
        coarse(**{"numerics.cavitation": "reynolds", "numerics.n_theta": 24, "numerics.n_z": 8})
    )
    assert r.converged and r.stable
    g = simulate(coarse(**{"numerics.n_theta": 24, "numerics.n_z": 8}))
    # Couette-dominated power is insensitive to the cavitation model (achieved 2.3 %).
    assert r.summary.friction_power == pytest.approx(g.summary.friction_power, rel=0.03)

    # Swift–Stieber does not conserve mass where the film re-forms (the known error of the
    # model): its crown inflow and band-end outflow differ by far more than Gumbel's
    # mass-conserving flows do at the same grid.
    def imbalance(x: Result) -> float:
        return abs(float(np.mean(x.inflow)) / x.summary.oil_leakage - 1)

    assert imbalance(r) > 0.05
    assert imbalance(g) < 0.1 * imbalance(r)


def test_friction_in_rod_force_is_the_film_friction_times_tan_beta() -> None:
    # T_x = −(F_gas − m a + F_f) tan β, or without F_f: the option reaches the kernel and
    # changes the side force by exactly −F_f tan β (with the friction of each run).
    base = Case().replace({"numerics.n_theta": 24, "numerics.n_z": 8})
    out = {}
    for flag in (True, False):
        case = base.replace({"crank.friction_in_rod_force": flag})
        cmap = CaseMap(case)
        out[flag] = cmap((0.3e-6, -0.2e-6, 0.0, 0.0)).series
        d = cmap.drive
    tan_beta, axial = d.motion.tan_beta, d.axial_force
    with_f, without = out[True], out[False]
    scale = float(np.max(np.abs(with_f["side_force"])))
    assert with_f["side_force"] == pytest.approx(
        -(axial + with_f["friction_force"]) * tan_beta, abs=1e-12 * scale
    )
    assert without["side_force"] == pytest.approx(-axial * tan_beta, abs=1e-12 * scale)
    # The friction term is not negligible: up to several percent of the side force.
    friction_term = np.abs(with_f["friction_force"] * tan_beta)
    assert float(np.max(friction_term)) > 0.01 * scale
    assert not np.array_equal(with_f["e_top"], without["e_top"])


def test_friction_in_rod_force_reaches_the_result() -> None:
    case = coarse(**{"numerics.n_theta": 24, "numerics.n_z": 8})
    r = simulate(case.replace({"crank.friction_in_rod_force": False}))
    d = drive(r.case, r.crank_angle)
    assert r.side_force == pytest.approx(-d.axial_force * d.motion.tan_beta, rel=1e-12, abs=1e-12)


def test_max_cycles_is_honoured() -> None:
    for cap in (1, 2, 3, 4, 5):
        case = Case().replace(
            {"numerics.n_theta": 24, "numerics.n_z": 8, "numerics.max_cycles": cap}
        )
        with pytest.warns(pistondyn.NotSettledWarning, match=r"not settled after \d+ cycles"):
            r = simulate(case)
        # The envelope method needs 2 plain cycles, then 2 Jacobian probes: it stops short
        # rather than exceed the cap.
        assert 1 <= r.cycles <= cap and not r.converged
        assert f"numerics.max_cycles = {cap}" in r.message
        assert r.summary.cycles == r.cycles


def test_film_at_reruns_the_settled_cycle(baseline: Result) -> None:
    r = baseline
    p = r.case.piston
    assert r.start_state is not None
    for k in (0, 1, 90, len(r.crank_angle) - 1):
        film = r.film_at(k)
        n = r.case.numerics
        assert film["film"].shape == film["pressure"].shape == (n.n_theta, n.n_z)
        # The step held the positions of its start — the end of step k − 1, or the cycle's
        # start — recorded by the result itself, not re-derived from the velocities.
        e_t, e_b = (r.e_top[k - 1], r.e_bottom[k - 1]) if k else r.start_state[:2]
        e = e_t + (e_b - e_t) * film["z"] / p.length
        h = p.clearance - np.cos(film["theta"])[:, None] * e[None, :]
        assert np.max(np.abs(film["film"] - h)) < 1e-12 * p.clearance
        assert film["z"][-1] == pytest.approx(r.band_end[k], rel=1e-12)
        # The pressure is the cylinder's at the crown and the suction's at the band end.
        assert film["pressure"][:, 0] == pytest.approx(r.cylinder_pressure[k], rel=1e-12)
        assert film["pressure"][:, -1] == pytest.approx(r.case.suction_pressure)
    with pytest.raises(IndexError):
        r.film_at(len(r.crank_angle))


def test_plausibility_warning_for_a_doubtful_settled_state() -> None:
    # μ = 1.5 mPa·s settles with the piston almost on the wall.
    thin = Case().replace(
        {
            "numerics.n_theta": 24,
            "numerics.n_z": 8,
            "oil.viscosity": 1.5e-3,
            "contact.model": "none",  # with asperities a thin film is modelled, no doubt
        }
    )
    with pytest.warns(pistondyn.PlausibilityWarning) as record:
        r = simulate(thin)
    s = r.summary
    assert r.converged
    doubtful = s.min_film < 0.5e-6, s.max_eccentricity_ratio > 0.95
    assert any(doubtful)
    assert len(s.plausibility) == sum(doubtful) == len(record)
    assert all(issubclass(w.category, pistondyn.PistondynWarning) for w in record)


def test_no_plausibility_warning_for_the_baseline(baseline: Result) -> None:
    s = baseline.summary
    assert s.min_film > 0.5e-6 and s.max_eccentricity_ratio < 0.95
    assert s.plausibility == ()
    with warnings.catch_warnings():
        warnings.simplefilter("error", pistondyn.PlausibilityWarning)
        simulate(Case().replace({"numerics.n_theta": 24, "numerics.n_z": 8}))


def test_gumbel_flow_definition_changes_the_flows_only() -> None:
    # The end flows are outputs: taking them from the clamped field (the loads' field)
    # instead of the linear one changes the leakage, not the orbit or the loads.
    case = Case().replace({"numerics.n_theta": 24, "numerics.n_z": 8})
    linear = simulate(case)
    clamped = simulate(case.replace({"numerics.gumbel_flows": "clamped"}))
    assert np.array_equal(linear.e_top, clamped.e_top)
    assert np.array_equal(linear.force, clamped.force)
    assert linear.summary.friction_power == clamped.summary.friction_power
    # docs/validation.md: the two definitions differ by 7-23 % over Table 2.
    assert abs(clamped.summary.oil_leakage / linear.summary.oil_leakage - 1) > 0.03
    with pytest.raises(pistondyn.CaseError, match="must be one of"):
        case.replace({"numerics.gumbel_flows": "mean"})
