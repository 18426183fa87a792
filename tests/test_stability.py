"""Stability maps (``pistondyn.stability_map``, ``pistondyn stability``): the dominant
multiplier of each settled point against two independent measures of it — the spectral
radius of a finite-difference Jacobian of the cycle map, and the rate at which a
disturbance of the settled orbit decays when the full map (rates free) is followed — the
drift of a point that does not settle against the cycle it was measured on, the CSV and the
figure, bad input."""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import pistondyn
from pistondyn import Case, CaseError
from pistondyn.cli import main
from pistondyn.cycle_map import CaseMap
from pistondyn.result import Result
from pistondyn.settle import forward_difference_jacobian
from pistondyn.stability import StabilityMap, _check_axes, dominant_multiplier, stability_map
from pistondyn.sweep import load_results

# Coarse on purpose: a 16×5 grid and 72 crank steps settle a Gümbel case in ~0.1 s.
COARSE = {"numerics.n_theta": 16, "numerics.n_z": 5, "numerics.steps_per_cycle": 72}
GUMBEL_MAP = {"piston.pin_z": [5e-3, 17e-3], "oil.viscosity": [1e-3, 5e-3]}
"""Four Gümbel points: a complex pair (a focus) at the high pin, two real multipliers at
the low one; |μ|max from 0.875 to 0.982."""


def probe_ends(
    cmap: CaseMap, rates: tuple[float, float]
) -> Callable[[list[np.ndarray]], list[np.ndarray]]:
    """The cycle map's end positions from each probe point, started with ``rates``."""

    def ends(points: list[np.ndarray]) -> list[np.ndarray]:
        return [np.array(cmap((float(p[0]), float(p[1]), *rates)).end[:2]) for p in points]

    return ends


def gumbel() -> Case:
    return Case().replace(COARSE)


@pytest.fixture(scope="module")
def gumbel_map(tmp_path_factory: pytest.TempPathFactory) -> tuple[StabilityMap, list[Result]]:
    out = tmp_path_factory.mktemp("stability")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        found = stability_map(gumbel(), GUMBEL_MAP, jobs=1, out=out)
    results = load_results(out, found.frame)
    assert all(r is not None for r in results)
    return found, [r for r in results if r is not None]


def test_every_gumbel_point_settles_inside_the_unit_circle(
    gumbel_map: tuple[StabilityMap, list[Result]],
) -> None:
    found, results = gumbel_map
    f = found.frame
    assert list(f.columns[:2]) == list(GUMBEL_MAP)
    assert len(f) == 4
    assert list(f["status"]) == ["ok"] * 4
    assert f["settled"].all()
    assert (f["mu_max"] < 1.0).all() and (f["mu_max"] > 0.0).all()
    assert np.allclose(f["stability_margin"], 1.0 - f["mu_max"], rtol=0, atol=0)
    assert f["drift_rate_m_per_cycle"].isna().all()  # a settled point has no drift
    for (_, row), r in zip(f.iterrows(), results, strict=True):
        assert row["mu_max"] == max(abs(m) for m in r.multipliers) == dominant_multiplier(r)


def test_the_dominant_multiplier_is_the_spectral_radius_of_a_finite_difference_jacobian(
    gumbel_map: tuple[StabilityMap, list[Result]],
) -> None:
    # The solver's multipliers come from the stepper's exact tangent; here ∂P/∂x is built
    # by forward differences of the cycle map itself, at two steps to see the first order.
    found, results = gumbel_map
    for (_, row), r in zip(found.frame.iterrows(), results, strict=True):
        assert r.start_state is not None
        cmap = CaseMap(r.case)
        x0 = r.start_state
        px = np.array(cmap(x0).end[:2])
        c = r.case.piston.clearance

        ends = probe_ends(cmap, (x0[2], x0[3]))
        errors = []
        for step in (1e-3 * c, 1e-4 * c):
            jac = forward_difference_jacobian(ends, np.array(x0[:2]), px, step)
            rho = float(np.max(np.abs(np.linalg.eigvals(jac))))
            errors.append(abs(rho / row["mu_max"] - 1.0))
        # Measured: 6.6e-6 at most at 1e-4 C (first order: 6.5e-5 at 1e-3 C); 3x margin.
        assert errors[1] < 2e-5, (row["piston.pin_z"], row["oil.viscosity"], errors)
        # The difference shrinks with the step where it is above round-off: it is the
        # finite difference's truncation, not a disagreement of the two Jacobians.
        if errors[0] > 1e-5:
            assert errors[1] < 0.3 * errors[0]


