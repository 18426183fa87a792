"""Compressor cases: validated, frozen, SI-valued inputs of a simulation.

``Case()`` is the paper's baseline (Kim 2003, Table 1, with the readings of it that
``docs/validation.md`` gives: the wrist pin at mid-length, the ideal valve cycle).
Sections: ``piston``, ``skirt`` (the skirt as machined), ``bore``, ``crank``, ``oil``,
``contact`` (asperity contact), ``operating``, ``numerics``. Every value is checked when the
case is built; a bad one raises :class:`CaseError` (a ``ValueError``) naming the dotted
field, the value and the rule. Every number has a finite range — physically generous, and
far enough inside the floating-point range that nothing the kernel derives from a case
overflows — written in the field's comment line of a case file (:meth:`Case.to_toml`).
"""

from __future__ import annotations

import dataclasses
import math
import sys
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Any, ClassVar, Literal, TypeAlias

import numpy as np

from pistondyn import _core, oil
from pistondyn.errors import CaseError, CaseFileError

Cavitation: TypeAlias = Literal["none", "gumbel", "reynolds", "jfo"]
Threshold: TypeAlias = Literal["gas_line", "cavity_pressure"]
Settle: TypeAlias = Literal["envelope", "plain"]
PressureTable: TypeAlias = tuple[tuple[float, float], ...]
ProfileTable: TypeAlias = tuple[tuple[float, float], ...]
ContactModel: TypeAlias = Literal["greenwood_tripp", "none"]
AsperityModel: TypeAlias = Literal["hu_fit", "gaussian"]
FilmBalanceKind: TypeAlias = Literal["none", "convective", "adiabatic"]

BARREL_SEGMENTS = 256
"""Linear pieces the barrel parabola is tabulated with for the kernel: the largest
deviation of the chords from the parabola is ``height/(4 n²) · (L/d)²`` with ``d`` the
crest's distance to the farther end (``≤ height/n²``): 3e-11 m for a 2 µm barrel, 1e-5 of
a 4 µm clearance."""


# The film grid's defaults are the kernel's (one set, also the bindings' defaults).
DEFAULT_N_THETA: int = _core.DEFAULT_N_THETA
DEFAULT_N_Z: int = _core.DEFAULT_N_Z

Check = Callable[[str, Any], None]

MAX_GRID_NODES = 4_000_000
"""The kernel's largest film grid, ``n_theta · n_z`` (its ``Grid::MAX_NODES``)."""


class Rule:
    """A field's check and the rule it enforces in words (``"in (0, 1000]"``), which case
    files show in their comment lines."""

    def __init__(
        self, check: Check, text: str = "", bounds: tuple[float, float] | None = None
    ) -> None:
        self.check = check
        self.text = text
        self.bounds = bounds
        """``(lo, hi)`` of a number's interval (``None``: not an interval)."""

    def __call__(self, name: str, v: Any) -> None:
        self.check(name, v)


def _number(name: str, v: Any, *, normal: bool = True) -> float:
    if isinstance(v, bool | np.bool_) or not isinstance(v, int | float | np.integer | np.floating):
        raise CaseError(name, v, "must be a number")
    try:
        x = float(v)
    except OverflowError:  # an int beyond the float range
        raise CaseError(name, v, "must be finite") from None
    if not math.isfinite(x):
        raise CaseError(name, v, "must be finite")
    if normal:
        _normal(name, v, x)
    return x


def _normal(name: str, v: Any, x: float) -> None:
    if x != 0.0 and abs(x) < sys.float_info.min:
        raise CaseError(name, v, "must be zero or a normal number (this one is subnormal)")


def within(lo: float, hi: float, *, open_lo: bool = False, open_hi: bool = False) -> Rule:
    """A number in the interval from ``lo`` to ``hi`` (closed unless ``open_lo``/``open_hi``).
    Every numeric field has finite bounds: physically generous, yet far enough from the
    floating-point range that nothing the kernel derives from them overflows."""
    interval = f"{'(' if open_lo else '['}{lo:g}, {hi:g}{')' if open_hi else ']'}"

    def check(name: str, v: Any) -> None:
        x = _number(name, v, normal=False)
        if x < lo or (open_lo and x == lo):
            op = ">" if open_lo else ">="
            raise CaseError(name, v, f"must be {op} {lo:g} (the range is {interval})")
        if x > hi or (open_hi and x == hi):
            op = "<" if open_hi else "<="
            raise CaseError(name, v, f"must be {op} {hi:g} (the range is {interval})")
        _normal(name, v, x)

    return Rule(check, f"in {interval}", (lo, hi))


def between(lo: float, hi: float, *, closed: bool = False) -> Rule:
    """A number in ``(lo, hi)``, or ``[lo, hi]`` when ``closed``."""
    brackets = "[]" if closed else "()"
    text = f"in {brackets[0]}{lo}, {hi}{brackets[1]}"

    def check(name: str, v: Any) -> None:
        x = _number(name, v, normal=False)
        if not (lo <= x <= hi if closed else lo < x < hi):
            raise CaseError(name, v, f"must lie {text}")
        _normal(name, v, x)

    return Rule(check, text, (lo, hi))


def integer(lo: int, hi: int, *, even: bool = False) -> Rule:
    text = f"an integer in [{lo}, {hi}]" + (", even" if even else "")

    def check(name: str, v: Any) -> None:
        if isinstance(v, bool) or not isinstance(v, int | np.integer):
            raise CaseError(name, v, f"must be an integer in [{lo}, {hi}]")
        if v < lo or v > hi:
            raise CaseError(name, v, f"must be in [{lo}, {hi}]")
        if even and v % 2:
            raise CaseError(name, v, "must be even")

    return Rule(check, text, (lo, hi))


def _boolean(name: str, v: Any) -> None:
    if not isinstance(v, bool | np.bool_):
        raise CaseError(name, v, "must be true or false")


boolean = Rule(_boolean)


def one_of(*choices: str) -> Rule:
    """One of the text ``choices`` (the field's meaning lists them)."""
    text = "one of " + ", ".join(repr(c) for c in choices)

    def check(name: str, v: Any) -> None:
        if not isinstance(v, str) or v not in choices:
            raise CaseError(name, v, "must be " + text)

    return Rule(check)


def _text(name: str, v: Any) -> None:
    """Unset or a non-empty name (a fluid's: what it names is checked where it is used)."""
    if v is not None and (not isinstance(v, str) or not v.strip()):
        raise CaseError(name, v, "must be a name (text) or unset")


def optional(inner: Rule) -> Rule:
    def check(name: str, v: Any) -> None:
        if v is not None:
            inner(name, v)

    return Rule(check, f"{inner.text} or unset" if inner.text else "", inner.bounds)


def _pairs(name: str, v: Any, what: str) -> list[tuple[Any, Any]]:
    """The rows of a table of pairs: any sequence (list, tuple, numpy array) of
    two-element sequences."""
    if isinstance(v, np.ndarray):
        if v.ndim != 2 or v.shape[1] != 2:
            raise CaseError(name, v, f"must be at least two {what} pairs (an array n × 2)")
        v = v.tolist()
    if isinstance(v, str | bytes) or not isinstance(v, Sequence) or len(v) < 2:
        raise CaseError(name, v, f"must be at least two {what} pairs")
    rows = []
    for k, row in enumerate(v):
        if isinstance(row, np.ndarray):
            row = row.tolist()
        if isinstance(row, str | bytes) or not isinstance(row, Sequence) or len(row) != 2:
            raise CaseError(f"{name}[{k}]", row, f"must be a {what} pair")
        rows.append((row[0], row[1]))
    return rows


MAX_PRESSURE = 1e8
"""The highest pressure a case may give (Pa): 1000 bar."""

_PRESSURE = within(1.0, MAX_PRESSURE)
_PRESSURE_TEXT = "at least two pairs, crank angles increasing in [0, 2π), pressures " + (
    _PRESSURE.text
)


def _pressure_table(name: str, v: Any) -> None:
    if v is None:
        return
    last = -math.inf
    what = "(crank angle rad, pressure Pa)"
    for k, row in enumerate(_pairs(name, v, what)):
        angle = _number(f"{name}[{k}][0]", row[0])
        if not (0.0 <= angle < 2.0 * math.pi) or angle <= last:
            raise CaseError(
                f"{name}[{k}][0]", row[0], "crank angles must increase within [0, 2π) rad"
            )
        last = angle
        _PRESSURE(f"{name}[{k}][1]", row[1])


MAX_DEVIATION = 1e-2
"""The largest skirt deviation, barrel, taper or ovality a case may give (m)."""

_DEVIATION = within(-MAX_DEVIATION, MAX_DEVIATION)
_LENGTH = within(0.0, 2.0)
_PROFILE_TEXT = f"at least two pairs, z increasing {_LENGTH.text}, δ {_DEVIATION.text}"


def _profile_table(name: str, v: Any) -> None:
    if v is None:
        return
    last = -math.inf
    for k, row in enumerate(_pairs(name, v, "(z m, δ m)")):
        z = _number(f"{name}[{k}][0]", row[0])
        _LENGTH(f"{name}[{k}][0]", row[0])
        _DEVIATION(f"{name}[{k}][1]", row[1])
        if z <= last:
            raise CaseError(f"{name}[{k}][0]", row[0], "z must increase strictly")
        last = z


def _triples(name: str, v: Any, what: str) -> list[tuple[Any, Any, Any]]:
    """The rows of a table of triples (a sequence or an ``n × 3`` array)."""
    if isinstance(v, np.ndarray):
        v = v.tolist()
    if isinstance(v, str | bytes) or not isinstance(v, Sequence) or len(v) < 2:
        raise CaseError(name, v, f"must be at least two {what} rows")
    rows = []
    for k, row in enumerate(v):
        if isinstance(row, np.ndarray):
            row = row.tolist()
        if isinstance(row, str | bytes) or not isinstance(row, Sequence) or len(row) != 3:
            raise CaseError(f"{name}[{k}]", row, f"must be a {what} row")
        rows.append((row[0], row[1], row[2]))
    return rows


_TABLE_TEMPERATURE = within(-100.0, 300.0)
_FRACTION = within(0.0, 1.0)
_VISCOSITY = within(1e-6, 1e2)
_SOLUBILITY_TEXT = (
    f"isotherms: rows (T °C {_TABLE_TEMPERATURE.text}, p Pa {_PRESSURE.text}, w "
    f"{_FRACTION.text}), T increasing by blocks, p increasing on each"
)
_MIXTURE_TEXT = (
    f"isotherms: rows (T °C {_TABLE_TEMPERATURE.text}, w {_FRACTION.text}, μ Pa·s "
    f"{_VISCOSITY.text}), T increasing by blocks, w increasing on each"
)


def _dilution_table(columns: tuple[Rule, Rule, Rule], what: str, abscissa: str) -> Check:
    def check(name: str, v: Any) -> None:
        if v is None:
            return
        rows = _triples(name, v, what)
        for k, row in enumerate(rows):
            for j, rule in enumerate(columns):
                rule(f"{name}[{k}][{j}]", row[j])
        from pistondyn.dilution import check_table

        check_table(name, [(float(a), float(b), float(c)) for a, b, c in rows], abscissa)

    return check


