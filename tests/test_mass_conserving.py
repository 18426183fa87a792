"""The mass-conserving film (``numerics.cavitation = "jfo"``) through cases, ``simulate``,
results, sweeps and the CLI: the oil balance at every crank step, the full-film limit, the
oil content as a fast field of the orbit, and the baseline's drift to the anti-thrust wall.

Coarse grid (24×8): the findings hold on finer grids (docs/validation.md).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import pistondyn
from pistondyn import Case, CaseError, Result, cli, simulate, sweep
from pistondyn.simulate import CaseMap, StepperCycle

COARSE = {"numerics.n_theta": 24, "numerics.n_z": 8}
# Without the asperity model: the film alone (with it, the baseline settles against the
# anti-thrust wall in contact: tests/test_contact.py).
# The verdict check off: these tests are about the drift on this grid (whether the verdict
# holds on a coarser one: tests/test_verdict.py).
JFO = {
    **COARSE,
    "numerics.cavitation": "jfo",
    "contact.model": "none",
    "numerics.verdict_check": "off",
}
C = Case().piston.clearance


def jfo(**changes: object) -> Case:
    return Case().replace({**JFO, **changes})


def quiet_simulate(case: Case) -> Result:
    """``simulate`` with the warnings a drifting, near-wall result issues silenced (what
    they say is in the result and tested where it matters)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pistondyn.PistondynWarning)
        return simulate(case)


@pytest.fixture(scope="module")
def baseline() -> Result:
    """The baseline under jfo: no settled state (it drifts to the anti-thrust wall)."""
    return quiet_simulate(jfo())


@pytest.fixture(scope="module")
def first_cycle() -> StepperCycle:
    return CaseMap(jfo())((0.0, 0.0, 0.0, 0.0))


# -- cases ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("changes", "field", "rule"),
    [
        ({"oil.cavity_pressure": 2e5}, "oil.cavity_pressure", "operating.suction_pressure"),
        ({"oil.cavity_pressure": -1.0}, "oil.cavity_pressure", "must be >= 0"),
        ({"oil.crown_fraction": 1.5}, "oil.crown_fraction", "must lie in [0.0, 1.0]"),
        ({"oil.skirt_fraction": -0.1}, "oil.skirt_fraction", "must lie in [0.0, 1.0]"),
        ({"numerics.solver": "direct"}, "numerics.solver", "'auto' or 'banded'"),
        ({"numerics.cavitation_threshold": "line"}, "numerics.cavitation_threshold", "one of"),
        (
            {"operating.pressure_table": ((0.0, 1.5e6), (3.0, 0.9e5)), "oil.cavity_pressure": 1e5},
            "oil.cavity_pressure",
            "the lowest pressure of operating.pressure_table = 90000.0",
        ),
    ],
)
def test_bad_mass_conserving_fields_name_field_value_and_rule(
    changes: dict[str, object], field: str, rule: str
) -> None:
    with pytest.raises(CaseError) as info:
        jfo(**changes)
    assert info.value.field == field and rule in info.value.rule
    assert str(info.value).startswith(f"{field} = ")


def test_fields_that_the_model_would_ignore_are_refused() -> None:
    # A cavity pressure only means something to jfo or to a constant threshold; a starved
    # crown only to jfo. Silently ignoring them would mislead a sweep.
    with pytest.raises(CaseError, match="used only by") as info:
        Case().replace({"oil.cavity_pressure": 1e5})
    assert info.value.field == "oil.cavity_pressure"
    with pytest.raises(CaseError, match="needs the mass-conserving film") as info:
        Case().replace({"oil.crown_fraction": 0.5})
    assert info.value.field == "oil.crown_fraction"
    with pytest.raises(CaseError, match="needs the mass-conserving film") as info:
        Case().replace({"oil.skirt_fraction": 0.5})
    assert info.value.field == "oil.skirt_fraction"
    ok = Case().replace(
        {"oil.cavity_pressure": 1e5, "numerics.cavitation_threshold": "cavity_pressure"}
    )
    assert ok.cavity_pressure == 1e5 and Case().cavity_pressure == 114.8e3