def test_a_disturbance_of_the_settled_orbit_decays_at_the_dominant_multiplier(
    gumbel_map: tuple[StabilityMap, list[Result]],
) -> None:
    # Follow the full cycle map (positions and rates, nothing held) from the settled state
    # and from one displaced by 1e-3 C; the linear map fitted to how their difference
    # evolves (least squares over cycles 6-30) has the multipliers of the map.
    found, results = gumbel_map
    for (_, row), r in zip(found.frame.iterrows(), results, strict=True):
        assert r.start_state is not None
        cmap = CaseMap(r.case)
        c = r.case.piston.clearance
        a = r.start_state
        b = (a[0] + 1e-3 * c, a[1] - 0.5e-3 * c, a[2], a[3])
        diffs = []
        for _ in range(30):
            a, b = cmap(a).end, cmap(b).end
            diffs.append((b[0] - a[0], b[1] - a[1]))
        d = np.array(diffs).T
        fitted = d[:, 6:] @ np.linalg.pinv(d[:, 5:-1])
        rate = float(np.max(np.abs(np.linalg.eigvals(fitted))))
        # Measured: within 8.9e-5 relative of |μ|max on these four points; 3x margin.
        assert rate == pytest.approx(row["mu_max"], rel=3e-4)
        assert float(np.hypot(*d[:, -1])) < float(np.hypot(*d[:, 0]))  # it decays


def test_a_point_that_does_not_settle_is_marked_with_the_drift_it_was_measured_on(
    tmp_path: Path,
) -> None:
    # The mass-conserving film without asperity contact drifts into the wall on a straight
    # skirt and settles with a 0.3 µm barrel (docs/exploration.md) — also on this grid.
    case = gumbel().replace(
        {
            "numerics.cavitation": "jfo",
            "contact.model": "none",
            "numerics.verdict_check": "off",
        }
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        found = stability_map(
            case,
            {"skirt.barrel_height": [0.0, 3e-7], "piston.clearance": [4e-6]},
            jobs=1,
            out=tmp_path,
        )
    f = found.frame
    assert list(f["verdict"]) == ["drifting", "ok"]
    assert list(f["settled"]) == [False, True]
    drifting, settled = f.iloc[0], f.iloc[1]
    assert math.isnan(drifting["mu_max"]) and drifting["multiplier_1"] == ""
    assert settled["mu_max"] < 1.0 and math.isnan(settled["drift_rate_m_per_cycle"])
    # The drift is the change over the last cycle from where it started: the cycle run
    # again from the stored start state and oil content moves the piston by exactly that.
    r = load_results(tmp_path, f)[0]
    assert r is not None and r.start_state is not None and r.drift is not None
    cmap = CaseMap(r.case)
    cmap.run(r.start_state, content=r.start_content)
    end = cmap.stepper.state
    moved = (end[0] - r.start_state[0], end[1] - r.start_state[1])
    assert moved == pytest.approx(r.drift, rel=1e-12, abs=0.0)
    assert drifting["drift_rate_m_per_cycle"] == max(abs(moved[0]), abs(moved[1]))
    assert drifting["drift_rate_m_per_cycle"] > 1e-9  # 0.015 µm per cycle measured
    csv = pd.read_csv(tmp_path / "stability.csv")
    assert list(csv["verdict"]) == ["drifting", "ok"]
    assert (tmp_path / "stability.png").stat().st_size > 10_000


def test_with_states_every_settled_state_is_counted_by_its_multipliers() -> None:
    # The coarse baseline has a thrust-side focus, an anti-thrust node and a saddle between
    # them (docs/exploration.md at 48×16; the same three here): each state's kind agrees
    # with its |μ|max, and the centred start's orbit is one of the stable ones.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        found = stability_map(
            gumbel(), {"piston.pin_z": [11e-3], "oil.viscosity": [5e-3]}, states=2, jobs=1
        )
    row = found.frame.iloc[0]
    assert (row["stable_states"], row["unstable_states"]) == (2, 1)
    listed = [part.rsplit(" |mu|max ", 1) for part in row["states"].split("; ")]
    for kind, mu in listed:
        assert (float(mu) < 1.0) == kind.startswith("stable"), (kind, mu)
    stable_mu = [float(mu) for kind, mu in listed if kind.startswith("stable")]
    # Measured 1e-6 relative (the same orbit settled from another start, to 1e-4 C).
    assert min(abs(m - row["mu_max"]) for m in stable_mu) < 1e-4 * row["mu_max"]


