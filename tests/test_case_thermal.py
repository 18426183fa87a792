"""The running clearance from the parts' temperatures (issue 19, item 3, the clearance):
closed forms, the film's equivalence with a case at the hot clearance, bad inputs, files."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pistondyn import Case, CaseError, simulate
from pistondyn.case import EXPANSION

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
IRON = {"thermal.piston_material": "cast_iron", "thermal.bore_material": "cast_iron"}
HOT = {**IRON, "thermal.piston_temperature": 85.0, "thermal.bore_temperature": 75.0}
COARSE = {"numerics.n_theta": 24, "numerics.n_z": 8}


def test_hot_clearance_is_the_difference_of_the_hot_radii() -> None:
    case = Case().replace(HOT)
    r, c, a = 11.5e-3, 4e-6, 10.5e-6
    bore = (r + c) * (1 + a * (75.0 - 20.0))
    piston = r * (1 + a * (85.0 - 20.0))
    assert case.hot_clearance == pytest.approx(bore - piston, rel=1e-12)
    # A piston 10 K hotter than a bore of the same iron loses 1.2 µm of its 4 µm.
    assert case.hot_clearance == pytest.approx(2.795e-6, abs=1e-9)


def test_a_uniform_temperature_scales_every_length() -> None:
    # One material, one temperature: the assembly grows by 1 + α ΔT, the clearance with it.
    for material, alpha in EXPANSION.items():
        case = Case().replace(
            {
                "thermal.piston_material": material,
                "thermal.bore_material": material,
                "thermal.piston_temperature": 120.0,
                "thermal.bore_temperature": 120.0,
            }
        )
        assert case.hot_clearance == pytest.approx(4e-6 * (1 + alpha * 100.0), rel=1e-9)
    at_assembly = {**IRON, "thermal.piston_temperature": 20.0, "thermal.bore_temperature": 20.0}
    assert Case().replace(at_assembly).hot_clearance == 4e-6
    assert Case().replace(at_assembly).profile() is None
    assert Case().hot_clearance == Case().piston.clearance


def test_given_coefficients_replace_the_materials() -> None:
    given = {
        "thermal.piston_expansion": 20e-6,
        "thermal.bore_expansion": 11e-6,
        "thermal.piston_temperature": 40.0,
        "thermal.bore_temperature": 40.0,
    }
    case = Case().replace(given)
    expected = 4e-6 + (11.5e-3 + 4e-6) * 11e-6 * 20.0 - 11.5e-3 * 20e-6 * 20.0
    assert case.hot_clearance == pytest.approx(expected, rel=1e-12)


def test_the_film_runs_at_the_hot_clearance() -> None:
    """The change is a uniform skirt deviation: the film, the walls and the flows see
    C_hot, so the cycle is the one of a case whose clearance is C_hot (e/C ratios aside,
    which stay to the assembly clearance). Measured: 2e-11 relative in the figures, 4e-11 C
    in the orbit (the profile path's round-off through the settling); tolerance 1e-9."""
    hot = Case().replace({**HOT, **COARSE})
    same = Case().replace({**COARSE, "piston.clearance": hot.hot_clearance})
    a, b = simulate(hot), simulate(same)
    assert a.converged and b.converged
    for name in ("friction_power", "oil_leakage", "min_film"):
        assert getattr(a.summary, name) == pytest.approx(getattr(b.summary, name), rel=1e-9)
    assert np.allclose(a.e_top, b.e_top, rtol=0, atol=1e-9 * hot.hot_clearance)
    assert a.summary.running_clearance == hot.hot_clearance
    assert b.summary.running_clearance == hot.hot_clearance
    ratio = a.summary.max_eccentricity_ratio / b.summary.max_eccentricity_ratio
    assert ratio == pytest.approx(hot.hot_clearance / 4e-6, rel=1e-9)


@pytest.mark.parametrize(
    ("changes", "field", "rule"),
    [
        (
            {
                "thermal.piston_material": "aluminium",
                "thermal.bore_material": "cast_iron",
                "thermal.piston_temperature": 90.0,
                "thermal.bore_temperature": 80.0,
            },
            "thermal.piston_temperature",
            "seizes",
        ),
        ({**IRON, "thermal.piston_temperature": 85.0}, "thermal.bore_temperature", "needed"),
        ({"thermal.piston_material": "steel"}, "thermal.piston_material", "used only"),
        ({**HOT, "thermal.piston_expansion": 1e-5}, "thermal.piston_expansion", "alternatives"),
        ({**HOT, "thermal.bore_material": None}, "thermal.bore_material", "needed"),
        ({**HOT, "thermal.bore_material": "brass"}, "thermal.bore_material", "one of"),
        ({**HOT, "thermal.piston_temperature": 400.0}, "thermal.piston_temperature", "<= 300"),
    ],
)
def test_bad_thermal_inputs_name_the_field(
    changes: dict[str, object], field: str, rule: str
) -> None:
    with pytest.raises(CaseError, match=rule) as info:
        Case().replace(changes)
    assert info.value.field == field


def test_the_thermal_example_and_round_trip(tmp_path: Path) -> None:
    case = Case.from_toml(EXAMPLES / "baseline_thermal.toml")
    assert case == Case().replace(HOT)
    path = tmp_path / "t.toml"
    text = case.to_toml(path)
    assert Case.from_toml(path) == case and Case.from_toml(path).to_toml() == text
    assert math.isclose(case.hot_clearance, 2.795e-6, abs_tol=1e-9)


@given(
    piston=st.floats(-60.0, 320.0),
    bore=st.floats(-60.0, 320.0),
    material=st.sampled_from(sorted(EXPANSION)),
)
@settings(max_examples=150, deadline=None)
def test_any_temperatures_give_a_case_error_or_a_positive_gap(
    piston: float, bore: float, material: str
) -> None:
    changes = {
        "thermal.piston_material": material,
        "thermal.bore_material": "cast_iron",
        "thermal.piston_temperature": piston,
        "thermal.bore_temperature": bore,
    }
    try:
        case = Case().replace(changes)
    except CaseError as err:
        assert err.field in changes, err.field
        return
    assert case.hot_clearance > 0.0
    profile = case.profile()
    assert profile is not None or case.hot_clearance == case.piston.clearance
