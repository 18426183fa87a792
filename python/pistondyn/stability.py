"""Stability maps: over a grid of two case fields, is the orbit settled, how stable is it,
and where none settles, how fast does it drift.

For each point of the grid the case is settled as :func:`pistondyn.simulate` settles it —
through :func:`pistondyn.sweep.sweep`, so the same local processes or Dask cluster, the
same records (``cases/``) and the same resumable output folder — and the row reads:

- ``status``: the sweep's (``ok``, ``not_settled``, ``drifting``, ``grid_dependent``,
  ``failed``);
- ``verdict``: the case's own verdict on its own grid, before the grid check (``ok``,
  ``not_settled``, ``drifting``, or ``failed``: no cycle, e.g. wall contact without the
  contact model); ``status`` is ``grid_dependent`` where the next coarser grid disagrees;
- ``settled``: the orbit settled on the case's own grid (``Result.converged``);
- ``multiplier_1``, ``multiplier_2``: the eigenvalues of the cycle map's Jacobian ``∂P/∂x``
  at the settled orbit (the positions ``(e_top, e_bottom)`` at the start of the cycle, the
  rates held; docs/theory.md, "Settling the orbit"), as text; ``mu_max`` their largest
  modulus ``|μ|max`` and ``stability_margin`` ``1 − |μ|max`` (> 0: a disturbance decays by
  the factor ``|μ|max`` per cycle; nan where the orbit did not settle);
- ``drift_crown_m_per_cycle``, ``drift_skirt_m_per_cycle``: where it did not settle, the
  last cycle's change of the crown's and the skirt bottom's lateral position (m per cycle,
  ``+x`` the thrust side), and ``drift_rate_m_per_cycle`` the larger of the two moduli;
- the summary figures (power, leakage, minimum film, …) as in ``sweep.csv``.

With ``states=n`` each point is also searched for every settled state from an ``n × n``
grid of starts (:func:`pistondyn.settled_states`, on ``jobs`` threads): ``stable_states``,
``unstable_states`` and ``states`` (each state's kind and ``|μ|max``).
"""

from __future__ import annotations

import math
import numbers
import os
import tempfile
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pistondyn.case import Case
from pistondyn.errors import CaseError, PistondynError

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

    from pistondyn.result import Result

__all__ = [
    "COLUMNS",
    "StabilityMap",
    "dominant_multiplier",
    "stability_map",
    "stability_margin",
]

COLUMNS = (
    "status",
    "verdict",
    "settled",
    "mu_max",
    "stability_margin",
    "multiplier_1",
    "multiplier_2",
    "drift_rate_m_per_cycle",
)
"""The stability columns of a map's rows, after the varied fields (then the sweep's)."""

STATES_COLUMNS = ("stable_states", "unstable_states", "states")
"""With ``states``: the counts of stable and unstable settled states and their list."""


def dominant_multiplier(result: Result) -> float:
    """``|μ|max``: the largest modulus of the cycle map's multipliers at ``result``'s
    settled orbit (dimensionless; < 1: stable). nan when the orbit did not settle on its
    own grid, or without a Jacobian."""
    if not result.converged:
        return math.nan
    mods = [abs(complex(m)) for m in result.multipliers]
    if not all(math.isfinite(m) for m in mods):
        return math.nan
    return max(mods)


def stability_margin(result: Result) -> float:
    """``1 − |μ|max`` of ``result``'s settled orbit (:func:`dominant_multiplier`): the
    fraction by which a disturbance of the orbit shrinks per cycle (> 0: stable, the larger
    the faster it settles back); nan where the orbit did not settle."""
    return 1.0 - dominant_multiplier(result)


def _multiplier_text(z: complex) -> str:
    z = complex(z)
    if not (math.isfinite(z.real) and math.isfinite(z.imag)):
        return ""
    return f"{z.real:.6f}" if abs(z.imag) < 1e-12 else f"{z.real:.6f}{z.imag:+.6f}j"


@dataclass
class StabilityMap:
    """What :func:`stability_map` found. SI units."""

    frame: pd.DataFrame
    """One row per point of the grid, in the grid's order: the two varied fields, then
    :data:`COLUMNS` (and :data:`STATES_COLUMNS` with ``states``), then the sweep's columns
    (the summary figures, ``cycles``, ``contact``, ``error``, ``key``)."""
    fields: tuple[str, str]
    """The two varied fields (dotted), the map's axes: the first across, the second up."""

    def figure(self) -> Figure:
        """The map (:func:`pistondyn.plot.stability_map_figure`)."""
        from pistondyn import plot

        return plot.stability_map_figure(self.frame, self.fields)


def _check_axes(case: Case, vary: Any) -> dict[str, list[Any]]:
    """The map's two axes as lists, checked: two case fields, each a non-empty list of
    distinct finite numbers."""
    if not isinstance(vary, Mapping) or len(vary) != 2:
        shown = list(vary) if isinstance(vary, Mapping) else vary
        raise CaseError(
            "vary",
            shown,
            "a stability map needs exactly two fields, each with its values: "
            "{'skirt.barrel_height': [...], 'skirt.barrel_crest': [...]}",
        )
    axes: dict[str, list[Any]] = {}
    for name, given in vary.items():
        try:
            case.get(str(name))
        except (KeyError, ValueError):
            raise CaseError(
                str(name), given, "is not a case field (dotted, e.g. piston.clearance)"
            ) from None
        if isinstance(given, str | bytes | Mapping) or not isinstance(given, Iterable):
            raise CaseError(str(name), given, "must be a list of numbers (the map's axis)")
        values = list(given)
        axes[str(name)] = values
        if not values:
            raise CaseError(str(name), list(values), "needs at least one value")
        for v in values:
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
                raise CaseError(str(name), v, "a map's axis takes finite numbers only")
        if len(set(values)) != len(values):
            raise CaseError(str(name), list(values), "repeats a value")
        # Plain Python numbers (a NumPy axis too): an integer stays one (grid counts).
        axes[str(name)] = [int(v) if isinstance(v, numbers.Integral) else float(v) for v in values]
    a, b = axes
    return {a: axes[a], b: axes[b]}