def test_the_case_reaches_the_kernel() -> None:
    # One step of the stepper each way: the threshold and the cavity pressure change the
    # Gümbel film exactly as the kernel's own options do.
    base = Case().replace(COARSE)
    const = base.replace(
        {"oil.cavity_pressure": 1.0e5, "numerics.cavitation_threshold": "cavity_pressure"}
    )
    a, b = CaseMap(base), CaseMap(const)
    out_a = a.run((0.3e-6, -0.2e-6, 0.0, 0.0), steps=30)
    out_b = b.run((0.3e-6, -0.2e-6, 0.0, 0.0), steps=30)
    assert not np.array_equal(out_a["force"], out_b["force"])
    s = pistondyn.Stepper(
        mass=base.piston.mass,
        inertia_pin=base.piston.inertia,
        radius=base.piston.radius,
        length=base.piston.length,
        pin_z=base.piston.pin_z,
        cg_z=base.piston.cg,
        clearance=base.piston.clearance,
        viscosity=base.oil.viscosity,
        n_theta=24,
        n_z=8,
        cavity_pressure=1.0e5,
        cavitation_threshold="cavity_pressure",
    )
    s.set_state(0.3e-6, -0.2e-6)
    d = b.drive
    direct = s.run(
        crank_angle=b.phi[:30],
        dt=b.dt,
        sliding_speed=d.motion.velocity[:30],
        band_end=d.band_end[:30],
        p_top=d.cylinder_pressure[:30],
        p_bottom=np.full(30, base.suction_pressure),
        axial_force=d.axial_force[:30],
        tan_beta=d.motion.tan_beta[:30],
    )
    assert np.array_equal(direct["force"], out_b["force"])


# -- the oil balance -----------------------------------------------------------------------


def test_oil_balance_closes_at_every_crank_step(baseline: Result) -> None:
    r = baseline
    amplitude = float(np.max(np.maximum(np.abs(r.inflow), np.abs(r.leakage))))
    # ΔV/Δt − inflow + leakage at every step, the remap of the moving band end included
    # (the skirt leaves the bore from 80.9° to 278.8°). Achieved 1.9e-13; tolerance 1e-12 (5×).
    assert r.summary.mass_residual_ratio == pytest.approx(
        float(np.max(np.abs(r.mass_residual))) / amplitude
    )
    assert r.summary.mass_residual_ratio < 1e-12
    assert np.ptp(r.band_end) > 5e-3  # the band does change
    # The record is consistent with itself: the balance from the recorded oil volume (the
    # band is flooded at TDC, where the cycle starts and ends, so its volume is the same).
    assert r.start_content is not None and np.all(r.start_content[0] > 1 - 1e-12)
    dt = 1.0 / (r.case.operating.speed * r.steps)
    volume = np.concatenate([[r.oil_volume[-1]], r.oil_volume])
    own = np.diff(volume) / dt - r.inflow + r.leakage
    # Achieved 1.9e-13 (the recorded volumes' round-off); tolerance 1e-12 (5×).
    assert float(np.max(np.abs(own))) < 1e-12 * amplitude
    # The suction stroke does cavitate the film, so the balance is tested with cavities.
    assert float(np.max(r.cavitated_fraction)) > 0.1
    assert float(np.max(r.cavitation_violation)) < 1e-6


@pytest.mark.parametrize("which", ["first cycle", "last cycle"])
def test_cycle_means_of_inflow_and_leakage_are_equal(
    first_cycle: StepperCycle, baseline: Result, which: str
) -> None:
    # The band is flooded at TDC, and a flooded band holds 2πRC·z1 of oil whatever the
    # eccentricity (∫ (C − e cos θ) dθ = 2πC): over a cycle from TDC to TDC the oil it
    # holds does not change, so what enters at the crown leaves at the band's end — even
    # while the orbit drifts (the first cycle from the centre, the last one near the wall).
    if which == "first cycle":
        inflow, leakage = first_cycle.series["inflow"], first_cycle.series["leakage"]
        assert first_cycle.end_content is not None
        assert np.all(first_cycle.end_content[0] > 1 - 1e-12)
    else:
        inflow, leakage = baseline.inflow, baseline.leakage
    q_in, q_out = float(np.mean(inflow)), float(np.mean(leakage))
    amplitude = float(np.max(np.abs(leakage)))
    assert q_out > 0
    # Achieved 1.1e-15 (first cycle) and 4.8e-16 (last) of the amplitude; tolerance 1e-14
    # (9×).
    assert abs(q_in - q_out) < 1e-14 * amplitude


