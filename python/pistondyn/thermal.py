"""The film's temperature from a heat balance over the cycle, consistent with its viscosity.

``thermal.film_balance`` chooses the balance; :func:`pistondyn.simulate` solves it when it
is set (each evaluation one settled cycle at a trial ``oil.film_temperature``):

- ``"convective"``: the friction power heats the film, which gives the heat to the piston
  and the bore, whose surfaces are at the sump's temperature ``T_s`` (``oil.temperature``).
  With a heat-transfer coefficient ``h`` (``thermal.heat_transfer_coefficient``, W/(m²·K))
  from the film to both walls per unit of the wetted band's area ``A = 2π R z̄₁`` (``z̄₁``
  the cycle mean of the band's length, ``Result.band_end``), the cycle's mean friction
  power ``P̄`` balances ``h A (T_f − T_s)``.
- ``"adiabatic"``: a share ``k`` (``thermal.adiabatic_fraction``) of ``P̄`` stays in the oil
  that passes through the film, which enters at ``T_s``: ``k P̄ = ρ c_p Q̄ (T_f − T_s)``,
  ``ρ`` = ``oil.density``, ``c_p`` = ``oil.specific_heat``, and ``Q̄`` the oil passing
  through the band, the cycle mean of ``(|q_in| + |q_out|)/2`` (the end flows relative to
  the ends, ``Result.inflow``/``Result.leakage``). ``k = 1`` is the adiabatic film (no heat
  to the walls); the effective-temperature method of bearing design, ``T_f`` the film's
  mean temperature.

The viscosity, and so ``P̄``, depends on ``T_f`` (``oil.film_temperature``: the Walther line,
the diluted mixture's), so the balance is solved for ``T_f``: ``g(T) = T − T_s − P̄(T)/G(T)``
(``G = h A`` or ``ρ c_p Q̄/k``). ``P̄`` falls as the oil thins, so ``g`` rises and has one root
in ``[T_s, T_s + P̄(T_s)/G(T_s)]``, found by regula falsi (Illinois) to
``thermal.balance_tolerance``. Temperatures in °C, powers in W.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from pistondyn.case import Case
from pistondyn.errors import ConvergenceError
from pistondyn.result import FilmBalance, Result

__all__ = ["MAX_EVALUATIONS", "solve_film_balance", "through_flow", "wetted_area"]

MAX_EVALUATIONS = 30
"""Settled cycles the balance may take (each at one trial film temperature)."""


def wetted_area(result: Result) -> float:
    """The wetted band's mean area ``2π R z̄₁`` (m²)."""
    return float(2.0 * math.pi * result.case.piston.radius * np.mean(result.band_end))


def through_flow(result: Result) -> float:
    """The oil passing through the band, the cycle mean of ``(|q_in| + |q_out|)/2`` (m³/s)."""
    return float(np.mean(0.5 * (np.abs(result.inflow) + np.abs(result.leakage))))


def _conductance(case: Case, result: Result) -> float:
    """``G`` (W/K) of the case's balance at the settled cycle ``result``."""
    t = case.thermal
    if t.film_balance == "convective":
        assert t.heat_transfer_coefficient is not None  # the case checks it
        return t.heat_transfer_coefficient * wetted_area(result)
    o = case.oil
    assert t.adiabatic_fraction is not None and o.density is not None
    assert o.specific_heat is not None
    return o.density * o.specific_heat * through_flow(result) / t.adiabatic_fraction


def solve_film_balance(case: Case, run: Callable[[Case], Result]) -> Result:
    """The settled cycle at the film temperature where ``case``'s ``thermal.film_balance``
    closes (module docstring), with :attr:`Result.film_balance` saying how it was found.
    ``run`` settles one case (:func:`pistondyn.simulate`); the cases it is given are
    ``case`` with ``oil.film_temperature`` set and the balance's fields (``oil.specific_heat``
    included) cleared, and the
    returned result's case is the last of them."""
    t = case.thermal
    if t.film_balance == "none":
        return run(case)
    sump = case.oil.temperature
    assert sump is not None  # the case checks it
    tol = t.balance_tolerance
    cleared = {
        "thermal.film_balance": "none",
        "thermal.heat_transfer_coefficient": None,
        "thermal.adiabatic_fraction": None,
        "oil.specific_heat": None,
    }
    history: list[tuple[float, float]] = []
    results: dict[float, tuple[Result, float]] = {}

    def g(temp: float) -> float:
        r = run(case.replace({**cleared, "oil.film_temperature": temp}))
        if not r.converged:
            raise ConvergenceError(
                f"the cycle at a film temperature of {temp:.4g} °C did not settle: {r.message}"
            )
        power = r.summary.friction_power
        history.append((temp, power))
        value = temp - sump - power / _conductance(case, r)
        results[temp] = (r, value)
        return value

    def done(temp: float) -> Result:
        r, residual = results[temp]
        balance = FilmBalance(
            kind=t.film_balance,
            temperature=temp,
            conductance=_conductance(case, r),
            residual=residual,
            history=tuple(history),
        )
        return dataclasses.replace(r, film_balance=balance)

    lo, g_lo = sump, g(sump)
    if g_lo >= 0.0:  # no heating (no friction power)
        return done(sump)
    hi = sump - g_lo  # T_s + P̄(T_s)/G(T_s)
    g_hi = g(hi)
    if g_hi < 0.0:
        raise ConvergenceError(
            f"the friction power over the film's conductance rises with the film's "
            f"temperature ({history[0][1]:.4g} W at {lo:.4g} °C, {history[1][1]:.4g} W at "
            f"{hi:.4g} °C): no bracket for thermal.film_balance = {t.film_balance!r}"
        )
    side = 0
    for _ in range(MAX_EVALUATIONS - 2):
        temp = (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
        g_t = g(temp)
        if abs(g_t) <= tol or hi - lo <= tol:
            return done(temp)
        if g_t < 0.0:
            lo, g_lo = temp, g_t
            if side == -1:
                g_hi *= 0.5  # Illinois: the end that stays is halved
            side = -1
        else:
            hi, g_hi = temp, g_t
            if side == 1:
                g_lo *= 0.5
            side = 1
    raise ConvergenceError(
        f"the film temperature's heat balance (thermal.film_balance = {t.film_balance!r}) did "
        f"not close to {tol} K in {MAX_EVALUATIONS} settled cycles (last {history[-1][0]:.4g} °C)"
    )
