"""Why our leakage is about half the paper's: what the factor is not, and what would give it.

For every Table 2 row it prints the paper's leakage, ours (Gümbel's end flows from the
linear, mass-conserving field: the default), ours with the flows of the clamped field the
loads use (``numerics.gumbel_flows = "clamped"``), and an estimate independent of the film
solution: the concentric Poiseuille flow of the same cylinder-pressure curve,
``mean(πRC³ (p_cyl − p_s) / (6 μ z1))`` (the Couette part and the band end's motion cancel
over a cycle; docs/theory.md, "Leakage"). Then the inputs that would reproduce the paper's
value if the film were the only cause — the Poiseuille flow scales as ``C³ Δp / μ``: the
clearance ``C (paper/ours)^(1/3)``, the viscosity ``μ ours/paper``, or the pressure
difference ``Δp paper/ours``.

Usage: ``python benchmarks/leakage_factor.py [FIELD=VALUE ...]`` (e.g. numerics.n_theta=24).
"""

from __future__ import annotations

import math
import sys

import numpy as np

from pistondyn import Case, simulate
from pistondyn.kinematics import drive
from pistondyn.paper import table2
from pistondyn.units import OIL_LEAKAGE


def poiseuille_estimate(case: Case) -> float:
    """Concentric Poiseuille leakage of the case's pressure curve over a cycle (m³/s)."""
    phi = np.linspace(0.0, 2 * math.pi, 3601)[1:]
    d = drive(case, phi)
    p = case.piston
    dp = d.cylinder_pressure - case.suction_pressure
    return float(
        np.mean(math.pi * p.radius * p.clearance**3 * dp / (6 * case.oil.viscosity * d.band_end))
    )


def main() -> None:
    overrides: dict[str, object] = {}
    for arg in sys.argv[1:]:
        name, _, value = arg.partition("=")
        overrides[name] = int(value) if value.isdigit() else float(value)
    q = OIL_LEAKAGE
    print(
        f"| μ mPa·s | C µm | paper {q.unit} | ours | ratio | clamped-field flows | ratio | "
        "concentric Poiseuille | ratio | C for the paper µm | μ for the paper mPa·s | "
        "Δp × for the paper |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for row in table2():
        case = Case().replace({**row.changes(), **overrides})
        ours = simulate(case).summary.oil_leakage
        clamped = simulate(case.replace({"numerics.gumbel_flows": "clamped"})).summary.oil_leakage
        est = poiseuille_estimate(case)
        k = row.oil_leakage / ours
        print(
            f"| {row.viscosity * 1e3:g} | {row.clearance * 1e6:g} | "
            f"{q.display(row.oil_leakage):.3f} | {q.display(ours):.3f} | "
            f"{ours / row.oil_leakage:.2f} | "
            f"{q.display(clamped):.3f} | {clamped / row.oil_leakage:.2f} | "
            f"{q.display(est):.3f} | {est / row.oil_leakage:.2f} | "
            f"{row.clearance * 1e6 * k ** (1 / 3):.2f} | {row.viscosity * 1e3 / k:.2f} | {k:.2f} |"
        )


if __name__ == "__main__":
    main()
