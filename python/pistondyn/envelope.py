"""The piston over a refrigerant's operating envelope: a grid of evaporating × condensing
temperatures, each point the case at its saturation pressures (:mod:`pistondyn.sweep`), and
the figure of the friction power and the minimum film over it.

Points where the condensing temperature is not above the evaporating one are not run (no
compressor works there); in the frame and the figure they are missing. Temperatures in °C,
the summary in SI with the display columns of :func:`pistondyn.sweep.sweep`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from pistondyn import units
from pistondyn.case import Case
from pistondyn.errors import CaseError
from pistondyn.sweep import Progress, sweep

__all__ = ["envelope_figure", "rating_map"]

EVAPORATING = "operating.evaporating_temperature"
CONDENSING = "operating.condensing_temperature"


def _temperatures(name: str, values: Any) -> list[float]:
    if isinstance(values, str | bytes) or not isinstance(values, Sequence | np.ndarray):
        raise CaseError(name, values, "must be a sequence of temperatures (°C)")
    out = []
    for v in values:
        if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating):
            raise CaseError(name, values, "must hold numbers (°C)")
        out.append(float(v))
    if not out:
        raise CaseError(name, values, "must hold one temperature at least")
    return out


def rating_map(
    case: Case,
    evaporating: Sequence[float],
    condensing: Sequence[float],
    *,
    jobs: int | None = None,
    client: Any = None,
    out: str | Path | None = None,
    progress: Progress | None = None,
) -> pd.DataFrame:
    """Run ``case`` (with ``operating.refrigerant``) at every evaporating × condensing
    temperature (°C) with a condensing above the evaporating; the suction (return-gas)
    temperature is the case's (or its rating point's). Returns the sweep's frame, one row
    per point run, with the saturation pressures added (``suction_pressure_Pa``,
    ``discharge_pressure_Pa``). ``jobs``, ``client``, ``out`` and ``progress`` are
    :func:`~pistondyn.sweep.sweep`'s."""
    op = case.operating
    if op.refrigerant is None:
        raise CaseError("operating.refrigerant", None, "is needed: the envelope is a refrigerant's")
    evap = _temperatures("evaporating", evaporating)
    cond = _temperatures("condensing", condensing)
    if op.rating_point is not None:  # the preset's temperatures, given one by one
        from pistondyn.refrigerant import PRESETS

        rating = PRESETS[op.rating_point]
        case = case.replace(
            {
                "operating.rating_point": None,
                EVAPORATING: rating.evaporating_temperature,
                CONDENSING: rating.condensing_temperature,
                "operating.suction_temperature": rating.suction_temperature,
            }
        )
    pairs = [(e, c) for e in evap for c in cond if c > e]
    if not pairs:
        raise CaseError("condensing", cond, "must hold a temperature above an evaporating one")
    vary = {EVAPORATING: [e for e, _ in pairs], CONDENSING: [c for _, c in pairs]}
    frame = sweep(case, vary, jobs=jobs, client=client, zip=True, out=out, progress=progress)
    points = [case.replace({EVAPORATING: e, CONDENSING: c}) for e, c in pairs]
    by_point = {(e, c): p for (e, c), p in zip(pairs, points, strict=True)}
    rows = [by_point[(e, c)] for e, c in zip(frame[EVAPORATING], frame[CONDENSING], strict=True)]
    frame["suction_pressure_Pa"] = [p.suction_pressure for p in rows]
    frame["discharge_pressure_Pa"] = [p.discharge_pressure for p in rows]
    return frame


def envelope_figure(frame: pd.DataFrame, refrigerant: str = "") -> Figure:
    """The friction power and the minimum film over the envelope of :func:`rating_map`'s
    frame: one panel each, evaporating temperature across, condensing up, a cell per point
    (missing points blank)."""
    evap = np.unique(frame[EVAPORATING].to_numpy(dtype=float))
    cond = np.unique(frame[CONDENSING].to_numpy(dtype=float))
    fig = Figure(figsize=(10.0, 4.2), layout="constrained")
    for k, q in enumerate((units.FRICTION_POWER, units.MIN_FILM)):
        grid = np.full((cond.size, evap.size), np.nan)
        for e, c, v in zip(frame[EVAPORATING], frame[CONDENSING], frame[q.si_key], strict=True):
            grid[np.searchsorted(cond, c), np.searchsorted(evap, e)] = q.display(float(v))
        ax = fig.add_subplot(1, 2, k + 1)
        mesh = ax.pcolormesh(evap, cond, np.ma.masked_invalid(grid), shading="nearest")
        fig.colorbar(mesh, ax=ax, label=f"{q.label} ({q.unit})")
        ax.set_xlabel("evaporating temperature (°C)")
        ax.set_ylabel("condensing temperature (°C)")
        ax.set_title(f"{q.label}{', ' + refrigerant if refrigerant else ''}")
    return fig
