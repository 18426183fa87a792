"""Oil diluted by refrigerant: how much refrigerant the sump oil holds and what that does to
the film's viscosity.

The sump oil of a hermetic compressor is saturated with refrigerant at the sump temperature
and the shell (suction) pressure; the film is that mixture. Two ways in:

* **Data-sheet tables** (the oil maker's "Daniel plot"): the solubility as isotherms of
  ``(T °C, p Pa, w)`` rows and the mixture's viscosity as isotherms of ``(T °C, w, μ Pa·s)``
  rows, ``w`` the refrigerant's mass fraction. On an isotherm ``w`` is linear in ``p``
  (every isotherm starts at ``(0 Pa, 0)``: no gas, nothing dissolved) and ``ln μ`` linear in
  ``w``; between isotherms both are linear in ``T``. Piecewise-linear interpolation keeps
  the data's monotonicity (it never overshoots); nothing is extrapolated.
* **A correlation**: Flory–Huggins solubility and the Grunberg–Nissan mixing rule. The
  refrigerant's activity in the liquid, with the oil's segment number ``r`` and the
  interaction parameter ``χ = (w₀/T)(1 + w₁/T)``, is
  ``ln a₁ = ln(1 − Φ₂) + (1 − 1/r) Φ₂ + χ Φ₂²``, ``Φ₂ = r x₂/(x₁ + r x₂)`` with ``x`` the
  *mole* fractions (1 the refrigerant, 2 the oil); at equilibrium ``a₁`` is the vapour's
  fugacity over the pure liquid refrigerant's at the same temperature and pressure,
  ``a₁ = f_V(T, p) / (φ_sat p_sat exp(v_L (p − p_sat)/(R T)))`` (CoolProp's equation of
  state; the Poynting factor with the saturated liquid's molar volume). The mixture's
  viscosity is ``ln μ = x₁ ln μ₁ + x₂ ln μ₂ + x₁ x₂ G₁₂`` with ``μ₁`` the refrigerant's
  saturated-liquid viscosity at ``T`` (CoolProp) and ``μ₂`` the undiluted oil's.

Against the 28 published points of R134a in PEC9 (Wahlström & Vamling, J. Chem. Eng. Data
45 (2000) 97–103, whose parameters these are: r = 10.41, w₀ = 938 K, w₁ = −176 K), the
fugacity form with the Poynting factor predicts the mole fraction within 4.7 % (rms 2.0 %);
with the pressure ratio ``p/p_sat`` instead it under-predicts by up to 36 %, with fugacities
but no Poynting factor by up to 11 % (tests/test_dilution.py, docs/validation.md).

Temperatures in °C at the interface (as ``oil.temperature``), K inside; pressures in Pa;
viscosities in Pa·s; fractions in kg/kg or mol/mol as named.
"""

from __future__ import annotations

import bisect
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

from pistondyn.errors import CaseError

ZERO_CELSIUS = 273.15
"""0 °C in K."""
GAS_CONSTANT = 8.314462618
"""J/(mol·K)."""

Rows = Sequence[tuple[float, float, float]]

PEC9_R134A = {
    "oil.flory_huggins_r": 10.41,
    "oil.flory_huggins_w0": 938.0,
    "oil.flory_huggins_w1": -176.0,
    "oil.molar_mass": 0.69705,
}
"""R134a in pentaerythritol tetranonanoate (PEC9, C₄₁H₇₆O₈, 697.05 g/mol): Wahlström &
Vamling's (2000) Flory–Huggins parameters, fitted over 303–363 K, as case fields
(``Case().replace({**PEC9_R134A, ...})``). The published points are
``data/r134a_pec9_solubility.csv``."""


@dataclass(frozen=True)
class Dilution:
    """The sump oil's state: what is dissolved and the film's viscosity. SI units."""

    mass_fraction: float
    """Refrigerant mass fraction of the liquid (kg/kg)."""
    viscosity: float
    """The mixture's dynamic viscosity (Pa·s)."""
    mole_fraction: float = math.nan
    """Refrigerant mole fraction (mol/mol; nan from tables, which give mass fractions)."""
    oil_viscosity: float = math.nan
    """The undiluted oil's viscosity at the temperature (Pa·s; nan from tables)."""
    refrigerant_viscosity: float = math.nan
    """The refrigerant's saturated-liquid viscosity at the temperature (Pa·s; nan from
    tables)."""


def isotherms(rows: Rows) -> list[tuple[float, list[tuple[float, float]]]]:
    """The rows grouped into isotherms ``(T, [(a, b), ...])`` in the order given."""
    out: list[tuple[float, list[tuple[float, float]]]] = []
    for t, a, b in rows:
        if out and out[-1][0] == t:
            out[-1][1].append((a, b))
        else:
            out.append((t, [(a, b)]))
    return out


