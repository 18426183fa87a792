"""Where the walls are for a case: how far start-of-cycle positions are toward the bore
(the settling solver's reach), how close a drift into it is judged, and where on the piston
it comes nearest. The gap on the thrust axis is ``C + δ(z) + δ₂`` (``docs/theory.md``), and
with a bore profile the bore's narrowest deviation is added (the wall wherever the piston
is: conservative, exact for a uniform one)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from pistondyn.case import Case

Array = npt.NDArray[np.float64]

__all__ = ["near_wall", "wall_point", "wall_reach"]


def wall_reach(case: Case) -> Callable[[Array], Array]:
    """For start-of-cycle positions ``(n, 2)`` of ``(e_top, e_bottom)``, how far each is
    toward the wall: ``max_z |e(z)| / (C + δ(z) + δ₂)`` over the piston (1 at the wall; on
    the thrust axis, θ = 0 or π, where the gap is least). ``e(z)`` is linear and the
    profile piecewise linear, so the nodes of the profile and the ends are enough."""
    p = case.piston
    table = case.profile()
    z = np.array([0.0, p.length]) if table is None else np.array([zk for zk, _ in table])
    gap = p.clearance + case.deviation(z) + case.skirt.ovality + case.bore_lowest
    w = z / p.length

    def reach(x: Array) -> Array:
        pts = np.atleast_2d(np.asarray(x, dtype=np.float64))
        e = pts[:, :1] * (1.0 - w[None, :]) + pts[:, 1:2] * w[None, :]
        return np.asarray(np.max(np.abs(e) / gap[None, :], axis=1))

    return reach


def near_wall(case: Case) -> float:
    """How close to the wall (a fraction of the gap on the thrust axis) a drift into it is
    judged: 2 %, or with asperity contact 5 % of the roughness (λ = 0.05) — the asperities
    hold a piston far closer to the bore than 2 % (the jfo baseline at λ ≈ 0.12-0.2, 1 % of
    a 4 µm clearance), and only what still drifts in there has nothing left to stop it."""
    if case.contact.model == "none":
        return 0.02
    table = case.profile()
    lowest = 0.0 if table is None else min(d for _, d in table)
    gap = case.piston.clearance + lowest + case.skirt.ovality + case.bore_lowest
    return min(0.02, 0.05 * case.contact.roughness / gap)


def wall_point(case: Case, state: tuple[float, float]) -> tuple[float, int]:
    """Where on the piston positions ``state`` come nearest the wall: ``(z, side)`` with
    ``z`` (m below the crown) and ``side`` +1 (thrust) or −1 (anti-thrust)."""
    p = case.piston
    table = case.profile()
    z = np.array([0.0, p.length]) if table is None else np.array([zk for zk, _ in table])
    gap = p.clearance + case.deviation(z) + case.skirt.ovality + case.bore_lowest
    e = state[0] + (state[1] - state[0]) * z / p.length
    k = int(np.argmax(np.abs(e) / gap))
    return float(z[k]), 1 if e[k] >= 0 else -1
