"""The flows through the band's ends in the frames of those moving ends (``docs/theory.md``,
"Leakage").

The kernel fills them for every model (its ``inflow`` and ``leakage`` series, converted in
one place, ``loads::EndFlows``): :func:`end_frame_flows` reads them. For the superposed models
the kernel sweeps the ends' oil with the exact displacements over each step (the cycle map
passes the piston's displacement), so over a periodic cycle the swept volumes sum to zero
exactly, with a profiled skirt too (``tests/test_leakage.py`` checks it against the
conversion written out from the bore-frame flows)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]

__all__ = ["end_frame_flows"]


def end_frame_flows(series: Mapping[str, Array]) -> tuple[Array, Array]:
    """``(leakage, inflow)`` per step (m³/s) from the kernel's record ``series``
    (``Stepper.run``): the flows out through the band's lower end and in through the crown,
    relative to those ends."""
    return np.asarray(series["leakage"]), np.asarray(series["inflow"])
