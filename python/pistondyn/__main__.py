"""``python -m pistondyn``: settle the orbit of the paper's baseline and print the summary."""

from __future__ import annotations

import math
import sys

from pistondyn.case import Case
from pistondyn.simulate import CycleReport, simulate


def _progress(r: CycleReport) -> None:
    dist = "" if not math.isfinite(r.distance) else f"  distance {r.distance:.2e} C"
    perr = "" if not math.isfinite(r.periodicity_error) else f"  Δorbit {r.periodicity_error:.2e} C"
    print(f"  cycle {r.cycle:3d} {r.kind:<8}{perr}{dist}", file=sys.stderr)


def main() -> None:
    case = Case()
    n = case.numerics
    print(
        f"pistondyn: baseline case (Kim 2003), grid {n.n_theta}×{n.n_z}, "
        f"{n.steps_per_cycle} steps per cycle, cavitation '{n.cavitation}'"
    )
    result = simulate(case, progress=_progress)
    s = result.summary
    print(result.message)
    print(f"  friction power     {s.friction_power:10.3f} W")
    print(f"  oil leakage        {s.oil_leakage * 1e6 * 3600:10.3f} cm³/h")
    print(
        f"  minimum film       {s.min_film * 1e6:10.3f} µm at {math.degrees(s.min_film_angle):.0f}°"
    )
    print(f"  max eccentricity   {s.max_eccentricity_ratio:10.3f} C")
    print(f"  cycles simulated   {s.cycles:10d}")
    print(f"  wall time          {result.wall_time:10.2f} s")


if __name__ == "__main__":
    main()
