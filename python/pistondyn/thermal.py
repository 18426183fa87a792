"""The film's temperature from a heat balance over the cycle, consistent with its viscosity.

The friction power heats the film; the film gives the heat to the piston and the bore, whose
surfaces are at the sump's temperature ``T_s`` (``oil.temperature``). With a heat-transfer
coefficient ``h`` (W/(m²·K)) from the film to both walls per unit of the wetted band's area
``A = 2π R z̄₁`` (``z̄₁`` the cycle mean of the band's length, ``Result.band_end``), the
cycle's mean friction power ``P̄`` balances ``h A (T_f − T_s)``. The viscosity, and so
``P̄``, depends on ``T_f`` (``oil.film_temperature``: the Walther line, the diluted
mixture's), so the balance is solved for ``T_f``: ``g(T) = T − T_s − P̄(T)/(h A) = 0``.
``P̄`` falls as the oil thins, so ``g`` rises and has one root in
``[T_s, T_s + P̄(T_s)/(h A)]``, found by regula falsi (Illinois), each evaluation one
settled cycle. Temperatures in °C, powers in W.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pistondyn.case import Case
from pistondyn.errors import CaseError, ConvergenceError
from pistondyn.result import Result
from pistondyn.simulate import simulate

__all__ = ["FilmTemperature", "film_temperature"]


@dataclass(frozen=True)
class FilmTemperature:
    """The heat balance's solution."""

    temperature: float
    """The film's temperature (°C)."""
    result: Result
    """The settled cycle at that temperature (its case has ``oil.film_temperature``)."""
    area: float
    """The wetted band's mean area ``2π R z̄₁`` (m²)."""
    residual: float
    """``T_f − T_s − P̄/(h A)`` at the solution (K)."""
    history: tuple[tuple[float, float], ...]
    """Every evaluation's ``(T_f °C, P̄ W)``, in order."""


def _area(result: Result) -> float:
    return float(2.0 * math.pi * result.case.piston.radius * np.mean(result.band_end))


def film_temperature(
    case: Case,
    heat_transfer_coefficient: float,
    *,
    tol: float = 0.01,
    max_evaluations: int = 30,
) -> FilmTemperature:
    """The film temperature (°C) at which the friction power balances the heat the film
    gives the walls (module docstring), to ``tol`` K. ``case`` needs ``oil.temperature``
    (the walls' and the sump's); its viscosity must come from the temperature (the Walther
    fields or ``oil.dilution``), else the film's temperature changes nothing and is found in
    one evaluation."""
    h = heat_transfer_coefficient
    if isinstance(h, bool) or not isinstance(h, int | float) or not 1.0 <= h <= 1e7:
        raise CaseError("heat_transfer_coefficient", h, "must be a number in [1, 1e7] W/(m²·K)")
    if isinstance(tol, bool) or not isinstance(tol, int | float) or not 1e-6 <= tol <= 10.0:
        raise CaseError("tol", tol, "must be a number in [1e-6, 10] K")
    sump = case.oil.temperature
    if sump is None:
        raise CaseError(
            "oil.temperature", None, "is needed: the walls' (and the sump's) temperature"
        )
    history: list[tuple[float, float]] = []
    results: dict[float, Result] = {}

    def g(t: float) -> float:
        r = simulate(case.replace({"oil.film_temperature": t}))
        if not r.converged:
            raise ConvergenceError(
                f"the cycle at a film temperature of {t:.4g} °C did not settle: {r.message}"
            )
        power = r.summary.friction_power
        history.append((t, power))
        results[t] = r
        return t - sump - power / (h * _area(r))

    lo, g_lo = sump, g(sump)
    if g_lo >= 0.0:  # no heating (no friction power)
        return FilmTemperature(sump, results[sump], _area(results[sump]), g_lo, tuple(history))
    hi = sump - g_lo  # T_s + P̄(T_s)/(h A)
    g_hi = g(hi)
    if g_hi < 0.0:
        raise ConvergenceError(
            f"the friction power rises with the film's temperature ({history[0][1]:.4g} W at "
            f"{lo:.4g} °C, {history[1][1]:.4g} W at {hi:.4g} °C): no bracket for the balance"
        )
    side = 0
    for _ in range(max_evaluations - 2):
        t = (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
        g_t = g(t)
        if abs(g_t) <= tol or hi - lo <= tol:
            return FilmTemperature(t, results[t], _area(results[t]), g_t, tuple(history))
        if g_t < 0.0:
            lo, g_lo = t, g_t
            if side == -1:
                g_hi *= 0.5  # Illinois: the end that stays is halved
            side = -1
        else:
            hi, g_hi = t, g_t
            if side == 1:
                g_lo *= 0.5
            side = 1
    raise ConvergenceError(
        f"the film temperature's heat balance did not close to {tol} K in {max_evaluations} "
        f"settled cycles (last {history[-1][0]:.4g} °C)"
    )