def check_table(name: str, rows: Rows, what: str) -> None:
    """A table of isotherms: temperatures non-decreasing (one block per isotherm), the
    abscissa strictly increasing on each isotherm, two rows at least on each."""
    last_t = -math.inf
    seen: set[float] = set()
    k = 0
    for t, points in isotherms(rows):
        if t < last_t or t in seen:
            raise CaseError(
                f"{name}[{k}][0]", t, "temperatures must increase, one block of rows each"
            )
        if len(points) < 2:
            raise CaseError(f"{name}[{k}]", t, "an isotherm needs two rows at least")
        seen.add(t)
        last_t = t
        last_a = -math.inf
        for a, _ in points:
            if a <= last_a:
                raise CaseError(f"{name}[{k}][1]", a, f"{what} must increase along an isotherm")
            last_a = a
            k += 1


def _on_isotherm(
    points: list[tuple[float, float]], a: float, field: str, value: float, what: str, log: bool
) -> float:
    lo, hi = points[0][0], points[-1][0]
    if not lo <= a <= hi:
        raise CaseError(
            field,
            value,
            f"gives {what} {a:.6g}, outside the table's isotherm [{lo:.6g}, {hi:.6g}] "
            "(a table is not extrapolated)",
        )
    for (a0, b0), (a1, b1) in itertools.pairwise(points):
        if a0 <= a <= a1:
            s = (a - a0) / (a1 - a0)
            if log:
                return math.exp(math.log(b0) + s * (math.log(b1) - math.log(b0)))
            return b0 + s * (b1 - b0)
    return points[-1][1]  # a == hi (a single-point isotherm cannot occur: two rows each)


def _interpolate(
    rows: Rows,
    t: float,
    a: float,
    *,
    field: str,
    table: str,
    value: float,
    what: str,
    log: bool,
    origin: bool,
) -> float:
    groups = isotherms(rows)
    if origin:
        groups = [(tt, [(0.0, 0.0), *pts] if pts[0][0] > 0.0 else pts) for tt, pts in groups]
    temps = [tt for tt, _ in groups]
    if not temps[0] <= t <= temps[-1]:
        raise CaseError(
            field,
            value,
            f"{t:.6g} °C is outside the isotherms of {table}, [{temps[0]:g}, {temps[-1]:g}] °C "
            "(a table is not extrapolated)",
        )
    for tt, pts in groups:
        if tt == t:  # on an isotherm: only it (its neighbours may span other pressures)
            return _on_isotherm(pts, a, field, value, what, log)
    k = bisect.bisect_left(temps, t)  # temps[k - 1] < t < temps[k]: t is on none of them
    (t0, p0), (t1, p1) = groups[k - 1], groups[k]
    b0 = _on_isotherm(p0, a, field, value, what, log)
    b1 = _on_isotherm(p1, a, field, value, what, log)
    s = (t - t0) / (t1 - t0)
    if log:
        return math.exp(math.log(b0) + s * (math.log(b1) - math.log(b0)))
    return b0 + s * (b1 - b0)


def table_solubility(rows: Rows, temperature: float, pressure: float) -> float:
    """Refrigerant mass fraction (kg/kg) at ``temperature`` (°C) and ``pressure`` (Pa)
    from ``oil.solubility_table``: linear in ``p`` on an isotherm from ``(0, 0)``, linear
    in ``T`` between isotherms."""
    return _interpolate(
        rows,
        temperature,
        pressure,
        field="oil.temperature",
        table="oil.solubility_table",
        value=temperature,
        what="the suction pressure (Pa)",
        log=False,
        origin=True,
    )


def table_viscosity(
    rows: Rows, temperature: float, mass_fraction: float, field: str = "oil.temperature"
) -> float:
    """Mixture viscosity (Pa·s) at ``temperature`` (°C) and refrigerant ``mass_fraction``
    from ``oil.viscosity_table``: ``ln μ`` linear in ``w`` on an isotherm and in ``T``
    between isotherms; outside the table a :class:`CaseError` names ``field``."""
    return _interpolate(
        rows,
        temperature,
        mass_fraction,
        field=field,
        table="oil.viscosity_table",
        value=temperature,
        what="the dissolved mass fraction",
        log=True,
        origin=False,
    )


def flory_huggins_log_activity(
    mole_fraction: float, temperature_k: float, r: float, w0: float, w1: float
) -> float:
    """``ln a₁`` of the refrigerant at mole fraction ``x₁`` and ``T`` (K):
    ``ln(1 − Φ₂) + (1 − 1/r) Φ₂ + χ Φ₂²``, ``Φ₂ = r x₂/(x₁ + r x₂)``,
    ``χ = (w₀/T)(1 + w₁/T)`` (``w₀``, ``w₁`` in K)."""
    x1 = mole_fraction
    x2 = 1.0 - x1
    phi2 = r * x2 / (x1 + r * x2)
    chi = w0 / temperature_k * (1.0 + w1 / temperature_k)
    return math.log1p(-phi2) + (1.0 - 1.0 / r) * phi2 + chi * phi2 * phi2