def test_without_cavitation_the_model_is_the_full_film() -> None:
    # The cavity far below every film pressure: no node cavitates, so the mass-conserving
    # cycle is the full-film cycle (positions, loads) and its conservative face flows are
    # the full film's end flows to the discretisation's difference of the two formulas.
    none = CaseMap(Case().replace({**COARSE, "numerics.cavitation": "none"}))
    full = none((0.0, 0.0, 0.0, 0.0)).series
    cycle = CaseMap(jfo(**{"oil.cavity_pressure": 0.0}))((0.0, 0.0, 0.0, 0.0))
    mc = cycle.series
    assert float(np.max(mc["cavitated_fraction"])) == 0.0
    for key in ("e_top", "e_bottom", "force", "moment", "friction_force", "friction_moment"):
        scale = float(np.max(np.abs(full[key])))
        # Achieved ≤ 3e-10 (the two solvers' round-off through 360 steps); tolerance 1e-8.
        assert float(np.max(np.abs(mc[key] - full[key]))) < 1e-8 * scale, key
    # Cavitation at the suction pressure does change the cycle (a guard on the above): the
    # orbit moves by 0.5 of its own excursion (the film force still balances the rod).
    cav = CaseMap(jfo())((0.0, 0.0, 0.0, 0.0)).series
    moved = float(np.max(np.abs(cav["e_top"] - full["e_top"])))
    assert moved > 0.1 * float(np.max(np.abs(full["e_top"])))


@pytest.mark.parametrize("p_cav", [1e4, 5e4, 1e5])
def test_a_cycle_runs_for_any_cavity_pressure_below_suction(p_cav: float) -> None:
    # At BDC the rod's force and the sliding vanish and both ends sit at the suction
    # pressure: the film's lateral loads are differences of ~1e2 N of uniform pressure.
    # The split's convergence test once sat below their round-off there and failed for
    # some cavity pressures (5e4 Pa at 24×8; 1e4 Pa at 48×16).
    cycle = CaseMap(jfo(**{"oil.cavity_pressure": p_cav}))((0.0, 0.0, 0.0, 0.0))
    assert np.all(np.isfinite(cycle.series["e_top"]))
    # Achieved ~1e-19 m³/s against flows of ~4e-7 m³/s.
    assert float(np.max(np.abs(cycle.series["mass_residual"]))) < 1e-15


# -- the oil content: a fast field slaved to the orbit -------------------------------------


def test_the_content_is_slaved_to_the_orbit(first_cycle: StepperCycle) -> None:
    # On the trajectory from a flooded start the band is full again at every TDC. Take
    # 5 % of the oil out of it there: within three cycles the start-of-cycle content is
    # full again — the content forgets a perturbation within a few cycles, so it is a
    # function of the orbit, and the settling solver need not treat it as a state of its
    # own (it carries it, and checks that it repeats).
    cmap = CaseMap(jfo())
    assert first_cycle.end_content is not None
    fill, band = first_cycle.end_content
    assert np.all(fill > 1 - 1e-12)
    content = (np.full_like(fill, 0.95), band)
    state = first_cycle.end
    deficits = []
    for _ in range(4):
        cmap.run(state, content=content)
        got = cmap.content()
        assert got is not None
        content, state = got, cmap.stepper.state
        deficits.append(1.0 - float(np.min(content[0])))
    # Achieved 0.043, 0.0053, 0 (to 1e-15), 0; tolerances: full again by the third cycle.
    assert deficits[0] > 0.01  # the perturbation is not simply flooded away at once
    assert deficits[2] < 1e-12 and deficits[3] < 1e-12


def test_a_starved_crown_leaves_a_content_that_follows_the_orbit() -> None:
    # With 95 % of the gap supplied at the crown the band is not full at TDC: the content
    # at the start of a cycle has a deficit that changes as the orbit does.
    cmap = CaseMap(jfo(**{"oil.supply": "fractions", "oil.crown_fraction": 0.95}))
    c1 = cmap((0.0, 0.0, 0.0, 0.0))
    c2 = cmap(c1.end, (c1, "end"))
    assert c2.start_content is not None and c2.end_content is not None
    assert float(np.min(c2.end_content[0])) == pytest.approx(0.95, abs=1e-9)
    assert 1e-4 < c2.content_periodicity < 0.05


def test_the_settling_history_records_the_content_periodicity(baseline: Result) -> None:
    h = baseline.content_periodicity_history
    assert len(h) == len(baseline.periodicity_history)
    finite = [v for v in h if math.isfinite(v)]  # nan: a trial cycle that touched the wall
    assert len(finite) >= len(h) - 3
    # The band is full at every TDC of the trajectory: the content repeats to round-off
    # (achieved 2e-16) while the positions drift by 2e-3 C per cycle.
    assert max(finite) < 1e-12