def _positive(name: str, v: Any) -> None:
    if _number(name, v) <= 0.0:
        raise CaseError(name, v, "must be > 0")


def _non_negative(name: str, v: Any) -> None:
    if _number(name, v) < 0.0:
        raise CaseError(name, v, "must be >= 0")


def _finite(name: str, v: Any) -> None:
    _number(name, v)


positive = Rule(_positive)
"""> 0, without an upper bound: give a case field :func:`within` instead."""
non_negative = Rule(_non_negative)
"""≥ 0, without an upper bound: give a case field :func:`within` instead."""
real = Rule(_finite)
"""Any finite number: give a case field :func:`within` instead."""


def spec(default: Any, unit: str, doc: str, check: Check, *, number: bool = False) -> Any:
    """A case field: default value, SI unit, one-line meaning, and its rule (a
    :class:`Rule`; a number's states its range). ``number``:
    an optional (``None`` by default) field that holds a float when set."""
    return field(
        default=default, metadata={"unit": unit, "doc": doc, "check": check, "number": number}
    )


_TABLES = ("pressure_table", "profile_table", "solubility_table", "viscosity_table")
"""Fields holding tables of pairs (TOML arrays of two-element arrays)."""


class _Section:
    """Validates its own fields on construction."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            v = getattr(self, f.name)
            f.metadata["check"](f"{self._name}.{f.name}", v)
            # Store plain Python numbers (numpy scalars, ints given for floats) so that
            # equal cases compare, hash and write to TOML identically.
            if isinstance(f.default, float) or (f.default is None and f.metadata["number"]):
                if v is not None and not isinstance(v, bool):
                    object.__setattr__(self, f.name, float(v))
            elif isinstance(f.default, bool):
                object.__setattr__(self, f.name, bool(v))
            elif isinstance(f.default, int):
                object.__setattr__(self, f.name, int(v))
            elif f.name in _TABLES and v is not None:
                table = tuple(tuple(float(x) for x in row) for row in v)
                object.__setattr__(self, f.name, table)

    _name = ""


@dataclass(frozen=True)
class Piston(_Section):
    """The piston (paper Table 1)."""

    _name = "piston"
    mass: float = spec(0.043, "kg", "piston mass", within(1e-6, 1e3))
    inertia: float = spec(
        3.93e-6, "kg·m²", "moment of inertia about the wrist pin", within(1e-15, 1e2)
    )
    radius: float = spec(11.5e-3, "m", "piston radius R", within(1e-4, 1.0))
    length: float = spec(22e-3, "m", "piston length L", within(1e-4, 2.0))
    pin_z: float = spec(11e-3, "m", "wrist pin below the crown", _LENGTH)
    clearance: float = spec(4e-6, "m", "radial clearance C", within(1e-8, 1e-2))
    cg_z: float | None = spec(
        None,
        "m",
        "centre of mass below the crown (default: at the pin)",
        optional(_LENGTH),
        number=True,
    )

    @property
    def cg(self) -> float:
        """Centre of mass below the crown (m)."""
        return self.pin_z if self.cg_z is None else self.cg_z

    @property
    def inertia_cg(self) -> float:
        """Moment of inertia about the centre of mass (kg·m²): ``I_pin − m (z_g − z_pin)²``
        (the parallel-axis theorem)."""
        return self.inertia - self.mass * (self.cg - self.pin_z) ** 2


@dataclass(frozen=True)
class Skirt(_Section):
    """The skirt as machined: the gap is ``h = C − e(z) cos θ + δ(z) + δ₂ cos 2θ``.

    ``δ(z)`` (m) is the radial deviation from the nominal radius, positive where the skirt
    is smaller (more clearance), ``z`` from the crown; a barrel, a taper and linear edge
    reliefs at the crown and the skirt bottom add up, or a measured ``profile_table``
    replaces them all. ``δ₂`` (``ovality``, m) adds clearance on the
    thrust axis (θ = 0, π) and takes it at 90°. Every term is even in θ, so the half-ring
    kernel applies. All zero (the default): the straight, round skirt, solved exactly as
    without a profile."""

    _name = "skirt"
    barrel_height: float = spec(
        0.0,
        "m",
        "barrel: deviation at the skirt end farther from the crest (parabola, 0 at the crest)",
        _DEVIATION,
    )
    barrel_crest: float | None = spec(
        None,
        "m",
        "barrel: station of the crest below the crown (default: mid-length)",
        optional(_LENGTH),
        number=True,
    )
    taper_crown: float = spec(0.0, "m", "taper: deviation at the crown (linear)", _DEVIATION)
    taper_bottom: float = spec(
        0.0, "m", "taper: deviation at the skirt bottom (linear)", _DEVIATION
    )
    profile_table: ProfileTable | None = spec(
        None,
        "m, m",
        "measured (z below the crown, δ) pairs from the crown to the skirt bottom, linear "
        "in between; replaces the barrel and the taper",
        Rule(_profile_table, _PROFILE_TEXT),
    )
    ovality: float = spec(0.0, "m", "ovality δ₂ (more clearance on the thrust axis)", _DEVIATION)
    crown_relief_depth: float = spec(
        0.0,
        "m",
        "edge relief at the crown: deviation at the crown edge, falling linearly to 0 at "
        "crown_relief_length",
        within(0.0, MAX_DEVIATION),
    )
    """m, >= 0. A machined edge break (a chamfer or a turned relief) adds
    ``d (1 − z/l)`` for ``z < l`` to the barrel and the taper. The crown's edge is where a
    mass-conserving film gathers its load against the wall: a sharp edge (the default) makes
    that answer depend on how the grid resolves it (docs/validation.md)."""
    crown_relief_length: float = spec(
        1e-3, "m", "edge relief at the crown: its axial length l", within(1e-6, 2.0)
    )
    bottom_relief_depth: float = spec(
        0.0,
        "m",
        "edge relief at the skirt bottom: deviation at the bottom edge, falling linearly to 0 "
        "bottom_relief_length above it",
        within(0.0, MAX_DEVIATION),
    )
    bottom_relief_length: float = spec(
        1e-3, "m", "edge relief at the skirt bottom: its axial length", within(1e-6, 2.0)
    )


@dataclass(frozen=True)
class Bore(_Section):
    """The cylinder bore, and its own profile: ``δ_b(ζ)`` (m), the radial deviation of the
    bore from its nominal radius, positive where the bore is wider (more clearance), ``ζ``
    in the bore from its head end (the crown's position at TDC). The film reads it where
    the piston is: ``h = C − e(z) cos θ + δ(z) + δ_b(s + z) + δ₂ cos 2θ`` with ``s`` the
    crown's displacement from TDC (``docs/theory.md``, "The bore's own profile"). A linear
    taper (``taper_head`` at ``ζ = 0``, ``taper_crankcase`` at ``ζ = length``) or a measured
    ``profile_table``, which replaces it; a ``thermal.bore_temperature_crankcase`` adds the
    thermal taper. All zero (the default): the straight bore, solved exactly as without
    one."""

    _name = "bore"
    length: float = spec(
        28.85e-3, "m", "bore length below the crown's position at TDC", within(1e-4, 5.0)
    )
    taper_head: float = spec(
        0.0,
        "m",
        "bore taper: deviation at the head end (ζ = 0, the crown at TDC; linear)",
        _DEVIATION,
    )
    taper_crankcase: float = spec(
        0.0,
        "m",
        "bore taper: deviation at the crankcase end (ζ = bore.length; linear)",
        _DEVIATION,
    )
    profile_table: ProfileTable | None = spec(
        None,
        "m, m",
        "measured (ζ from the bore's head end, δ) pairs from ζ = 0 to bore.length, linear "
        "in between; replaces the taper",
        Rule(_profile_table, _PROFILE_TEXT),
    )


@dataclass(frozen=True)
class Crank(_Section):
    """The crank–slider mechanism."""

    _name = "crank"
    radius: float = spec(7.5e-3, "m", "crank radius r", within(1e-4, 2.0))
    rod_length: float = spec(51.4e-3, "m", "connecting-rod length l", within(1e-4, 10.0))
    pin_offset: float = spec(0.0, "m", "lateral offset d of the wrist pin (+x)", within(-1.0, 1.0))
    friction_in_rod_force: bool = spec(
        True,
        "-",
        "include the film friction F_f in the rod's side force T_x = −(F_gas − m a + F_f) tan β",
        boolean,
    )

    @property
    def stroke(self) -> float:
        """Piston stroke (m): ``√((l + r)² − d²) − √((l − r)² − d²)`` (the wrist pin's
        distance from the crank centre at TDC, crank and rod in line, less that at BDC)."""
        r, rod, d = self.radius, self.rod_length, self.pin_offset
        return math.sqrt((rod + r) ** 2 - d**2) - math.sqrt((rod - r) ** 2 - d**2)


@dataclass(frozen=True)
class Oil(_Section):
    """The lubricant."""

    _name = "oil"
    viscosity: float = spec(5e-3, "Pa·s", "dynamic viscosity μ", within(1e-6, 1e2))
    cavity_pressure: float | None = spec(
        None,
        "Pa",
        "cavity pressure of 'jfo' and of cavitation_threshold = 'cavity_pressure' "
        "(default: the suction pressure)",
        optional(within(0.0, MAX_PRESSURE)),
        number=True,
    )
    """Pa, absolute. The oil is saturated with refrigerant at the crankcase pressure and
    gives gas off below it, so by default a cavity is at the suction pressure. At most the
    lowest pressure the film is fed at (the suction pressure, and the lowest of
    ``operating.pressure_table``); used by ``numerics.cavitation = "jfo"`` and, as the
    constant threshold instead of the gas line, by ``"gumbel"``/``"reynolds"`` with
    ``numerics.cavitation_threshold = "cavity_pressure"`` (an error otherwise)."""
    crown_fraction: float = spec(
        1.0,
        "-",
        "oil fraction supplied at the crown ('jfo'; 1 = flooded)",
        between(0.0, 1.0, closed=True),
    )
    """Oil volume fraction of the gap that the crown end of the band is fed with, in
    [0, 1]: the crown faces the compression chamber, so it may be starved (< 1; only the
    mass-conserving film, ``"jfo"``, can say what that does). The band's lower end:
    ``skirt_fraction``."""
    skirt_fraction: float = spec(
        1.0,
        "-",
        "oil fraction supplied at the band's lower end ('jfo'; 1 = flooded)",
        between(0.0, 1.0, closed=True),
    )
    """Oil volume fraction of the gap that the band's lower end (the skirt's end, or the
    bore's end while the skirt protrudes) is fed with, in [0, 1]: 1 (the default) is a
    skirt end in the crankcase's splash; < 1 a starved end, only with the mass-conserving
    film, ``"jfo"``."""
    supply: Literal["flooded", "fractions", "bore_film"] = spec(
        "flooded",
        "-",
        "the oil fed at the band's ends: 'flooded' (both ends full), 'fractions' "
        "(oil.crown_fraction, oil.skirt_fraction) or 'bore_film' ('jfo': the oil the skirt "
        "left on the bore, oil.crankcase_supply below the bore)",
        one_of("flooded", "fractions", "bore_film"),
    )
    """``"bore_film"`` (docs/theory.md, "The oil supply from the bore"): the bore carries a
    film per ring column on its own axial grid; an end that uncovers the bore leaves there
    the oil leaving the gap across it, an end that covers the bore takes the film in (fill
    fraction = (film swept + ridge) / (swept length × gap), capped at 1); the excess is
    pushed ahead of the edge as a ridge; what the crown pushes to its TDC reach goes into
    the cylinder. What the gap takes in across an end over a step is capped by the oil there
    (the swept film and ridge of a leading end; the ridge and the film just outside a
    trailing one), so the film on the bore stays >= 0. Only with ``numerics.cavitation =
    "jfo"``. The oil on the bore settles slowly from a dry start (about 2000 cycles for the
    default compressor at 24×8: docs/validation.md, "The oil supply from the bore"), so
    raise ``numerics.max_cycles``."""
    crankcase_supply: float = spec(
        1.0,
        "-",
        "oil fraction fed at the band's lower end while the skirt protrudes from the bore "
        "(oil.supply = 'bore_film'; 1 = flooded)",
        between(0.0, 1.0, closed=True),
    )
    """In [0, 1]: the crankcase's splash on the protruding skirt. While the whole skirt is
    inside the bore its lower end reads the bore's film like the crown."""
    bore_start_film: float = spec(
        0.0,
        "m",
        "oil film on the bore where the skirt does not cover it at the start, the same "
        "everywhere (oil.supply = 'bore_film'; 0 = a dry bore)",
        within(0.0, 1e-4),
    )
    """The oil on the bore the settling starts from (a start condition, like the start
    state). The settled answer depends on it: the oil the system holds changes only by
    what the crankcase supplies and the cylinder takes, and a dry and a wetted bore
    settle on different orbits for the default compressor (docs/validation.md, "The oil
    supply from the bore")."""
    temperature: float | None = spec(
        None,
        "°C",
        "oil temperature: the viscosity from the Walther equation (default: oil.viscosity)",
        optional(between(-60.0, 200.0)),
        number=True,
    )
    """°C. When set, the film's viscosity is ``ρ ν(T)`` with ν on the Walther line (ASTM
    D341) through ``viscosity_40c`` and ``viscosity_100c`` (:mod:`pistondyn.oil`), and
    ``oil.viscosity`` is not used (it must be left at its default)."""
    film_temperature: float | None = spec(
        None,
        "°C",
        "the film's temperature, where its viscosity is taken (default: oil.temperature, "
        "which stays the sump's)",
        optional(between(-60.0, 200.0)),
        number=True,
    )
    """°C. Needs ``oil.temperature``. The viscosity (the Walther line's, the mixture's) is
    taken at this temperature; the dissolved fraction stays the sump's, saturated at
    ``oil.temperature``. :func:`pistondyn.thermal.film_temperature` finds it from a heat
    balance."""
    viscosity_40c: float | None = spec(
        None,
        "mm²/s",
        "kinematic viscosity at 40 °C",
        optional(within(1e-3, 1e8)),
        number=True,
    )
    viscosity_100c: float | None = spec(
        None,
        "mm²/s",
        "kinematic viscosity at 100 °C",
        optional(within(1e-3, 1e8)),
        number=True,
    )
    density: float | None = spec(
        None,
        "kg/m³",
        "density at the oil temperature",
        optional(between(500.0, 2000.0)),
        number=True,
    )
    specific_heat: float | None = spec(
        None,
        "J/(kg·K)",
        "specific heat c_p (thermal.film_balance = 'adiabatic')",
        optional(within(100.0, 1e4)),
        number=True,
    )
    dilution: Literal["none", "table", "flory_huggins"] = spec(
        "none",
        "-",
        "refrigerant dissolved in the oil, saturated at oil.temperature and the suction "
        "pressure: 'none', 'table' (oil.solubility_table, oil.viscosity_table) or "
        "'flory_huggins' (with operating.refrigerant: Flory–Huggins, Grunberg–Nissan)",
        one_of("none", "table", "flory_huggins"),
    )
    """With dilution the film's viscosity is the mixture's (:attr:`Case.viscosity`,
    :attr:`Case.dilution`, :mod:`pistondyn.dilution`) at ``oil.temperature`` (the sump's and
    the film's). ``"table"``: the oil maker's data, the undiluted oil included (w = 0 rows);
    ``"flory_huggins"``: the undiluted oil's viscosity is ``oil.viscosity`` or, with the
    Walther fields, their line at ``oil.temperature``."""
    solubility_table: tuple[tuple[float, float, float], ...] | None = spec(
        None,
        "°C, Pa, kg/kg",
        "dilution 'table': solubility isotherms (T, p, refrigerant mass fraction w); w linear "
        "in p from (0, 0), linear in T between isotherms",
        Rule(
            _dilution_table(
                (_TABLE_TEMPERATURE, _PRESSURE, _FRACTION), "(T °C, p Pa, w)", "pressures"
            ),
            _SOLUBILITY_TEXT,
        ),
    )
    viscosity_table: tuple[tuple[float, float, float], ...] | None = spec(
        None,
        "°C, kg/kg, Pa·s",
        "dilution 'table': mixture viscosity isotherms (T, w, μ); ln μ linear in w and in T",
        Rule(
            _dilution_table(
                (_TABLE_TEMPERATURE, _FRACTION, _VISCOSITY), "(T °C, w, μ Pa·s)", "fractions"
            ),
            _MIXTURE_TEXT,
        ),
    )
    flory_huggins_r: float | None = spec(
        None,
        "-",
        "dilution 'flory_huggins': the oil's segment number r (Φ₂ = r x₂/(x₁ + r x₂))",
        optional(within(1.0, 1e3)),
        number=True,
    )
    flory_huggins_w0: float | None = spec(
        None,
        "K",
        "dilution 'flory_huggins': w₀ of χ = (w₀/T)(1 + w₁/T)",
        optional(within(-1e4, 1e4)),
        number=True,
    )
    flory_huggins_w1: float | None = spec(
        None,
        "K",
        "dilution 'flory_huggins': w₁ of χ = (w₀/T)(1 + w₁/T)",
        optional(within(-1e4, 1e4)),
        number=True,
    )
    molar_mass: float | None = spec(
        None,
        "kg/mol",
        "dilution 'flory_huggins': the oil's molar mass (mole ↔ mass fractions)",
        optional(within(0.01, 100.0)),
        number=True,
    )
    viscosity_interaction: float = spec(
        0.0,
        "-",
        "dilution 'flory_huggins': Grunberg–Nissan's G₁₂ in ln μ = x₁ ln μ₁ + x₂ ln μ₂ + "
        "x₁x₂G₁₂ (0: ideal log mixing)",
        within(-50.0, 50.0),
    )


@dataclass(frozen=True)
class Contact(_Section):
    """Asperity contact where the film is thin (Greenwood–Tripp: the exact integral of
    Gaussian heights, or the fit of Hu et al. 1994) and the boundary friction it brings.

    On the film's nodes, with ``λ = h/σ``: contact pressure ``p_c = K E* F_{5/2}(λ)``, the
    exact Greenwood–Tripp integral of Gaussian heights (``asperity_model = "gaussian"``, the
    default: tabulated once, 1e-10 relative, defined and rising below ``λ = 0``, zero from
    ``λ = 7``) or ``p_c = K E* A (4 − λ)^6.804`` for ``λ < 4`` (``"hu_fit"``,
    ``A = 4.4086e-5``: 2–11 % low for ``0 ≤ λ ≤ 2``, 4× low at ``λ = 3``),
    ``K = (16√2/15) π (ηβσ)² √(σ/β)``, and boundary shear
    ``τ_c = −f_b p_c tanh(U/1 mm/s)`` on the piston. ``E*`` is Greenwood–Tripp's (Hertz's)
    contact modulus, ``1/E* = Σ(1−ν²)/E``; the ``modulus`` field is the composite ``E′``
    with ``2/E′ = Σ(1−ν²)/E``, and the kernel uses ``E* = E′/2``. Instead of ``modulus`` a
    case may give the two materials, ``modulus_1``, ``poisson_1``, ``modulus_2``,
    ``poisson_2`` (Young's moduli in Pa and Poisson's ratios of the piston and the bore; all
    four, with ``modulus`` left at its default): then ``1/E* = (1−ν₁²)/E₁ + (1−ν₂²)/E₂``
    (:attr:`contact_modulus`). ``model = "none"``: no asperities (a vanishing film is a
    ``ContactError``)."""

    _name = "contact"
    model: ContactModel = spec(
        "greenwood_tripp",
        "-",
        "asperity contact: 'greenwood_tripp' or 'none'",
        one_of("greenwood_tripp", "none"),
    )
    asperity_model: AsperityModel = spec(
        "gaussian",
        "-",
        "Greenwood–Tripp's F(λ): 'gaussian' (the exact F_5/2 of Gaussian asperity heights, "
        "zero from λ = 7) or 'hu_fit' (Hu et al. 1994, A(4 − λ)^6.804, continued below λ = 0)",
        one_of("hu_fit", "gaussian"),
    )
    roughness: float = spec(
        0.3e-6,
        "m",
        "composite rms roughness σ (at most half the clearance)",
        within(1e-10, 1e-4),
    )
    asperity_density: float = spec(0.04, "-", "asperity density parameter ηβσ", within(1e-6, 10.0))
    asperity_ratio: float = spec(0.001, "-", "asperity slope ratio σ/β", within(1e-8, 1.0))
    modulus: float = spec(
        1.0e11,
        "Pa",
        "composite modulus E′ = 2E*: p_c = K E* F(λ) with Hertz's 1/E* = Σ(1−ν²)/E and "
        "K = (16√2/15)π(ηβσ)²√(σ/β) (or give the two materials instead)",
        within(1e6, 1e13),
    )
    modulus_1: float | None = spec(
        None,
        "Pa",
        "Young's modulus E₁ of the piston (with the other materials, instead of modulus)",
        optional(within(1e6, 1e13)),
        number=True,
    )
    poisson_1: float | None = spec(
        None, "-", "Poisson's ratio ν₁ of the piston", optional(within(0.0, 0.5)), number=True
    )
    modulus_2: float | None = spec(
        None,
        "Pa",
        "Young's modulus E₂ of the bore (with the other materials, instead of modulus)",
        optional(within(1e6, 1e13)),
        number=True,
    )
    poisson_2: float | None = spec(
        None, "-", "Poisson's ratio ν₂ of the bore", optional(within(0.0, 0.5)), number=True
    )
    friction_coefficient: float = spec(
        0.1, "-", "boundary friction coefficient f_b", within(0.0, 2.0)
    )

    _MATERIALS = ("modulus_1", "poisson_1", "modulus_2", "poisson_2")

    def __post_init__(self) -> None:
        super().__post_init__()
        given = [name for name in self._MATERIALS if getattr(self, name) is not None]
        if not given:
            return
        named = ", ".join(f"contact.{name}" for name in self._MATERIALS)
        for name in self._MATERIALS:
            if getattr(self, name) is None:
                raise CaseError(
                    f"contact.{name}",
                    None,
                    f"is needed with contact.{given[0]}: the materials are given as all of {named}",
                )
        if self.modulus != Contact.modulus:
            raise CaseError(
                "contact.modulus",
                self.modulus,
                f"the composite modulus and the materials ({named}) are alternatives: leave "
                "contact.modulus at its default or unset the materials",
            )

    @property
    def contact_modulus(self) -> float:
        """Hertz's contact modulus ``E*`` (Pa), the one Greenwood–Tripp's ``K`` pairs with:
        ``1/E* = (1−ν₁²)/E₁ + (1−ν₂²)/E₂`` from the materials when given, else ``E′/2``
        from ``modulus``."""
        if self.modulus_1 is None:
            return 0.5 * self.modulus
        assert self.poisson_1 is not None and self.modulus_2 is not None
        assert self.poisson_2 is not None
        compliance = (1 - self.poisson_1**2) / self.modulus_1
        compliance += (1 - self.poisson_2**2) / self.modulus_2
        return 1.0 / compliance

    def asperity(self) -> dict[str, float | str] | None:
        """The kernel's ``asperity`` mapping (``None`` for ``model = "none"``); its
        ``modulus`` is the composite ``E′ = 2 E*`` (:attr:`contact_modulus`), its ``model``
        the law ``F(λ)`` (:attr:`asperity_model`)."""
        if self.model == "none":
            return None
        return {
            "roughness": self.roughness,
            "asperity_density": self.asperity_density,
            "asperity_ratio": self.asperity_ratio,
            "modulus": 2.0 * self.contact_modulus,
            "friction_coefficient": self.friction_coefficient,
            "model": self.asperity_model,
        }


_TEMPERATURE = within(-200.0, 400.0)
_RATING_POINTS = ("ashrae_lbp",)
_RATING_TEMPERATURES = (
    "evaporating_temperature",
    "condensing_temperature",
    "suction_temperature",
)
DEFAULT_SUCTION_PRESSURE = 114.8e3
"""Pa: the paper's suction pressure (R134a saturated at the ASHRAE LBP point's −23.3 °C)."""
DEFAULT_DISCHARGE_PRESSURE = 1469.8e3
"""Pa: the paper's discharge pressure (R134a saturated at 54.4 °C)."""
DEFAULT_POLYTROPIC_EXPONENT = 1.10
"""The paper's polytropic exponent, used when neither it nor a refrigerant is given."""


@dataclass(frozen=True)
class Operating(_Section):
    """The operating point: speed and the refrigerant cycle's pressures.

    The pressures are given either as numbers (``suction_pressure``,
    ``discharge_pressure``; by default the paper's) or from a refrigerant: with
    ``refrigerant`` (a CoolProp fluid name) and the rating temperatures
    (``evaporating_temperature``, ``condensing_temperature``, ``suction_temperature``, °C)
    or a named rating point (``rating_point = "ashrae_lbp"``: −23.3 / 54.4 / 32.2 °C) the
    suction and discharge pressures are the fluid's saturation pressures at the evaporating
    and condensing temperatures, and the polytropic exponent, unless given, is the
    vapour's ``c_p/c_v`` at the suction state (:mod:`pistondyn.refrigerant`). The two ways
    are alternatives: with a refrigerant the two pressure fields must be left at their
    defaults. The pressures in use are :attr:`Case.suction_pressure`,
    :attr:`Case.discharge_pressure` and :attr:`Case.polytropic_exponent`. CoolProp is
    imported only for a case with a refrigerant."""

    _name = "operating"
    speed: float = spec(60.0, "Hz", "crank speed (revolutions per second)", within(1e-2, 1e3))
    suction_pressure: float = spec(
        DEFAULT_SUCTION_PRESSURE,
        "Pa",
        "suction (crankcase) pressure (not with operating.refrigerant)",
        _PRESSURE,
    )
    discharge_pressure: float = spec(
        DEFAULT_DISCHARGE_PRESSURE,
        "Pa",
        "discharge pressure (not with operating.refrigerant)",
        _PRESSURE,
    )
    polytropic_exponent: float | None = spec(
        None,
        "-",
        "polytropic exponent n (default: c_p/c_v at suction with a refrigerant, else 1.1)",
        optional(between(1.0, 2.0, closed=True)),
        number=True,
    )
    clearance_volume_ratio: float = spec(
        0.03, "-", "clearance volume over swept volume", within(1e-4, 1.0, open_hi=True)
    )
    pressure_table: PressureTable | None = spec(
        None,
        "rad, Pa",
        "measured (crank angle from TDC, pressure) pairs, replacing the ideal cycle",
        Rule(_pressure_table, _PRESSURE_TEXT),
    )
    refrigerant: str | None = spec(
        None,
        "-",
        "refrigerant, a CoolProp fluid name ('R134a', 'R600a', 'R290', 'R1234yf', ...): "
        "the pressures at saturation instead of the two pressure fields",
        Rule(lambda name, v: _text(name, v)),
    )
    rating_point: str | None = spec(
        None,
        "-",
        "named rating point giving the three temperatures: 'ashrae_lbp' (−23.3, 54.4, 32.2 °C)",
        optional(one_of(*_RATING_POINTS)),
    )
    evaporating_temperature: float | None = spec(
        None,
        "°C",
        "evaporating temperature (with operating.refrigerant)",
        optional(_TEMPERATURE),
        number=True,
    )
    condensing_temperature: float | None = spec(
        None,
        "°C",
        "condensing temperature (with operating.refrigerant)",
        optional(_TEMPERATURE),
        number=True,
    )
    suction_temperature: float | None = spec(
        None,
        "°C",
        "return-gas temperature at the compressor inlet (with operating.refrigerant)",
        optional(_TEMPERATURE),
        number=True,
    )

    _point: ClassVar[tuple[float, float, float]]
    """``(suction, discharge, exponent)`` in use, resolved once when the section is built
    (an instance attribute, not a field: equal inputs give equal sections)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "_point", self._resolve())

    def _resolve(self) -> tuple[float, float, float]:
        """``(suction, discharge, exponent)`` in use; CoolProp only with a refrigerant."""
        temps = [n for n in _RATING_TEMPERATURES if getattr(self, n) is not None]
        if self.refrigerant is None:
            for name in ("rating_point", *temps):
                if getattr(self, name) is not None:
                    raise CaseError(
                        f"operating.{name}",
                        getattr(self, name),
                        "is used only with operating.refrigerant (the pressures at "
                        "saturation); set operating.refrigerant or leave it unset",
                    )
            n = self.polytropic_exponent
            return (
                self.suction_pressure,
                self.discharge_pressure,
                DEFAULT_POLYTROPIC_EXPONENT if n is None else n,
            )
        for name, default in (
            ("suction_pressure", DEFAULT_SUCTION_PRESSURE),
            ("discharge_pressure", DEFAULT_DISCHARGE_PRESSURE),
        ):
            if getattr(self, name) != default:
                raise CaseError(
                    f"operating.{name}",
                    getattr(self, name),
                    f"operating.{name} and operating.refrigerant are alternatives (the "
                    "refrigerant gives the pressures at saturation): leave the pressure at "
                    "its default or unset the refrigerant",
                )
        from pistondyn import refrigerant  # CoolProp only for a case with a refrigerant

        refrigerant.check_fluid_name(self.refrigerant)
        if self.rating_point is not None:
            if temps:
                raise CaseError(
                    f"operating.{temps[0]}",
                    getattr(self, temps[0]),
                    f"operating.rating_point = {self.rating_point!r} gives the three "
                    "temperatures: leave operating.evaporating_temperature, "
                    "condensing_temperature and suction_temperature unset, or unset the "
                    "rating point",
                )
            rating = refrigerant.PRESETS[self.rating_point]
        else:
            for name in _RATING_TEMPERATURES:
                if getattr(self, name) is None:
                    raise CaseError(
                        f"operating.{name}",
                        None,
                        "is needed with operating.refrigerant (or give operating.rating_point"
                        " = 'ashrae_lbp')",
                    )
            rating = refrigerant.RatingPoint(
                *(float(getattr(self, name)) for name in _RATING_TEMPERATURES)
            )
        point = refrigerant.operating_point(
            self.refrigerant, rating, heat_capacity=self.polytropic_exponent is None
        )
        for name, p, t in (
            ("evaporating_temperature", point.suction_pressure, rating.evaporating_temperature),
            ("condensing_temperature", point.discharge_pressure, rating.condensing_temperature),
        ):
            if not _PRESSURE.bounds[0] <= p <= _PRESSURE.bounds[1]:  # type: ignore[index]
                raise CaseError(
                    f"operating.{name}",
                    t,
                    f"gives {self.refrigerant}'s saturation pressure {p:.4g} Pa, outside the "
                    f"pressures a case may have ({_PRESSURE.text} Pa)",
                )
        if not point.discharge_pressure > point.suction_pressure:
            raise CaseError(
                "operating.condensing_temperature",
                rating.condensing_temperature,
                f"gives {self.refrigerant}'s saturation pressure {point.discharge_pressure:.6g} "
                "Pa, not above the suction's: the condensing temperature must be above the "
                "evaporating one by more than round-off",
            )
        n = self.polytropic_exponent
        if n is None:
            n = point.heat_capacity_ratio
            if not 1.0 <= n <= 2.0:
                raise CaseError(
                    "operating.suction_temperature",
                    rating.suction_temperature,
                    f"gives c_p/c_v = {n:.4g} at suction, outside the polytropic exponent's "
                    "range [1, 2]: give operating.polytropic_exponent",
                )
        return point.suction_pressure, point.discharge_pressure, n

    def derived(self) -> tuple[str, ...]:
        """Fields whose value is not used because other fields give it (the pressures with
        a refrigerant): a case file shows them as comments."""
        return () if self.refrigerant is None else ("suction_pressure", "discharge_pressure")


@dataclass(frozen=True)
class Numerics(_Section):
    """Grid, time step, models and the settling controls."""

    _name = "numerics"
    n_theta: int = spec(
        DEFAULT_N_THETA,
        "-",
        "film grid nodes around the piston (even)",
        integer(8, 4096, even=True),
    )
    n_z: int = spec(DEFAULT_N_Z, "-", "film grid nodes along the wetted band", integer(4, 4096))
    steps_per_cycle: int = spec(360, "-", "crank steps per revolution", integer(36, 100_000))
    cavitation: Cavitation = spec(
        "gumbel",
        "-",
        "cavitation model: 'gumbel' (the paper's), 'reynolds' (Swift–Stieber), 'jfo' "
        "(mass-conserving) or 'none' (full film)",
        one_of("none", "gumbel", "reynolds", "jfo"),
    )
    cavitation_threshold: Threshold = spec(
        "gas_line",
        "-",
        "where 'gumbel'/'reynolds' cavitate: below the paper's 'gas_line' or the constant "
        "'cavity_pressure'",
        one_of("gas_line", "cavity_pressure"),
    )
    content_transport: Literal["upwind", "limited"] = spec(
        "upwind",
        "-",
        "'jfo': the oil fraction a Couette face flux carries, the upwind node's ('upwind', "
        "first order in the axial spacing where the film cavitates) or a van Leer limited "
        "reconstruction ('limited', second order where the content is smooth)",
        one_of("upwind", "limited"),
    )
    solver: Literal["auto", "banded", "direct"] = spec(
        "auto",
        "-",
        "film factorisation: 'auto' (the kernel's choice by grid and memory), 'banded' "
        "(band Cholesky) or 'direct' (faer sparse)",
        one_of("auto", "banded", "direct"),
    )
    gumbel_flows: Literal["linear", "clamped"] = spec(
        "linear",
        "-",
        "Gümbel's end flows from the 'linear' (mass-conserving) field or the 'clamped' one "
        "the loads use",
        one_of("linear", "clamped"),
    )
    periodic_tol: float = spec(
        1e-4,
        "-",
        "settled when the distance to the periodic orbit is below tol·C",
        between(0.0, 0.1),
    )
    max_cycles: int = spec(400, "-", "cap on simulated cycles", integer(1, 1_000_000))
    settle: Settle = spec(
        "envelope",
        "-",
        "settled-state solver: 'envelope' or 'plain' cycling",
        one_of("envelope", "plain"),
    )
    jacobian: Literal["tangent", "differences"] = spec(
        "tangent",
        "-",
        "the cycle map's Jacobian for 'envelope': the steps' 'tangent' (exact, with every "
        "cycle; for 'jfo' with the start content's oil fractions held) or forward "
        "'differences' (two more cycles)",
        one_of("tangent", "differences"),
    )
    sequencing: Literal["auto", "off"] = spec(
        "auto",
        "-",
        "settle a coarse discretisation (24×8 nodes, 90 steps) from the start first and "
        "finish on this grid from its settled state: 'auto' (where it applies and leads to "
        "this grid's own settled state, else this grid from the start) or 'off' (this grid "
        "from the start only)",
        one_of("auto", "off"),
    )
    check_multistability: bool = spec(
        False,
        "-",
        "also settle from three more starts (the found state mirrored, ±0.6 C at both "
        "ends) and report in the summary whether another settled state exists",
        boolean,
    )
    verdict_check: Literal["auto", "off", "always"] = spec(
        "auto",
        "-",
        "also settle on the next coarser grid (2/3 of n_theta and n_z, at least 12×4) and "
        "report 'grid_dependent' if the verdict or the headline figures differ: 'auto' for "
        "'jfo' or a cycle in asperity contact, 'always', or 'off' (costs one more settling, "
        "about half of this one's time per cycle)",
        one_of("auto", "off", "always"),
    )
    initial_e_top: float = spec(0.0, "m", "initial lateral displacement at the crown", _DEVIATION)
    initial_e_bottom: float = spec(
        0.0, "m", "initial lateral displacement at the skirt bottom", _DEVIATION
    )

    @property
    def constant_threshold(self) -> bool:
        """The film cavitates at the constant cavity pressure (``oil.cavity_pressure``):
        ``jfo``, or ``gumbel``/``reynolds`` with ``cavitation_threshold =
        "cavity_pressure"``. Not for ``none``: the full film has no threshold at all (the
        threshold field is then unused), so its pressure is shown against the gas line."""
        return self.cavitation == "jfo" or (
            self.cavitation in ("gumbel", "reynolds")
            and self.cavitation_threshold == "cavity_pressure"
        )


EXPANSION = {"steel": 12.0e-6, "cast_iron": 10.5e-6, "aluminium": 23.1e-6}
"""Linear thermal expansion coefficients (1/K) of ``thermal.piston_material`` and
``thermal.bore_material``: typical room-temperature values (aluminium: the pure metal's,
23.1e-6; carbon steel 12e-6, grey cast iron 10.5e-6, each within about ±1e-6 across
grades). Give ``thermal.piston_expansion``/``bore_expansion`` for a particular alloy."""
_MATERIAL = one_of(*EXPANSION)


@dataclass(frozen=True)
class Thermal(_Section):
    """The running clearance from the parts' temperatures.

    Unset temperatures (the default): the clearance is ``piston.clearance`` as given. With
    ``piston_temperature`` and ``bore_temperature`` the radial clearance at running
    temperature is, ``R`` the piston radius and ``R + C`` the bore's, both at the assembly
    temperature ``T₀``:
    ``C_hot = C + (R + C) α_b (T_b − T₀) − R α_p (T_p − T₀)`` (:attr:`Case.hot_clearance`).
    The change is uniform along the piston, so the film sees it as a uniform deviation
    added to the skirt's profile (:meth:`Case.profile`); ``piston.clearance`` stays the
    assembly clearance (the eccentricity ratios e/C are to it), and the radius in the
    film's geometry stays ``R`` (its change, α ΔT ≈ 1e-3 relative, is left out: the
    clearance's, R/C ≈ 3000 times larger, is not)."""

    _name = "thermal"
    piston_material: str | None = spec(
        None,
        "-",
        "piston material: 'steel', 'cast_iron' or 'aluminium' (or piston_expansion)",
        optional(_MATERIAL),
    )
    bore_material: str | None = spec(
        None,
        "-",
        "bore (cylinder block) material: 'steel', 'cast_iron' or 'aluminium' (or bore_expansion)",
        optional(_MATERIAL),
    )
    piston_expansion: float | None = spec(
        None,
        "1/K",
        "piston's linear thermal expansion coefficient (instead of piston_material)",
        optional(within(0.0, 1e-4)),
        number=True,
    )
    bore_expansion: float | None = spec(
        None,
        "1/K",
        "bore's linear thermal expansion coefficient (instead of bore_material)",
        optional(within(0.0, 1e-4)),
        number=True,
    )
    assembly_temperature: float = spec(
        20.0, "°C", "temperature at which piston.clearance is measured", within(-50.0, 100.0)
    )
    piston_temperature: float | None = spec(
        None, "°C", "piston's running temperature", optional(within(-50.0, 300.0)), number=True
    )
    bore_temperature: float | None = spec(
        None, "°C", "bore's running temperature", optional(within(-50.0, 300.0)), number=True
    )
    bore_temperature_crankcase: float | None = spec(
        None,
        "°C",
        "bore's running temperature at its crankcase end (ζ = bore.length; default: "
        "thermal.bore_temperature, uniform)",
        optional(within(-50.0, 300.0)),
        number=True,
    )
    """°C. The bore's temperature then runs linearly from ``bore_temperature`` at its head
    end (``ζ = 0``) to this at ``ζ = bore.length``; each end's radius follows its own
    temperature, ``(R + C)(1 + α_b (T − T₀))``, so the bore gains the linear thermal taper
    ``(R + C) α_b (T_crankcase − T_head) ζ/bore.length`` (:meth:`Case.bore_profile`), on
    top of ``bore.taper_*`` or ``bore.profile_table``. :attr:`Case.hot_clearance` is the
    head end's running clearance, :attr:`Case.hot_clearance_crankcase` the other end's."""

    film_balance: FilmBalanceKind = spec(
        "none",
        "-",
        "the film's temperature: 'none' (oil.film_temperature, or the sump's), 'convective' "
        "(friction power = h A (T_f − T_s)) or 'adiabatic' (a share of it heats the oil "
        "passing through the film)",
        one_of("none", "convective", "adiabatic"),
    )
    """With a balance :func:`pistondyn.simulate` finds ``oil.film_temperature`` from it
    (:mod:`pistondyn.thermal`; needs ``oil.temperature``, the sump's and the walls'), and
    :attr:`Result.film_balance` says how."""
    heat_transfer_coefficient: float | None = spec(
        None,
        "W/(m²·K)",
        "'convective': film-to-walls heat-transfer coefficient h over the wetted band",
        optional(within(1.0, 1e7)),
        number=True,
    )
    adiabatic_fraction: float | None = spec(
        None,
        "-",
        "'adiabatic': share k of the friction power the oil passing through the film carries",
        optional(within(1e-3, 1.0)),
        number=True,
    )
    balance_tolerance: float = spec(
        0.01, "K", "the film balance's tolerance on T_f", within(1e-6, 10.0)
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        self._check_balance_fields()
        if self.bore_temperature_crankcase is not None and self.bore_temperature is None:
            raise CaseError(
                "thermal.bore_temperature_crankcase",
                self.bore_temperature_crankcase,
                "is used only with thermal.bore_temperature (the head end's) and "
                "thermal.piston_temperature: set them or leave it unset",
            )
        on = self.piston_temperature is not None or self.bore_temperature is not None
        for part, other in (("piston", "bore"), ("bore", "piston")):
            if on and getattr(self, f"{part}_temperature") is None:
                raise CaseError(
                    f"thermal.{part}_temperature",
                    None,
                    f"is needed with thermal.{other}_temperature (the clearance follows "
                    "from both parts' temperatures)",
                )
        for part in ("piston", "bore"):
            material, expansion = f"{part}_material", f"{part}_expansion"
            given = [n for n in (material, expansion) if getattr(self, n) is not None]
            if not on:
                if given:
                    raise CaseError(
                        f"thermal.{given[0]}",
                        getattr(self, given[0]),
                        "is used only with thermal.piston_temperature and "
                        "thermal.bore_temperature: set them or leave it unset",
                    )
                continue
            if len(given) == 2:
                raise CaseError(
                    f"thermal.{expansion}",
                    getattr(self, expansion),
                    f"thermal.{material} and thermal.{expansion} are alternatives: give one",
                )
            if not given:
                raise CaseError(
                    f"thermal.{material}",
                    None,
                    f"is needed with the temperatures (or give thermal.{expansion})",
                )

    def _check_balance_fields(self) -> None:
        needs = {"convective": "heat_transfer_coefficient", "adiabatic": "adiabatic_fraction"}
        for kind, name in needs.items():
            value = getattr(self, name)
            if self.film_balance == kind and value is None:
                raise CaseError(
                    f"thermal.{name}", None, f"is needed with thermal.film_balance = {kind!r}"
                )
            if self.film_balance != kind and value is not None:
                raise CaseError(
                    f"thermal.{name}",
                    value,
                    f"is used only with thermal.film_balance = {kind!r} (it is "
                    f"{self.film_balance!r}): set that or leave this unset",
                )

    @property
    def on(self) -> bool:
        """The running temperatures are given."""
        return self.piston_temperature is not None

    def expansion(self, part: str) -> float:
        """The linear expansion coefficient (1/K) of ``"piston"`` or ``"bore"``."""
        given = getattr(self, f"{part}_expansion")
        if given is not None:
            return float(given)
        return EXPANSION[getattr(self, f"{part}_material")]


SECTIONS: dict[str, type[Any]] = {
    "piston": Piston,
    "skirt": Skirt,
    "bore": Bore,
    "crank": Crank,
    "oil": Oil,
    "contact": Contact,
    "operating": Operating,
    "thermal": Thermal,
    "numerics": Numerics,
}


@dataclass(frozen=True)
class Case:
    """A compressor design, operating point and numerics. Defaults: the paper's baseline."""

    piston: Piston = field(default_factory=Piston)
    skirt: Skirt = field(default_factory=Skirt)
    bore: Bore = field(default_factory=Bore)
    crank: Crank = field(default_factory=Crank)
    oil: Oil = field(default_factory=Oil)
    contact: Contact = field(default_factory=Contact)
    operating: Operating = field(default_factory=Operating)
    numerics: Numerics = field(default_factory=Numerics)
    thermal: Thermal = field(default_factory=Thermal)

    _dilution: ClassVar[Any]
    """The sump oil's dilution, resolved once when the case is built (not a field)."""

    def __post_init__(self) -> None:
        for name, cls in SECTIONS.items():
            if not isinstance(getattr(self, name), cls):
                raise CaseError(name, getattr(self, name), f"must be a {cls.__name__}")
        p, b, c, o, n = self.piston, self.bore, self.crank, self.operating, self.numerics
        if p.pin_z > p.length:
            raise CaseError("piston.pin_z", p.pin_z, f"must lie on the piston, in [0, {p.length}]")
        if not 0.0 <= p.cg <= p.length:
            raise CaseError("piston.cg_z", p.cg_z, f"must lie on the piston, in [0, {p.length}]")
        if p.inertia_cg <= 0.0:
            raise CaseError(
                "piston.inertia",
                p.inertia,
                "must exceed mass·(cg_z − pin_z)² (inertia about the centre of mass > 0)",
            )
        if p.clearance >= 0.1 * p.radius:
            raise CaseError(
                "piston.clearance", p.clearance, f"must be < 0.1·radius = {0.1 * p.radius}"
            )
        if c.rod_length <= c.radius + abs(c.pin_offset):
            raise CaseError(
                "crank.rod_length",
                c.rod_length,
                f"must exceed crank.radius + |crank.pin_offset| = {c.radius + abs(c.pin_offset)}",
            )
        if b.length < p.length:
            raise CaseError(
                "bore.length",
                b.length,
                f"must be >= piston.length = {p.length} (the bore holds the piston at TDC)",
            )
        s = c.stroke
        if b.length - s < 0.05 * p.length:
            raise CaseError(
                "bore.length",
                b.length,
                f"must exceed the stroke {s:.6g} m by 5 % of the piston length "
                "(else the piston nearly leaves the bore at BDC)",
            )
        if o.refrigerant is None and o.discharge_pressure <= o.suction_pressure:
            raise CaseError(
                "operating.discharge_pressure",
                o.discharge_pressure,
                f"must exceed operating.suction_pressure = {o.suction_pressure}",
            )
        if n.n_theta * n.n_z > MAX_GRID_NODES:
            raise CaseError(
                "numerics.n_theta",
                n.n_theta,
                f"numerics.n_theta · numerics.n_z = {n.n_theta} · {n.n_z} = "
                f"{n.n_theta * n.n_z} must be <= {MAX_GRID_NODES} (the largest film grid)",
            )
        k = self.contact
        if k.model != "none" and k.roughness > 0.5 * p.clearance:
            raise CaseError(
                "contact.roughness",
                k.roughness,
                f"must be <= piston.clearance/2 = {0.5 * p.clearance:g} m: the asperity "
                "model holds for a roughness small against the gap (or contact.model = 'none')",
            )
        self._check_cavitation()
        self._check_oil()
        self._check_film_balance()
        self._check_skirt()
        object.__setattr__(self, "_dilution", self._dilute())
        for name, e in (
            ("initial_e_top", n.initial_e_top),
            ("initial_e_bottom", n.initial_e_bottom),
        ):
            if abs(e) >= p.clearance:
                raise CaseError(
                    f"numerics.{name}", e, f"|e| must be < piston.clearance = {p.clearance}"
                )

    def _check_cavitation(self) -> None:
        o, op, n = self.oil, self.operating, self.numerics
        if o.cavity_pressure is not None:
            if not n.constant_threshold:
                raise CaseError(
                    "oil.cavity_pressure",
                    o.cavity_pressure,
                    "is used only by numerics.cavitation = 'jfo' or by "
                    "numerics.cavitation_threshold = 'cavity_pressure' (with 'gumbel' or "
                    f"'reynolds'); numerics.cavitation is {n.cavitation!r} with threshold "
                    f"{n.cavitation_threshold!r}",
                )
            where = (
                "operating.suction_pressure"
                if op.refrigerant is None
                else (
                    f"the suction pressure ({op.refrigerant} saturated at the evaporating "
                    "temperature)"
                )
            )
            lowest = self.suction_pressure
            if op.pressure_table is not None:
                table_min = min(p for _, p in op.pressure_table)
                if table_min < lowest:
                    lowest, where = table_min, "the lowest pressure of operating.pressure_table"
            if o.cavity_pressure > lowest:
                raise CaseError(
                    "oil.cavity_pressure",
                    o.cavity_pressure,
                    f"must be <= the lowest boundary pressure of the film, {where} = {lowest} "
                    "(the oil cannot cavitate above the pressure it is fed at)",
                )
        for name, end in (("crown_fraction", "crown"), ("skirt_fraction", "skirt end")):
            fraction = getattr(o, name)
            if fraction != 1.0 and n.cavitation != "jfo":
                raise CaseError(
                    f"oil.{name}",
                    fraction,
                    f"a starved {end} (< 1) needs the mass-conserving film, "
                    f"numerics.cavitation = 'jfo' (it is {n.cavitation!r})",
                )
            if fraction != 1.0 and o.supply != "fractions":
                raise CaseError(
                    f"oil.{name}",
                    fraction,
                    f"a fraction other than 1 needs oil.supply = 'fractions' (it is {o.supply!r})",
                )
        if o.supply == "bore_film" and n.cavitation != "jfo":
            raise CaseError(
                "oil.supply",
                o.supply,
                "the oil film on the bore needs the mass-conserving film, numerics.cavitation "
                f"= 'jfo' (it is {n.cavitation!r})",
            )
        if o.bore_start_film != 0.0 and o.supply != "bore_film":
            raise CaseError(
                "oil.bore_start_film",
                o.bore_start_film,
                f"wets the bore film's model: needs oil.supply = 'bore_film' (it is {o.supply!r})",
            )
        if o.crankcase_supply != 1.0 and o.supply != "bore_film":
            raise CaseError(
                "oil.crankcase_supply",
                o.crankcase_supply,
                f"feeds the bore film's model: needs oil.supply = 'bore_film' (it is {o.supply!r})",
            )
        if n.content_transport != "upwind" and n.cavitation != "jfo":
            raise CaseError(
                "numerics.content_transport",
                n.content_transport,
                "transports the mass-conserving film's content: needs numerics.cavitation = "
                f"'jfo' (it is {n.cavitation!r})",
            )
        if n.cavitation == "jfo" and n.solver not in ("auto", "banded"):
            raise CaseError(
                "numerics.solver",
                n.solver,
                "the mass-conserving film factorises its band with a pivoted LU: 'auto' or "
                "'banded' (not 'direct')",
            )

    _TABLE_FIELDS = ("solubility_table", "viscosity_table")
    _FLORY_HUGGINS_FIELDS = (
        "flory_huggins_r",
        "flory_huggins_w0",
        "flory_huggins_w1",
        "molar_mass",
    )

    def _check_film_balance(self) -> None:
        """The sections the film's heat balance reads (:mod:`pistondyn.thermal`)."""
        o, kind = self.oil, self.thermal.film_balance
        if o.specific_heat is not None and kind != "adiabatic":
            raise CaseError(
                "oil.specific_heat",
                o.specific_heat,
                "is used only with thermal.film_balance = 'adiabatic': set that or leave "
                "this unset",
            )
        if kind == "none":
            return
        if o.temperature is None:
            raise CaseError(
                "oil.temperature",
                None,
                f"is needed with thermal.film_balance = {kind!r}: the sump's (and the "
                "walls') temperature the film is heated from",
            )
        if o.film_temperature is not None:
            raise CaseError(
                "oil.film_temperature",
                o.film_temperature,
                f"is what thermal.film_balance = {kind!r} finds: leave it unset",
            )
        if kind == "adiabatic":
            for name, why in (("density", "ρ"), ("specific_heat", "c_p")):
                if getattr(o, name) is None:
                    raise CaseError(
                        f"oil.{name}",
                        None,
                        f"is needed with thermal.film_balance = 'adiabatic' (the oil's {why})",
                    )

    def _check_oil(self) -> None:
        o = self.oil
        walther = ("viscosity_40c", "viscosity_100c", "density")
        self._check_dilution_fields()
        if o.dilution == "table":
            for name in walther:
                if getattr(o, name) is not None:
                    raise CaseError(
                        f"oil.{name}",
                        getattr(o, name),
                        "is not used with oil.dilution = 'table' (the viscosity table gives "
                        "the oil's viscosity, undiluted included): leave it unset",
                    )
            if o.viscosity != Oil.viscosity:
                raise CaseError(
                    "oil.viscosity",
                    o.viscosity,
                    "is replaced by oil.viscosity_table with oil.dilution = 'table': leave it "
                    "at its default",
                )
            return
        if o.film_temperature is not None and o.temperature is None:
            raise CaseError(
                "oil.film_temperature",
                o.film_temperature,
                "is used only with oil.temperature (the sump's); set it or leave this unset",
            )
        if o.temperature is None:
            for name in walther:
                if getattr(o, name) is not None:
                    raise CaseError(
                        f"oil.{name}",
                        getattr(o, name),
                        "is used only with oil.temperature (the viscosity from the Walther "
                        "equation); set oil.temperature or leave it unset",
                    )
            return
        given = [name for name in walther if getattr(o, name) is not None]
        if o.dilution == "flory_huggins" and not given:
            return  # the undiluted oil's viscosity is oil.viscosity at oil.temperature
        for name in walther:
            if getattr(o, name) is None:
                raise CaseError(
                    f"oil.{name}", None, "is needed with oil.temperature (the Walther equation)"
                )
        assert o.viscosity_40c is not None and o.viscosity_100c is not None
        if o.viscosity_100c >= o.viscosity_40c:
            raise CaseError(
                "oil.viscosity_100c",
                o.viscosity_100c,
                f"must be < oil.viscosity_40c = {o.viscosity_40c} (oil thins as it warms)",
            )
        if o.viscosity_100c < oil.MIN_KINEMATIC:
            raise CaseError(
                "oil.viscosity_100c",
                o.viscosity_100c,
                f"must be >= {oil.MIN_KINEMATIC} mm²/s, the range of ASTM D341's Walther form",
            )
        if o.viscosity != Oil.viscosity:
            raise CaseError(
                "oil.viscosity",
                o.viscosity,
                "is replaced by the Walther viscosity while oil.temperature is set: leave it "
                "at its default or unset oil.temperature",
            )
        film = o.temperature if o.film_temperature is None else o.film_temperature
        nu = oil.kinematic_viscosity(film, 40.0, o.viscosity_40c, 100.0, o.viscosity_100c)
        if not nu >= oil.MIN_KINEMATIC:
            raise CaseError(
                "oil.temperature" if o.film_temperature is None else "oil.film_temperature",
                film,
                f"gives ν = {nu:.3g} mm²/s, below {oil.MIN_KINEMATIC} mm²/s, the range of "
                "ASTM D341's Walther form",
            )

    def _check_dilution_fields(self) -> None:
        """Each way's fields given with it and only with it."""
        o = self.oil
        needed = {
            "none": (),
            "table": self._TABLE_FIELDS,
            "flory_huggins": self._FLORY_HUGGINS_FIELDS,
        }[o.dilution]
        for name in (*self._TABLE_FIELDS, *self._FLORY_HUGGINS_FIELDS):
            v = getattr(o, name)
            if name in needed and v is None:
                raise CaseError(
                    f"oil.{name}", None, f"is needed with oil.dilution = {o.dilution!r}"
                )
            if name not in needed and v is not None:
                raise CaseError(
                    f"oil.{name}",
                    v,
                    f"is not used with oil.dilution = {o.dilution!r}: leave it unset",
                )
        if o.dilution != "flory_huggins" and o.viscosity_interaction != 0.0:
            raise CaseError(
                "oil.viscosity_interaction",
                o.viscosity_interaction,
                "is used only with oil.dilution = 'flory_huggins': leave it 0",
            )
        if o.dilution == "none":
            return
        if o.temperature is None:
            raise CaseError(
                "oil.temperature",
                None,
                f"is needed with oil.dilution = {o.dilution!r}: the sump's (and the film's) "
                "temperature, where the oil is saturated with refrigerant",
            )
        if o.dilution == "flory_huggins" and self.operating.refrigerant is None:
            raise CaseError(
                "oil.dilution",
                o.dilution,
                "'flory_huggins' needs operating.refrigerant (its vapour pressure, fugacity "
                "and liquid viscosity)",
            )

    def _dilute(self) -> Any:
        """The sump oil's :class:`~pistondyn.dilution.Dilution` (``None`` without)."""
        o = self.oil
        if o.dilution == "none":
            return None
        from pistondyn import dilution

        assert o.temperature is not None
        if o.dilution == "table":
            assert o.solubility_table is not None and o.viscosity_table is not None
            w = dilution.table_solubility(o.solubility_table, o.temperature, self.suction_pressure)
            if o.film_temperature is None:
                mu = dilution.table_viscosity(o.viscosity_table, o.temperature, w)
            else:
                mu = dilution.table_viscosity(
                    o.viscosity_table, o.film_temperature, w, "oil.film_temperature"
                )
            return dilution.Dilution(mass_fraction=w, viscosity=mu)
        try:
            mix = self._correlation(dilution)
        except ValueError as err:  # CoolProp's, for a state its equation of state refuses
            if isinstance(err, CaseError):
                raise
            raise CaseError(
                "oil.dilution",
                o.dilution,
                f"CoolProp cannot give {self.operating.refrigerant}'s fugacity or liquid "
                f"viscosity here ({err})",
            ) from None
        lo, hi = _VISCOSITY.bounds  # type: ignore[misc]
        if not lo <= mix.viscosity <= hi:
            raise CaseError(
                "oil.viscosity_interaction",
                o.viscosity_interaction,
                f"gives a mixture viscosity of {mix.viscosity:.4g} Pa·s, outside the "
                f"viscosities a case may have ({_VISCOSITY.text} Pa·s)",
            )
        return mix

    def _correlation(self, dilution: Any) -> Any:
        """Flory–Huggins and Grunberg–Nissan (:func:`pistondyn.dilution.correlation`)."""
        o = self.oil
        assert self.operating.refrigerant is not None and o.temperature is not None
        assert o.flory_huggins_r is not None and o.flory_huggins_w0 is not None
        assert o.flory_huggins_w1 is not None and o.molar_mass is not None
        return dilution.correlation(
            self.operating.refrigerant,
            o.temperature,
            self.suction_pressure,
            r=o.flory_huggins_r,
            w0=o.flory_huggins_w0,
            w1=o.flory_huggins_w1,
            oil_molar_mass=o.molar_mass,
            oil_viscosity=self._undiluted_viscosity(),
            interaction=o.viscosity_interaction,
            film_temperature=o.film_temperature,
        )

    def _check_skirt(self) -> None:
        sk, p = self.skirt, self.piston
        if sk.profile_table is not None:
            for name in (
                "barrel_height",
                "taper_crown",
                "taper_bottom",
                "crown_relief_depth",
                "bottom_relief_depth",
            ):
                if getattr(sk, name) != 0.0:
                    raise CaseError(
                        f"skirt.{name}",
                        getattr(sk, name),
                        "a measured skirt.profile_table replaces the barrel, the taper and "
                        "the edge reliefs: leave it 0",
                    )
            z0, z1 = sk.profile_table[0][0], sk.profile_table[-1][0]
            tol = 1e-9 * p.length
            if abs(z0) > tol or abs(z1 - p.length) > tol:
                raise CaseError(
                    "skirt.profile_table",
                    sk.profile_table,
                    f"must run from z = 0 (the crown) to z = piston.length = {p.length}",
                )
        reliefs = sk.crown_relief_length + sk.bottom_relief_length
        if sk.crown_relief_depth and sk.bottom_relief_depth and reliefs > p.length:
            raise CaseError(
                "skirt.bottom_relief_length",
                sk.bottom_relief_length,
                f"the two edge reliefs overlap: crown_relief_length + bottom_relief_length = "
                f"{reliefs:g} m must be <= piston.length = {p.length}",
            )
        for edge in ("crown", "bottom"):
            length = getattr(sk, f"{edge}_relief_length")
            if getattr(sk, f"{edge}_relief_depth") and length > p.length:
                raise CaseError(
                    f"skirt.{edge}_relief_length",
                    length,
                    f"must be <= piston.length = {p.length}",
                )
        if sk.barrel_crest is not None and sk.barrel_crest > p.length:
            raise CaseError(
                "skirt.barrel_crest",
                sk.barrel_crest,
                f"must lie on the piston, in [0, {p.length}]",
            )
        t = self.thermal
        if t.on and self.hot_clearance <= 0.0:
            raise CaseError(
                "thermal.piston_temperature",
                t.piston_temperature,
                f"gives a running clearance of {self.hot_clearance:.4g} m (piston.clearance "
                f"{p.clearance:g} m at {t.assembly_temperature:g} °C): the piston seizes in "
                "the bore; it must be > 0",
            )
        self._check_bore()
        table = self.profile()
        lowest = 0.0 if table is None else min(d for _, d in table)
        lowest += self.bore_lowest
        if p.clearance + lowest - abs(sk.ovality) <= 0.0:
            value: Any
            if t.on:
                name, value = "thermal.piston_temperature", t.piston_temperature
            elif self.bore_lowest < 0.0:
                name, value = self._bore_field()
            elif sk.ovality:
                name, value = "skirt.ovality", sk.ovality
            elif sk.profile_table is not None:
                name, value = "skirt.profile_table", sk.profile_table
            else:
                # The deepest of the barrel and the two taper ends names the field.
                name, value = min(
                    (
                        ("skirt.barrel_height", sk.barrel_height),
                        ("skirt.taper_crown", sk.taper_crown),
                        ("skirt.taper_bottom", sk.taper_bottom),
                    ),
                    key=lambda f: f[1],
                )
            raise CaseError(
                name,
                value,
                "the centred piston must have a gap: piston.clearance + min δ − |δ₂| "
                f"= {p.clearance + lowest - abs(sk.ovality):.4g} m must be > 0",
            )

    def profile(self) -> list[tuple[float, float]] | None:
        """The skirt's axial profile as the kernel's piecewise-linear ``(z, δ)`` table (m),
        from the crown to the skirt bottom; ``None`` for the straight skirt (δ ≡ 0). With
        ``thermal`` temperatures the running clearance's change, ``hot_clearance − C``, is
        added to every ``δ`` (a uniform deviation is a clearance change: ``h = C + δ − e
        cos θ``).

        A barrel is tabulated with :data:`BARREL_SEGMENTS` chords and its crest as a node;
        a taper is linear, so exact on any nodes; a measured table is passed as it is."""
        table = self._skirt_profile()
        shift = self.hot_clearance - self.piston.clearance
        if shift == 0.0:
            return table
        if table is None:
            return [(0.0, shift), (float(self.piston.length), shift)]
        return [(z, d + shift) for z, d in table]

    def _check_bore(self) -> None:
        b, t = self.bore, self.thermal
        if b.profile_table is not None:
            for name in ("taper_head", "taper_crankcase"):
                if getattr(b, name) != 0.0:
                    raise CaseError(
                        f"bore.{name}",
                        getattr(b, name),
                        "a measured bore.profile_table replaces the bore's taper: leave it 0",
                    )
            z0, z1 = b.profile_table[0][0], b.profile_table[-1][0]
            tol = 1e-9 * b.length
            if abs(z0) > tol or abs(z1 - b.length) > tol:
                raise CaseError(
                    "bore.profile_table",
                    b.profile_table,
                    f"must run from ζ = 0 (the bore's head end, the crown at TDC) to "
                    f"ζ = bore.length = {b.length}",
                )
        if t.on and self.hot_clearance_crankcase <= 0.0:
            raise CaseError(
                "thermal.bore_temperature_crankcase",
                t.bore_temperature_crankcase,
                f"gives a running clearance of {self.hot_clearance_crankcase:.4g} m at the "
                "bore's crankcase end: the piston seizes there; it must be > 0",
            )

    def _bore_field(self) -> tuple[str, Any]:
        """The field that sets the bore's deepest deviation (for an error)."""
        b = self.bore
        if b.profile_table is not None:
            return "bore.profile_table", b.profile_table
        if self.thermal.bore_temperature_crankcase is not None:
            return "thermal.bore_temperature_crankcase", self.thermal.bore_temperature_crankcase
        if b.taper_head <= b.taper_crankcase:
            return "bore.taper_head", b.taper_head
        return "bore.taper_crankcase", b.taper_crankcase

    def bore_profile(self) -> list[tuple[float, float]] | None:
        """The bore's own profile as the kernel's piecewise-linear ``(ζ, δ_b)`` table (m),
        ``ζ`` from the bore's head end (the crown's position at TDC) to ``bore.length``;
        ``None`` for the straight bore (the film is then computed exactly as without one).
        The measured ``bore.profile_table`` or the taper, plus the thermal taper of
        ``thermal.bore_temperature_crankcase``: ``(R + C) α_b (T_crankcase − T_head)`` at
        ``ζ = bore.length``, linear (so exact at the table's nodes)."""
        b = self.bore
        if b.profile_table is not None:
            table = [(float(z), float(d)) for z, d in b.profile_table]
        else:
            table = [(0.0, float(b.taper_head)), (float(b.length), float(b.taper_crankcase))]
        rise = self.hot_clearance_crankcase - self.hot_clearance
        if rise != 0.0:
            table = [(z, d + rise * z / b.length) for z, d in table]
        if all(d == 0.0 for _, d in table):
            return None
        return table

    @property
    def bore_lowest(self) -> float:
        """The bore's smallest deviation (m, :meth:`bore_profile`; 0 for a straight bore)."""
        table = self.bore_profile()
        return 0.0 if table is None else min(d for _, d in table)

    @property
    def hot_clearance_crankcase(self) -> float:
        """The radial clearance at the running temperatures at the bore's crankcase end
        (m): :attr:`hot_clearance` with ``thermal.bore_temperature_crankcase`` for the
        bore's (the head end's ``thermal.bore_temperature`` when it is unset)."""
        t, p = self.thermal, self.piston
        if not t.on or t.bore_temperature_crankcase is None:
            return self.hot_clearance
        assert t.bore_temperature is not None
        rise = (p.radius + p.clearance) * t.expansion("bore")
        return self.hot_clearance + rise * (t.bore_temperature_crankcase - t.bore_temperature)

    @property
    def hot_clearance(self) -> float:
        """The radial clearance at the running temperatures (m): ``piston.clearance``, or
        with ``thermal`` temperatures ``C + (R + C) α_b (T_b − T₀) − R α_p (T_p − T₀)``."""
        t, p = self.thermal, self.piston
        if not t.on:
            return p.clearance
        assert t.piston_temperature is not None and t.bore_temperature is not None
        bore = (p.radius + p.clearance) * t.expansion("bore")
        bore *= t.bore_temperature - t.assembly_temperature
        piston = p.radius * t.expansion("piston") * (t.piston_temperature - t.assembly_temperature)
        return p.clearance + bore - piston

    def _skirt_profile(self) -> list[tuple[float, float]] | None:
        sk, length = self.skirt, self.piston.length
        if sk.profile_table is not None:
            if all(d == 0.0 for _, d in sk.profile_table):
                return None
            return [(float(z), float(d)) for z, d in sk.profile_table]
        shapes = (sk.barrel_height, sk.taper_crown, sk.taper_bottom)
        if all(v == 0.0 for v in shapes) and not sk.crown_relief_depth + sk.bottom_relief_depth:
            return None
        crest = 0.5 * length if sk.barrel_crest is None else sk.barrel_crest
        zs = (
            np.linspace(0.0, length, BARREL_SEGMENTS + 1)
            if sk.barrel_height
            else np.array([0.0, length])
        )
        zs = np.unique(np.append(zs, crest if sk.barrel_height else []))
        # The reliefs' ends are nodes of the table (each relief is linear in between).
        top_end = sk.crown_relief_length if sk.crown_relief_depth else None
        bottom_end = length - sk.bottom_relief_length if sk.bottom_relief_depth else None
        zs = np.unique(np.append(zs, [z for z in (top_end, bottom_end) if z is not None]))
        reach = max(crest, length - crest)
        barrel = sk.barrel_height * ((zs - crest) / reach) ** 2
        taper = sk.taper_crown + (sk.taper_bottom - sk.taper_crown) * zs / length
        relief = np.zeros_like(zs)
        if top_end is not None:
            relief += sk.crown_relief_depth * np.clip(1.0 - zs / top_end, 0.0, None)
        if bottom_end is not None:
            up = (zs - bottom_end) / sk.bottom_relief_length
            relief += sk.bottom_relief_depth * np.clip(up, 0.0, None)
        dev = barrel + taper + relief
        return [(float(z), float(d)) for z, d in zip(zs, dev, strict=True)]

    def deviation(self, z: Any) -> Any:
        """``δ(z)`` (m) of :meth:`profile` at ``z`` (m below the crown), linear between its
        nodes (0 for the straight skirt)."""
        table = self.profile()
        if table is None:
            return np.zeros_like(np.asarray(z, dtype=float))
        t = np.asarray(table)
        return np.interp(z, t[:, 0], t[:, 1])

    @property
    def viscosity(self) -> float:
        """The film's dynamic viscosity (Pa·s): ``oil.viscosity``, or with
        ``oil.temperature`` the Walther equation's ``ρ ν(T)``; with ``oil.dilution`` the
        mixture's (:attr:`dilution`); at ``oil.film_temperature`` when given."""
        if self._dilution is not None:
            return float(self._dilution.viscosity)
        return self._undiluted_viscosity()

    def _undiluted_viscosity(self) -> float:
        """The undiluted oil's viscosity at the film's temperature (Pa·s)."""
        o = self.oil
        if o.temperature is None or o.viscosity_40c is None:
            return o.viscosity
        assert o.viscosity_100c is not None and o.density is not None
        film = o.temperature if o.film_temperature is None else o.film_temperature
        return oil.dynamic_viscosity(film, o.viscosity_40c, o.viscosity_100c, o.density)

    @property
    def dilution(self) -> Any:
        """The sump oil saturated with refrigerant (a :class:`pistondyn.dilution.Dilution`:
        the dissolved mass fraction, the mixture's viscosity), or ``None`` without
        ``oil.dilution``."""
        return self._dilution

    @property
    def cavity_pressure(self) -> float:
        """The cavity pressure in use (Pa): ``oil.cavity_pressure``, or the suction pressure."""
        o = self.oil
        return self.suction_pressure if o.cavity_pressure is None else o.cavity_pressure

    @property
    def suction_pressure(self) -> float:
        """The suction (crankcase) pressure in use (Pa, absolute): ``operating.suction_pressure``,
        or with ``operating.refrigerant`` its saturation pressure at the evaporating
        temperature."""
        return self.operating._point[0]

    @property
    def discharge_pressure(self) -> float:
        """The discharge pressure in use (Pa, absolute): ``operating.discharge_pressure``, or
        with ``operating.refrigerant`` its saturation pressure at the condensing
        temperature."""
        return self.operating._point[1]

    @property
    def polytropic_exponent(self) -> float:
        """The compression's polytropic exponent in use (-): ``operating.polytropic_exponent``;
        unset, the refrigerant vapour's ``c_p/c_v`` at the suction state, or without a
        refrigerant :data:`DEFAULT_POLYTROPIC_EXPONENT` (1.10, the paper's)."""
        return self.operating._point[2]

    def replace(self, changes: Mapping[str, Any]) -> Case:
        """A new case with dotted fields changed, e.g. ``{"oil.viscosity": 7e-3}``. A table
        field (``operating.pressure_table``, ``skirt.profile_table``) takes any sequence of
        pairs or an ``n × 2`` array."""
        if not isinstance(changes, Mapping):
            raise CaseError(
                "changes",
                changes,
                'must be a mapping of dotted field names to values, e.g. {"oil.viscosity": 7e-3}',
            )
        sections: dict[str, dict[str, Any]] = {}
        for key, value in changes.items():
            if not isinstance(key, str):
                raise CaseError(
                    repr(key), value, "a field name must be a dotted string, e.g. 'oil.viscosity'"
                )
            section, _, name = key.partition(".")
            if section not in SECTIONS:
                raise CaseError(key, value, "unknown section; one of " + ", ".join(SECTIONS))
            names = {f.name for f in dataclasses.fields(SECTIONS[section])}
            if name not in names:
                raise CaseError(
                    key, value, f"unknown field of {section}; one of " + ", ".join(sorted(names))
                )
            sections.setdefault(section, {})[name] = value
        updated = {s: dataclasses.replace(getattr(self, s), **kv) for s, kv in sections.items()}
        return dataclasses.replace(self, **updated)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Nested plain values (``None`` fields and fields other fields give left out), the
        TOML layout."""
        out: dict[str, dict[str, Any]] = {}
        for name in SECTIONS:
            sec = getattr(self, name)
            values = {}
            derived = sec.derived() if hasattr(sec, "derived") else ()
            for f in dataclasses.fields(sec):
                v = getattr(sec, f.name)
                if v is None or f.name in derived:
                    continue
                values[f.name] = [list(row) for row in v] if isinstance(v, tuple) else v
            out[name] = values
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Case:
        """A case from nested values; unknown sections or fields are errors."""
        if not isinstance(data, Mapping):
            raise CaseError("<case>", data, "must be a table of sections")
        changes: dict[str, Any] = {}
        for section, values in data.items():
            if section not in SECTIONS:
                raise CaseError(section, values, "unknown section; one of " + ", ".join(SECTIONS))
            if not isinstance(values, Mapping):
                raise CaseError(section, values, "must be a table of fields")
            for name, value in values.items():
                changes[f"{section}.{name}"] = value
        return cls().replace(changes)

    @classmethod
    def from_toml(cls, path: str | Path) -> Case:
        """Read a case file (UTF-8, a byte-order mark allowed). Errors name the file, the
        dotted field, the value and the rule; a file that cannot be read as a whole raises
        :class:`~pistondyn.errors.CaseFileError`."""
        if isinstance(path, bytes) or not isinstance(path, str | PathLike):
            raise CaseError("path", path, "must be the case file's path (a str or a Path)")
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8-sig")
        except OSError as err:
            raise CaseFileError(str(p), f"cannot read the case file ({err.strerror})") from err
        except UnicodeDecodeError as err:
            raise CaseFileError(str(p), f"cannot read the case file (not UTF-8: {err})") from err
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as err:
            raise CaseFileError(str(p), f"malformed TOML: {err}") from err
        if not data:
            raise CaseFileError(str(p), "empty case file; to run the baseline give no file")
        try:
            return cls.from_dict(data)
        except CaseError as err:
            raise CaseError(f"{p}: {err.field}", err.value, err.rule) from err

    def to_toml(self, path: str | Path | None = None) -> str:
        """Write (and return) the case as TOML, one comment line per field with its unit."""
        lines = ["# pistondyn case file: SI units (m, kg, s, Pa, Hz)."]
        for name, cls in SECTIONS.items():
            sec = getattr(self, name)
            lines += ["", f"[{name}]"]
            derived = sec.derived() if hasattr(sec, "derived") else ()
            for f in dataclasses.fields(cls):
                v = getattr(sec, f.name)
                rule = f.metadata["check"]
                also = f"; {rule.text}" if isinstance(rule, Rule) and rule.text else ""
                lines.append(f"# {f.metadata['doc']} ({f.metadata['unit']}){also}")
                if f.name in derived:
                    shown = _toml_value(getattr(self, f.name))
                    lines.append(f"# {f.name} = {shown} (from operating.refrigerant)")
                    continue
                if v is None:
                    lines.append(f"# {f.name} = (unset)")
                    continue
                lines.append(f"{f.name} = {_toml_value(v)}")
        text = "\n".join(lines) + "\n"
        if path is not None:
            Path(path).write_text(text, encoding="utf-8")
        return text

    @staticmethod
    def describe(key: str) -> tuple[str, str]:
        """``(meaning, SI unit)`` of a dotted field, e.g. ``("radial clearance C", "m")``."""
        section, _, name = key.partition(".")
        if section not in SECTIONS:
            raise KeyError(key)
        for f in dataclasses.fields(SECTIONS[section]):
            if f.name == name:
                return str(f.metadata["doc"]), str(f.metadata["unit"])
        raise KeyError(key)

    def get(self, key: str) -> Any:
        """The value of a dotted field."""
        section, _, name = key.partition(".")
        if section not in SECTIONS or not hasattr(getattr(self, section), name):
            raise KeyError(key)
        return getattr(getattr(self, section), name)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(float(v))  # shortest repr: reads back to the same float
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, tuple | list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} to TOML")