def stability_map(
    case: Case,
    vary: Mapping[str, Sequence[float]],
    *,
    states: int | None = None,
    jobs: int | None = None,
    client: Any = None,
    out: str | Path | None = None,
    progress: Callable[[int, int, dict[str, Any]], None] | None = None,
) -> StabilityMap:
    """The stability map of ``case`` over the grid of two fields ``vary`` (dotted field →
    list of numbers, SI; every combination).

    Each point is settled through :func:`pistondyn.sweep.sweep` (``jobs`` local processes,
    or ``client``, a ``dask.distributed.Client``; with ``out`` the points are recorded as
    they finish and a rerun skips them, and ``stability.csv`` and ``stability.png`` are
    written there). ``states=n`` also searches every point for all its settled states
    from ``n × n`` starts (:func:`pistondyn.settled_states`, ``jobs`` threads).
    ``progress(done, total, record)`` is the sweep's. Raises :class:`CaseError` for a bad
    ``vary`` (not two fields, not numbers, an empty or repeated axis) or ``states``.
    """
    import pandas as pd

    from pistondyn.sweep import load_results, sweep

    if not isinstance(case, Case):
        raise CaseError("case", case, "must be a pistondyn.Case")
    axes = _check_axes(case, vary)
    a, b = axes
    fields = (a, b)
    if states is not None and (
        isinstance(states, bool) or not isinstance(states, int) or states < 1
    ):
        raise CaseError("states", states, "must be an integer >= 1 (starts per axis) or None")
    if out is not None and (not isinstance(out, str | os.PathLike) or str(out) == ""):
        raise CaseError("out", out, "must be a folder path (str or os.PathLike), or None")
    out_dir = None if out is None else Path(out)
    # The multipliers are read back from the sweep's stored results: without ``out`` the
    # sweep records into a folder of its own, removed afterwards.
    scratch = tempfile.TemporaryDirectory(prefix="stability-") if out_dir is None else None
    store = Path(scratch.name) if scratch is not None else out_dir
    assert store is not None
    try:
        frame = sweep(
            case,
            axes,
            jobs=jobs,
            client=client,
            out=store,
            progress=progress,
        )
        results = load_results(store, frame)
    finally:
        if scratch is not None:
            scratch.cleanup()
    rows: list[dict[str, Any]] = []
    for (_, rec), result in zip(frame.iterrows(), results, strict=True):
        row: dict[str, Any] = {name: rec[name] for name in fields}
        row.update(_stability_columns(rec, result))
        if states is not None:
            point = {
                f: int(v) if isinstance(v, numbers.Integral) else float(v)
                for f, v in ((f, rec[f]) for f in fields)
            }
            row.update(_states_columns(case.replace(point), states, jobs))
        for col in frame.columns:
            if col not in row:
                row[col] = rec[col]
        rows.append(row)
    columns = [*fields, *COLUMNS, *(STATES_COLUMNS if states is not None else ())]
    columns += [c for c in frame.columns if c not in columns]
    table = pd.DataFrame(rows, columns=columns)
    found = StabilityMap(table, fields)
    if out_dir is not None:
        _write(out_dir, found)
    return found


def _stability_columns(rec: pd.Series[Any], result: Result | None) -> dict[str, Any]:
    status = str(rec["status"])
    settled = result is not None and result.converged
    mu = dominant_multiplier(result) if result is not None else math.nan
    m1, m2 = ("", "") if result is None else (_multiplier_text(m) for m in result.multipliers)
    crown, skirt = rec["drift_crown_m_per_cycle"], rec["drift_skirt_m_per_cycle"]
    drift = [abs(float(v)) for v in (crown, skirt) if _finite(v)]
    if result is None:
        verdict = "failed"
    elif result.converged:
        verdict = "ok"
    else:
        verdict = "drifting" if result.drifting else "not_settled"
    return {
        "status": status,
        "verdict": verdict,
        "settled": bool(settled),
        "mu_max": mu,
        "stability_margin": 1.0 - mu,
        "multiplier_1": m1 if settled else "",
        "multiplier_2": m2 if settled else "",
        "drift_rate_m_per_cycle": max(drift) if drift and not settled else math.nan,
    }


def _finite(v: Any) -> bool:
    try:
        return math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def _states_columns(case: Case, grid: int, threads: int | None) -> dict[str, Any]:
    from pistondyn.states import settled_states

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            found = settled_states(case, grid=grid, threads=threads)
    except PistondynError as err:
        return {"stable_states": 0, "unstable_states": 0, "states": f"{type(err).__name__}: {err}"}
    parts = []
    for s in found.states:
        mu = max(abs(complex(m)) for m in s.multipliers)
        parts.append(f"{s.kind} |mu|max {mu:.6f}")
    stable = sum(1 for s in found.states if s.stable)
    return {
        "stable_states": stable,
        "unstable_states": len(found.states) - stable,
        "states": "; ".join(parts) or "none found",
    }


def _write(out: Path, found: StabilityMap) -> None:
    from pistondyn.sweep import _write_atomic

    frame = found.frame
    _write_atomic(out / "stability.csv", lambda p: frame.to_csv(p, index=False))
    fig = found.figure()
    _write_atomic(out / "stability.png", lambda p: fig.savefig(p, dpi=110, format="png"))
