"""The cycle map's drift over the clearance, per cavitation model: where the orbit goes.

For each start-of-cycle state ``x = (e_t, e_b)`` on a grid inside the clearance, one cycle
lets the velocities (and, for ``jfo``, the oil content) settle from rest, then one cycle from
``x`` again gives the drift ``d(x) = P(x) − x``. A settled orbit is a zero of the drift; its
absence (every arrow pointing to a wall) means no settled state.

Usage: ``python benchmarks/drift_field.py [--grid N] [--models gumbel,reynolds,jfo]
[--out docs/img/drift_field.png] [FIELD=VALUE ...]`` (after ``make build``), e.g.
``oil.cavity_pressure=1.0e5``. Prints the drift at the centre and the largest drift per model.
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np
from matplotlib.figure import Figure

from pistondyn import Case, PistondynError
from pistondyn.simulate import CaseMap

JFO_FIELDS = ("oil.cavity_pressure", "oil.crown_fraction")


def cycle_map(changes: dict[str, object], model: str, threshold: str) -> CaseMap:
    """The cycle map of the baseline with ``changes`` under ``model``, the film alone (no
    asperity contact); the mass-conserving film's oil fields go to ``jfo`` only (and the
    cavity pressure to a constant ``threshold``)."""
    fields: dict[str, object] = {"numerics.cavitation": model, "contact.model": "none"}
    keep = dict(changes)
    if model != "jfo":
        fields["numerics.cavitation_threshold"] = threshold
        keep.pop("oil.crown_fraction", None)
        if threshold != "cavity_pressure":
            keep.pop("oil.cavity_pressure", None)
    elif keep.get("oil.crown_fraction", 1.0) != 1.0:
        fields["oil.supply"] = "fractions"
    return CaseMap(Case().replace({**keep, **fields}))


def drift(cm: CaseMap, x: tuple[float, float]) -> np.ndarray:
    """``P(x) − x`` (m) after one relaxing cycle from rest at ``x`` (flooded), the second
    with the first's end rates and oil content; NaN if a cycle hits the wall."""
    try:
        first = cm((x[0], x[1], 0.0, 0.0))
        second = cm((x[0], x[1], first.end[2], first.end[3]), (first, "end"))
    except PistondynError:
        return np.array([math.nan, math.nan])
    return np.array(second.end[:2]) - np.array(x)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=5, help="starts per axis (default 5)")
    ap.add_argument("--models", default="gumbel,reynolds,jfo")
    ap.add_argument("--threshold", default="gas_line", help="gumbel/reynolds threshold")
    ap.add_argument("--out", default="docs/img/drift_field.png")
    ap.add_argument("changes", nargs="*", help="case FIELD=VALUE overrides")
    args = ap.parse_args()
    changes: dict[str, object] = {}
    for item in args.changes:
        k, _, v = item.partition("=")
        try:
            changes[k] = int(v) if v.lstrip("-").isdigit() else float(v)
        except ValueError:
            changes[k] = v
    # The steppers are built per model below; the case is read for its parameters only, as
    # a mass-conserving one so that the oil's cavity and crown fields are accepted.
    plain = {k: v for k, v in changes.items() if k not in JFO_FIELDS}
    c = Case().replace(plain).piston.clearance
    axis = np.linspace(-0.6, 0.6, args.grid) * c
    models = args.models.split(",")
    fig = Figure(figsize=(4.2 * len(models), 4.2), layout="constrained")
    print(f"# drift per cycle (C), grid {args.grid}x{args.grid}, {changes or 'baseline'}")
    for m_i, model in enumerate(models):
        cm = cycle_map(changes, model, args.threshold)
        field = np.full((args.grid, args.grid, 2), math.nan)
        for a, et in enumerate(axis):
            for b, eb in enumerate(axis):
                field[a, b] = drift(cm, (float(et), float(eb)))
        centre = drift(cm, (0.0, 0.0)) / c
        big = float(np.nanmax(np.hypot(field[..., 0], field[..., 1]))) / c
        print(
            f"{model:9s} centre ({centre[0]:+.2e}, {centre[1]:+.2e}) C/cycle, "
            f"largest |d| {big:.2e} C/cycle"
        )
        sys.stdout.flush()
        ax = fig.add_subplot(1, len(models), m_i + 1)
        et, eb = np.meshgrid(axis / c, axis / c, indexing="ij")
        ax.quiver(et, eb, field[..., 0] / c, field[..., 1] / c, angles="xy", color="C0")
        ax.axhline(0, color="k", lw=0.5)
        ax.axvline(0, color="k", lw=0.5)
        ax.set_title(f"{model}: drift per cycle")
        ax.set_xlabel("crown e_t/C at cycle start")
        ax.set_ylabel("skirt bottom e_b/C at cycle start")
        ax.set_aspect("equal")
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
