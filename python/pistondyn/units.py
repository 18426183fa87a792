"""Units in one place: the summary quantities with their SI and display units, and the
engineering scale of a case field's values.

Everything pistondyn computes is SI. What a user reads (the CLI's summary, ``summary.json``,
``sweep.csv``, the paper report, the trend plots) shows some quantities in the units a
compressor designer uses — leakage in cm³/h and g/h, film thickness in µm — and takes the factor
from :data:`SUMMARY`, the one table of them.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Quantity:
    """A summary figure: its :class:`~pistondyn.Summary` attribute and its units."""

    name: str
    """Attribute of :class:`pistondyn.Summary`."""
    label: str
    """What it is, for people (``"oil leakage"``)."""
    si_unit: str
    """Its SI unit, the unit of the attribute (``"m³/s"``)."""
    unit: str
    """The unit it is shown in (``"cm³/h"``)."""
    factor: float
    """Display value = SI value × ``factor``."""
    si_key: str
    """Column / JSON key of the SI value (``"oil_leakage_m3_s"``)."""
    key: str
    """Column / JSON key of the displayed value (``"oil_leakage_cm3_h"``; ``si_key`` when
    the two units are the same)."""
    digits: int = 3
    """Decimals when printed in the display unit (significant digits with ``sci``)."""
    optional: bool = False
    """Not defined for every case (nan then, ``null`` in JSON): e.g. the per-step oil
    balance of a model that does not track the oil."""
    sci: bool = False
    """Printed in scientific notation (a ratio near round-off)."""

    def display(self, si_value: float) -> float:
        """The value in the display unit."""
        return si_value * self.factor

    def text(self, si_value: float) -> str:
        """The number in the display unit, without the unit (``"—"`` when undefined)."""
        v = self.display(float(si_value))
        if not math.isfinite(v):
            return "—"
        return f"{v:.{self.digits}e}" if self.sci else f"{v:.{self.digits}f}"

    def format(self, si_value: float) -> str:
        """``"4.142 cm³/h"``: the value in the display unit, with the unit."""
        sep = "" if self.unit == "°" else " "
        unit = "" if self.unit == "-" else self.unit
        return f"{self.text(si_value)}{sep}{unit}".rstrip()


SUMMARY: tuple[Quantity, ...] = (
    Quantity("friction_power", "friction power", "W", "W", 1.0, "friction_power_W",
             "friction_power_W"),
    Quantity("oil_leakage", "oil leakage", "m³/s", "cm³/h", 1e6 * 3600.0, "oil_leakage_m3_s",
             "oil_leakage_cm3_h"),
    Quantity("oil_leakage_mass", "oil leakage (mass)", "kg/s", "g/h", 1e3 * 3600.0,
             "oil_leakage_mass_kg_s", "oil_leakage_mass_g_h", optional=True),
    Quantity("min_film", "minimum film", "m", "µm", 1e6, "min_film_m", "min_film_um"),
    Quantity("min_film_angle", "minimum film at crank angle", "rad", "°", 180.0 / math.pi,
             "min_film_angle_rad", "min_film_angle_deg", digits=1),
    Quantity("max_eccentricity_ratio", "max eccentricity", "C", "C", 1.0,
             "max_eccentricity_ratio", "max_eccentricity_ratio"),
    Quantity("oil_inflow", "oil inflow at the crown", "m³/s", "cm³/h", 1e6 * 3600.0,
             "oil_inflow_m3_s", "oil_inflow_cm3_h"),
    Quantity("oil_imbalance", "oil balance (inflow − leakage)/leakage", "-", "%", 100.0,
             "oil_imbalance", "oil_imbalance_pct"),
    Quantity("mass_residual_ratio", "oil balance per step, max |residual|/flow", "-", "-",
             1.0, "mass_residual_ratio", "mass_residual_ratio", digits=2, optional=True,
             sci=True),
    Quantity("film_friction_power", "film friction power", "W", "W", 1.0,
             "film_friction_power_W", "film_friction_power_W"),
    Quantity("boundary_friction_power", "boundary friction power", "W", "W", 1.0,
             "boundary_friction_power_W", "boundary_friction_power_W"),
    Quantity("peak_contact_force", "peak contact force (net lateral)", "N", "N", 1.0,
             "peak_contact_force_N", "peak_contact_force_N"),
    Quantity("peak_contact_normal_load", "peak total normal contact load", "N", "N", 1.0,
             "peak_contact_normal_load_N", "peak_contact_normal_load_N"),
    Quantity("wear_load", "Archard wear load per cycle", "N·m", "mN·m",
             1e3, "wear_load_N_m", "wear_load_mN_m"),
    Quantity("min_lambda", "minimum λ = h/σ", "-", "-", 1.0, "min_lambda", "min_lambda",
             digits=2),
    Quantity("peak_lateral_energy", "peak lateral kinetic energy (slap)", "J", "nJ", 1e9,
             "peak_lateral_energy_J", "peak_lateral_energy_nJ", digits=4),
    Quantity("peak_lateral_energy_angle", "peak lateral kinetic energy at crank angle",
             "rad", "°", 180.0 / math.pi, "peak_lateral_energy_angle_rad",
             "peak_lateral_energy_angle_deg", digits=1),
    Quantity("lateral_work_side_force", "lateral work per cycle: rod side force", "J", "µJ",
             1e6, "lateral_work_side_force_J", "lateral_work_side_force_uJ", digits=4),
    Quantity("lateral_work_film_pressure", "lateral work per cycle: film pressure", "J",
             "µJ", 1e6, "lateral_work_film_pressure_J", "lateral_work_film_pressure_uJ",
             digits=4),
    Quantity("lateral_work_friction_moment", "lateral work per cycle: friction moment", "J",
             "µJ", 1e6, "lateral_work_friction_moment_J", "lateral_work_friction_moment_uJ",
             digits=4),
    Quantity("lateral_work_contact", "lateral work per cycle: asperity contact", "J", "µJ",
             1e6, "lateral_work_contact_J", "lateral_work_contact_uJ", digits=4),
    Quantity("lateral_kinetic_energy_change", "lateral kinetic energy change per cycle", "J",
             "µJ", 1e6, "lateral_kinetic_energy_change_J", "lateral_kinetic_energy_change_uJ",
             digits=3, optional=True, sci=True),
    Quantity("lateral_energy_residual", "lateral energy balance: works − kinetic change",
             "J", "µJ", 1e6, "lateral_energy_residual_J", "lateral_energy_residual_uJ",
             digits=3, optional=True, sci=True),
    Quantity("lateral_step_dissipation", "lateral energy the implicit step dissipates",
             "J", "µJ", 1e6, "lateral_step_dissipation_J", "lateral_step_dissipation_uJ",
             digits=3, optional=True, sci=True),
    Quantity("film_viscosity", "film viscosity", "Pa·s", "mPa·s", 1e3, "film_viscosity_Pa_s",
             "film_viscosity_mPa_s", digits=4),
    Quantity("dissolved_fraction", "refrigerant dissolved in the oil", "kg/kg", "wt%", 100.0,
             "dissolved_fraction", "dissolved_fraction_pct", digits=3, optional=True),
    Quantity("running_clearance", "running (hot) clearance", "m", "µm", 1e6,
             "running_clearance_m", "running_clearance_um"),
    Quantity("running_clearance_crankcase", "running clearance at the bore's crankcase end",
             "m", "µm", 1e6, "running_clearance_crankcase_m", "running_clearance_crankcase_um"),
    Quantity("film_temperature", "film temperature (the viscosity's)", "°C", "°C", 1.0,
             "film_temperature_C", "film_temperature_C", digits=2, optional=True),
    Quantity("indicated_power", "indicated power (p–V loop)", "W", "W", 1.0,
             "indicated_power_W", "indicated_power_W", digits=2),
    Quantity("friction_share", "friction power / indicated power", "-", "%", 100.0,
             "friction_share", "friction_share_pct", digits=2, optional=True),
    Quantity("oil_to_cylinder", "oil carried into the cylinder per cycle", "m³", "mm³",
             1e9, "oil_to_cylinder_m3", "oil_to_cylinder_mm3", digits=4, optional=True),
    Quantity("oil_from_crankcase", "oil supplied by the crankcase per cycle", "m³", "mm³",
             1e9, "oil_from_crankcase_m3", "oil_from_crankcase_mm3", digits=4,
             optional=True),
)  # fmt: skip
"""The summary figures in display order (:class:`pistondyn.Summary` has each ``name``)."""

BY_NAME: dict[str, Quantity] = {q.name: q for q in SUMMARY}

FRICTION_POWER = BY_NAME["friction_power"]
OIL_LEAKAGE = BY_NAME["oil_leakage"]
OIL_LEAKAGE_MASS = BY_NAME["oil_leakage_mass"]
MIN_FILM = BY_NAME["min_film"]
MIN_FILM_ANGLE = BY_NAME["min_film_angle"]

HEADLINE: tuple[Quantity, ...] = (
    FRICTION_POWER,
    OIL_LEAKAGE,
    MIN_FILM,
    BY_NAME["max_eccentricity_ratio"],
)
"""The figures a one-line description of a result shows (its ``repr``); with asperity
contact the peak total normal contact load, the peak (net lateral) contact force and
the minimum λ are added."""
CONTACT_HEADLINE: tuple[Quantity, ...] = (
    BY_NAME["peak_contact_normal_load"],
    BY_NAME["peak_contact_force"],
    BY_NAME["min_lambda"],
)


def summary_keys() -> tuple[str, ...]:
    """Every key of :func:`summary_values`, in order (SI before display for each)."""
    keys: list[str] = []
    for q in SUMMARY:
        keys += [q.si_key] if q.key == q.si_key else [q.si_key, q.key]
    return tuple(keys)


def summary_values(summary: Any) -> dict[str, float]:
    """Each summary figure under its SI key and, where it differs, its display key."""
    out: dict[str, float] = {}
    for q in SUMMARY:
        v = float(getattr(summary, q.name))
        out[q.si_key] = v
        out[q.key] = q.display(v)
    return out


# SI prefixes a value may be shown with, by exponent (engineering notation).
_PREFIXES = {-9: "n", -6: "µ", -3: "m", 0: "", 3: "k", 6: "M", 9: "G"}
# Units that take a prefix (on their first symbol): the others are shown as they are.
_PREFIXABLE = ("m", "Pa·s", "Pa", "s", "N", "Hz", "W", "N·m")


def engineering(unit: str, values: Iterable[float]) -> tuple[float, str]:
    """``(factor, unit)`` that shows ``values`` (in ``unit``, SI) in engineering scale.

    The prefix is the power of 1000 that puts the largest magnitude in [1, 1000):
    clearances in µm, viscosities in mPa·s, lengths in mm. Units without a sensible prefix
    (``kg·m²``, ``-``, ``rad``) are returned unscaled.
    """
    if unit not in _PREFIXABLE:
        return 1.0, unit
    mags = [abs(float(v)) for v in values if math.isfinite(float(v)) and float(v) != 0.0]
    if not mags:
        return 1.0, unit
    exp = 3 * math.floor(math.log10(max(mags)) / 3 + 1e-9)
    exp = min(max(exp, min(_PREFIXES)), max(_PREFIXES))
    return 10.0 ** (-exp), _PREFIXES[exp] + unit


def field_axis_label(doc: str, unit: str, values: Sequence[float]) -> tuple[float, str]:
    """``(factor, "radial clearance C (µm)")`` for a case field (its doc and SI unit); a doc
    that ends in a parenthesis takes the unit inside it (``"crank speed (revolutions per
    second, Hz)"``)."""
    factor, shown = engineering(unit, values)
    if shown in ("", "-"):
        return factor, doc
    if doc.endswith(")"):
        return factor, f"{doc[:-1]}, {shown})"
    return factor, f"{doc} ({shown})"


def json_safe(obj: Any) -> Any:
    """``obj`` with every non-finite float replaced by ``None`` (JSON ``null``).

    JSON has no NaN or infinity; ``json.dumps(json_safe(x), allow_nan=False)`` is valid
    JSON for any nesting of dicts, lists, tuples and numbers.
    """
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, Mapping):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [json_safe(v) for v in obj]
    return obj
