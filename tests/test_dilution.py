"""Oil diluted by refrigerant (issue 19, item 2): Flory–Huggins solubility against published
points, the Grunberg–Nissan rule's closed-form limits, data-sheet tables against published
mixture data, the case's wiring (the film runs at the mixture's viscosity, the summary
reports it) and bad inputs."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pistondyn import Case, CaseError, simulate
from pistondyn import dilution as d

DATA = Path(d.__file__).resolve().parent / "data"
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
LBP = {"operating.refrigerant": "R134a", "operating.rating_point": "ashrae_lbp"}
DILUTED = {**LBP, "oil.dilution": "flory_huggins", "oil.temperature": 60.0, **d.PEC9_R134A}
TINY = {"numerics.n_theta": 12, "numerics.n_z": 4, "numerics.steps_per_cycle": 72}


def rows(name: str) -> np.ndarray:
    with (DATA / name).open(encoding="utf-8") as f:
        body = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    return np.array([[float(x) for x in r] for r in body[1:]])


PEC9 = rows("r134a_pec9_solubility.csv")
LAB = rows("isobutane_lab_iso5.csv")


def predicted_mole_fraction(t_k: float, p: float, activity: float | None = None) -> float:
    a = d.refrigerant_activity("R134a", t_k - d.ZERO_CELSIUS, p) if activity is None else activity
    return d.flory_huggins_mole_fraction(math.log(a), t_k, 10.41, 938.0, -176.0)


def test_flory_huggins_predicts_the_published_r134a_pec9_points() -> None:
    """Wahlström & Vamling (2000), 28 points at 303–363 K and 0.1–1.2 MPa, with their own
    parameters: the activity is the vapour's fugacity over the pure liquid's at the same T
    and p (Poynting factor included). Achieved: 4.7 % largest, 2.0 % rms."""
    assert PEC9.shape == (28, 3)
    err = np.array([predicted_mole_fraction(t, p) / x - 1.0 for t, p, x in PEC9])
    assert np.max(np.abs(err)) < 0.05
    assert np.sqrt(np.mean(err**2)) < 0.025
    assert abs(np.mean(err)) < 0.01  # no bias: +0.3 % measured


def test_the_plain_pressure_ratio_is_not_the_activity() -> None:
    """Why a = p/p_sat misses the published points: R134a's vapour at 0.1–1.2 MPa is not
    ideal (φ = 0.87–0.98). With p/p_sat the mole fraction comes out 3.5–36 % low, worst at
    363 K; fugacities without the Poynting factor still 11 % low."""
    from pistondyn.refrigerant import saturation_pressure

    err = np.array(
        [
            predicted_mole_fraction(t, p, p / saturation_pressure("R134a", t - 273.15)) / x - 1
            for t, p, x in PEC9
        ]
    )
    assert np.all(err < -0.03) and np.min(err) < -0.3


def test_flory_huggins_limits() -> None:
    # r = 1, χ = 0: an ideal solution, a = x (Raoult).
    for x in (1e-6, 0.1, 0.5, 0.9):
        assert d.flory_huggins_log_activity(x, 300.0, 1.0, 0.0, 0.0) == pytest.approx(math.log(x))
        assert d.flory_huggins_mole_fraction(math.log(x), 300.0, 1.0, 0.0, 0.0) == pytest.approx(
            x, rel=1e-12
        )
    # The pure refrigerant: a = 1 whatever r and χ.
    assert d.flory_huggins_log_activity(1.0, 320.0, 10.41, 938.0, -176.0) == 0.0
    # At the saturation pressure the vapour's fugacity is the pure liquid's: a → 1.
    from pistondyn.refrigerant import saturation_pressure

    p_sat = saturation_pressure("R134a", 50.0)
    assert d.refrigerant_activity("R134a", 50.0, p_sat * (1 - 1e-9)) == pytest.approx(1.0, abs=1e-6)


def test_mass_and_mole_fractions() -> None:
    assert d.mass_fraction(0.3, 0.1, 0.1) == pytest.approx(0.3)  # equal molar masses
    # One mole R134a (0.102 kg) in one mole PEC9 (0.697 kg): w = 0.102/0.799.
    assert d.mass_fraction(0.5, 0.102, 0.697) == pytest.approx(0.102 / 0.799)
    assert d.mole_fraction(d.mass_fraction(0.37, 0.102, 0.697), 0.102, 0.697) == pytest.approx(0.37)


def test_grunberg_nissan_limits() -> None:
    mu1, mu2 = 1.2e-4, 5e-3
    assert d.grunberg_nissan(0.0, mu1, mu2, 3.0) == pytest.approx(mu2, rel=1e-15)
    assert d.grunberg_nissan(1.0, mu1, mu2, 3.0) == pytest.approx(mu1, rel=1e-15)
    # G = 0: the geometric mean at x = 1/2; G shifts ln μ by x₁x₂G.
    assert d.grunberg_nissan(0.5, mu1, mu2, 0.0) == pytest.approx(math.sqrt(mu1 * mu2))
    assert d.grunberg_nissan(0.5, mu1, mu2, 2.0) == pytest.approx(
        math.sqrt(mu1 * mu2) * math.exp(0.5), rel=1e-14
    )


HOT = LAB[np.abs(LAB[:, 0] - 353.0) < 2.0]  # the 80 °C isotherm, its pure oil included
HOT = HOT[np.argsort(HOT[:, 4])]


def test_log_viscosity_interpolates_the_published_isotherm() -> None:
    """Leave one point out of the isobutane/LAB ISO 5 isotherm at 80 °C and interpolate it
    from its neighbours: ln μ linear in w is within 4.7 % up to w = 0.5 (linear μ: 7.3 %);
    over the wide gap from 0.49 to 0.92 both miss (20 % and 27 %)."""
    w, mu = HOT[:, 4], HOT[:, 3] * 1e-3
    table = [(79.7, float(a), float(b)) for a, b in zip(w, mu, strict=True)]
    log_err, lin_err = [], []
    for k in range(1, len(w) - 1):
        rest = table[:k] + table[k + 1 :]
        log_err.append(d.table_viscosity(rest, 79.7, float(w[k])) / mu[k] - 1)
        s = (w[k] - w[k - 1]) / (w[k + 1] - w[k - 1])
        lin_err.append((mu[k - 1] + s * (mu[k + 1] - mu[k - 1])) / mu[k] - 1)
    inner = w[1:-1] <= 0.5
    assert np.max(np.abs(np.array(log_err)[inner])) < 0.05
    assert np.max(np.abs(log_err)) < np.max(np.abs(lin_err))


def test_grunberg_nissan_against_the_published_isotherm() -> None:
    """The mixing rule against isobutane in LAB ISO 5 at 80 °C (mole fractions with the oil's
    200 g/mol; the pure liquid's viscosity from CoolProp). Measured: ideal log mixing
    (G₁₂ = 0) is 25–48 % low at every point; G₁₂ fitted by least squares on ln μ (2.44)
    brings it within 13 % up to w = 0.32, 16 % to w = 0.68 and 35 % at w = 0.92."""
    from pistondyn.refrigerant import coolprop

    cp = coolprop()
    m1 = float(cp.PropsSI("M", "IsoButane"))
    mix = HOT[HOT[:, 4] > 0]
    x = np.array([d.mole_fraction(w, m1, 0.200) for w in mix[:, 4]])
    mu1 = np.array([cp.PropsSI("V", "T", t, "Q", 0.0, "IsoButane") for t in mix[:, 0]])
    mu, mu2 = mix[:, 3] * 1e-3, HOT[0, 3] * 1e-3

    def err(g: float) -> np.ndarray:
        fit = [d.grunberg_nissan(a, b, mu2, g) for a, b in zip(x, mu1, strict=True)]
        return np.asarray(np.array(fit) / mu - 1.0)

    assert np.all(err(0.0) < -0.24) and np.min(err(0.0)) > -0.49
    excess = np.log(mu) - x * np.log(mu1) - (1 - x) * np.log(mu2)
    g = float(np.dot(x * (1 - x), excess) / np.dot(x * (1 - x), x * (1 - x)))
    assert g == pytest.approx(2.44, abs=0.01)
    fitted = err(g)
    assert np.max(np.abs(fitted[mix[:, 4] <= 0.32])) < 0.13
    assert np.max(np.abs(fitted[mix[:, 4] <= 0.68])) < 0.17


def test_tables_reproduce_their_rows_and_interpolate_monotonically() -> None:
    case = Case.from_toml(EXAMPLES / "r600a_lbp_table.toml")
    sol, vis = case.oil.solubility_table, case.oil.viscosity_table
    assert sol is not None and vis is not None
    for t, p, w in sol:
        assert d.table_solubility(sol, t, p) == pytest.approx(w, rel=1e-14)
    for t, w, mu in vis:
        assert d.table_viscosity(vis, t, w) == pytest.approx(mu, rel=1e-14)
    # From (0, 0) on an isotherm, linear; between isotherms linear in T.
    assert d.table_solubility(sol, 79.7, 92e3) == pytest.approx(0.5 * 0.054)
    mid = d.table_solubility(sol, 0.5 * (59.8 + 79.7), 200e3)
    ends = [d.table_solubility(sol, t, 200e3) for t in (59.8, 79.7)]
    assert mid == pytest.approx(0.5 * sum(ends))
    ps = np.linspace(0.0, 1.2e6, 400)
    ws = [d.table_solubility(sol, 79.7, p) for p in ps]
    assert np.all(np.diff(ws) > 0)
    mus = [d.table_viscosity(vis, 79.7, w) for w in np.linspace(0.0, 0.92, 400)]
    assert np.all(np.diff(mus) < 0)  # the data fall, the interpolation does not overshoot


def test_the_r600a_table_example_is_the_published_data() -> None:
    case = Case.from_toml(EXAMPLES / "r600a_lbp_table.toml")
    # R600a saturated at −23.3 °C: 62.9 kPa (its normal boiling point is −11.7 °C).
    assert 60e3 < case.suction_pressure < 66e3
    # Below the first measured row (184 kPa, w = 0.054): on the line from (0, 0).
    w = case.dilution.mass_fraction
    assert w == pytest.approx(0.054 * case.suction_pressure / 184e3, rel=1e-12)
    # ln μ between the pure oil (1.60 mPa·s) and the first mixture row (1.32 mPa·s).
    assert case.viscosity == pytest.approx(1.60e-3 * (1.32 / 1.60) ** (w / 0.054), rel=1e-12)
    assert case.viscosity < 1.60e-3


def test_the_film_runs_at_the_mixtures_viscosity() -> None:
    diluted = Case().replace({**DILUTED, **TINY})
    mix = diluted.dilution
    # R134a at the shell's 114.8 kPa in PEC9 at 60 °C: 1.5 % by mass, 9.6 % by moles.
    assert 0.01 < mix.mass_fraction < 0.02
    assert mix.mole_fraction == pytest.approx(
        d.mole_fraction(mix.mass_fraction, 0.102032, 0.69705), rel=1e-4
    )
    assert diluted.viscosity == mix.viscosity < diluted.oil.viscosity
    plain = Case().replace({**LBP, **TINY, "oil.viscosity": mix.viscosity})
    a, b = simulate(diluted), simulate(plain)
    assert np.array_equal(a.e_top, b.e_top) and np.array_equal(a.friction_power, b.friction_power)
    assert a.summary.film_viscosity == mix.viscosity
    assert a.summary.dissolved_fraction == mix.mass_fraction
    assert math.isnan(b.summary.dissolved_fraction)
    assert b.summary.film_viscosity == mix.viscosity


def test_the_undiluted_oil_may_follow_the_walther_line() -> None:
    walther = {"oil.viscosity_40c": 10.0, "oil.viscosity_100c": 2.7, "oil.density": 950.0}
    case = Case().replace({**DILUTED, **walther})
    assert (
        case.dilution.oil_viscosity
        == Case().replace({**walther, "oil.temperature": 60.0}).viscosity
    )


def test_case_files_round_trip_with_dilution(tmp_path: Path) -> None:
    for name in ("baseline_lbp_diluted.toml", "r600a_lbp_table.toml"):
        case = Case.from_toml(EXAMPLES / name)
        path = tmp_path / name
        text = case.to_toml(path)
        assert Case.from_toml(path) == case and Case.from_toml(path).to_toml() == text
    assert Case.from_toml(EXAMPLES / "baseline_lbp_diluted.toml") == Case().replace(DILUTED)


TABLE = Case.from_toml(EXAMPLES / "r600a_lbp_table.toml")


@pytest.mark.parametrize(
    ("base", "changes", "field", "rule"),
    [
        ("plain", {"oil.dilution": "flory_huggins", "oil.temperature": 60.0, **d.PEC9_R134A},
         "oil.dilution", "operating.refrigerant"),
        ("plain", {**DILUTED, "oil.temperature": None}, "oil.temperature", "is needed"),
        ("plain", {**DILUTED, "oil.flory_huggins_r": None}, "oil.flory_huggins_r", "is needed"),
        ("plain", {**LBP, "oil.molar_mass": 0.7}, "oil.molar_mass", "not used"),
        ("plain", {**LBP, "oil.viscosity_interaction": 1.0}, "oil.viscosity_interaction",
         "only with"),
        ("plain", {**DILUTED, "oil.temperature": -30.0}, "oil.temperature", "condenses"),
        ("plain", {**DILUTED, "oil.dilution": "table"}, "oil.solubility_table", "is needed"),
        ("plain", {"oil.dilution": "bubbles"}, "oil.dilution", "one of"),
        ("table", {"oil.temperature": 20.0}, "oil.temperature", "outside the isotherms"),
        ("table", {"oil.temperature": 60.0}, "oil.temperature", "outside the isotherms"),
        ("table", {"oil.viscosity": 7e-3}, "oil.viscosity", "viscosity_table"),
        ("table", {"oil.solubility_table": [[20.0, 1e5, 0.1], [20.0, 9e4, 0.2]]},
         "oil.solubility_table[1][1]", "increase"),
        ("table", {"oil.solubility_table": [[20.0, 1e5, 0.1], [20.0, 2e5, 0.2],
                                            [10.0, 2e5, 0.2], [10.0, 3e5, 0.3]]},
         "oil.solubility_table[2][0]", "temperatures must increase"),
        ("table", {"oil.viscosity_table": [[80.0, 0.0, 1e-3], [80.0, 1.5, 1e-4]]},
         "oil.viscosity_table[1][1]", "must be <= 1"),
        ("table", {"oil.viscosity_table": [[80.0, 0.0, 1e-3], [90.0, 0.5, 1e-4]]},
         "oil.viscosity_table[0]", "two rows"),
        ("table", {"oil.viscosity_table": [[80.0, 0.0], [80.0, 0.5]]},
         "oil.viscosity_table[0]", "row"),
    ],
)  # fmt: skip
def test_bad_dilution_inputs_name_the_field(
    base: str, changes: dict[str, object], field: str, rule: str
) -> None:
    with pytest.raises(CaseError, match=rule) as info:
        (TABLE if base == "table" else Case()).replace(changes)
    assert info.value.field == field


@given(
    sump=st.one_of(st.floats(-70.0, 210.0), st.sampled_from([-60.0, -26.1, 101.0, 200.0])),
    film=st.one_of(st.none(), st.floats(-70.0, 210.0)),
    interaction=st.floats(-60.0, 60.0),
)
@settings(max_examples=150, deadline=None)
def test_any_sump_gives_a_case_error_or_a_finite_mixture(
    sump: float, film: float | None, interaction: float
) -> None:
    changes = {
        **DILUTED,
        "oil.temperature": sump,
        "oil.film_temperature": film,
        "oil.viscosity_interaction": interaction,
    }
    try:
        case = Case().replace(changes)
    except CaseError as err:
        assert err.field in changes, err.field
        return
    mix = case.dilution
    assert 0.0 <= mix.mass_fraction < 1.0 and 0.0 <= mix.mole_fraction < 1.0
    assert math.isfinite(case.viscosity) and case.viscosity > 0.0
