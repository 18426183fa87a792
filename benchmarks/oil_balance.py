"""The mass-conserving film's oil balance on profiled skirts, and the supply from the bore.

Usage (after ``make build``)::

    python benchmarks/oil_balance.py remap
    python benchmarks/oil_balance.py bore_film

(docs/validation.md, "The content remap on a profiled skirt" and "The oil supply from the
bore").

``remap``: ``examples/baseline_jfo.toml`` with the verdict check off, on the sharp skirt, crown
reliefs, a fixed band (``bore.length = 0.05``: the skirt never leaves the bore) and a 1 µm
barrel; per case the largest per-step oil-balance residual over the flow amplitude
(``Summary.mass_residual_ratio``) and the settled cycle's mean crown inflow and leakage.
``bore_film``: the default case with ``numerics.cavitation = "jfo"``, ``oil.supply =
"bore_film"``, 24×8, at most 60 cycles from the centre, for ``oil.crankcase_supply`` 1, 0.5,
0.2 (``--crankcase`` to choose): verdict, power, leakage, minimum film, largest e/C, the oil
carried into the cylinder and supplied by the crankcase over the last cycle.
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import numpy as np

from pistondyn import Case, simulate
from pistondyn.units import MIN_FILM, OIL_LEAKAGE

ROOT = Path(__file__).resolve().parents[1]
JFO = Case.from_toml(ROOT / "examples" / "baseline_jfo.toml")


def barrel(height: float, crest: float = 13.75e-3, chords: int = 40) -> list[list[float]]:
    """A barrel of ``height`` (m) cresting ``crest`` (m) below the crown, in ``chords``."""
    length = JFO.piston.length
    reach = max(crest, length - crest)
    z = np.linspace(0.0, length, chords + 1)
    return [[float(x), float(height * ((x - crest) / reach) ** 2)] for x in z]


def relief(depth: float, length: float) -> dict[str, object]:
    return {"skirt.crown_relief_depth": depth, "skirt.crown_relief_length": length}


def grid(n_theta: int, n_z: int) -> dict[str, object]:
    return {"numerics.n_theta": n_theta, "numerics.n_z": n_z, "numerics.verdict_check": "off"}


REMAP: dict[str, dict[str, object]] = {
    "sharp skirt, 24×8": grid(24, 8),
    "1 µm × 3 mm relief, 24×8": {**grid(24, 8), **relief(1e-6, 3e-3)},
    "the same, band fixed": {**grid(24, 8), **relief(1e-6, 3e-3), "bore.length": 0.05},
    "1 µm × 3 mm relief, 48×16": {**grid(48, 16), **relief(1e-6, 3e-3)},
    "1 µm × 1 mm relief, 48×16": {**grid(48, 16), **relief(1e-6, 1e-3)},
    "1 µm barrel (40 chords, crest 13.75 mm), 24×8": {
        **grid(24, 8),
        "skirt.profile_table": barrel(1e-6),
    },
}


def remap() -> None:
    print("| case | residual ratio | inflow cm³/h | leakage cm³/h | wall s |")
    print("|---|---|---|---|---|")
    for name, changes in REMAP.items():
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            s = simulate(JFO.replace(changes)).summary
        print(
            f"| {name} | {s.mass_residual_ratio:.1e} | {OIL_LEAKAGE.display(s.oil_inflow):.3f} | "
            f"{OIL_LEAKAGE.display(s.oil_leakage):.3f} | {time.perf_counter() - t0:.1f} |",
            flush=True,
        )


def bore_film(supplies: list[float]) -> None:
    base = Case().replace(
        {
            **grid(24, 8),
            "numerics.cavitation": "jfo",
            "numerics.max_cycles": 60,
            "oil.supply": "bore_film",
        }
    )
    print(
        "| crankcase_supply | status (cycles) | power W | leakage cm³/h | h_min µm | max e/C | "
        "into the cylinder mm³ | from the crankcase mm³ | wall s |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for f in supplies:
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = simulate(base.replace({"oil.crankcase_supply": f}))
        s = r.summary
        print(
            f"| {f:g} | {r.status} ({s.cycles}) | {s.friction_power:.2f} | "
            f"{OIL_LEAKAGE.display(s.oil_leakage):.1f} | {MIN_FILM.display(s.min_film):.2f} | "
            f"{s.max_eccentricity_ratio:.2f} | {s.oil_to_cylinder * 1e9:.4f} | "
            f"{s.oil_from_crankcase * 1e9:.3f} | {time.perf_counter() - t0:.0f} |",
            flush=True,
        )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("what", choices=["remap", "bore_film"])
    ap.add_argument("--crankcase", default="1,0.5,0.2", metavar="F,F,...")
    args = ap.parse_args()
    if args.what == "remap":
        remap()
    else:
        bore_film([float(v) for v in args.crankcase.split(",")])


if __name__ == "__main__":
    main()
