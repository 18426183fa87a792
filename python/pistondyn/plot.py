"""Figures of a settled orbit and of sweeps, as matplotlib ``Figure`` objects.

The functions build figures without pyplot (no GUI backend needed); save them with
``fig.savefig(path)``. Axes are in engineering units: crank angle in degrees, eccentricity
over the clearance, forces in N, moments in N·mm, pressures in kPa, lengths in mm, the
summary figures in the units of :data:`pistondyn.units.SUMMARY`. Legends sit beside the
axes, never over the curves.
"""

from __future__ import annotations

import contextlib
import math
import numbers
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from pistondyn import units
from pistondyn.case import Case
from pistondyn.result import BoreFilmHistory, Result, Summary, WearMap

Array = npt.NDArray[np.float64]


def _deg(r: Result) -> Array:
    return np.asarray(np.degrees(r.crank_angle))


def _crank_axis(ax: Axes) -> None:
    ax.set_xlabel("crank angle from TDC (°)")
    ax.set_xlim(0, 360)
    ax.set_xticks(range(0, 361, 60))
    ax.grid(True, alpha=0.3)


def _mark_contact(r: Result, ax: Axes, label: bool = True) -> None:
    """Shade the crank-angle ranges with asperity contact."""
    spans: list[tuple[float, float]] = []
    for a, b in r.summary.contact_ranges:
        a_deg, b_deg = math.degrees(a), math.degrees(b)
        spans += [(a_deg, 360.0), (0.0, b_deg)] if b < a else [(a_deg, b_deg)]
    for i, (a_deg, b_deg) in enumerate(spans):
        ax.axvspan(
            a_deg,
            b_deg,
            color="tab:red",
            alpha=0.12,
            lw=0,
            label="asperity contact" if label and i == 0 else None,
        )


def _legend_beside(ax: Axes) -> None:
    """The legend to the right of the axes, outside the plotting area."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, fontsize="small")


def cycle_words(r: Result) -> str:
    """What the cycle shown is: ``"settled cycle"``, ``"last cycle, not settled"`` (or
    drifting), ``"settled cycle, grid-dependent verdict"``."""
    if r.status == "grid_dependent":
        own = "settled cycle" if r.converged else "last cycle, not settled"
        return f"{own}; grid-dependent verdict"
    if r.converged:
        return "settled cycle"
    return "last cycle, drifting: no settled state" if r.drifting else "last cycle, not settled"


def orbit_figure(r: Result) -> Figure:
    """Lateral eccentricity ``e/C`` at the crown, pin, boundary B and skirt bottom (Fig. 4):
    between the walls ``±C`` above, and zoomed to the orbit's own range below."""
    fig = Figure(figsize=(8, 7), layout="constrained")
    full, zoom = fig.subplots(2, 1, sharex=True)
    c = r.case.piston.clearance
    series = (
        (r.e_top, "crown"),
        (r.e_pin, "pin"),
        (r.e_boundary, "boundary B: lower end of\nthe wetted band (in the bore)"),
        (r.e_bottom, "skirt bottom"),
    )
    for i, ax in enumerate((full, zoom)):
        for values, label in series:
            ax.plot(_deg(r), values / c, label=label)
        _mark_contact(r, ax, label=i == 0)
        _crank_axis(ax)
    for wall in (1.0, -1.0):
        full.axhline(wall, color="k", lw=0.8, ls="--")
    full.set_ylim(-1.1, 1.1)
    full.set_ylabel("eccentricity e/C  (+ thrust side)")
    full.set_title(f"Piston orbit ({cycle_words(r)}) between the walls ±C")
    full.set_xlabel("")
    lo = min(float(np.min(v)) for v, _ in series) / c
    hi = max(float(np.max(v)) for v, _ in series) / c
    pad = 0.08 * max(hi - lo, 1e-6)
    zoom.set_ylim(lo - pad, hi + pad)
    zoom.set_ylabel("e/C (zoomed to the orbit)")
    _legend_beside(full)
    return fig


