"""The per-step series, declared once: name, unit, ``cycle.csv`` column, meaning and where
each comes from.

:class:`~pistondyn.result.Result` has one array field per kept series (checked when
:mod:`pistondyn.result` is imported); its DataFrame and ``cycle.csv`` columns, its file
(:meth:`~pistondyn.result.Result.save`/``load``), the series the cycle map reads from the
kernel (:data:`KERNEL`) and :func:`markdown` (the table of the docs) all derive from
:data:`SERIES`. A new per-step output of the kernel is one row here and one field of
``Result`` (and the kernel's record). Sample ``k`` is the end of crank step ``k``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

__all__ = ["KEPT", "KERNEL", "LATER", "SERIES", "Series", "columns", "markdown"]

Source = Literal["kernel", "drive", "derived"]


@dataclass(frozen=True)
class Series:
    """One per-step series."""

    name: str
    """The ``Result`` field (for ``source = "kernel"`` also the kernel's record name)."""
    unit: str
    """SI unit (``-``: a number)."""
    column: str
    """The ``cycle.csv``/DataFrame column (the unit in its name)."""
    doc: str
    """What it is, in a line."""
    source: Source = "kernel"
    """``kernel``: the stepper's record; ``drive``: the crank's motion and the cylinder
    pressure; ``derived``: computed from those when the result is built."""
    later: bool = False
    """Added after the first file format: a file without it reads it back as nan."""
    kept: bool = True
    """A field of ``Result`` (``False``: a kernel diagnostic the result does not keep)."""


def _k(name: str, unit: str, column: str, doc: str, later: bool = False) -> Series:
    return Series(name, unit, column, doc, "kernel", later)


SERIES: tuple[Series, ...] = (
    Series("crank_angle", "rad", "crank_angle_rad", "crank angle from TDC", "drive"),
    Series("displacement", "m", "displacement_m", "piston displacement from TDC", "drive"),
    Series("velocity", "m/s", "sliding_speed_m_s", "sliding speed U", "drive"),
    Series(
        "cylinder_pressure", "Pa", "cylinder_pressure_Pa", "cylinder pressure (absolute)", "drive"
    ),
    Series("band_end", "m", "band_end_m", "wetted band's lower end below the crown", "drive"),
    _k("side_force", "N", "side_force_T_x_N", "rod side force T_x at the pin"),
    _k("force", "N", "film_force_F_h_N", "film force F_h (+x)"),
    _k("moment", "N·m", "film_moment_M_h_N_m", "film moment M_h about the pin"),
    _k("friction_force", "N", "friction_force_F_f_N", "film friction force F_f (+z)"),
    _k("friction_moment", "N·m", "friction_moment_M_f_N_m", "friction moment M_f about the pin"),
    _k("e_top", "m", "e_crown_m", "lateral position of the crown"),
    Series("e_pin", "m", "e_pin_m", "lateral position at the pin", "derived"),
    Series("e_boundary", "m", "e_boundary_B_m", "lateral position at the band's end", "derived"),
    _k("e_bottom", "m", "e_skirt_bottom_m", "lateral position of the skirt bottom"),
    _k("v_top", "m/s", "v_crown_m_s", "lateral velocity of the crown"),
    _k("v_bottom", "m/s", "v_skirt_bottom_m_s", "lateral velocity of the skirt bottom"),
    _k("min_film", "m", "min_film_m", "minimum film thickness"),
    _k("flow_top", "m³/s", "flow_crown_vs_bore_m3_s", "flow through the crown, bore frame"),
    _k(
        "flow_bottom",
        "m³/s",
        "flow_band_end_vs_bore_m3_s",
        "flow through the band's end, bore frame",
    ),
    _k("leakage", "m³/s", "leakage_m3_s", "flow out through the band's end, relative to it"),
    _k("inflow", "m³/s", "inflow_m3_s", "flow in through the crown, relative to it"),
    _k("oil_volume", "m³", "oil_volume_m3", "oil in the band (jfo)", later=True),
    _k("mass_residual", "m³/s", "mass_residual_m3_s", "step's oil balance (jfo)", later=True),
    _k(
        "cavitation_violation",
        "-",
        "cavitation_violation",
        "distance of the step's split from complementarity (jfo)",
        later=True,
    ),
    _k("supply_crown", "-", "supply_crown", "mean oil fraction fed at the crown (jfo)", True),
    _k(
        "supply_lower",
        "-",
        "supply_band_end",
        "mean oil fraction fed at the band's lower end (jfo)",
        later=True,
    ),
    _k("bore_oil", "m³", "bore_oil_m3", "oil on the bore and ahead of the ends", later=True),
    _k(
        "cylinder_oil_flow",
        "m³/s",
        "cylinder_oil_flow_m3_s",
        "oil carried into the cylinder past the crown (bore_film)",
        later=True,
    ),
    _k(
        "crankcase_oil_flow",
        "m³/s",
        "crankcase_oil_flow_m3_s",
        "net oil supplied by the crankcase (bore_film)",
        later=True,
    ),
    _k("cavitated_fraction", "-", "cavitated_fraction", "area fraction cavitated", later=True),
    _k("contact_force", "N", "contact_force_F_c_N", "asperity force F_c (+x)", later=True),
    _k(
        "contact_moment",
        "N·m",
        "contact_moment_M_c_N_m",
        "asperity moment M_c about the pin",
        later=True,
    ),
    _k(
        "contact_normal_load",
        "N",
        "contact_normal_load_W_c_N",
        "total asperity normal load W_c",
        later=True,
    ),
    _k(
        "boundary_friction",
        "N",
        "boundary_friction_F_fc_N",
        "boundary (asperity) friction F_fc (+z)",
        later=True,
    ),
    _k(
        "boundary_friction_moment",
        "N·m",
        "boundary_friction_moment_M_fc_N_m",
        "boundary friction moment M_fc about the pin",
        later=True,
    ),
    Series("min_lambda", "-", "min_lambda", "min_film / σ", "derived", later=True),
    Series("film_friction_power", "W", "film_friction_power_W", "−F_f U", "derived", later=True),
    Series(
        "boundary_friction_power",
        "W",
        "boundary_friction_power_W",
        "−F_fc U",
        "derived",
        later=True,
    ),
    Series("friction_power", "W", "friction_power_W", "−(F_f + F_fc) U", "derived"),
    Series(
        "lateral_kinetic_energy",
        "J",
        "lateral_kinetic_energy_J",
        "½ m ẋ_g² + ½ I_g α̇²",
        "derived",
        later=True,
    ),
    Series(
        "film_lateral_power",
        "W",
        "film_lateral_power_W",
        "F_h ẋ_pin + (M_h + M_f) α̇",
        "derived",
        later=True,
    ),
    _k("newton_iterations", "-", "newton_iterations", "the step's Newton iterations"),
    Series("min_film_z", "m", "min_film_z_m", "where the film is thinnest", "kernel", kept=False),
    Series(
        "factorizations", "-", "factorizations", "the step's factorisations", "kernel", kept=False
    ),
    Series("residual", "-", "residual", "the step's final Newton residual", "kernel", kept=False),
)

KEPT: tuple[Series, ...] = tuple(s for s in SERIES if s.kept)
"""The series a :class:`~pistondyn.result.Result` keeps, in its field order."""
KERNEL: tuple[str, ...] = tuple(s.name for s in SERIES if s.source == "kernel")
"""The kernel's record fields (``_core.STEP_OUTPUTS``), every one."""
LATER: tuple[str, ...] = tuple(s.name for s in KEPT if s.later)
"""Kept series that results written before they existed lack (read back as nan)."""


def columns() -> tuple[tuple[str, str], ...]:
    """``(Result field, cycle.csv column)`` of every kept series, in order."""
    return tuple((s.name, s.column) for s in KEPT)


def markdown() -> str:
    """The kept series as a Markdown table (column, unit, meaning, source)."""
    rows = ["| column | unit | meaning | from |", "|---|---|---|---|"]
    rows += [f"| `{s.column}` | {s.unit} | {s.doc} | {s.source} |" for s in KEPT]
    return "\n".join(rows)
