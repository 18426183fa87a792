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
``bore_film``: the default case (or ``--base FILE``) with ``numerics.cavitation = "jfo"``,
``oil.supply = "bore_film"``, from the centre, for each grid (``--grid``, 24x8),
``oil.crankcase_supply`` (``--crankcase``, 1, 0.5, 0.2) and start film on the bore
(``--wet``, in C; 0, dry), with ``--transport`` (``numerics.content_transport``, upwind), at
most ``--cycles`` (2000): verdict, power, leakage, minimum film, largest e/C, the
eccentricities the last cycle started from, the oil carried into the cylinder and supplied by
the crankcase over the last cycle.
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import numpy as np

from pistondyn import Case, simulate
from pistondyn.errors import ContactError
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


def bore_film(
    supplies: list[float], wet: list[float], grids: list[str], cycles: int, base: Case
) -> None:
    print(
        "| grid | crankcase_supply | start film (C) | status (cycles) | power W | leakage cm³/h | "
        "h_min µm | max e/C | e at the cycle start (crown, skirt) C | into the cylinder mm³ | "
        "from the crankcase mm³ | wall s |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    c = base.piston.clearance
    for g in grids:
        nt, nz = (int(v) for v in g.split("x"))
        for f in supplies:
            for w in wet:
                case = base.replace(
                    {
                        **grid(nt, nz),
                        "numerics.cavitation": "jfo",
                        "numerics.max_cycles": cycles,
                        "oil.supply": "bore_film",
                        "oil.crankcase_supply": f,
                        "oil.bore_start_film": w * c,
                    }
                )
                t0 = time.perf_counter()
                try:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        r = simulate(case)
                except ContactError as err:
                    # The piston reached the bore: where and when, instead of a result.
                    print(f"| {g} | {f:g} | {w:g} | {err} | | | | | | | | "
                          f"{time.perf_counter() - t0:.0f} |", flush=True)  # fmt: skip
                    continue
                s = r.summary
                e = r.start_state[:2] if r.start_state is not None else (np.nan, np.nan)
                print(
                    f"| {g} | {f:g} | {w:g} | {r.status} ({s.cycles}) | {s.friction_power:.3f} | "
                    f"{OIL_LEAKAGE.display(s.oil_leakage):.2f} | "
                    f"{MIN_FILM.display(s.min_film):.3f} | {s.max_eccentricity_ratio:.3f} | "
                    f"({e[0] / c:+.3f}, {e[1] / c:+.3f}) | {s.oil_to_cylinder * 1e9:.5f} | "
                    f"{s.oil_from_crankcase * 1e9:.5f} | {time.perf_counter() - t0:.0f} |",
                    flush=True,
                )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("what", choices=["remap", "bore_film"])
    ap.add_argument("--crankcase", default="1,0.5,0.2", metavar="F,F,...")
    ap.add_argument("--wet", default="0", metavar="W,W,...", help="start film on the bore (C)")
    ap.add_argument("--grid", default="24x8", metavar="NxM,...")
    ap.add_argument("--cycles", type=int, default=2000)
    ap.add_argument("--base", type=Path, help="case file to start from (default: the default case)")
    ap.add_argument("--transport", default="upwind", help="numerics.content_transport")
    args = ap.parse_args()
    if args.what == "remap":
        remap()
    else:
        bore_film(
            [float(v) for v in args.crankcase.split(",")],
            [float(v) for v in args.wet.split(",")],
            args.grid.split(","),
            args.cycles,
            (Case() if args.base is None else Case.from_toml(args.base)).replace(
                {"numerics.content_transport": args.transport}
            ),
        )


if __name__ == "__main__":
    main()