def _pair_figure(
    r: Result,
    series: tuple[tuple[Array, str], tuple[Array, str]],
    ylabel: str,
    title: str,
    extra: tuple[Array, str] | None = None,
) -> Figure:
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.add_subplot()
    (a, la), (b, lb) = series
    ax.plot(_deg(r), a, label=la)
    ax.plot(_deg(r), b, label=lb, ls="--")
    if extra is not None:
        ax.plot(_deg(r), extra[0], label=extra[1], ls=":", color="tab:red")
    _mark_contact(r, ax)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    _legend_beside(ax)
    _crank_axis(ax)
    return fig


def loads_figure(r: Result) -> Figure:
    """Rod side force ``T_x`` and film force ``F_h`` (Fig. 2); with asperity contact, the
    contact force ``F_c`` too and the crank angles in contact shaded."""
    series = ((r.side_force, "rod side force $T_x$"), (r.force, "film force $F_h$"))
    contact = bool(r.summary.contact_ranges)
    return _pair_figure(
        r,
        series,
        "lateral force (N, + thrust side)",
        "Side force balanced by the film" + (" and the asperities" if contact else ""),
        extra=(r.contact_force, "asperity contact force $F_c$") if contact else None,
    )


def moments_figure(r: Result) -> Figure:
    """Friction moment ``M_f`` and film moment ``M_h`` about the pin (Fig. 3)."""
    series = (
        (r.friction_moment * 1e3, "friction moment $M_f$"),
        (r.moment * 1e3, "film moment $M_h$"),
    )
    return _pair_figure(r, series, "moment about the pin (N·mm)", "Moments about the wrist pin")


def pressure_figure(r: Result) -> Figure:
    """Cylinder pressure over the cycle, with the suction (crankcase) pressure."""
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(_deg(r), r.cylinder_pressure / 1e3, label="cylinder pressure")
    ax.axhline(
        r.case.suction_pressure / 1e3,
        color="k",
        lw=0.8,
        ls=":",
        label="suction pressure (crankcase)",
    )
    ax.set_ylabel("pressure (kPa abs)")
    ax.set_title("Cylinder pressure")
    _legend_beside(ax)
    _crank_axis(ax)
    return fig


def film_step(r: Result, angle_deg: float | None = None) -> int:
    """The step shown by the film maps: nearest to ``angle_deg`` (° from TDC), or by
    default the step of peak ``|F_h|``, where the film carries the largest side load."""
    if angle_deg is None:
        return int(np.argmax(np.abs(r.force)))
    diff = np.mod(_deg(r) - float(angle_deg) + 180.0, 360.0) - 180.0
    return int(np.argmin(np.abs(diff)))


def film_at(r: Result, k: int) -> tuple[Array, Array, Array, Array]:
    """Film thickness and pressure over the skirt as solved in step ``k``
    (:meth:`Result.film_at`), closed around the ring.

    Returns ``(theta_deg, z_mm, h_um, p_kPa)``: ``theta_deg`` runs from 0 to 360 inclusive
    (the last column repeats the first), ``h`` and ``p`` are ``(n_theta + 1, n_z)``.
    """
    theta, z, h, p, _ = _film_maps(r, k)
    return theta, z, h, p


def _closed(values: Array) -> Array:
    """A ``(n_theta, n_z)`` field with its first row repeated (the ring closed at 360°)."""
    return np.vstack([values, values[:1]])


def _film_maps(r: Result, k: int) -> tuple[Array, Array, Array, Array, Array | None]:
    """:func:`film_at` and, for ``jfo``, the oil fraction θ (closed around the ring)."""
    film = r.film_at(k)
    theta = np.degrees(np.append(film["theta"], 2.0 * math.pi))
    content = film.get("content")
    return (
        theta,
        film["z"] * 1e3,
        _closed(film["film"]) * 1e6,
        _closed(film["pressure"]) / 1e3,
        None if content is None else _closed(content),
    )