def test_film_at_replays_the_cycle_with_its_start_content(tmp_path: Path) -> None:
    # A starved crown leaves a content at TDC that differs from flooded: replaying without
    # it would give another film.
    r = quiet_simulate(
        jfo(**{"oil.supply": "fractions", "oil.crown_fraction": 0.95, "numerics.max_cycles": 6})
    )
    assert r.start_content is not None and float(np.min(r.start_content[0])) < 0.99
    k = 120
    film = r.film_at(k)
    assert "content" in film and film["content"].shape == (24, 8)
    # Rerun independently: the case map from the recorded start, content included.
    cmap = CaseMap(r.case)
    out = cmap.run(r.start_state, steps=k + 1, content=r.start_content)  # type: ignore[arg-type]
    assert np.array_equal(out["e_top"], r.e_top[: k + 1])
    assert np.array_equal(out["leakage"], r.leakage[: k + 1])
    flooded = cmap.run(r.start_state, steps=k + 1)  # type: ignore[arg-type]
    assert not np.array_equal(flooded["leakage"], r.leakage[: k + 1])
    # The file keeps the content: the loaded result replays the same film.
    r.save(tmp_path / "r.npz")
    back = Result.load(tmp_path / "r.npz")
    assert back == r
    again = back.film_at(k)
    for name in ("film", "pressure", "content"):
        assert np.array_equal(again[name], film[name]), name


# -- the baseline's drift ------------------------------------------------------------------


def test_the_baseline_has_no_settled_state_it_drifts_to_the_anti_thrust_wall(
    baseline: Result,
) -> None:
    r = baseline
    assert r.status == "drifting" and not r.converged and r.drift is not None
    msg = r.message
    assert msg.startswith("no settled state")
    assert "toward the anti-thrust wall, crown first" in msg
    # The drift from the start, in µm per cycle, as the second plain cycle measured it
    # (independent implementation: (−1.7e-3, +2.5e-3) C per cycle at its grids; ours at
    # 24×8: (−2.1e-3, +2.75e-3) C).
    cmap = CaseMap(r.case)
    c1 = cmap((0.0, 0.0, 0.0, 0.0))
    c2 = cmap(c1.end, (c1, "end"))
    d = np.array(c2.end[:2]) - np.array(c2.start[:2])
    assert f"at {abs(d[0]) * 1e6:.4g} µm per cycle at e = " in msg
    assert d[0] < 0 < d[1]
    assert -3e-3 < d[0] / C < -1.5e-3 and 2e-3 < d[1] / C < 3.5e-3


def test_the_drift_reaches_the_wall_when_plain_cycling_does(baseline: Result) -> None:
    # The solver followed the drift in ~15 cycles and says when the physical trajectory
    # gets to the wall; plain cycling of the same map is the oracle (it touches the wall,
    # crown first, in cycle 289 at 24×8).
    cmap = CaseMap(baseline.case)
    state: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    basis = None
    plain = 0  # becomes the cycle in which the wall is touched
    with pytest.raises(pistondyn.ContactError) as info:
        while plain < 1000:
            plain += 1
            cycle = cmap(state, basis)
            state, basis = cycle.end, (cycle, "end")
    assert info.value.z == 0.0  # the crown
    assert info.value.h_min is not None and state[0] < -0.95 * C  # the anti-thrust side
    match = [w for w in baseline.message.split("; ") if "reaches the wall about" in w]
    assert match, baseline.message
    estimate = float(match[0].split("about ")[1].split(" cycles")[0])
    # Achieved 288 against 289; tolerance 5 %.
    assert estimate == pytest.approx(plain, rel=0.05)
    assert baseline.cycles < 0.1 * plain


# -- results, sweeps, the CLI --------------------------------------------------------------


def test_simulate_warns_and_the_summary_reports_the_oil_balance(baseline: Result) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pistondyn.PlausibilityWarning)  # near the wall
        with pytest.warns(pistondyn.NotSettledWarning, match="no settled state"):
            simulate(jfo(**{"numerics.max_cycles": 40}))
    s = baseline.summary
    assert s.oil_inflow == pytest.approx(float(np.mean(baseline.inflow)))
    assert s.oil_imbalance == pytest.approx((s.oil_inflow - s.oil_leakage) / s.oil_leakage)
    assert "oil balance per step" in str(s)
    assert "DRIFTING" in repr(baseline)


