"""Crank–slider kinematics, cylinder pressure and the forces that drive the piston.

The model is that of ``docs/theory.md``, "Crank mechanism and forces".

Crank angle ``φ`` is measured from top dead centre (TDC: where the wrist pin is farthest
from the crank centre; with a pin offset this is not where the crank points along the bore
axis, so the crank's own angle is ``ψ = φ + ψ_TDC``). The crank pin is at ``+x`` during
the down-stroke. All functions are vectorised over ``φ`` (rad) and SI-valued.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from pistondyn.case import Case, Crank

Array = npt.NDArray[np.float64]


def _y(c: Crank, psi: Array | float) -> Array:
    """Wrist pin's distance from the crank centre along the bore axis (m)."""
    lateral = c.radius * np.sin(psi) - c.pin_offset
    return np.asarray(c.radius * np.cos(psi) + np.sqrt(c.rod_length**2 - lateral**2))


def tdc_angle(c: Crank) -> float:
    """Crank angle ψ of TDC (rad): crank and rod in line, ``sin ψ = d/(l + r)``."""
    return math.asin(c.pin_offset / (c.rod_length + c.radius))


def bdc_angle(c: Crank) -> float:
    """Crank angle φ of BDC measured from TDC (rad): ``sin ψ = −d/(l − r)`` past π."""
    psi = math.pi + math.asin(c.pin_offset / (c.rod_length - c.radius))
    return psi - tdc_angle(c)


def stroke(c: Crank) -> float:
    """Piston stroke (m), :attr:`Crank.stroke <pistondyn.case.Crank.stroke>`."""
    return c.stroke


@dataclass(frozen=True)
class Motion:
    """Axial motion of the piston at crank angles ``phi``."""

    phi: Array
    displacement: Array
    """``s``, distance from TDC toward the crankcase (m)."""
    velocity: Array
    """``U = ds/dt`` (m/s), ``+z`` toward the crankcase."""
    acceleration: Array
    """``d²s/dt²`` (m/s²)."""
    tan_beta: Array
    """Rod angle ``tan β``, ``sin β = (r sin ψ − d)/l``."""


def motion(c: Crank, speed_hz: float, phi: Array) -> Motion:
    """Displacement, velocity, acceleration and rod angle at crank angles ``phi``."""
    w = 2.0 * math.pi * speed_hz
    psi0 = tdc_angle(c)
    psi = np.asarray(phi, dtype=float) + psi0
    r, rod, d = c.radius, c.rod_length, c.pin_offset
    q = r * np.sin(psi) - d
    root = np.sqrt(rod**2 - q**2)
    dq = r * np.cos(psi)
    # y = r cos ψ + √(l² − q²); y' and y'' with respect to ψ.
    dy = -r * np.sin(psi) - q * dq / root
    ddy = -r * np.cos(psi) - (dq**2 + q * (-r * np.sin(psi))) / root - (q * dq) ** 2 / root**3
    s = _y(c, psi0) - (r * np.cos(psi) + root)
    return Motion(
        phi=np.asarray(phi, dtype=float),
        displacement=np.asarray(s),
        velocity=-w * dy,
        acceleration=-(w**2) * ddy,
        tan_beta=q / root,
    )


def cylinder_pressure(case: Case, phi: Array) -> Array:
    """Cylinder pressure (Pa, absolute) at crank angles ``phi`` (rad from TDC).

    Ideal valve cycle: re-expansion from discharge pressure, suction, polytropic
    compression, discharge; or periodic linear interpolation of ``operating.pressure_table``.
    """
    op = case.operating
    phi = np.mod(np.asarray(phi, dtype=float), 2.0 * math.pi)
    if op.pressure_table is not None:
        table = np.asarray(op.pressure_table, dtype=float)
        return np.asarray(np.interp(phi, table[:, 0], table[:, 1], period=2.0 * math.pi))
    c = case.crank
    s = motion(c, op.speed, phi).displacement
    swept = stroke(c)
    v_c = op.clearance_volume_ratio  # volumes over the swept volume
    v = v_c + s / swept
    n = case.polytropic_exponent
    ps, pd = case.suction_pressure, case.discharge_pressure
    expansion = np.maximum(pd * (v_c / v) ** n, ps)
    compression = np.minimum(ps * ((v_c + 1.0) / v) ** n, pd)
    return np.where(phi <= bdc_angle(c), expansion, compression)


@dataclass(frozen=True)
class Drive:
    """Everything the stepper needs at crank angles ``phi``. SI units."""

    phi: Array
    motion: Motion
    cylinder_pressure: Array
    gas_force: Array
    """Net gas force on the piston ``(p_cyl − p_s) π R²`` (N), ``+z``."""
    band_end: Array
    """Lower end of the wetted band ``z1 = min(L, L_cyl − s)`` (m)."""
    axial_force: Array
    """``F_gas − m a`` (N): what the rod and the friction must balance axially."""


def drive(case: Case, phi: Array) -> Drive:
    """Kinematics, cylinder pressure and forces at crank angles ``phi`` (rad from TDC)."""
    mo = motion(case.crank, case.operating.speed, phi)
    p = cylinder_pressure(case, phi)
    pis = case.piston
    f_gas = (p - case.suction_pressure) * math.pi * pis.radius**2
    z1 = np.minimum(pis.length, case.bore.length - mo.displacement)
    return Drive(
        phi=mo.phi,
        motion=mo,
        cylinder_pressure=p,
        gas_force=f_gas,
        band_end=z1,
        axial_force=f_gas - pis.mass * mo.acceleration,
    )