def test_the_cli_writes_the_table_and_the_map(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    case_file = tmp_path / "case.toml"
    gumbel().to_toml(case_file)
    out = tmp_path / "map"
    code = main(
        [
            "stability",
            str(case_file),
            "--vary",
            "piston.pin_z=5e-3,17e-3",
            "--vary",
            "oil.viscosity=1e-3",
            "--jobs",
            "1",
            "--out",
            str(out),
        ]
    )
    assert code == 0, capsys.readouterr().err
    table = pd.read_csv(out / "stability.csv")
    assert list(table.columns[:4]) == ["piston.pin_z", "oil.viscosity", "status", "verdict"]
    assert {"mu_max", "stability_margin", "drift_rate_m_per_cycle", "min_film_um"} <= set(table)
    assert len(table) == 2 and (table["mu_max"] < 1.0).all()
    assert (out / "stability.png").stat().st_size > 10_000
    assert "stability.csv" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("vary", "says"),
    [
        (["piston.pin_z=5e-3,17e-3"], "exactly two fields"),
        (["piston.pin_z=5e-3,abc", "oil.viscosity=1e-3"], "'abc'"),
        (["piston.pin_zz=5e-3", "oil.viscosity=1e-3"], "piston.pin_zz"),
        (["piston.pin_z", "oil.viscosity=1e-3"], "expected FIELD=V1,V2"),
        (["piston.pin_z=5e-3", "piston.pin_z=6e-3"], "already varied"),
        (["piston.pin_z=5e-3,5e-3", "oil.viscosity=1e-3"], "repeats a value"),
        (["numerics.cavitation=jfo", "oil.viscosity=1e-3"], "finite numbers only"),
    ],
)
def test_bad_vary_is_exit_2_with_a_message(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], vary: list[str], says: str
) -> None:
    case_file = tmp_path / "case.toml"
    gumbel().to_toml(case_file)
    args = ["stability", str(case_file), "--out", str(tmp_path / "map")]
    for item in vary:
        args += ["--vary", item]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert says in err and "pistondyn: error:" in err
    assert not (tmp_path / "map" / "stability.csv").exists()


def test_the_function_refuses_bad_input() -> None:
    case = gumbel()
    with pytest.raises(CaseError, match="exactly two fields"):
        stability_map(case, {"piston.pin_z": [5e-3]})
    with pytest.raises(CaseError, match=r"oil\.viscosity"):
        stability_map(case, {"piston.pin_z": [5e-3], "oil.viscosity": []})
    with pytest.raises(CaseError, match="finite numbers"):
        stability_map(case, {"piston.pin_z": [5e-3], "oil.viscosity": [math.nan]})
    with pytest.raises(CaseError, match="states"):
        stability_map(case, {"piston.pin_z": [5e-3], "oil.viscosity": [1e-3]}, states=0)
    with pytest.raises(CaseError, match="folder path"):
        stability_map(case, {"piston.pin_z": [5e-3], "oil.viscosity": [1e-3]}, out="")
    with pytest.raises(CaseError, match="case"):
        stability_map("case.toml", {"piston.pin_z": [5e-3], "oil.viscosity": [1e-3]})  # type: ignore[arg-type]
    assert pistondyn.stability_map is stability_map
    # A NumPy axis is taken as plain numbers, an integer field's values stay integers.
    axes = _check_axes(
        case, {"numerics.n_theta": np.array([12, 16]), "oil.viscosity": np.array([1e-3])}
    )
    assert axes == {"numerics.n_theta": [12, 16], "oil.viscosity": [1e-3]}
    assert [type(v) for v in axes["numerics.n_theta"]] == [int, int]
