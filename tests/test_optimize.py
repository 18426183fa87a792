"""The design optimiser: optima against brute-force scans of the same objective, a
constraint that moves the optimum to its boundary, a Pareto front without dominated points,
resumable studies, failures recorded as infeasible, bad input."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pistondyn import Case, CaseError, simulate
from pistondyn.optimize import Constraint, Objective, Range, optimize, pareto_front

FAST = {"numerics.n_theta": 24, "numerics.n_z": 8, "numerics.steps_per_cycle": 120}
CM3_H = 1.0 / 3.6e9  # 1 cm³/h in m³/s


def fast(**changes: float) -> Case:
    return Case().replace({**FAST, **changes})


def summary(case: Case) -> tuple[float, float, float]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = simulate(case).summary
    return s.friction_power, s.oil_leakage, s.min_film


def test_a_constraint_moves_the_optimum_to_its_boundary() -> None:
    # Power falls with the clearance, leakage rises with it: without the constraint the
    # optimum is the upper bound; a leakage cap moves it to where leakage meets the cap.
    grid = np.linspace(2e-6, 6e-6, 17)  # spacing 0.25 µm
    scan = [(c, *summary(fast(**{"piston.clearance": float(c)}))) for c in grid]
    cap = 2.5 * CM3_H
    feasible = [row for row in scan if row[2] <= cap]
    brute = min(feasible, key=lambda r: r[1])[0]
    assert 2.5e-6 < brute < 5.5e-6  # the cap cuts the unconstrained optimum (6 µm)
    r = optimize(
        fast(),
        {"piston.clearance": (2e-6, 6e-6)},
        objectives=["friction_power"],
        constraints=[f"oil_leakage <= {cap}"],
        trials=16,
    )
    assert r.best is not None and r.best_case is not None
    c_best = float(r.best["piston.clearance"])
    assert abs(c_best - brute) <= 0.25e-6  # within the scan's spacing
    assert r.best["oil_leakage"] <= cap  # feasible, and the cap is nearly active
    assert r.best["oil_leakage"] > 0.8 * cap
    assert r.best_case.piston.clearance == c_best
    unconstrained = optimize(
        fast(), {"piston.clearance": (2e-6, 6e-6)}, objectives=["friction_power"], trials=12
    )
    assert unconstrained.best is not None
    assert float(unconstrained.best["piston.clearance"]) > 6e-6 - 0.25e-6


def test_a_two_dimensional_optimum_matches_a_brute_force_scan() -> None:
    # Power over clearance and viscosity under a leakage cap: leakage grows as C³/μ, power
    # falls with C and rises with μ, so the optimum lies on the cap's curve inside the box.
    cs = np.linspace(2.5e-6, 5.5e-6, 7)  # spacing 0.5 µm
    mus = np.linspace(3e-3, 9e-3, 7)  # spacing 1 mPa·s
    cap = 3.0 * CM3_H
    best = (math.inf, 0.0, 0.0)
    for c in cs:
        for mu in mus:
            power, leak, _ = summary(
                fast(**{"piston.clearance": float(c), "oil.viscosity": float(mu)})
            )
            if leak <= cap and power < best[0]:
                best = (power, float(c), float(mu))
    r = optimize(
        fast(),
        {"piston.clearance": (2.5e-6, 5.5e-6), "oil.viscosity": (3e-3, 9e-3)},
        objectives=["friction_power"],
        constraints=[f"oil_leakage <= {cap}"],
        trials=30,
    )
    assert r.best is not None
    # The optimiser's best is at least as good as the scan's, up to the objective's change
    # over one grid cell, and lies within a cell of it along the cap's curve.
    assert r.best["friction_power"] <= best[0] * 1.03
    assert r.best["oil_leakage"] <= cap
    assert abs(float(r.best["oil.viscosity"]) - best[2]) <= 1e-3 + 1e-12


def test_the_pareto_front_has_no_dominated_point(tmp_path: Path) -> None:
    r = optimize(
        fast(),
        {"piston.clearance": (2e-6, 6e-6), "oil.viscosity": (3e-3, 9e-3)},
        objectives=["friction_power", "oil_leakage"],
        constraints=["min_film >= 1.0e-6"],
        trials=16,
        out=tmp_path,
    )
    front = r.pareto
    assert front is not None and len(front) >= 3
    rows = front[["friction_power", "oil_leakage"]].to_numpy()
    for i, a in enumerate(rows):
        for j, b in enumerate(rows):
            if i != j:
                assert not (np.all(b <= a) and np.any(b < a)), (a, b)
    # Every feasible trial off the front is dominated by a point on it.
    ok = r.trials[r.trials["feasible"]][["friction_power", "oil_leakage"]].to_numpy()
    for a in ok:
        assert any(np.all(b <= a) for b in rows)
    for name in ("trials.csv", "pareto.csv", "pareto.png", "study.log"):
        assert (tmp_path / name).stat().st_size > 0, name


def test_a_study_resumes_and_recomputes_nothing(tmp_path: Path) -> None:
    kw = {
        "objectives": ["friction_power"],
        "trials": 4,
        "out": tmp_path,
    }
    first = optimize(fast(), {"piston.clearance": (3e-6, 5e-6)}, **kw)  # type: ignore[arg-type]
    cases = sorted(p.name for p in (tmp_path / "cases").glob("*.json"))
    more = optimize(fast(), {"piston.clearance": (3e-6, 5e-6)}, **{**kw, "trials": 6})  # type: ignore[arg-type]
    assert len(first.trials) == 4 and len(more.trials) == 6
    pd.testing.assert_frame_equal(more.trials.iloc[:4], first.trials, check_dtype=False)
    assert set(cases) <= {p.name for p in (tmp_path / "cases").glob("*.json")}
    assert (tmp_path / "best.toml").exists() and (tmp_path / "convergence.png").exists()
    assert Case.from_toml(tmp_path / "best.toml") == more.best_case


def test_a_failing_case_is_infeasible_with_its_reason() -> None:
    # A very thin oil cannot carry the side force: without asperities the piston reaches
    # the wall.
    r = optimize(
        fast(**{"contact.model": "none"}),  # type: ignore[arg-type]
        {"oil.viscosity": (1e-5, 3e-5)},
        objectives=["friction_power"],
        trials=3,
    )
    assert len(r.trials) == 3
    assert not r.trials["feasible"].any()
    assert (r.trials["status"] != "ok").all()
    assert r.trials["error"].str.len().min() > 0
    assert r.best is None and r.best_case is None


def test_bad_input_is_a_case_error() -> None:
    case = fast()
    with pytest.raises(CaseError, match=r"piston\.colour"):
        optimize(case, {"piston.colour": (1.0, 2.0)})
    with pytest.raises(CaseError, match="LOW < HIGH"):
        optimize(case, {"piston.clearance": (5e-6, 3e-6)})
    with pytest.raises(CaseError, match="objective"):
        optimize(case, {"piston.clearance": (3e-6, 5e-6)}, objectives=["happiness"])
    with pytest.raises(CaseError, match="constraint"):
        Constraint.parse("min_film = 1e-6")
    with pytest.raises(CaseError, match="trials"):
        optimize(case, {"piston.clearance": (3e-6, 5e-6)}, trials=0)
    assert Objective.parse("max:min_film").direction == "maximize"
    assert Range.parse("x", "1e-3:1e-2:log").log
    with pytest.raises(CaseError, match="log range"):
        Range.parse("x", "0:1e-2:log")


def test_pareto_front_of_a_known_set() -> None:
    frame = pd.DataFrame(
        {"friction_power": [1.0, 2.0, 3.0, 2.5], "oil_leakage": [3.0, 2.0, 1.0, 2.5]}
    )
    objs = (Objective("friction_power"), Objective("oil_leakage"))
    front = pareto_front(frame, objs)
    assert front["friction_power"].tolist() == [1.0, 2.0, 3.0]


def test_the_stability_margin_is_an_objective_and_a_constraint() -> None:
    # 1 − |μ|max of each trial against that of the trial's case settled on its own here;
    # the constraint marks infeasible exactly the trials whose margin is below its bound.
    coarse = {"numerics.n_theta": 16, "numerics.n_z": 5, "numerics.steps_per_cycle": 72}
    case = Case().replace(coarse)
    bound = 0.02
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = optimize(
            case,
            {"oil.viscosity": (1e-3, 5e-3)},
            objectives=["max:stability_margin"],
            constraints=[f"stability_margin >= {bound}", "min_film >= 1e-6"],
            trials=5,
        )
        assert len(r.trials) == 5 and (r.trials["status"] == "ok").all()
        for _, row in r.trials.iterrows():
            own = simulate(case.replace({"oil.viscosity": float(row["oil.viscosity"])}))
            margin = 1.0 - max(abs(m) for m in own.multipliers)
            assert row["stability_margin"] == margin  # the same settling, bit for bit
            assert 0.0 < margin < 1.0
            assert row["feasible"] == (margin >= bound and own.summary.min_film >= 1e-6)
    assert r.best is not None
    feasible = r.trials[r.trials["feasible"]]
    assert r.best["stability_margin"] == feasible["stability_margin"].max()
    assert Objective.parse("max:stability_margin").direction == "maximize"
    with pytest.raises(CaseError, match="stability_margin"):
        Objective.parse("stability_marginal")
