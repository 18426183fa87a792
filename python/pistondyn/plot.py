"""Figures of a settled orbit and of sweeps, as matplotlib ``Figure`` objects.

The functions build figures without pyplot (no GUI backend needed); save them with
``fig.savefig(path)``. Axes are in engineering units: crank angle in degrees, eccentricity
over the clearance, forces in N, moments in N·mm, pressures in kPa or MPa, lengths in mm.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure

from pistondyn._core import FilmSolver
from pistondyn.simulate import Result

Array = npt.NDArray[np.float64]


def _deg(r: Result) -> Array:
    return np.asarray(np.degrees(r.crank_angle))


def _crank_axis(ax: object) -> None:
    ax.set_xlabel("crank angle from TDC (°)")  # type: ignore[attr-defined]
    ax.set_xlim(0, 360)  # type: ignore[attr-defined]
    ax.set_xticks(range(0, 361, 60))  # type: ignore[attr-defined]
    ax.grid(True, alpha=0.3)  # type: ignore[attr-defined]


def orbit_figure(r: Result) -> Figure:
    """Lateral eccentricity ``e/C`` at the crown, pin, boundary B and skirt bottom (Fig. 4)."""
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.add_subplot()
    c = r.case.piston.clearance
    for series, label in (
        (r.e_top, "crown"),
        (r.e_pin, "pin"),
        (r.e_boundary, "boundary B (band end)"),
        (r.e_bottom, "skirt bottom"),
    ):
        ax.plot(_deg(r), series / c, label=label)
    ax.axhline(1.0, color="k", lw=0.8, ls="--")
    ax.axhline(-1.0, color="k", lw=0.8, ls="--")
    ax.set_ylabel("eccentricity e/C  (+ thrust side)")
    ax.set_title("Piston orbit (settled cycle)")
    ax.legend(loc="best", fontsize="small")
    _crank_axis(ax)
    return fig


def _pair_figure(
    r: Result, series: tuple[tuple[Array, str], tuple[Array, str]], ylabel: str, title: str
) -> Figure:
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.add_subplot()
    (a, la), (b, lb) = series
    ax.plot(_deg(r), a, label=la)
    ax.plot(_deg(r), b, label=lb, ls="--")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(loc="best", fontsize="small")
    _crank_axis(ax)
    return fig


def loads_figure(r: Result) -> Figure:
    """Rod side force ``T_x`` and film force ``F_h`` (Fig. 2)."""
    series = ((r.side_force, "rod side force $T_x$"), (r.force, "film force $F_h$"))
    return _pair_figure(
        r, series, "lateral force (N, + thrust side)", "Side force balanced by the film"
    )


def moments_figure(r: Result) -> Figure:
    """Friction moment ``M_f`` and film moment ``M_h`` about the pin (Fig. 3)."""
    series = (
        (r.friction_moment * 1e3, "friction moment $M_f$"),
        (r.moment * 1e3, "film moment $M_h$"),
    )
    return _pair_figure(r, series, "moment about the pin (N·mm)", "Moments about the wrist pin")


def pressure_figure(r: Result) -> Figure:
    """Cylinder pressure over the cycle."""
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(_deg(r), r.cylinder_pressure / 1e3)
    ax.axhline(r.case.operating.suction_pressure / 1e3, color="k", lw=0.8, ls=":")
    ax.set_ylabel("cylinder pressure (kPa abs)")
    ax.set_title("Cylinder pressure")
    _crank_axis(ax)
    return fig


def film_at(r: Result, k: int) -> tuple[Array, Array, Array, Array]:
    """Film thickness and pressure over the skirt as solved in step ``k``.

    Returns ``(theta_deg, z_mm, h_um, p_kPa)``; ``h`` and ``p`` are ``(n_theta, n_z)``.
    The step held the positions of its start, ``e_k − v_k Δt``, with velocities ``v_k``.
    """
    case = r.case
    n = case.numerics
    p = case.piston
    dt = 1.0 / (case.operating.speed * len(r.crank_angle))
    e_t = float(r.e_top[k] - r.v_top[k] * dt)
    e_b = float(r.e_bottom[k] - r.v_bottom[k] * dt)
    z1 = float(r.band_end[k])
    sol = FilmSolver(n.n_theta, n.n_z, n.cavitation).solve(
        radius=p.radius,
        clearance=p.clearance,
        viscosity=case.oil.viscosity,
        piston_length=p.length,
        band_end=z1,
        pin_z=p.pin_z,
        e_top=e_t,
        e_bottom=e_b,
        de_top=float(r.v_top[k]),
        de_bottom=float(r.v_bottom[k]),
        sliding_speed=float(r.velocity[k]),
        p_top=float(r.cylinder_pressure[k]),
        p_bottom=case.operating.suction_pressure,
        return_pressure=True,
    )
    assert sol.pressure is not None
    theta = np.arange(n.n_theta) * 360.0 / n.n_theta
    z = np.linspace(0.0, z1, n.n_z)
    e = e_t + (e_b - e_t) * z / p.length
    h = p.clearance - np.cos(np.radians(theta))[:, None] * e[None, :]
    return theta, z * 1e3, h * 1e6, sol.pressure / 1e3


def film_maps_figure(r: Result, k: int | None = None) -> Figure:
    """Film thickness and pressure maps over the skirt at the crank angle of minimum film
    (or at step ``k``)."""
    k = int(np.argmin(r.min_film)) if k is None else k
    theta, z, h, p = film_at(r, k)
    fig = Figure(figsize=(10, 4.2), layout="constrained")
    fig.suptitle(f"Film at crank angle {math.degrees(r.crank_angle[k]):.0f}°")
    for ax_i, (field, label) in enumerate(((h, "film thickness (µm)"), (p, "pressure (kPa abs)"))):
        ax = fig.add_subplot(1, 2, ax_i + 1)
        cs = ax.contourf(theta, z, field.T, levels=20, cmap="viridis")
        fig.colorbar(cs, ax=ax, label=label)
        ax.set_xlabel("angle from thrust side θ (°)")
        ax.set_ylabel("distance below the crown z (mm)")
        ax.invert_yaxis()
    return fig


def pin_orbits_figure(results: Sequence[tuple[str, Result]], title: str = "") -> Figure:
    """Pin orbits ``e_pin/C`` of several cases overlaid (paper Figs. 5–8)."""
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.add_subplot()
    for label, r in results:
        ax.plot(_deg(r), r.e_pin / r.case.piston.clearance, label=label)
    ax.set_ylabel("pin eccentricity e/C  (+ thrust side)")
    ax.set_title(title or "Pin orbits")
    ax.legend(loc="best", fontsize="small")
    _crank_axis(ax)
    return fig


def trend_figure(
    x: Sequence[float],
    power: Sequence[float],
    leakage: Sequence[float],
    xlabel: str,
    title: str = "",
) -> Figure:
    """Friction power (W) and oil leakage (cm³/h) against a varied parameter."""
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(x, power, "o-", color="C0")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("friction power (W)", color="C0")
    ax2 = ax.twinx()
    ax2.plot(x, np.asarray(leakage) * 3.6e9, "s--", color="C1")
    ax2.set_ylabel("oil leakage (cm³/h)", color="C1")
    ax.set_title(title or "Power and leakage")
    ax.grid(True, alpha=0.3)
    return fig
