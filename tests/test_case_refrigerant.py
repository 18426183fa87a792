"""The operating point from a refrigerant in the case (issue 19, item 1): the pressures at
saturation, the polytropic exponent from c_p/c_v, the ASHRAE LBP preset, the rules, case
files, and the baseline given that way."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pistondyn import Case, CaseError, simulate
from pistondyn.kinematics import drive
from pistondyn.refrigerant import heat_capacity_ratio

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
LBP = {"operating.refrigerant": "R134a", "operating.rating_point": "ashrae_lbp"}
LBP_TEMPERATURES = {
    "operating.refrigerant": "R134a",
    "operating.evaporating_temperature": -23.3,
    "operating.condensing_temperature": 54.4,
    "operating.suction_temperature": 32.2,
}


def test_r134a_at_lbp_gives_the_papers_pressures() -> None:
    # Kim 2003's 114.8 and 1469.8 kPa are R134a's saturation pressures at the LBP point;
    # the bar is 0.05 % (CoolProp gives 114.84 and 1469.82 kPa).
    for changes in (LBP, LBP_TEMPERATURES):
        case = Case().replace(changes)
        assert case.suction_pressure == pytest.approx(114.8e3, rel=5e-4)
        assert case.discharge_pressure == pytest.approx(1469.8e3, rel=5e-4)
    assert Case().replace(LBP).suction_pressure == Case().replace(LBP_TEMPERATURES).suction_pressure


def test_the_exponent_is_cp_over_cv_at_suction_unless_given() -> None:
    case = Case().replace(LBP)
    gamma = heat_capacity_ratio("R134a", 32.2, case.suction_pressure)
    assert case.polytropic_exponent == gamma
    # R134a's ideal-gas γ near 300 K is 1.106 (tests/test_refrigerant.py); the real gas
    # at 115 kPa is a little above it.
    assert 1.106 < gamma < 1.13
    assert Case().replace({**LBP, "operating.polytropic_exponent": 1.1}).polytropic_exponent == 1.1
    # Without a refrigerant: the paper's 1.10, as before the field became optional.
    assert Case().polytropic_exponent == 1.1
    assert Case().replace({"operating.polytropic_exponent": 1.3}).polytropic_exponent == 1.3


def test_the_drive_reads_the_refrigerants_pressures() -> None:
    ref = Case().replace({**LBP, "operating.polytropic_exponent": 1.1})
    num = Case().replace(
        {
            "operating.suction_pressure": ref.suction_pressure,
            "operating.discharge_pressure": ref.discharge_pressure,
        }
    )
    phi = np.linspace(0.0, 2.0 * np.pi, 73)
    a, b = drive(ref, phi), drive(num, phi)
    assert np.array_equal(a.cylinder_pressure, b.cylinder_pressure)
    assert np.array_equal(a.gas_force, b.gas_force)
    assert ref.cavity_pressure == num.cavity_pressure == ref.suction_pressure


def test_the_settled_baseline_given_by_the_refrigerant_is_todays() -> None:
    """The paper's pressures are CoolProp's rounded to 4 and 5 digits: 114.8 kPa is off by
    3.7e-4 (its rounding allows 4.4e-4), 1469.8 kPa by 1.5e-5. Measured at 48 × 16 with
    CoolProp's pressures given as numbers: the leakage, which follows the pressure
    difference across the band, moves by 1.0e-4; the power, the minimum film and the
    eccentricity by at most 9.4e-6. (While the cycle map still reads the skirt end's
    pressure from the field, 114.8 kPa, the refrigerant case moves the leakage by 3.0e-4 and
    the others by 1.7e-5: within the same bounds.)"""
    base = simulate(Case()).summary
    ref = Case().replace({**LBP, "operating.polytropic_exponent": 1.1})
    num = Case().replace(
        {
            "operating.suction_pressure": ref.suction_pressure,
            "operating.discharge_pressure": ref.discharge_pressure,
        }
    )
    for case in (ref, num):
        lbp = simulate(case).summary
        # The suction pressure's rounding, 0.05/114.8 = 4.4e-4, bounds the leakage's change.
        assert lbp.oil_leakage == pytest.approx(base.oil_leakage, rel=4.4e-4)
        # 3x the larger measured 1.7e-5.
        for name in ("friction_power", "min_film", "max_eccentricity_ratio"):
            assert getattr(lbp, name) == pytest.approx(getattr(base, name), rel=5e-5), name


@pytest.mark.parametrize(
    ("changes", "field", "rule"),
    [
        ({"operating.refrigerant": "R9999"}, "operating.refrigerant", "CoolProp"),
        ({**LBP, "operating.refrigerant": "R32&R125"}, "operating.refrigerant", "mixture"),
        (
            {**LBP, "operating.refrigerant": "Water"},
            "operating.evaporating_temperature",
            "triple point",
        ),
        (
            {**LBP, "operating.refrigerant": "CO2"},
            "operating.condensing_temperature",
            "critical point",
        ),
        ({"operating.refrigerant": ""}, "operating.refrigerant", "name"),
        ({"operating.refrigerant": 134}, "operating.refrigerant", "name"),
        (
            {**LBP_TEMPERATURES, "operating.evaporating_temperature": 60.0},
            "operating.condensing_temperature",
            "above operating.evaporating_temperature",
        ),
        (
            {**LBP_TEMPERATURES, "operating.evaporating_temperature": 54.4},
            "operating.condensing_temperature",
            "above operating.evaporating_temperature",
        ),
        (
            {**LBP_TEMPERATURES, "operating.condensing_temperature": 120.0},
            "operating.condensing_temperature",
            "critical point",
        ),
        (
            {**LBP_TEMPERATURES, "operating.evaporating_temperature": -150.0},
            "operating.evaporating_temperature",
            "triple point",
        ),
        (
            {**LBP_TEMPERATURES, "operating.suction_temperature": -30.0},
            "operating.suction_temperature",
            "superheated",
        ),
        (
            {**LBP, "operating.suction_pressure": 1e5},
            "operating.suction_pressure",
            "alternatives",
        ),
        (
            {**LBP, "operating.discharge_pressure": 1.2e6},
            "operating.discharge_pressure",
            "alternatives",
        ),
        (
            {**LBP, "operating.suction_temperature": 20.0},
            "operating.suction_temperature",
            "rating_point",
        ),
        (
            {"operating.refrigerant": "R134a"},
            "operating.evaporating_temperature",
            "is needed",
        ),
        (
            {"operating.evaporating_temperature": -23.3},
            "operating.evaporating_temperature",
            "only with operating.refrigerant",
        ),
        ({"operating.rating_point": "ashrae_lbp"}, "operating.rating_point", "only with"),
        ({**LBP, "operating.rating_point": "lbp"}, "operating.rating_point", "ashrae_lbp"),
    ],
)
def test_bad_refrigerant_inputs_name_the_field(
    changes: dict[str, object], field: str, rule: str
) -> None:
    with pytest.raises(CaseError, match=rule) as info:
        Case().replace(changes)
    assert info.value.field == field


def test_case_files_round_trip_with_and_without_a_refrigerant(tmp_path: Path) -> None:
    for changes in ({}, LBP, LBP_TEMPERATURES, {**LBP, "operating.polytropic_exponent": 1.2}):
        case = Case().replace(changes)
        path = tmp_path / "case.toml"
        text = case.to_toml(path)
        assert Case.from_toml(path) == case
        assert Case.from_toml(path).to_toml() == text
    # With a refrigerant the pressures are shown, as comments, not given.
    text = Case().replace(LBP).to_toml()
    assert "\n# suction_pressure = 114842." in text and "\nsuction_pressure" not in text


def test_an_old_case_file_loads_with_its_exponent(tmp_path: Path) -> None:
    path = tmp_path / "old.toml"
    path.write_text("[operating]\nsuction_pressure = 114800.0\npolytropic_exponent = 1.1\n")
    case = Case.from_toml(path)
    assert case == Case().replace({"operating.polytropic_exponent": 1.1})
    assert case.polytropic_exponent == Case().polytropic_exponent == 1.1


def test_the_lbp_example_is_r134a_at_the_preset() -> None:
    case = Case.from_toml(EXAMPLES / "baseline_lbp.toml")
    assert case == Case().replace(LBP)


def test_a_case_without_a_refrigerant_does_not_import_coolprop() -> None:
    code = (
        "import sys; from pistondyn import Case, simulate;"
        "c = Case().replace({'numerics.n_theta': 12, 'numerics.n_z': 4, "
        "'numerics.max_cycles': 2}); simulate(c); c.to_toml();"
        "assert not any(m.startswith('CoolProp') for m in sys.modules), 'CoolProp imported'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_the_band_end_is_at_the_refrigerants_suction_pressure() -> None:
    # R600a saturated at −23.3 °C: 62.9 kPa, far from the field's default 114.8 kPa.
    case = Case().replace(
        {
            "operating.refrigerant": "R600a",
            "operating.rating_point": "ashrae_lbp",
            "numerics.n_theta": 12,
            "numerics.n_z": 4,
            "numerics.steps_per_cycle": 72,
            "numerics.max_cycles": 3,
        }
    )
    film = simulate(case).film_at(10)
    assert film["pressure"][:, -1] == pytest.approx(case.suction_pressure, rel=1e-12)


TEMPERATURES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-120.0, max_value=120.0),
    st.sampled_from([-273.15, -200.0, -103.3, -26.07, 0.0, 101.06, 101.07, 400.0, 1e300]),
)


@given(evaporating=TEMPERATURES, condensing=TEMPERATURES, suction=TEMPERATURES)
@settings(max_examples=200, deadline=None)
def test_any_rating_temperatures_give_a_case_error_or_a_valid_point(
    evaporating: float, condensing: float, suction: float
) -> None:
    changes = {
        "operating.refrigerant": "R134a",
        "operating.evaporating_temperature": evaporating,
        "operating.condensing_temperature": condensing,
        "operating.suction_temperature": suction,
    }
    try:
        case = Case().replace(changes)
    except CaseError as err:
        assert err.field in changes, err.field
        return
    assert 1.0 <= case.suction_pressure < case.discharge_pressure <= 1e8
    assert 1.0 <= case.polytropic_exponent <= 2.0
    assert evaporating < condensing and evaporating < suction
