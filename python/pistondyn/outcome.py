"""From a settled cycle to its :class:`~pistondyn.result.Result`: :func:`settle_case` settles
a case once (the cycle map handed to :func:`pistondyn.settle.settle`) and :func:`result_of`
turns the cycle into the result — the oil flows in the frames of the band's ends, the orbit
at the pin and at the band's end, the friction power, the lateral kinetic energy.
``docs/theory.md`` has the model ("Settling the orbit", "Leakage")."""

from __future__ import annotations

import dataclasses
import time

import numpy as np
import numpy.typing as npt

from pistondyn.case import Case
from pistondyn.cycle_map import Bore, CaseMap, StepperCycle, bore_cells
from pistondyn.errors import CaseError, ContactError, ConvergenceError, NumericalError
from pistondyn.messages import describe_drift, settled_message
from pistondyn.result import Result
from pistondyn.sequencing import (
    RUNG_MAX_CYCLES,
    WARM_TOL_FRACTION,
    CoarseOrbit,
    Level,
    Sequencing,
    accepts,
    coarse_orbit,
    counted,
    not_sequenced_because,
    promising,
)
from pistondyn.series import KEPT
from pistondyn.settle import CycleReport, Progress, SettleResult, State, settle
from pistondyn.walls import near_wall, wall_reach

Array = npt.NDArray[np.float64]

__all__ = ["result_of", "settle_case"]

_PASSED = tuple(
    s.name for s in KEPT if s.source == "kernel" and s.name not in ("leakage", "inflow")
)
"""The kernel series a result keeps unchanged (:mod:`pistondyn.series`)."""


def result_of(
    case: Case,
    cmap: CaseMap,
    res: SettleResult[StepperCycle],
    wall_time: float,
    content_history: list[float] | None = None,
) -> Result:
    """The :class:`Result` of a settled (or last) cycle of ``cmap``."""
    d = cmap.drive
    p = case.piston
    out = res.cycle.series
    e_t, e_b = out["e_top"], out["e_bottom"]

    def ecc(z: Array | float) -> Array:
        return np.asarray(e_t + (e_b - e_t) * np.asarray(z) / p.length)

    u = d.motion.velocity
    # The kernel's flows relative to the band's moving ends, every model (loads::EndFlows;
    # the superposed models with the exact displacements over each step).
    leakage, inflow = out["leakage"], out["inflow"]
    drift = res.drift
    start_content = res.cycle.start_content
    start_bore = _start_bore(case, res.cycle.start_bore) if cmap.bore_film else None
    # Slap: the lateral motion's kinetic energy with the velocities of each step, and the
    # power the film's lateral loads put into it (moments about the pin, α = (e_b − e_t)/L).
    v_t, v_b = out["v_top"], out["v_bottom"]
    rate = (v_b - v_t) / p.length
    v_g = v_t + (v_b - v_t) * p.cg / p.length
    v_pin = v_t + (v_b - v_t) * p.pin_z / p.length
    inertia_cg = p.inertia_cg
    kinetic = 0.5 * p.mass * v_g**2 + 0.5 * inertia_cg * rate**2
    film_power = out["force"] * v_pin + (out["moment"] + out["friction_moment"]) * rate
    return Result(
        case=case,
        converged=res.success,
        cycles=res.cycles,
        periodicity_history=res.periodicity_history,
        distance_history=res.distance_history,
        multipliers=res.multipliers,
        stable=res.stable,
        message=settled_message(case, res),
        wall_time=wall_time,
        crank_angle=cmap.phi,
        displacement=d.motion.displacement,
        velocity=u,
        cylinder_pressure=d.cylinder_pressure,
        band_end=d.band_end,
        # The kept kernel series as they come (the flows in the ends' frames above).
        **{name: out[name] for name in _PASSED},  # type: ignore[arg-type]
        e_pin=ecc(p.pin_z),
        e_boundary=ecc(d.band_end),
        leakage=leakage,
        inflow=inflow,
        min_lambda=out["min_film"] / case.contact.roughness,
        film_friction_power=-out["friction_force"] * u,
        boundary_friction_power=-out["boundary_friction"] * u,
        friction_power=-(out["friction_force"] + out["boundary_friction"]) * u,
        lateral_kinetic_energy=kinetic,
        film_lateral_power=film_power,
        start_state=res.cycle.start,
        start_content=None
        if start_content is None
        else (start_content[0].copy(), start_content[1]),
        start_bore=start_bore,
        content_periodicity_history=list(content_history or []),
        drifting=res.status == "drifting",
        drift=None if drift is None or res.success else drift.per_cycle,
    )


