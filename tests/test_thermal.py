"""The film's temperature (issue 19, item 3): the viscosity at oil.film_temperature with the
sump's composition, and the heat balances of thermal.film_balance (pistondyn.thermal)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pistondyn import Case, CaseError, Result, simulate
from pistondyn import dilution as d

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


def convective(h: float, tol: float = 0.01) -> dict[str, object]:
    return {
        "thermal.film_balance": "convective",
        "thermal.heat_transfer_coefficient": h,
        "thermal.balance_tolerance": tol,
    }


def adiabatic(k: float, tol: float = 0.01) -> dict[str, object]:
    return {
        "thermal.film_balance": "adiabatic",
        "thermal.adiabatic_fraction": k,
        "oil.specific_heat": 1900.0,
        "thermal.balance_tolerance": tol,
    }


def test_the_convective_balance_closes_at_a_true_root() -> None:
    """At the returned temperature T_f − T_s = P̄/(h A), recomputed here from the result;
    and the balance changes sign across it (two more settled cycles, 0.05 K either side)."""
    case = Case().replace({**WALTHER, **COARSE})
    h = 2000.0
    r = simulate(case.replace(convective(h, tol=0.005)))
    sol = r.film_balance
    assert sol is not None and sol.kind == "convective"
    area = 2 * math.pi * case.piston.radius * float(np.mean(r.band_end))
    power = float(np.mean(r.friction_power))
    assert sol.temperature - 60.0 == pytest.approx(power / (h * area), abs=0.005)
    assert r.case.oil.film_temperature == sol.temperature == r.summary.film_temperature
    assert 1.0 < sol.temperature - 60.0 < 10.0  # 8.7 W over 14 cm² at 2 kW/(m² K): 3 K

    def g(t: float) -> float:
        rr = simulate(case.replace({"oil.film_temperature": t}))
        return t - 60.0 - rr.summary.friction_power / (h * area)

    assert g(sol.temperature - 0.05) < 0.0 < g(sol.temperature + 0.05)


def test_the_adiabatic_balance_closes_at_a_true_root() -> None:
    """k P̄ = ρ c_p Q̄ (T_f − T_s), Q̄ the cycle mean of (|q_in| + |q_out|)/2, recomputed here
    from the result's end flows; the balance changes sign 0.05 K either side."""
    case = Case().replace({**WALTHER, **COARSE})
    k = 0.5
    r = simulate(case.replace(adiabatic(k, tol=0.005)))
    sol = r.film_balance
    assert sol is not None and sol.kind == "adiabatic"

    def rise(rr: object) -> float:
        q = float(np.mean(0.5 * (np.abs(rr.inflow) + np.abs(rr.leakage))))  # type: ignore[attr-defined]
        return k * rr.summary.friction_power / (950.0 * 1900.0 * q)  # type: ignore[attr-defined]

    assert sol.temperature - 60.0 == pytest.approx(rise(r), abs=0.005)
    assert r.summary.film_temperature == sol.temperature

    def g(t: float) -> float:
        return t - 60.0 - rise(simulate(case.replace({"oil.film_temperature": t})))

    assert g(sol.temperature - 0.05) < 0.0 < g(sol.temperature + 0.05)


def test_the_adiabatic_rise_grows_with_the_share_the_oil_carries() -> None:
    case = Case().replace({**WALTHER, **COARSE})
    half = simulate(case.replace(adiabatic(0.5))).summary.film_temperature
    full = simulate(case.replace(adiabatic(1.0))).summary.film_temperature
    assert 60.0 < half < full
    # Twice the share, about twice the rise (less: the thinner oil dissipates less).
    assert 1.6 < (full - 60.0) / (half - 60.0) < 2.0


def test_a_better_cooled_film_is_nearer_the_sump() -> None:
    case = Case().replace({**WALTHER, **COARSE})
    warm = simulate(case.replace(convective(2000.0))).summary.film_temperature
    cool = simulate(case.replace(convective(20000.0))).summary.film_temperature
    assert 60.0 < cool < warm
    # Ten times the coefficient, about a tenth of the rise (the viscosity's feedback aside).
    assert (cool - 60.0) == pytest.approx((warm - 60.0) / 10.0, rel=0.1)


def test_without_a_balance_the_film_is_at_the_given_temperature() -> None:
    assert math.isnan(simulate(Case().replace(COARSE)).summary.film_temperature)
    r = simulate(Case().replace({**WALTHER, **COARSE}))
    assert r.film_balance is None and r.summary.film_temperature == 60.0


def test_bad_inputs() -> None:
    with pytest.raises(CaseError, match=r"oil\.temperature"):
        Case().replace({"oil.film_temperature": 70.0})
    with pytest.raises(CaseError) as info:
        Case().replace(convective(2000.0))
    assert info.value.field == "oil.temperature"
    for h in (0.0, -5.0, math.nan, "2000", True):
        with pytest.raises(CaseError) as info:
            Case().replace({**WALTHER, **convective(h)})  # type: ignore[arg-type]
        assert info.value.field == "thermal.heat_transfer_coefficient"
    bad: list[tuple[dict[str, object], str]] = [
        ({"thermal.film_balance": "convective"}, "thermal.heat_transfer_coefficient"),
        ({"thermal.film_balance": "adiabatic"}, "thermal.adiabatic_fraction"),
        ({"thermal.heat_transfer_coefficient": 2000.0}, "thermal.heat_transfer_coefficient"),
        ({**convective(2000.0), "thermal.adiabatic_fraction": 0.5}, "thermal.adiabatic_fraction"),
        ({**convective(2000.0), "oil.film_temperature": 70.0}, "oil.film_temperature"),
        ({**adiabatic(0.5), "oil.specific_heat": None}, "oil.specific_heat"),
        ({**convective(2000.0), "oil.specific_heat": 1900.0}, "oil.specific_heat"),
        ({**adiabatic(1.5)}, "thermal.adiabatic_fraction"),
        ({"thermal.film_balance": "radiative"}, "thermal.film_balance"),
    ]
    for changes, field in bad:
        with pytest.raises(CaseError) as info:
            Case().replace({**WALTHER, **changes})
        assert info.value.field == field, changes
    # A diluted oil given without the Walther fields has no density: no adiabatic balance.
    with pytest.raises(CaseError) as info:
        Case().replace({**DILUTED, **adiabatic(0.5)})
    assert info.value.field == "oil.density"


def test_the_balance_is_saved_with_the_result(tmp_path: Path) -> None:
    r = simulate(Case().replace({**WALTHER, **COARSE, **convective(2000.0)}))
    r.save(tmp_path / "r.npz")
    back = Result.load(tmp_path / "r.npz")
    assert back.film_balance == r.film_balance
    assert back.summary.film_temperature == r.summary.film_temperature
