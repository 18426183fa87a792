"""The film's temperature (issue 19, item 3): the viscosity at oil.film_temperature with the
sump's composition, and the heat balance of pistondyn.thermal.film_temperature."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pistondyn import Case, CaseError, simulate
from pistondyn import dilution as d
from pistondyn.thermal import film_temperature

WALTHER = {
    "oil.temperature": 60.0,
    "oil.viscosity_40c": 10.0,
    "oil.viscosity_100c": 2.7,
    "oil.density": 950.0,
}
COARSE = {"numerics.n_theta": 24, "numerics.n_z": 8}
DILUTED = {
    "operating.refrigerant": "R134a",
    "operating.rating_point": "ashrae_lbp",
    "oil.dilution": "flory_huggins",
    "oil.temperature": 60.0,
    **d.PEC9_R134A,
}


def walther(t: float) -> float:
    """μ (Pa·s) on the ASTM D341 line through the WALTHER points, written out here."""

    def w(nu: float) -> float:
        return math.log10(math.log10(nu + 0.7))

    x40, x100, x = (math.log10(v + 273.15) for v in (40.0, 100.0, t))
    b = (w(10.0) - w(2.7)) / (x100 - x40)
    return 950.0 * (10 ** (10 ** (w(10.0) + b * x40 - b * x)) - 0.7) * 1e-6


def test_the_viscosity_is_taken_at_the_film_temperature() -> None:
    case = Case().replace({**WALTHER, "oil.film_temperature": 75.0})
    assert case.viscosity == pytest.approx(walther(75.0), rel=1e-12)
    assert Case().replace(WALTHER).viscosity == pytest.approx(walther(60.0), rel=1e-12)


def test_the_diluted_film_keeps_the_sumps_composition() -> None:
    sump = Case().replace(DILUTED)
    hot = Case().replace({**DILUTED, "oil.film_temperature": 80.0})
    assert hot.dilution.mass_fraction == sump.dilution.mass_fraction
    x = sump.dilution.mole_fraction
    from pistondyn.refrigerant import coolprop

    mu1 = coolprop().PropsSI("V", "T", 353.15, "Q", 0.0, "R134a")
    # The undiluted oil is oil.viscosity (no Walther fields): only μ₁ follows the film.
    expected = math.exp(x * math.log(mu1) + (1 - x) * math.log(5e-3))
    assert hot.viscosity == pytest.approx(expected, rel=1e-12)
    assert hot.viscosity < sump.viscosity


def test_the_heat_balance_closes_at_a_true_root() -> None:
    """At the returned temperature T_f − T_s = P̄/(h A), recomputed here from the result;
    and the balance changes sign across it (two more settled cycles, 0.05 K either side)."""
    case = Case().replace({**WALTHER, **COARSE})
    h = 2000.0
    sol = film_temperature(case, h, tol=0.005)
    r = sol.result
    area = 2 * math.pi * case.piston.radius * float(np.mean(r.band_end))
    power = float(np.mean(r.friction_power))
    assert sol.temperature - 60.0 == pytest.approx(power / (h * area), abs=0.005)
    assert r.case.oil.film_temperature == sol.temperature
    assert 1.0 < sol.temperature - 60.0 < 10.0  # 8.7 W over 14 cm² at 2 kW/(m² K): 3 K

    def g(t: float) -> float:
        rr = simulate(case.replace({"oil.film_temperature": t}))
        return t - 60.0 - rr.summary.friction_power / (h * area)

    assert g(sol.temperature - 0.05) < 0.0 < g(sol.temperature + 0.05)


def test_a_better_cooled_film_is_nearer_the_sump() -> None:
    case = Case().replace({**WALTHER, **COARSE})
    warm = film_temperature(case, 2000.0).temperature
    cool = film_temperature(case, 20000.0).temperature
    assert 60.0 < cool < warm
    # Ten times the coefficient, about a tenth of the rise (the viscosity's feedback aside).
    assert (cool - 60.0) == pytest.approx((warm - 60.0) / 10.0, rel=0.1)


def test_bad_inputs() -> None:
    with pytest.raises(CaseError, match=r"oil\.temperature"):
        Case().replace({"oil.film_temperature": 70.0})
    with pytest.raises(CaseError) as info:
        film_temperature(Case(), 2000.0)
    assert info.value.field == "oil.temperature"
    for h in (0.0, -5.0, math.nan, "2000", True):
        with pytest.raises(CaseError) as info:
            film_temperature(Case().replace(WALTHER), h)  # type: ignore[arg-type]
        assert info.value.field == "heat_transfer_coefficient"
