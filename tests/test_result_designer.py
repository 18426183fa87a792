"""Results in the designer's terms (issue 19, item 5, in part): the cycle's indicated power
from the p–V loop against the ideal compressor's closed form, and the friction's share."""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from pistondyn import Case, cli, simulate, units
from pistondyn.case import Oil
from pistondyn.kinematics import drive
from pistondyn.result import film_density, indicated_power

COARSE = {"numerics.n_theta": 24, "numerics.n_z": 8}


def ideal_indicated_power(case: Case) -> float:
    """The ideal valve cycle with polytropic compression and re-expansion (one exponent):
    ``f n/(n−1) p_s (V_BDC − V_4) ((p_d/p_s)^((n−1)/n) − 1)``, ``V_4 = V_c (p_d/p_s)^(1/n)``
    the volume where re-expansion reaches the suction pressure."""
    n, ps, pd = case.polytropic_exponent, case.suction_pressure, case.discharge_pressure
    area = math.pi * case.piston.radius**2
    v_c = area * case.operating.clearance_volume_ratio * case.crank.stroke
    v_bdc = v_c + area * case.crank.stroke
    v_4 = v_c * (pd / ps) ** (1.0 / n)
    work = n / (n - 1.0) * ps * (v_bdc - v_4) * ((pd / ps) ** ((n - 1.0) / n) - 1.0)
    return float(work * case.operating.speed)


@pytest.mark.parametrize(
    "changes",
    [{}, {"operating.refrigerant": "R134a", "operating.rating_point": "ashrae_lbp"}],
)
def test_indicated_power_is_the_ideal_cycles(changes: dict[str, object]) -> None:
    case = Case().replace({**COARSE, **changes})
    s = simulate(case).summary
    # The trapezoid rule over 360 steps across the valves' kinks: 3.6e-5 measured (the
    # baseline: 89.35 W against 89.35 W); 1e-4 allowed.
    assert s.indicated_power == pytest.approx(ideal_indicated_power(case), rel=1e-4)
    assert 80.0 < s.indicated_power < 100.0
    assert s.friction_share == pytest.approx(s.friction_power / s.indicated_power, rel=1e-15)


def test_a_constant_pressure_does_no_work() -> None:
    case = Case()
    phi = np.arange(1, 361) * 2 * math.pi / 360
    d = drive(case, phi)
    flat = SimpleNamespace(
        case=case, displacement=d.motion.displacement, cylinder_pressure=np.full(360, 3e5)
    )
    assert abs(indicated_power(flat)) < 1e-12 * 3e5 * 1e-5 * case.operating.speed  # type: ignore[arg-type]
    loop = SimpleNamespace(
        case=case, displacement=d.motion.displacement, cylinder_pressure=d.cylinder_pressure
    )
    assert indicated_power(loop) == pytest.approx(ideal_indicated_power(case), rel=1e-4)  # type: ignore[arg-type]


EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_the_oil_leakage_as_a_mass_rate_is_the_volume_rate_times_the_density() -> None:
    case = Case.from_toml(EXAMPLES / "baseline_oil_60c.toml").replace(COARSE)
    assert case.oil.density == 860.0  # the example's data-sheet density (kg/m³)
    r = simulate(case)
    s = r.summary
    # The closed form, from the series itself: the cycle mean leakage (m³/s) times ρ.
    assert s.oil_leakage_mass == pytest.approx(float(np.mean(r.leakage)) * 860.0, rel=1e-15)
    shown = units.summary_values(s)
    # g/h = cm³/h × ρ in g/cm³ (0.860); both display factors are one table's.
    assert shown["oil_leakage_mass_g_h"] == pytest.approx(
        shown["oil_leakage_cm3_h"] * 0.860, rel=1e-12
    )
    assert shown["oil_leakage_mass_g_h"] == pytest.approx(s.oil_leakage_mass * 3.6e6, rel=1e-15)
    rows = {label: (value, unit) for label, value, unit in cli.summary_rows(r)}
    assert rows["oil leakage (mass)"][1] == "g/h"
    assert float(rows["oil leakage (mass)"][0]) == pytest.approx(
        shown["oil_leakage_mass_g_h"], abs=5e-4
    )


def test_without_a_density_no_mass_rate_is_guessed() -> None:
    # The paper's baseline gives a viscosity, no density: the figure is left out, never NaN.
    r = simulate(Case().replace(COARSE))
    assert film_density(r.case) is None and math.isnan(r.summary.oil_leakage_mass)
    assert "oil leakage (mass)" not in [label for label, _, _ in cli.summary_rows(r)]
    text = json.dumps(cli.summary_dict(r), allow_nan=False)
    assert json.loads(text)["oil_leakage_mass_g_h"] is None
    # A diluted film: the oil's density is not the mixture's, so none either.
    diluted = Case.from_toml(EXAMPLES / "baseline_lbp_diluted.toml").replace(
        {
            "oil.viscosity": Oil.viscosity,  # the Walther line instead, with a density
            "oil.viscosity_40c": 22.0,
            "oil.viscosity_100c": 4.5,
            "oil.density": 960.0,
        }
    )
    assert diluted.oil.dilution == "flory_huggins" and diluted.dilution.mass_fraction > 0.01
    assert film_density(diluted) is None
    walther = Case.from_toml(EXAMPLES / "baseline_oil_60c.toml")
    assert film_density(walther) == walther.oil.density