def _start_bore(case: Case, bore: Bore | None) -> Bore:
    """The oil on the bore a cycle started from, a dry one (``None``) written out: a
    ``bore_film`` result always keeps it, so that ``None`` means a file from an older
    pistondyn."""
    if bore is not None:
        return (bore[0].copy(), bore[1].copy())
    columns = case.numerics.n_theta // 2 + 1
    return (np.zeros((columns, bore_cells(case))), np.zeros((2, columns)))


def settle_case(
    case: Case,
    progress: Progress | None = None,
    sequencing: Sequencing | None = None,
    levels: list[Level] | None = None,
) -> Result:
    """Settle ``case`` once from its initial state and return the :class:`Result` of the
    settled (or last) cycle: no multistability or grid check, no warnings
    (:func:`pistondyn.simulate` adds them).

    ``sequencing`` (default: the case's ``numerics.sequencing``, ``"auto"`` where the case
    has no such field): ``"auto"`` settles a coarse discretisation first and finishes on
    the requested grid from its state (:mod:`pistondyn.sequencing`), falling back to the
    requested grid's own settling from the start where that does not apply or lands
    elsewhere; ``"off"``: that own settling only. ``levels``: the discretisations
    ``(n_theta, n_z, steps)`` to sequence through, the requested one last (default
    :func:`pistondyn.sequencing.ladder`). ``progress`` hears the requested grid's cycles
    only."""
    t0 = time.perf_counter()
    n = case.numerics
    mode = sequencing if sequencing is not None else n.sequencing
    if mode not in ("auto", "off"):
        raise CaseError("sequencing", mode, "must be 'auto' or 'off'")
    cmap = CaseMap(case)
    content_history: list[float] = []
    calls, count = counted(cmap)

    def report(rep: CycleReport) -> None:
        if rep.kind != "jacobian":
            content_history.append(cmap.last_content_periodicity)
        if progress is not None:
            progress(rep)

    def settle_from(start: State, budget: int, warm: bool) -> SettleResult[StepperCycle]:
        return settle(
            calls,
            start,
            scale=case.piston.clearance,
            tol=n.periodic_tol * (WARM_TOL_FRACTION if warm else 1.0),
            max_cycles=budget,
            method=n.settle,
            progress=report,
            wall=wall_reach(case),
            near_wall=near_wall(case),
            fast=True,
            tangent=cmap.tracking,
            describe=lambda drift: describe_drift(case, drift),
            warm=warm,
        )

    start: State = (n.initial_e_top, n.initial_e_bottom, 0.0, 0.0)
    if mode == "auto" and not_sequenced_because(case) is None:
        seed = coarse_orbit(case, start, levels)
        if isinstance(seed, CoarseOrbit) and promising(seed, case.piston.clearance):
            try:
                res = settle_from(seed.state, min(RUNG_MAX_CYCLES, n.max_cycles), warm=True)
            except (ContactError, ConvergenceError, NumericalError):
                res = None
            if res is not None and accepts(seed, res, case.piston.clearance):
                res = dataclasses.replace(res, cycles=count[0])
                return result_of(case, cmap, res, time.perf_counter() - t0, content_history)
            content_history.clear()
    # The requested grid's own settling from the start, after the cycles a sequenced try
    # spent there (the same cap on the requested grid's cycles).
    spent = count[0]
    res = settle_from(start, n.max_cycles - spent, warm=False)
    if spent:
        res = dataclasses.replace(res, cycles=count[0])
    return result_of(case, cmap, res, time.perf_counter() - t0, content_history)
