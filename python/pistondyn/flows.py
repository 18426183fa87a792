"""The flows through the band's ends in the frames of those moving ends (``docs/theory.md``,
"Leakage").

The kernel fills them for every model (its ``inflow`` and ``leakage`` series, converted in
one place, ``loads::EndFlows``): :func:`end_frame_flows` reads them. :func:`oil_flows` is the
former conversion in Python from the bore-frame flows, kept only while :mod:`pistondyn.outcome`
still calls it; it uses the crank's exact displacement over a step where the kernel uses the
speed at the step's end: the same cycle means to round-off (1.6e-14 relative on the 24×8
baseline), per step within 2 % of the peak leakage."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import numpy.typing as npt

from pistondyn.case import Case
from pistondyn.kinematics import Drive

Array = npt.NDArray[np.float64]

__all__ = ["end_frame_flows", "oil_flows"]


def end_frame_flows(series: Mapping[str, Array]) -> tuple[Array, Array]:
    """``(leakage, inflow)`` per step (m³/s) from the kernel's record ``series``
    (``Stepper.run``): the flows out through the band's lower end and in through the crown,
    relative to those ends."""
    return np.asarray(series["leakage"]), np.asarray(series["inflow"])


def oil_flows(
    case: Case, d: Drive, dt: float, flow_top: Array, flow_bottom: Array
) -> tuple[Array, Array]:
    """``(leakage, inflow)`` per step (m³/s): the flows through the band's lower end and
    through the crown, relative to those ends (``docs/theory.md``, "Leakage"), from the
    bore-frame flows; superseded by :func:`end_frame_flows`.

    The stepper's flows are relative to the bore. The crown moves at ``U``, the band's
    lower end at ``U + dz1/dt`` (``U`` while the skirt is in the bore, 0 while it
    protrudes); the film's cross-section is ``2πR (C + δ(z))`` whatever the eccentricity
    (``2πRC`` for the straight skirt). Over step
    ``k`` the exact displacements are used, ``Δs_k = s(φ_k) − s(φ_{k−1})`` and
    ``Δz1_k = z1(φ_k) − z1(φ_{k−1})`` (the sample before the first is the last, the
    same crank position): over a cycle they sum to zero exactly, so the cycle means of
    inflow and leakage differ by the film's own flow balance and nothing else.
    """
    p = case.piston
    ring = 2.0 * math.pi * p.radius
    s, z1 = d.motion.displacement, d.band_end
    # With a profile the cross-section is 2πR (C + δ(z)) (the cos θ and cos 2θ terms
    # integrate to zero around the ring).
    area_crown = ring * (p.clearance + float(case.deviation(0.0)))
    area_end = ring * (p.clearance + np.asarray(case.deviation(z1)))
    ds = s - np.roll(s, 1)
    dz1 = z1 - np.roll(z1, 1)
    leakage = flow_bottom - area_end * (ds + dz1) / dt
    inflow = flow_top - area_crown * ds / dt
    return np.asarray(leakage), np.asarray(inflow)
