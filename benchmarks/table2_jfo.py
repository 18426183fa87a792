"""What the mass-conserving film says about the paper's Table 2 (issue 18, item 6).

Usage: ``python benchmarks/table2_jfo.py [--relief DEPTH,LENGTH] [--grids 48x16,96x32]``
(after ``make build``). For each row of the paper's Table 2: the paper's figures, Gümbel's
(the default case, 48×16), the mass-conserving film (``jfo``, Gaussian asperities) on the
sharp-edged skirt with the default verdict check, and with a linear crown edge relief
(default 1 µm over 1 mm, ``skirt.crown_relief_*``) on each grid given (verdict check off:
the grids are the check).
"""

from __future__ import annotations

import argparse
import math
import warnings

from pistondyn import Case, simulate
from pistondyn.errors import PistondynError
from pistondyn.paper import table2
from pistondyn.units import MIN_FILM, OIL_LEAKAGE

JFO = {"numerics.cavitation": "jfo", "contact.asperity_model": "gaussian"}


def run(case: Case) -> str:
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = simulate(case)
    except PistondynError as e:
        return f"{type(e).__name__}"
    s = r.summary
    wear = getattr(s, "wear_load", math.nan)
    return (
        f"{r.status} ({s.cycles}) | {s.friction_power:.3f} | {s.boundary_friction_power:.3f} | "
        f"{OIL_LEAKAGE.display(s.oil_leakage):.3f} | {MIN_FILM.display(s.min_film):.3f} | "
        f"{wear * 1e3:.3g}"
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--relief", default="1e-6,1e-3", metavar="DEPTH,LENGTH")
    ap.add_argument("--grids", default="48x16,96x32")
    args = ap.parse_args()
    depth, length = (float(v) for v in args.relief.split(","))
    relief = {"skirt.crown_relief_depth": depth, "skirt.crown_relief_length": length}
    print(
        f"relief {depth * 1e6:g} µm over {length * 1e3:g} mm; columns per model: status "
        "(cycles) | power W | boundary W | leakage cm³/h | h_min µm | wear mN·m/cycle"
    )
    for row in table2():
        base = Case().replace(row.changes())
        head = (
            f"μ {row.viscosity * 1e3:g} mPa·s, C {row.clearance * 1e6:g} µm: paper "
            f"{row.friction_power:.3f} W, {OIL_LEAKAGE.display(row.oil_leakage):.3f} cm³/h, "
            f"{MIN_FILM.display(row.min_film):.3f} µm"
        )
        print(head, flush=True)
        print(f"  gumbel 48x16 | {run(base)}", flush=True)
        print(f"  jfo sharp 48x16 | {run(base.replace(JFO))}", flush=True)
        for grid in args.grids.split(","):
            nt, nz = (int(v) for v in grid.split("x"))
            case = base.replace(
                {
                    **JFO,
                    **relief,
                    "numerics.verdict_check": "off",
                    "numerics.n_theta": nt,
                    "numerics.n_z": nz,
                }
            )
            print(f"  jfo relief {grid} | {run(case)}", flush=True)


if __name__ == "__main__":
    main()
