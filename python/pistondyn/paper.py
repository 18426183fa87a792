"""Reproduce Kim (2003): Table 2 and Figs. 2–9, written to ``report.md`` with figures.

Kim, T.-J., *Numerical Analysis of the Piston Secondary Dynamics in Reciprocating
Compressors*, KSME International Journal 17(3), 2003. The paper's Table 2 values are
quoted below; every study runs through :func:`pistondyn.sweep.sweep`, so an interrupted
``pistondyn paper`` resumes where it stopped.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pistondyn import plot
from pistondyn.case import Case
from pistondyn.simulate import Result
from pistondyn.sweep import load_results, sweep

# (viscosity mPa·s, clearance µm) → (power W, leakage cm³/h, minimum film µm), paper Table 2.
# The 2 µm leakage (8.460) breaks the paper's own C³/μ trend: likely a misprint of 0.846.
TABLE2: dict[tuple[float, float], tuple[float, float, float]] = {
    (5, 2): (14.115, 8.460, 1.661),
    (5, 3): (10.414, 3.412, 2.063),
    (5, 4): (8.393, 8.701, 2.739),
    (5, 5): (7.744, 17.571, 3.145),
    (4, 4): (7.768, 11.372, 2.479),
    (7, 4): (10.948, 5.713, 2.710),
    (10, 4): (14.286, 3.440, 3.123),
    (15, 4): (20.764, 2.091, 3.505),
}

STUDIES: dict[str, tuple[str, str, list[float], float, str]] = {
    # name: (field, label, values in display units, display → SI factor, figure title)
    "clearance": ("piston.clearance", "C (µm)", [2, 3, 4, 5], 1e-6, "Fig. 5: radial clearance"),
    "viscosity": ("oil.viscosity", "μ (mPa·s)", [4, 5, 7, 10, 15], 1e-3, "Fig. 6: oil viscosity"),
    "pin": ("piston.pin_z", "pin below crown (mm)", [8, 9.2, 11, 13], 1e-3, "Fig. 7: pin location"),
    "bore": ("bore.length", "bore length (mm)", [25, 28.85, 32, 37], 1e-3, "Fig. 8: bore length"),
}


def _save(fig: Any, path: Path) -> str:
    fig.savefig(path, dpi=110)
    return path.name


def reproduce(out: Path, jobs: int | None = None, quick: bool = False) -> Path:
    """Run every study into ``out`` and write ``out/report.md``; returns its path."""
    out.mkdir(parents=True, exist_ok=True)
    base = Case()
    if quick:
        base = base.replace({"numerics.n_theta": 24, "numerics.n_z": 8})
    n = base.numerics
    lines = [
        "# Kim (2003) reproduced with pistondyn",
        "",
        f"Grid {n.n_theta}×{n.n_z}, {n.steps_per_cycle} steps per cycle, cavitation "
        f"'{n.cavitation}', settled to {n.periodic_tol:g}·C from a centred start.",
        "",
    ]

    # Table 2.
    keys = list(TABLE2)
    t2 = sweep(
        base,
        {
            "oil.viscosity": [k[0] * 1e-3 for k in keys],
            "piston.clearance": [k[1] * 1e-6 for k in keys],
        },
        zip=True,
        jobs=jobs,
        out=out / "table2",
    )
    lines += [
        "## Table 2",
        "",
        "| μ (mPa·s) | C (µm) | power W: paper | ours | leakage cm³/h: paper | ours | "
        "h_min µm: paper | ours |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for (mu, c), (_, row) in zip(keys, t2.iterrows(), strict=True):
        p, q, h = TABLE2[(mu, c)]
        if row["status"] != "ok":
            lines.append(f"| {mu:g} | {c:g} | {p} | failed: {row['error']} | {q} | | {h} | |")
            continue
        lines.append(
            f"| {mu:g} | {c:g} | {p:.3f} | {row['friction_power_W']:.3f} | {q:.3f} | "
            f"{row['oil_leakage_cm3_h']:.3f} | {h:.3f} | {row['min_film_um']:.3f} |"
        )
    lines += [
        "",
        "See the project's `docs/validation.md` for why leakage is about half the paper's and "
        "where the minimum film differs.",
        "",
    ]

    # Figs. 2–4: the baseline.
    t2_results = load_results(out / "table2", t2)
    baseline = next(
        (r for (mu, c), r in zip(keys, t2_results, strict=True) if (mu, c) == (5, 4)), None
    )
    if isinstance(baseline, Result):
        lines += ["## Baseline (Figs. 2–4)", ""]
        for name, fig, caption in (
            ("fig2_side_force.png", plot.loads_figure(baseline), "Fig. 2: T_x balanced by F_h"),
            ("fig3_moments.png", plot.moments_figure(baseline), "Fig. 3: M_f and M_h"),
            ("fig4_orbit.png", plot.orbit_figure(baseline), "Fig. 4: orbits"),
        ):
            lines += [f"![{caption}]({_save(fig, out / name)})", ""]

    # Figs. 5–9: the design studies.
    lines += ["## Design studies (Figs. 5–9)", ""]
    for key, (field, label, values, factor, title) in STUDIES.items():
        frame = sweep(base, {field: [v * factor for v in values]}, jobs=jobs, out=out / key)
        results = load_results(out / key, frame)
        ok = [
            (f"{label} = {v:g}", r) for v, r in zip(values, results, strict=True) if r is not None
        ]
        lines += [f"### {title}", "", f"| {label} | power W | leakage cm³/h | h_min µm | stable |"]
        lines.append("|---|---|---|---|---|")
        for v, (_, row) in zip(values, frame.iterrows(), strict=True):
            if row["status"] == "ok":
                lines.append(
                    f"| {v:g} | {row['friction_power_W']:.3f} | {row['oil_leakage_cm3_h']:.3f} | "
                    f"{row['min_film_um']:.3f} | {row['stable']} |"
                )
            else:
                lines.append(f"| {v:g} | failed: {row['error']} | | | |")
        lines.append("")
        if ok:
            name = _save(plot.pin_orbits_figure(ok, title), out / f"{key}_pin_orbits.png")
            lines += [f"![{title}]({name})", ""]
            xs = [v for v, r in zip(values, results, strict=True) if r is not None]
            power = [r.summary.friction_power for _, r in ok]
            leak = [r.summary.oil_leakage for _, r in ok]
            trend = plot.trend_figure(xs, power, leak, label, f"Fig. 9: power and leakage vs {key}")
            lines += [f"![trend]({_save(trend, out / f'{key}_trends.png')})", ""]
    report = out / "report.md"
    report.write_text("\n".join(lines) + "\n")
    return report
