"""``python -m pistondyn``: solve the film of the paper's baseline piston at one instant.

The instant is mid up-stroke (crank angle 270° from top dead centre), during compression,
with the piston tilted in the bore. Kinematics: crank radius 7.5 mm, rod 51.4 mm, 60 Hz;
cylinder pressure from polytropic compression (n = 1.10) of R134a suction gas at ASHRAE LBP.
"""

from __future__ import annotations

import math
from typing import TypedDict

from pistondyn import FilmSolver


class FilmArgs(TypedDict):
    """Keyword arguments of ``FilmSolver.solve`` (SI units)."""

    radius: float
    clearance: float
    viscosity: float
    piston_length: float
    band_end: float
    pin_z: float
    e_top: float
    e_bottom: float
    de_top: float
    de_bottom: float
    sliding_speed: float
    p_top: float
    p_bottom: float


def baseline_instant() -> FilmArgs:
    """Film inputs (SI) of the baseline piston at a crank angle of 270°."""
    radius, length, bore_length = 11.5e-3, 22e-3, 28.85e-3
    crank, rod, speed_hz = 7.5e-3, 51.4e-3, 60.0
    p_suction, p_discharge, n_poly, clearance_ratio = 114.8e3, 1469.8e3, 1.10, 0.03
    omega = 2.0 * math.pi * speed_hz
    phi = math.radians(270.0)

    def y(a: float) -> float:
        return crank * math.cos(a) + math.sqrt(rod**2 - (crank * math.sin(a)) ** 2)

    s = y(0.0) - y(phi)
    root = math.sqrt(rod**2 - (crank * math.sin(phi)) ** 2)
    u = omega * crank * math.sin(phi) * (1.0 + crank * math.cos(phi) / root)
    stroke = 2.0 * crank
    volume = clearance_ratio + s / stroke  # over the swept volume
    p_cyl = min(p_suction * ((clearance_ratio + 1.0) / volume) ** n_poly, p_discharge)
    c = 4e-6
    return {
        "radius": radius,
        "clearance": c,
        "viscosity": 5e-3,
        "piston_length": length,
        "band_end": min(length, bore_length - s),
        "pin_z": 11e-3,
        "e_top": 0.3 * c,
        "e_bottom": -0.2 * c,
        "de_top": 0.0,
        "de_bottom": 0.0,
        "sliding_speed": u,
        "p_top": p_cyl,
        "p_bottom": p_suction,
    }


def main() -> None:
    inputs = baseline_instant()
    solver = FilmSolver(n_theta=72, n_z=24, cavitation="reynolds", method="direct")
    sol = solver.solve(**inputs)
    print("pistondyn: film of the baseline piston at crank angle 270° (compression)")
    print(f"  sliding speed       {inputs['sliding_speed']:10.3f} m/s")
    print(f"  cylinder pressure   {inputs['p_top'] / 1e3:10.1f} kPa")
    print(f"  wetted band         {inputs['band_end'] * 1e3:10.3f} mm")
    print(f"  film force F_h      {sol.force:10.3f} N")
    print(f"  film moment M_h     {sol.moment * 1e3:10.4f} N·mm")
    print(f"  friction force F_f  {sol.friction_force:10.4f} N")
    print(f"  friction moment M_f {sol.friction_moment * 1e3:10.5f} N·mm")
    print(f"  flow at crown       {sol.flow_top * 1e6 * 3600:10.4f} cm³/h")
    print(f"  flow at band end    {sol.flow_bottom * 1e6 * 3600:10.4f} cm³/h")
    print(f"  minimum film        {sol.min_film * 1e6:10.3f} µm")
    print(f"  cavitated fraction  {sol.cavitated_fraction:10.3f}")
    print(f"  active-set solves   {sol.iterations:10d}")


if __name__ == "__main__":
    main()