def film_maps_figure(r: Result, k: int | None = None, angle_deg: float | None = None) -> Figure:
    """Film thickness, pressure and the pressure above the cavitation threshold over the
    skirt at step ``k``, or at the crank angle nearest ``angle_deg``, or by default at the
    crank angle of peak ``|F_h|``; for the mass-conserving film (``jfo``) a fourth map, the
    oil fraction θ of the gap (1 = full film, less = a cavity carrying that fraction).

    The threshold is the gas line ``p_g(z)`` of the Gümbel and Swift–Stieber models (falling
    linearly from the cylinder pressure at the crown to the suction pressure at the band's
    end, docs/theory.md, "Cavitation") or the constant cavity pressure (``jfo``, or
    ``numerics.cavitation_threshold = "cavity_pressure"``): what is above it is the film's
    own (hydrodynamic) pressure, which carries the side load."""
    chosen = k is not None or angle_deg is not None
    k = film_step(r, angle_deg) if k is None else k
    theta, z, h, p, content = _film_maps(r, k)
    if r.case.numerics.constant_threshold:
        ref = np.full_like(z, r.case.cavity_pressure / 1e3)
        ref_label = "pressure above the cavity pressure (kPa)"
    else:
        p_top, p_bottom = r.cylinder_pressure[k] / 1e3, r.case.suction_pressure / 1e3
        ref = p_top + (p_bottom - p_top) * z / z[-1]
        ref_label = "pressure above the gas line (kPa)"
    panels = 3 if content is None else 4
    fig = Figure(figsize=(5 * panels, 4.2), layout="constrained")
    why = "" if chosen else " (peak film force)"
    fig.suptitle(
        f"Film at crank angle {math.degrees(r.crank_angle[k]):.0f}°{why}: "
        f"F_h = {r.force[k]:.1f} N, sliding speed {r.velocity[k]:.2f} m/s"
    )
    maps = [
        (h, "film thickness (µm)", "viridis"),
        (p, "pressure (kPa abs)", "viridis"),
        (p - ref[None, :], ref_label, "magma"),
    ]
    if content is not None:
        maps.append((content, "oil fraction θ of the gap (1 = full film)", "Blues"))
    for ax_i, (values, label, cmap) in enumerate(maps):
        ax = fig.add_subplot(1, panels, ax_i + 1)
        v0 = float(values.flat[0])
        levels: Any = 20
        if cmap == "Blues":
            # The oil fraction on its whole range 0–1, whatever the map's own: a film
            # cavitated to 0.997 must not look empty. The range it spans is in the title.
            levels = np.linspace(0.0, 1.0 + 1e-12, 21)
            lo, hi = float(np.min(values)), float(np.max(values))
            ax.set_title(f"oil fraction θ here {lo:.4g}–{hi:.4g}", fontsize="medium")
        elif float(np.ptp(values)) <= 1e-12 * max(1.0, abs(v0)):
            levels = [v0 - 1e-6 * max(1.0, abs(v0)), v0 + 1e-6 * max(1.0, abs(v0))]
        cs = ax.contourf(theta, z, values.T, levels=levels, cmap=cmap)
        fig.colorbar(cs, ax=ax, label=label)
        ax.set_xlabel("angle from thrust side θ (°)")
        ax.set_xlim(0, 360)
        ax.set_xticks(range(0, 361, 90))
        ax.set_ylabel("distance below the crown z (mm)")
        ax.invert_yaxis()
    return fig


def case_label(changes: Mapping[str, Any]) -> str:
    """``"radial clearance C 3 µm, dynamic viscosity μ 5 mPa·s"``: varied case fields
    (dotted names, SI values) in engineering units; text values as they are."""
    parts = []
    for name, value in changes.items():
        try:
            doc, unit = Case.describe(name)
        except (KeyError, ValueError):
            parts.append(f"{name} = {value}")
            continue
        short = doc.split(":")[0].split(" (")[0]
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            parts.append(f"{short} {value}")
            continue
        factor, shown = units.engineering(unit, [float(value)])
        unit_text = "" if shown in ("", "-") else f" {shown}"
        parts.append(f"{short} {float(value) * factor:.4g}{unit_text}")
    return ", ".join(parts)


def pin_orbits_figure(
    results: Sequence[tuple[str | Mapping[str, Any], Result]], title: str = ""
) -> Figure:
    """Pin orbits ``e_pin/C`` of several cases overlaid (paper Figs. 5–8). Each label is a
    text, or the case's varied fields (dotted name → SI value), shown with their units
    (:func:`case_label`)."""
    fig = Figure(figsize=(9, 4.5), layout="constrained")
    ax = fig.add_subplot()
    for label, r in results:
        text = label if isinstance(label, str) else case_label(label)
        ax.plot(_deg(r), r.e_pin / r.case.piston.clearance, label=text)
    ax.set_ylabel("pin eccentricity e/C  (+ thrust side)")
    ax.set_title(title or "Pin orbits")
    _legend_beside(ax)
    _crank_axis(ax)
    return fig


