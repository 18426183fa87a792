"""From a case to its settled cycle: :func:`simulate`.

The engine's concepts each have a module, and this one composes them:

- :mod:`pistondyn.cycle_map` — the stepper adapter, the case's cycle map (:class:`CaseMap`);
- :mod:`pistondyn.walls` — where the walls are (the settling solver's reach);
- :mod:`pistondyn.flows` — the flows in the frames of the band's ends;
- :mod:`pistondyn.messages` — the result's message, a drift in words;
- :mod:`pistondyn.outcome` — settling a case once and the :class:`Result` of its cycle;
- :mod:`pistondyn.multistability` — ``numerics.check_multistability``;
- :mod:`pistondyn.verdict` — ``numerics.verdict_check``, the coarser grid's verdict;
- :mod:`pistondyn.replay` — one step's film again (:meth:`Result.film_at`).

The names below are re-exported from those modules for code that imported them from here.
``docs/theory.md`` has the model ("Time stepping", "Settling the orbit", "Leakage").
"""

from __future__ import annotations

import dataclasses
import time
import warnings

from pistondyn.case import Case
from pistondyn.cycle_map import SERIES, CaseMap, Content, StepperCycle, make_stepper
from pistondyn.errors import (
    CaseError,
    GridDependenceWarning,
    NotSettledWarning,
    PlausibilityWarning,
)
from pistondyn.flows import end_frame_flows
from pistondyn.messages import describe_drift
from pistondyn.multistability import other_settled_states
from pistondyn.outcome import result_of, settle_case
from pistondyn.parallel import thread_count
from pistondyn.replay import replay_film
from pistondyn.result import Result
from pistondyn.settle import CycleReport, Progress
from pistondyn.thermal import solve_film_balance
from pistondyn.verdict import (
    COARSEST_CHECK_GRID,
    coarser_grid,
    wants_verdict_check,
    with_grid_check,
)
from pistondyn.walls import near_wall, wall_point, wall_reach

__all__ = [
    "COARSEST_CHECK_GRID",
    "SERIES",
    "CaseMap",
    "Content",
    "CycleReport",
    "Progress",
    "StepperCycle",
    "coarser_grid",
    "describe_drift",
    "end_frame_flows",
    "make_stepper",
    "near_wall",
    "other_settled_states",
    "replay_film",
    "result_of",
    "settle_case",
    "simulate",
    "wall_point",
    "wall_reach",
    "wants_verdict_check",
    "with_grid_check",
]


def simulate(
    case: Case | None = None, progress: Progress | None = None, threads: int | None = None
) -> Result:
    """Integrate the piston until its orbit is periodic; return the settled cycle.

    ``progress`` is called with a :class:`~pistondyn.settle.CycleReport` after every
    simulated cycle. Raises :class:`~pistondyn.ContactError` if the film vanishes on the
    trajectory (``.cycle``, ``.crank_angle`` and ``.z`` say where) and
    :class:`~pistondyn.ConvergenceError` if a step's Newton iteration fails. If the orbit
    has not settled within ``numerics.max_cycles`` the result has ``converged = False`` and
    a :class:`~pistondyn.NotSettledWarning` is issued; a physically doubtful cycle (film
    below 0.5 µm, eccentricity above 0.95 C) issues a :class:`~pistondyn.PlausibilityWarning`
    and is listed in ``summary.plausibility``. ``threads`` (default: every core) runs the
    extra starts of ``numerics.check_multistability`` side by side (the same bits whatever
    the count, :mod:`pistondyn.parallel`). With ``thermal.film_balance`` the film's
    temperature is found first (:mod:`pistondyn.thermal`: one settled cycle per trial
    temperature) and the result is the cycle at it, :attr:`Result.film_balance` saying how.
    """
    case = Case() if case is None else case
    if not isinstance(case, Case):
        raise CaseError(
            "case",
            case,
            "must be a pistondyn.Case (a file: Case.from_toml(path); nested values: "
            "Case.from_dict(data))",
        )
    workers = thread_count(threads)
    if case.thermal.film_balance != "none":
        # Each evaluation of the balance is one settled cycle at a trial film temperature.
        return solve_film_balance(case, lambda c: simulate(c, progress, workers))
    t0 = time.perf_counter()
    n = case.numerics
    result = settle_case(case, progress)
    if n.check_multistability and result.converged:
        others = other_settled_states(case, result, workers)
        result = dataclasses.replace(
            result, other_states=others, wall_time=time.perf_counter() - t0
        )
    if wants_verdict_check(case, result):
        result = with_grid_check(case, result)
        result = dataclasses.replace(result, wall_time=time.perf_counter() - t0)
    if result.status == "grid_dependent":
        warnings.warn(result.message, GridDependenceWarning, stacklevel=2)
    elif not result.converged:
        warnings.warn(result.message, NotSettledWarning, stacklevel=2)
    for doubt in result.summary.plausibility:
        warnings.warn(doubt, PlausibilityWarning, stacklevel=2)
    return result
