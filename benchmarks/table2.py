"""Reproduce the paper's Table 2 with the default case and print a Markdown table.

Usage: ``python benchmarks/table2.py [FIELD=VALUE ...]`` (after ``make build``), e.g.
``python benchmarks/table2.py piston.pin_z=9.2e-3`` for the paper's "z_p = 0.8" reading.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

from pistondyn import Case, simulate

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "kim2003_table2.csv"


def main() -> None:
    grid: dict[str, float | int] = {}
    for arg in sys.argv[1:]:
        name, _, value = arg.partition("=")
        grid[name] = int(value) if value.isdigit() else float(value)
    with DATA.open() as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    print(
        "| μ mPa·s | C µm | power W (paper) | ours | Δ | leakage cm³/h (paper) | ours | "
        "ratio | h_min µm (paper) | ours | Δ | cycles | multipliers |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for row in rows:
        mu, c = float(row["viscosity_mPa_s"]), float(row["clearance_um"])
        case = Case().replace({"oil.viscosity": mu * 1e-3, "piston.clearance": c * 1e-6, **grid})
        r = simulate(case)
        s = r.summary
        p, q, h = (float(row[k]) for k in ("power_W", "oil_leakage_cm3_per_h", "min_film_um"))
        ours_q = s.oil_leakage * 3.6e9
        m = r.multipliers[0]
        print(
            f"| {mu:g} | {c:g} | {p:.3f} | {s.friction_power:.3f} | "
            f"{100 * (s.friction_power / p - 1):+.1f} % | {q:.3f} | {ours_q:.3f} | "
            f"{ours_q / q:.2f} | {h:.3f} | {s.min_film * 1e6:.3f} | "
            f"{100 * (s.min_film * 1e6 / h - 1):+.1f} % | {s.cycles} | "
            f"{m.real:.4f}{m.imag:+.4f}i |"
        )


if __name__ == "__main__":
    main()