def trend_figure(
    field: str, values: Sequence[Any], summaries: Sequence[Summary], title: str = ""
) -> Figure:
    """Friction power, oil leakage and minimum film against a varied case field.

    ``values`` are the field's SI values; the axis shows them in engineering scale of the
    field's unit (clearance in µm, viscosity in mPa·s, lengths in mm).
    """
    doc, unit = Case.describe(field)
    factor, xlabel = units.field_axis_label(doc, unit, [float(v) for v in values])
    x = np.asarray(values, dtype=float) * factor
    fig = Figure(figsize=(7, 8), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    for ax, q, marker in zip(
        axes, (units.FRICTION_POWER, units.OIL_LEAKAGE, units.MIN_FILM), "os^", strict=True
    ):
        y = [q.display(float(getattr(s, q.name))) for s in summaries]
        ax.plot(x, y, marker + "-")
        ax.set_ylabel(f"{q.label} ({q.unit})")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel(xlabel)
    axes[0].set_title(title or f"Power, leakage and minimum film against {doc}")
    return fig


def map_grid(frame: Any, fields: Sequence[str], column: str) -> tuple[Array, Array, Array]:
    """``(x, y, values)`` of a numeric ``column`` of a two-field map (a
    :func:`pistondyn.stability_map` frame): the sorted distinct values of ``fields[0]``
    (``x``) and ``fields[1]`` (``y``), and ``values`` of shape ``(len(y), len(x))`` (nan
    where a point has no row or no number)."""
    x = np.array(sorted({float(v) for v in frame[fields[0]]}))
    y = np.array(sorted({float(v) for v in frame[fields[1]]}))
    values = np.full((len(y), len(x)), np.nan)
    for _, row in frame.iterrows():
        i = int(np.searchsorted(y, float(row[fields[1]])))
        j = int(np.searchsorted(x, float(row[fields[0]])))
        with contextlib.suppress(TypeError, ValueError):
            values[i, j] = float(row[column])
    return x, y, values


STATUS_MARKS = {
    "drifting": ("X", "tab:red", "drifting: no settled state (µm/cycle shown)"),
    "not_settled": ("o", "0.4", "not settled within numerics.max_cycles"),
    "failed": ("x", "k", "failed (wall contact or no convergence)"),
}
"""How :func:`stability_map_figure` marks a point by its own verdict when it has no settled
state: marker, colour, legend text. A grid-dependent verdict (``status``) is ringed too."""


def stability_map_figure(frame: Any, fields: Sequence[str], title: str = "") -> Figure:
    """The stability map over two case fields (a :func:`pistondyn.stability_map` frame):
    one cell per point of the grid (equal cells, ticks at the fields' values in
    engineering units), a settled point's cell coloured by the dominant cycle-map
    multiplier ``|μ|max`` (< 1: stable; the nearer 1, the slower a disturbance decays) and
    labelled with it (a black triangle where that orbit is in asperity contact: settled on
    the wall, not off it); a drifting point's cell hatched red with its drift rate (µm per
    cycle), a point not settled within ``numerics.max_cycles`` or failed grey with its
    marker; a grid-dependent verdict ringed. Contours of friction power (W, dashed) and
    minimum film (µm, solid) run over the settled cells, drawn in the cells' index
    coordinates (linear between neighbouring points)."""
    from matplotlib.patches import Rectangle

    fx, fy = str(fields[0]), str(fields[1])
    x, y, mu = map_grid(frame, (fx, fy), "mu_max")
    _, _, power = map_grid(frame, (fx, fy), units.FRICTION_POWER.si_key)
    _, _, film = map_grid(frame, (fx, fy), units.MIN_FILM.si_key)
    _, _, settled = map_grid(frame, (fx, fy), "settled")
    kx, label_x = _map_axis(fx, x)
    ky, label_y = _map_axis(fy, y)
    ix, iy = np.arange(len(x), dtype=float), np.arange(len(y), dtype=float)
    fig = Figure(figsize=(9.5, 5.5), layout="constrained")
    ax = fig.add_subplot()
    shown = np.where(settled == 1.0, mu, np.nan)
    finite = shown[np.isfinite(shown)]
    lo = float(np.min(finite)) if finite.size else 0.0
    mesh = ax.pcolormesh(
        np.arange(len(x) + 1) - 0.5,
        np.arange(len(y) + 1) - 0.5,
        np.ma.masked_invalid(shown),
        cmap="viridis",
        vmin=min(lo, 0.999),
        vmax=1.0,
        shading="flat",
    )
    fig.colorbar(mesh, ax=ax, label="dominant cycle-map multiplier |μ|max (settled)")
    for i, j in zip(*np.nonzero(np.isfinite(shown)), strict=True):
        ax.annotate(
            f"{shown[i, j]:.4f}",
            (ix[j], iy[i] + 0.3),
            ha="center",
            va="center",
            fontsize=7,
            color="w" if shown[i, j] < 0.5 * (lo + 1.0) else "k",
        )
    verdicts = frame["verdict"] if "verdict" in frame else frame["status"]

    def cell(row: Any) -> tuple[float, float]:
        return (
            float(np.searchsorted(x, float(row[fx]))),
            float(np.searchsorted(y, float(row[fy]))),
        )

    for status, (marker, colour, text) in STATUS_MARKS.items():
        rows = frame[verdicts == status]
        if not len(rows):
            continue
        at = [cell(row) for _, row in rows.iterrows()]
        for a, b in at:
            ax.add_patch(
                Rectangle(
                    (a - 0.5, b - 0.5),
                    1.0,
                    1.0,
                    facecolor="mistyrose" if status == "drifting" else "0.9",
                    hatch="//" if status == "drifting" else None,
                    edgecolor=colour if status == "drifting" else "0.7",
                    lw=0.0,
                    zorder=1,
                )
            )
        px, py = [a for a, _ in at], [b for _, b in at]
        ax.scatter(px, py, marker=marker, s=70, color=colour, label=text, zorder=3)
        if status == "drifting":
            for a, b, rate in zip(px, py, rows["drift_rate_m_per_cycle"], strict=True):
                if _finite_number(rate):
                    ax.annotate(
                        f"{float(rate) * 1e6:.2g} µm/cycle",
                        (a, b),
                        xytext=(0, -11),
                        textcoords="offset points",
                        ha="center",
                        va="top",
                        fontsize=7,
                        color=colour,
                        zorder=4,
                    )
    if "contact" in frame:
        touching = frame[
            (frame["settled"] == True)  # noqa: E712 - a column read back from CSV
            & frame["contact"].fillna("").astype(str).str.len().gt(0)
            & (frame["contact"].fillna("").astype(str) != "none")
        ]
        if len(touching):
            at = [cell(row) for _, row in touching.iterrows()]
            ax.scatter(
                [a for a, _ in at],
                [b for _, b in at],
                marker="^",
                s=60,
                color="k",
                zorder=3,
                label="settled in asperity contact (on the wall)",
            )
    doubtful = frame[frame["status"] == "grid_dependent"]
    if len(doubtful):
        at = [cell(row) for _, row in doubtful.iterrows()]
        ax.scatter(
            [a for a, _ in at],
            [b for _, b in at],
            marker="s",
            s=420,
            facecolors="none",
            edgecolors="tab:orange",
            linewidths=1.6,
            zorder=4,
            label="grid-dependent verdict (numerics.verdict_check)",
        )
    for values, factor, colour, style, name in (
        (power, 1.0, "w", "--", "friction power (W)"),
        (film, 1e6, "tab:red", "-", "minimum film (µm)"),
    ):
        grid = np.where(settled == 1.0, values * factor, np.nan)
        if len(ix) >= 2 and len(iy) >= 2 and int(np.isfinite(grid).sum()) >= 4:
            cs = ax.contour(
                ix,
                iy,
                np.ma.masked_invalid(grid),
                levels=6,
                colors=colour,
                linewidths=0.9,
                linestyles=style,
                zorder=2,
            )
            ax.clabel(cs, fontsize=7, fmt="%.3g")
            ax.plot([], [], ls=style, color="0.5" if colour == "w" else colour, label=name)
    ax.set_xticks(ix, [f"{v * kx:.4g}" for v in x])
    ax.set_yticks(iy, [f"{v * ky:.4g}" for v in y])
    ax.set_xlim(-0.5, len(x) - 0.5)
    ax.set_ylim(-0.5, len(y) - 0.5)
    ax.set_xlabel(label_x)
    ax.set_ylabel(label_y)
    ax.set_title(title or "Stability map: |μ|max of the settled orbit")
    if ax.get_legend_handles_labels()[0]:
        _legend_beside(ax)
    return fig


def _map_axis(name: str, values: Array) -> tuple[float, str]:
    """A map axis: ``(factor, label)``, the dotted field and its engineering unit
    (``"skirt.barrel_height (µm)"``); the field's doc is often too long for an axis."""
    _, unit = Case.describe(name)
    factor, shown = units.engineering(unit, [float(v) for v in values])
    return factor, name if shown in ("", "-") else f"{name} ({shown})"


def _finite_number(v: Any) -> bool:
    try:
        return math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def wear_map_figure(r: Result, wear: WearMap | None = None) -> Figure:
    """Where on the skirt the cycle's Archard wear load falls (:meth:`Result.wear_map`, or
    ``wear`` when already computed): ``∫ p_c |U| dt`` per unit skirt area over the cycle
    (N/m per cycle, engineering-scaled) over the angle from the thrust side and the distance
    below the crown, one cell per film node; the title gives the cycle's total
    (:attr:`Summary.wear_load`) and the peak's place. A cycle without contact shows an
    empty map and says so."""
    wm = r.wear_map() if wear is None else wear
    # The thrust side (θ = 0) in the middle, from −180° to 180° (the anti-thrust side at
    # both edges): a patch around the thrust axis stays in one piece.
    n = len(wm.theta)
    shift = n // 2
    theta = np.degrees(np.roll(wm.theta, shift))
    theta[:shift] -= 360.0
    load = np.roll(wm.load, shift, axis=0)
    # The anti-thrust cell at both edges (θ = −180° is +180°), each showing its half.
    theta = np.append(theta, 180.0)
    load = np.vstack([load, load[:1]])
    z_mm = wm.z * 1e3
    # Cell edges halfway between nodes (the band's two ends at its end nodes).
    dth = 360.0 / n
    t_edges = np.append(theta - 0.5 * dth, theta[-1] + 0.5 * dth)
    z_mid = 0.5 * (z_mm[1:] + z_mm[:-1])
    z_edges = np.concatenate([[z_mm[0]], z_mid, [z_mm[-1]]])
    peak = float(np.max(wm.load))
    # Engineering scale of N/m (not one of units.engineering's prefixable units).
    scale, prefix = 1.0, ""
    if peak > 0:
        exp = min(max(3 * math.floor(math.log10(peak) / 3 + 1e-9), -9), 9)
        scale = 10.0 ** (-exp)
        prefix = {-9: "n", -6: "µ", -3: "m", 0: "", 3: "k", 6: "M", 9: "G"}[exp]
    fig = Figure(figsize=(8.4, 4.6), layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    mesh = ax.pcolormesh(
        t_edges, z_edges, (load * scale).T, cmap="inferno", shading="flat", vmin=0.0
    )
    fig.colorbar(mesh, ax=ax, label=f"wear load per unit area ∫ p_c |U| dt ({prefix}N/m per cycle)")
    ax.set_xlabel("angle from the thrust side θ (°)")
    ax.set_xticks([-180, -90, 0, 90, 180])
    ax.set_xticklabels(["−180\nanti-thrust", "−90", "0\nthrust", "90", "180\nanti-thrust"])
    ax.set_xlim(-180.0, 180.0)
    ax.set_ylabel("distance below the crown z (mm)")
    ax.set_ylim(z_edges[-1], z_edges[0])
    total = units.BY_NAME["wear_load"]
    if peak > 0:
        _, t_pk, z_pk = wm.peak()
        where = (
            f"peak {peak * scale:.3g} {prefix}N/m at θ = {math.degrees(t_pk):.0f}°, "
            f"z = {z_pk * 1e3:.1f} mm"
        )
    else:
        where = "no asperity contact over the cycle"
    ax.set_title(
        f"Archard wear over the skirt ({cycle_words(r)}): {total.format(r.summary.wear_load)} "
        f"per cycle\n{where}",
        fontsize="medium",
    )
    return fig


def bore_film_figure(r: Result, history: BoreFilmHistory | None = None) -> Figure:
    """The oil film on the bore over the cycle (``oil.supply = "bore_film"``;
    :meth:`Result.bore_film_history`, or ``history`` when already computed): two space–time
    maps, crank angle × bore position from the crown's TDC position (head end at the top),
    of the film thickness (µm) on the thrust side (θ = 0) and the anti-thrust side (θ = π),
    one cell per step and bore cell, with the span the skirt's band covers outlined (the
    crown and the band's lower end); below them the fill fractions fed at the crown and at
    the band's lower end (``supply_crown``, ``supply_lower``) and the oil carried into the
    cylinder since TDC (mm³, the cycle's total :attr:`Summary.oil_to_cylinder` in the
    legend). The ridges pushed ahead of the ends are oil volumes, not films: not drawn.
    Under the skirt the maps are bare where the skirt's ends swept the bore (docs/theory.md,
    "The bore film as a result")."""
    h = r.bore_film_history() if history is None else history
    deg = np.degrees(h.crank_angle)
    step = 360.0 / len(deg)
    # Sample k is the bore after step k: drawn over the step, from (k) Δφ to (k + 1) Δφ.
    t_edges = np.append(deg - step, deg[-1])
    x_edges = h.edges * 1e3
    top = float(max(np.max(h.thrust), np.max(h.anti_thrust))) * 1e6
    fig = Figure(figsize=(9.5, 10.5), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True, height_ratios=(1.0, 1.0, 0.8))
    mesh = None
    for ax, film, side in (
        (axes[0], h.thrust, "thrust side (θ = 0°)"),
        (axes[1], h.anti_thrust, "anti-thrust side (θ = 180°)"),
    ):
        mesh = ax.pcolormesh(
            t_edges,
            x_edges,
            (film * 1e6).T,
            cmap="viridis",
            shading="flat",
            vmin=0.0,
            vmax=max(top, 1e-9),
        )
        for edge, style in ((h.crown, "-"), (h.lower, "--")):
            ax.stairs(edge * 1e3, t_edges, baseline=None, color="w", lw=1.4, ls=style)
        ax.set_ylim(x_edges[-1], x_edges[0])
        ax.set_ylabel("bore position from the\ncrown's TDC position (mm)")
        ax.set_title(f"Oil film on the bore, {side}", fontsize="medium")
        ax.set_xlim(0, 360)
    assert mesh is not None
    fig.colorbar(mesh, ax=list(axes[:2]), label="film on the bore (µm)")
    sup = axes[2]
    sup.plot(deg, r.supply_crown, label="fill fraction at the crown")
    sup.plot(deg, r.supply_lower, ls="--", label="fill fraction at the band's lower end")
    sup.set_ylim(-0.05, 1.05)
    sup.set_ylabel("fill fraction fed (-)")
    dt = 1.0 / (r.case.operating.speed * len(deg))
    carried = np.cumsum(np.nan_to_num(r.cylinder_oil_flow)) * dt * 1e9
    oil = sup.twinx()
    oil.plot(
        deg,
        carried,
        color="tab:red",
        ls=":",
        label=f"oil into the cylinder since TDC (mm³; "
        f"{r.summary.oil_to_cylinder * 1e9:.3g} mm³ per cycle)",
    )
    oil.set_ylabel("oil into the cylinder (mm³)", color="tab:red")
    oil.set_ylim(bottom=0.0, top=max(float(carried[-1]), 1e-9) * 1.1)
    lines = sup.get_legend_handles_labels()
    more = oil.get_legend_handles_labels()
    sup.legend(
        lines[0] + more[0],
        lines[1] + more[1],
        loc="upper center",
        bbox_to_anchor=(0.5, -0.22),
        ncol=2,
        fontsize="small",
    )
    _crank_axis(sup)
    fig.suptitle(
        f"The oil supply from the bore ({cycle_words(r)})\nthe skirt covers the bore "
        "between the crown (solid white) and the band's lower end (dashed white)"
    )
    return fig