@pytest.mark.filterwarnings("ignore::pistondyn.PlausibilityWarning")
def test_sweep_records_the_status_and_the_drift(tmp_path: Path) -> None:
    frame = sweep(
        jfo(),
        {"numerics.cavitation": ["jfo", "gumbel"]},
        jobs=1,
        out=tmp_path,
    )
    rows = {row["numerics.cavitation"]: row for _, row in frame.iterrows()}
    assert rows["jfo"]["status"] == "drifting" and rows["gumbel"]["status"] == "ok"
    assert rows["jfo"]["drift_crown_m_per_cycle"] < 0  # toward the anti-thrust wall
    assert "no settled state" in rows["jfo"]["error"]
    assert math.isnan(rows["gumbel"]["drift_crown_m_per_cycle"])
    assert rows["jfo"]["mass_residual_ratio"] < 1e-12  # achieved 1.9e-13 (5× margin)
    assert math.isnan(rows["gumbel"]["mass_residual_ratio"])  # gumbel does not track oil
    csv = pd.read_csv(tmp_path / "sweep.csv")
    assert list(csv["status"]) == ["drifting", "ok"]
    # The records read back (null for what gumbel does not define): a rerun computes nothing.
    again: list[object] = []
    sweep(
        jfo(),
        {"numerics.cavitation": ["jfo", "gumbel"]},
        jobs=1,
        out=tmp_path,
        progress=lambda *a: again.append(a),
    )
    assert again == []


def test_cli_runs_and_reports_a_drifting_case(tmp_path: Path) -> None:
    case = tmp_path / "jfo.toml"
    jfo(**{"numerics.max_cycles": 60}).to_toml(case)
    out = tmp_path / "out"
    res = subprocess.run(
        [sys.executable, "-m", "pistondyn", "run", str(case), "--out", str(out), "--quiet"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert res.returncode == 1, res.stderr  # not settled: a physical outcome, exit 1
    assert "no settled state" in res.stdout and "NO (drifting)" in res.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "drifting"
    assert summary["drift_m_per_cycle"][0] < 0
    assert (out / "film_maps.png").exists()


def test_the_film_maps_show_the_oil_fraction(baseline: Result) -> None:
    from pistondyn import plot

    k = int(np.argmax(baseline.cavitated_fraction))
    fig = plot.film_maps_figure(baseline, k=k)
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert any("oil fraction" in label for label in labels)
    assert len([ax for ax in fig.axes if ax.get_xlabel()]) == 4  # four maps
    assert any("cavity pressure" in label for label in labels)


@pytest.mark.filterwarnings("ignore::pistondyn.PlausibilityWarning")
def test_paper_runs_on_the_mass_conserving_film(tmp_path: Path) -> None:
    # `pistondyn paper CASE --quick`: Table 2 and the design studies from a jfo baseline.
    case = tmp_path / "jfo.toml"
    # (The verdict check off: at the quick grid's coarser neighbour some rows settle, and
    # their status would be grid_dependent, tests/test_verdict.py. 120 crank steps, a third
    # of the default, keep the test at 30 s; the 5 µm row still drifts.)
    Case().replace(
        {
            "numerics.cavitation": "jfo",
            "numerics.verdict_check": "off",
            "numerics.steps_per_cycle": 120,
        }
    ).to_toml(case)
    out = tmp_path / "paper"
    code = cli.main(["paper", str(case), "--quick", "--jobs", "1", "--out", str(out)])
    assert code == 0
    text = (out / "report.md").read_text(encoding="utf-8")
    assert "cavitation 'jfo'" in text
    assert "drifting (no settled state, crown " in text  # a drifting row, in a few words


def test_a_starved_skirt_end_reaches_the_kernel(first_cycle: StepperCycle) -> None:
    # oil.skirt_fraction is the kernel's EndSupply at the band's lower end (its oracle, the
    # inflow in proportion to the fill, is the kernel test
    # a_starved_skirt_end_feeds_the_film_in_proportion_to_its_fill): half a fill there
    # changes the first cycle from the centre, which the flooded default leaves as it was.
    starved = CaseMap(jfo(**{"oil.supply": "fractions", "oil.skirt_fraction": 0.5}))(
        (0.0, 0.0, 0.0, 0.0)
    )
    flooded = CaseMap(jfo(**{"oil.skirt_fraction": 1.0}))((0.0, 0.0, 0.0, 0.0))
    assert np.array_equal(flooded.series["leakage"], first_cycle.series["leakage"])
    assert not np.allclose(starved.series["leakage"], flooded.series["leakage"], rtol=1e-3)