def refrigerant_activity(fluid: str, temperature: float, pressure: float) -> float:
    """The dissolved refrigerant's activity at equilibrium with its vapour at
    ``temperature`` (°C) and ``pressure`` (Pa, below saturation): the vapour's fugacity
    over the pure liquid's at the same ``T`` and ``p``,
    ``φ_V p / (φ_sat p_sat exp(v_L (p − p_sat)/(R T)))``."""
    from pistondyn.refrigerant import coolprop

    cp = coolprop()
    t = temperature + ZERO_CELSIUS
    sat = cp.AbstractState("HEOS", fluid)
    sat.update(cp.QT_INPUTS, 0.0, t)
    p_sat = sat.p()
    if not pressure < p_sat:
        raise CaseError(
            "oil.temperature",
            temperature,
            f"must be above {fluid}'s saturation temperature at the suction pressure "
            f"{pressure:.6g} Pa (else the refrigerant condenses in the sump: p_sat = "
            f"{p_sat:.6g} Pa here)",
        )
    f_liquid = sat.fugacity_coefficient(0) * p_sat
    f_liquid *= math.exp((pressure - p_sat) / (sat.rhomolar() * GAS_CONSTANT * t))
    gas = cp.AbstractState("HEOS", fluid)
    gas.specify_phase(cp.iphase_gas)
    gas.update(cp.PT_INPUTS, pressure, t)
    return float(gas.fugacity_coefficient(0) * pressure / f_liquid)


def flory_huggins_mole_fraction(
    log_activity: float, temperature_k: float, r: float, w0: float, w1: float
) -> float:
    """The oil-rich liquid's refrigerant mole fraction with ``ln a₁ = log_activity``
    (``< 0``): the first root from the oil's side (beyond it Flory–Huggins may have a
    miscibility gap), by bisection to round-off."""

    def f(x: float) -> float:
        return flory_huggins_log_activity(x, temperature_k, r, w0, w1) - log_activity

    # ln a₁ → −∞ as x₁ → 0; step out until it passes the target, then bisect.
    lo, hi = 0.0, 1e-12
    while f(hi) < 0.0:
        lo, hi = hi, min(1.0, hi * 2.0 if hi < 0.5 else hi + 0.01)
        if hi >= 1.0:  # cannot happen for ln a₁ < 0 (ln a₁(1) = 0); kept total
            return 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        lo, hi = (mid, hi) if f(mid) < 0.0 else (lo, mid)
    return 0.5 * (lo + hi)


def mass_fraction(
    mole_fraction: float, refrigerant_molar_mass: float, oil_molar_mass: float
) -> float:
    """Refrigerant mass fraction from its mole fraction (molar masses in kg/mol)."""
    m1 = mole_fraction * refrigerant_molar_mass
    return m1 / (m1 + (1.0 - mole_fraction) * oil_molar_mass)


def mole_fraction(
    mass_fraction: float, refrigerant_molar_mass: float, oil_molar_mass: float
) -> float:
    """Refrigerant mole fraction from its mass fraction (molar masses in kg/mol)."""
    n1 = mass_fraction / refrigerant_molar_mass
    return n1 / (n1 + (1.0 - mass_fraction) / oil_molar_mass)


def grunberg_nissan(
    mole_fraction: float, refrigerant_viscosity: float, oil_viscosity: float, interaction: float
) -> float:
    """``exp(x₁ ln μ₁ + x₂ ln μ₂ + x₁ x₂ G₁₂)`` (Pa·s): the Grunberg–Nissan mixture
    viscosity, 1 the refrigerant, 2 the oil, ``G₁₂`` the interaction parameter."""
    x1, x2 = mole_fraction, 1.0 - mole_fraction
    return math.exp(
        x1 * math.log(refrigerant_viscosity) + x2 * math.log(oil_viscosity) + x1 * x2 * interaction
    )


def correlation(
    fluid: str,
    temperature: float,
    pressure: float,
    *,
    r: float,
    w0: float,
    w1: float,
    oil_molar_mass: float,
    oil_viscosity: float,
    interaction: float,
    film_temperature: float | None = None,
) -> Dilution:
    """The sump oil saturated with ``fluid`` at ``temperature`` (°C) and ``pressure`` (Pa):
    Flory–Huggins solubility, Grunberg–Nissan viscosity (module docstring) at
    ``film_temperature`` (°C; default ``temperature``) with the sump's composition;
    ``oil_viscosity`` is the undiluted oil's at the film temperature."""
    from pistondyn.refrigerant import coolprop

    cp = coolprop()
    t = temperature + ZERO_CELSIUS
    t_film = t if film_temperature is None else film_temperature + ZERO_CELSIUS
    log_a = math.log(refrigerant_activity(fluid, temperature, pressure))
    x1 = flory_huggins_mole_fraction(log_a, t, r, w0, w1)
    m1 = float(cp.PropsSI("M", fluid))
    try:
        mu1 = float(cp.PropsSI("V", "T", t_film, "Q", 0.0, fluid))
    except ValueError:
        raise CaseError(
            "oil.film_temperature" if film_temperature is not None else "oil.temperature",
            t_film - ZERO_CELSIUS,
            f"must lie on {fluid}'s saturation line (its liquid viscosity there)",
        ) from None
    return Dilution(
        mass_fraction=mass_fraction(x1, m1, oil_molar_mass),
        viscosity=grunberg_nissan(x1, mu1, oil_viscosity, interaction),
        mole_fraction=x1,
        oil_viscosity=oil_viscosity,
        refrigerant_viscosity=mu1,
    )
