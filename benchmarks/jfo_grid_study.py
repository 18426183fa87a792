"""The mass-conserving film's verdict and figures against the grid (issue 18, item 2).

Usage: ``python benchmarks/jfo_grid_study.py [--set FIELD=VALUE ...] [--grids 24x8,36x12,...]``
(after ``make build``). Each grid is settled from the centre with ``numerics.verdict_check``
off (the table is the grid check), on ``examples/baseline_jfo.toml`` with the changes given;
a VALUE is read as JSON (numbers, strings in double quotes, lists for tables), else as text.
``--edge-relief DEPTH,LENGTH`` (m) adds a linear relief at the crown edge: the skirt's
deviation falls from DEPTH at the crown to 0 at LENGTH below it (``skirt.crown_relief_*``).
"""

from __future__ import annotations

import argparse
import json
import time
import warnings
from pathlib import Path

from pistondyn import Case, simulate
from pistondyn.errors import PistondynError
from pistondyn.units import MIN_FILM, OIL_LEAKAGE

BASE = Path(__file__).resolve().parents[1] / "examples" / "baseline_jfo.toml"


def value(text: str) -> object:
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE")
    ap.add_argument("--grids", default="24x8,36x12,48x16,72x24,96x32")
    ap.add_argument("--edge-relief", default=None, metavar="DEPTH,LENGTH")
    args = ap.parse_args()
    changes: dict[str, object] = {"numerics.verdict_check": "off"}
    for item in args.set:
        name, _, text = item.partition("=")
        changes[name] = value(text)
    if args.edge_relief is not None:
        depth, length = (float(v) for v in args.edge_relief.split(","))
        changes["skirt.crown_relief_depth"] = depth
        changes["skirt.crown_relief_length"] = length
    base = Case.from_toml(BASE).replace(changes)
    print(f"changes: {changes}")
    print(
        "| grid | status | cycles | power W | boundary W | leakage cm³/h | h_min µm | "
        "λ_min | e/C max | start e/C (crown, skirt) | multipliers | wall s |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for grid in args.grids.split(","):
        nt, nz = (int(v) for v in grid.split("x"))
        case = base.replace({"numerics.n_theta": nt, "numerics.n_z": nz})
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                r = simulate(case)
        except PistondynError as e:
            print(f"| {nt}×{nz} | {type(e).__name__}: {e} | | | | | | | | | | |", flush=True)
            continue
        wall = time.perf_counter() - t0
        s = r.summary
        mus = ", ".join(f"{abs(m):.3f}" for m in r.multipliers)
        c = case.piston.clearance
        start = f"{r.e_top[-1] / c:+.3f}, {r.e_bottom[-1] / c:+.3f}"
        print(
            f"| {nt}×{nz} | {r.status} | {s.cycles} | {s.friction_power:.3f} | "
            f"{s.boundary_friction_power:.3f} | {OIL_LEAKAGE.display(s.oil_leakage):.3f} | "
            f"{MIN_FILM.display(s.min_film):.4f} | {s.min_lambda:.3f} | "
            f"{s.max_eccentricity_ratio:.3f} | {start} | {mus} | "
            f"{wall:.1f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
