"""The settled cycle of a result, solved again: rerun from its start state (and oil content,
and with ``oil.supply = "bore_film"`` the oil on the bore) up to a step
(``Result.film_at``), or step by step (``Result.wear_map``,
``Result.bore_film_history``)."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import numpy.typing as npt

from pistondyn import _core
from pistondyn.case import Case
from pistondyn.cycle_map import Bore, CaseMap, Content
from pistondyn.errors import CaseError, ResultFileError, StepRangeError
from pistondyn.settle import State

Array = npt.NDArray[np.float64]

__all__ = ["replay_film", "replay_steps"]


def _started(
    case: Case, start_state: State | None, start_content: Content | None, start_bore: Bore | None
) -> CaseMap:
    """A fresh cycle map of ``case`` set to the start of the cycle (the state, then the
    content at its positions, then the bore: the order of :meth:`CaseMap.run`)."""
    if start_state is None:
        raise ResultFileError("the result has no start_state (written by an older pistondyn)")
    cmap = CaseMap(case)
    cmap.start(start_state, start_content, start_bore)
    return cmap


def replay_film(
    case: Case,
    start_state: State | None,
    start_content: Content | None,
    k: int,
    start_bore: Bore | None = None,
) -> dict[str, Array]:
    """The film solved in step ``k`` of the cycle of ``case`` that starts from
    ``start_state`` (and for ``jfo`` the oil content ``start_content``, ``None``: flooded;
    with ``oil.supply = "bore_film"`` the oil on the bore ``start_bore``, ``None``: dry):
    the cycle rerun up to step ``k`` (:meth:`Result.film_at`)."""
    steps = case.numerics.steps_per_cycle
    if isinstance(k, bool) or not isinstance(k, int | np.integer):
        raise CaseError("k", k, f"must be a step of the cycle, an integer in 0..{steps - 1}")
    if not 0 <= k < steps:
        raise StepRangeError("k", k, f"step outside the cycle's 0..{steps - 1}")
    if start_state is None:
        raise ResultFileError("the result has no start_state (written by an older pistondyn)")
    cmap = CaseMap(case)
    cmap.run(start_state, steps=k + 1, content=start_content, bore=start_bore)
    film = cmap.stepper.last_film()
    assert film is not None  # a step has run
    content = cmap.content()
    if content is not None:
        film = {**film, "content": content[0]}
    return film


def replay_steps(
    case: Case,
    start_state: State | None,
    start_content: Content | None,
    start_bore: Bore | None = None,
) -> Iterator[tuple[int, dict[str, float], _core.Stepper]]:
    """The cycle of ``case`` from ``start_state`` (``start_content``, ``start_bore`` as
    :func:`replay_film`) one step at a time: ``(k, outputs, stepper)`` after step ``k``,
    ``outputs`` the step's ``_core.Stepper.step`` record, ``stepper`` to read its film, oil
    content or bore film (valid until the next step)."""
    cmap = _started(case, start_state, start_content, start_bore)
    d, st = cmap.drive, cmap.stepper
    for k in range(cmap.steps):
        out = st.step(
            crank_angle=float(cmap.phi[k]),
            dt=cmap.dt,
            sliding_speed=float(d.motion.velocity[k]),
            band_end=float(d.band_end[k]),
            p_top=float(d.cylinder_pressure[k]),
            p_bottom=case.suction_pressure,
            axial_force=float(d.axial_force[k]),
            tan_beta=float(d.motion.tan_beta[k]),
            displacement=float(d.motion.displacement[k]),
        )
        yield k, out, st
