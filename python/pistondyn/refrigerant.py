"""The operating point from a refrigerant and its rating temperatures, through CoolProp.

A compressor is rated at a refrigerant's evaporating and condensing temperatures (the
ASHRAE low-back-pressure point, :data:`ASHRAE_LBP`, for household refrigerators). The
compressor's suction and discharge pressures are the refrigerant's saturation pressures at
those temperatures (the shell of a hermetic compressor is at suction pressure), and the
polytropic exponent of the compression is, by default, the ideal-gas-like ratio of specific
heats ``γ = c_p/c_v`` of the superheated vapour at the suction state (the return-gas
temperature at the suction pressure); a real compression with heat loss runs slightly
below it.

Temperatures are in °C (the designer's unit, as ``oil.temperature``), pressures in Pa.
CoolProp (``pip install pistondyn[refrigerant]``) is needed only when a refrigerant is
given; it is imported on first use.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import ModuleType

from .errors import CaseError, PistondynError

ZERO_CELSIUS = 273.15
"""0 °C in K."""


@dataclass(frozen=True)
class RatingPoint:
    """A rating point's temperatures (°C)."""

    evaporating_temperature: float
    condensing_temperature: float
    suction_temperature: float
    """Return-gas temperature at the compressor's inlet."""


ASHRAE_LBP = RatingPoint(-23.3, 54.4, 32.2)
"""ASHRAE low-back-pressure rating point (household refrigeration): evaporating −23.3 °C,
condensing 54.4 °C, return gas 32.2 °C (ASHRAE Standard 23; the −10 °F / 130 °F / 90 °F
point)."""

PRESETS: dict[str, RatingPoint] = {"ashrae_lbp": ASHRAE_LBP}
"""Rating points by name (``operating.rating_point``)."""


class RefrigerantUnavailableError(PistondynError):
    """A refrigerant was given but CoolProp, which computes its properties, is not
    installed."""


def coolprop() -> ModuleType:
    try:
        import CoolProp.CoolProp as cp  # noqa: N813 (the library's own spelling)
    except ImportError as err:  # pragma: no cover - exercised only without CoolProp
        raise RefrigerantUnavailableError(
            "a refrigerant's properties need CoolProp: pip install 'pistondyn[refrigerant]'"
        ) from err
    return cp


def check_fluid_name(name: str, field: str = "operating.refrigerant") -> str:
    """The CoolProp name of ``name``, or a :class:`CaseError` naming ``field``."""
    cp = coolprop()
    if not isinstance(name, str) or not name.strip():
        raise CaseError(field, name, "must be a CoolProp fluid name such as 'R134a'")
    try:
        cp.get_fluid_param_string(name, "CAS")
    except ValueError:
        raise CaseError(
            field, name, "is not a fluid CoolProp knows (e.g. R134a, R600a, R290, R1234yf)"
        ) from None
    try:
        _limits(name)
    except ValueError:
        raise CaseError(
            field,
            name,
            "is a fluid whose saturation line CoolProp does not give (a mixture such as "
            "'R32&R125'?): give a pure or pseudo-pure fluid (R404A, R410A are)",
        ) from None
    return name


def _limits(fluid: str) -> tuple[float, float]:
    """The saturation line's range (°C): from the triple point to the critical point."""
    cp = coolprop()
    return (
        cp.PropsSI("T_triple", fluid) - ZERO_CELSIUS,
        cp.PropsSI("Tcrit", fluid) - ZERO_CELSIUS,
    )


def saturation_pressure(
    fluid: str, temperature: float, field: str = "operating.evaporating_temperature"
) -> float:
    """Saturation pressure (Pa, absolute) of ``fluid`` at ``temperature`` (°C), between
    its triple and critical points; outside them a :class:`CaseError` names ``field``."""
    fluid = check_fluid_name(fluid)
    low, high = _limits(fluid)
    if not (math.isfinite(temperature) and low < temperature < high):
        raise CaseError(
            field,
            temperature,
            f"must lie on {fluid}'s saturation line, between its triple point "
            f"({low:.2f} °C) and critical point ({high:.2f} °C)",
        )
    return float(coolprop().PropsSI("P", "T", temperature + ZERO_CELSIUS, "Q", 0.0, fluid))


def heat_capacity_ratio(fluid: str, temperature: float, pressure: float) -> float:
    """``c_p/c_v`` (-) of ``fluid`` vapour at ``temperature`` (°C) and ``pressure`` (Pa)."""
    cp = coolprop()
    t = temperature + ZERO_CELSIUS
    return float(cp.PropsSI("CPMASS", "T", t, "P", pressure, fluid)) / float(
        cp.PropsSI("CVMASS", "T", t, "P", pressure, fluid)
    )


@dataclass(frozen=True)
class OperatingPoint:
    """Pressures and the compression's exponent of a refrigerant at a rating point."""

    refrigerant: str
    suction_pressure: float
    """Pa: saturation pressure at the evaporating temperature."""
    discharge_pressure: float
    """Pa: saturation pressure at the condensing temperature."""
    heat_capacity_ratio: float
    """``c_p/c_v`` of the vapour at the suction state (-), the default polytropic exponent."""


def operating_point(
    fluid: str, rating: RatingPoint, *, heat_capacity: bool = True
) -> OperatingPoint:
    """The suction and discharge pressures and the suction vapour's ``c_p/c_v`` of
    ``fluid`` at ``rating``. The suction state must be superheated vapour (return gas above
    the evaporating temperature), and the condensing temperature above the evaporating.
    ``heat_capacity=False``: ``c_p/c_v`` is not computed (nan; the exponent is given)."""
    if not rating.condensing_temperature > rating.evaporating_temperature:
        raise CaseError(
            "operating.condensing_temperature",
            rating.condensing_temperature,
            f"must be above operating.evaporating_temperature "
            f"({rating.evaporating_temperature} °C)",
        )
    if not rating.suction_temperature > rating.evaporating_temperature:
        raise CaseError(
            "operating.suction_temperature",
            rating.suction_temperature,
            f"must be above operating.evaporating_temperature "
            f"({rating.evaporating_temperature} °C): the return gas is superheated vapour",
        )
    p_s = saturation_pressure(
        fluid, rating.evaporating_temperature, "operating.evaporating_temperature"
    )
    p_d = saturation_pressure(
        fluid, rating.condensing_temperature, "operating.condensing_temperature"
    )
    if not heat_capacity:
        return OperatingPoint(fluid, p_s, p_d, math.nan)
    try:
        gamma = heat_capacity_ratio(fluid, rating.suction_temperature, p_s)
    except ValueError as err:  # CoolProp's: a state it cannot place (at saturation, say)
        raise CaseError(
            "operating.suction_temperature",
            rating.suction_temperature,
            f"gives a suction state where CoolProp has no vapour c_p/c_v ({err}); give a "
            "larger superheat or operating.polytropic_exponent",
        ) from None
    if not math.isfinite(gamma):
        raise CaseError(
            "operating.suction_temperature",
            rating.suction_temperature,
            f"gives c_p/c_v = {gamma} at suction; give operating.polytropic_exponent",
        )
    return OperatingPoint(fluid, p_s, p_d, gamma)
