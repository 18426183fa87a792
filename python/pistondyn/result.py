"""The settled cycle as data: :class:`Result` (per-step series), :class:`Summary` (cycle
figures), their file format and DataFrame.

All values SI. Sample ``k`` of every series is the end of crank step ``k``, at crank angle
``(k + 1) Δφ`` from TDC; the last sample is TDC again (``2π``).
"""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, TypeAlias

import numpy as np
import numpy.typing as npt

from pistondyn import series, units
from pistondyn.case import Case
from pistondyn.cycle_map import Bore, bore_cells
from pistondyn.errors import CaseError, ResultFileError
from pistondyn.replay import replay_film, replay_steps

if TYPE_CHECKING:
    import pandas as pd

Array = npt.NDArray[np.float64]
State: TypeAlias = tuple[float, float, float, float]

MIN_PLAUSIBLE_FILM = 0.5e-6
"""A settled minimum film below this (m) is physically doubtful: surface roughness of
honed bores and ground skirts is of this order, and the smooth-film model stops holding."""
MAX_PLAUSIBLE_ECCENTRICITY = 0.95
"""A settled eccentricity above this (over C) is physically doubtful for the same reason."""
MIXED_LUBRICATION_LAMBDA = 3.0
"""With asperity contact modelled: a settled minimum ``λ = h/σ`` below this is mixed
lubrication (the asperities carry part of the side load; the Hu et al. fit,
``contact.asperity_model = "hu_fit"``, is 4× low at λ = 3, docs/theory.md), a doubt on
the film result."""
MAX_BOUNDARY_FRICTION_SHARE = 0.01
"""With asperity contact modelled: boundary friction above this share of the friction power
(``boundary_friction_power / friction_power``) is doubtful — the result then depends on the
boundary friction coefficient and the roughness model more than on the film."""
MAX_OIL_IMBALANCE = 0.25
"""A cycle whose mean inflow and leakage differ by more than this share of the larger of the
two (``|q_in − q_out| / max(|q_in|, |q_out|)``) does not conserve oil: its leakage is not a
flow of the film (Swift–Stieber loses or creates oil where the film re-forms,
docs/validation.md)."""


def plausibility(
    min_film: float,
    max_eccentricity_ratio: float,
    asperities: bool = False,
    *,
    min_lambda: float = math.nan,
    boundary_share: float = math.nan,
    oil_inflow: float = math.nan,
    oil_leakage: float = math.nan,
    bore_film: bool = False,
) -> tuple[str, ...]:
    """Why a cycle with these figures is physically doubtful (empty when it is not).

    ``min_film`` (m) below :data:`MIN_PLAUSIBLE_FILM` without an asperity model; with the
    asperity contact modelled (``asperities``) a thin film is judged by ``min_lambda``
    (``h/σ``, below :data:`MIXED_LUBRICATION_LAMBDA`: mixed lubrication) and by
    ``boundary_share`` (boundary over total friction power, above
    :data:`MAX_BOUNDARY_FRICTION_SHARE`); a piston on the bore (``max_eccentricity_ratio``
    over C above :data:`MAX_PLAUSIBLE_ECCENTRICITY`) always is (its skirt would deform); the
    cycle means ``oil_inflow`` and ``oil_leakage`` (m³/s) that differ by more than
    :data:`MAX_OIL_IMBALANCE` of the larger one are an oil balance that does not close
    (with ``bore_film``, ``oil.supply = "bore_film"``, the gap's store may still be changing
    with the oil on the bore: the cycle has not settled). Undefined (nan) figures are not
    judged."""
    doubts = []
    if min_film < MIN_PLAUSIBLE_FILM and not asperities:
        doubts.append(
            f"minimum film {units.MIN_FILM.format(min_film)} is below "
            f"{units.MIN_FILM.format(MIN_PLAUSIBLE_FILM)}: asperity contact likely, the "
            "smooth-film model is strained"
        )
    if asperities and min_lambda < MIXED_LUBRICATION_LAMBDA:
        doubts.append(
            f"minimum λ = h/σ {min_lambda:.2f} (film {units.MIN_FILM.format(min_film)}) is "
            f"below {MIXED_LUBRICATION_LAMBDA:g}: mixed lubrication, the asperities carry part "
            "of the load"
        )
    if asperities and boundary_share > MAX_BOUNDARY_FRICTION_SHARE:
        doubts.append(
            f"boundary (asperity) friction is {boundary_share:.1%} of the friction power "
            f"(above {MAX_BOUNDARY_FRICTION_SHARE:.0%}): the result depends on the contact "
            "model's friction coefficient and roughness"
        )
    if max_eccentricity_ratio > MAX_PLAUSIBLE_ECCENTRICITY:
        doubts.append(
            f"max eccentricity {max_eccentricity_ratio:.3f} C exceeds "
            f"{MAX_PLAUSIBLE_ECCENTRICITY} C: the piston nearly touches the bore"
        )
    scale = max(abs(oil_inflow), abs(oil_leakage))
    if scale > 0 and abs(oil_inflow - oil_leakage) > MAX_OIL_IMBALANCE * scale:
        doubts.append(
            f"the oil balance does not close: inflow at the crown "
            f"{units.OIL_LEAKAGE.format(oil_inflow)} against a leakage of "
            f"{units.OIL_LEAKAGE.format(oil_leakage)} (they differ by "
            f"{abs(oil_inflow - oil_leakage) / scale:.0%} of the larger, above "
            f"{MAX_OIL_IMBALANCE:.0%}): "
            + (
                "the oil in the gap is still changing with the oil on the bore (the cycle "
                "has not settled)"
                if bore_film
                else "the cavitation model loses or creates oil"
            )
        )
    return tuple(doubts)


def _ranges(angle: Array, flag: npt.NDArray[np.bool_]) -> tuple[tuple[float, float], ...]:
    """The runs of ``flag`` as ``(first, last)`` values of ``angle`` (``(0, 2π)``: all)."""
    if len(flag) and bool(np.all(flag)):
        return ((0.0, 2.0 * math.pi),)
    out: list[tuple[float, float]] = []
    start: int | None = None
    for k, f in enumerate(flag):
        if f and start is None:
            start = k
        if start is not None and (not f or k == len(flag) - 1):
            last = k if f else k - 1
            out.append((float(angle[start]), float(angle[last])))
            start = None
    if len(out) > 1 and flag[0] and flag[-1]:
        # The cycle is periodic: a run through TDC is one range, from its start before TDC
        # to its end after it.
        out = [(out[-1][0], out[0][1]), *out[1:-1]]
    return tuple(out)


@dataclass(frozen=True)
class Summary:
    """Cycle figures of the settled orbit. SI units (see :data:`pistondyn.units.SUMMARY`)."""

    friction_power: float
    """Cycle mean of ``−(F_f + F_fc) U`` (W): the film's and the asperities' (boundary)
    friction."""
    oil_leakage: float
    """Cycle mean flow out through the band's lower end, relative to that end (m³/s)."""
    oil_leakage_mass: float
    """:attr:`oil_leakage` as a mass rate (kg/s): times the oil's density at the film's
    temperature (:func:`film_density`, the ``ρ`` of the film's ``μ = ρ ν``); nan when the
    case gives no density (``oil.density`` unset, or a diluted film, whose mixture density
    the case does not know)."""
    min_film: float
    """Minimum film thickness over the cycle (m)."""
    min_film_angle: float
    """Crank angle of the minimum film (rad from TDC)."""
    max_eccentricity_ratio: float
    """Largest ``|e|/C`` over the wetted band and the cycle."""
    oil_inflow: float
    """Cycle mean flow in through the crown end of the band, relative to the crown (m³/s)."""
    oil_imbalance: float
    """``(oil_inflow − oil_leakage)/oil_leakage``: how well the cycle's oil balance closes
    (0 for a periodic, mass-conserving film; Swift–Stieber loses oil where it re-forms)."""
    mass_residual_ratio: float
    """``jfo``: the largest per-step oil balance residual ``|ΔV/Δt − inflow + leakage|`` over
    the flow amplitude ``max(|inflow|, |leakage|)`` (nan for the other models)."""
    film_friction_power: float
    """Cycle mean of ``−F_f U`` (W): the hydrodynamic part of the friction power."""
    boundary_friction_power: float
    """Cycle mean of ``−F_fc U`` (W): the asperities' boundary friction."""
    peak_contact_force: float
    """Largest ``|F_c|`` over the cycle (N): the net lateral resultant of the asperity
    pressure, not the load the asperities carry (:attr:`peak_contact_normal_load`)."""
    peak_contact_normal_load: float
    """Largest total asperity normal load ``W_c = ∫∫ p_c dA`` over the cycle (N, ``>= 0``):
    the pressure on opposite sides of the ring adds up here and cancels in ``F_c``."""
    wear_load: float
    """The Archard wear load of the cycle, ``∫∫∫ p_c |U| dA dt`` (N·m per cycle, ``>= 0``):
    the asperity contact pressure times the sliding distance, over the skirt and the
    cycle (Archard's law makes the worn volume per cycle ``k/H`` times it, with the wear
    coefficient ``k`` and the hardness ``H``). The kernel's total asperity normal load
    ``W_c`` of each recorded step times that step's ``|U| Δt``, summed over the cycle
    (:func:`wear_load`); :meth:`Result.wear_map` says where on the skirt it falls."""
    min_lambda: float
    """Smallest ``λ = h_min/σ`` over the cycle (the asperities touch below 7 with the
    default Gaussian law, below 4 with the Hu et al. fit)."""
    peak_lateral_energy: float
    """Largest lateral kinetic energy ``½ m ẋ_g² + ½ I_g α̇²`` over the cycle (J): the slap
    indicator."""
    peak_lateral_energy_angle: float
    """Crank angle of that peak (rad from TDC)."""
    lateral_work_side_force: float
    """Work of the rod's side force on the lateral motion over the cycle, ``∮ T_x ẋ_pin dt``
    (J; the energy balance of the lateral motion, :func:`lateral_energy_terms`)."""
    lateral_work_film_pressure: float
    """Work of the film's pressure loads, ``∮ (F_h ẋ_pin + M_h α̇) dt`` (J; negative: the
    film takes energy from the lateral motion, its squeeze damping)."""
    lateral_work_friction_moment: float
    """Work of the film friction's moment about the pin, ``∮ M_f α̇ dt`` (J)."""
    lateral_work_contact: float
    """Work of the asperity loads, ``∮ (F_c ẋ_pin + (M_c + M_fc) α̇) dt`` (J)."""
    lateral_kinetic_energy_change: float
    """Change of the lateral kinetic energy over the cycle, end minus start (J; 0 for a
    periodic orbit, to the settling tolerance)."""
    lateral_energy_residual: float
    """The balance: the four works minus the kinetic energy's change (J). The implicit step
    itself dissipates ``½ Σ Δvᵀ M Δv`` per cycle (:attr:`lateral_step_dissipation`), so the
    residual is that, ≥ 0 and first order in the step, not 0."""
    lateral_step_dissipation: float
    """What the implicit (backward Euler) velocity step dissipates over the cycle,
    ``½ Σ_k Δv_kᵀ M Δv_k`` with the lateral mass matrix ``M`` (J; ``O(Δt)``)."""
    film_viscosity: float
    """The film's dynamic viscosity (Pa·s, :attr:`Case.viscosity`): the oil's, or with
    ``oil.dilution`` the mixture's."""
    dissolved_fraction: float
    """Refrigerant mass fraction of the sump oil and the film (kg/kg, ``oil.dilution``; nan
    without)."""
    running_clearance: float
    """The radial clearance at the running temperatures (m, :attr:`Case.hot_clearance`):
    ``piston.clearance`` without ``thermal`` temperatures."""
    running_clearance_crankcase: float
    """The running clearance at the bore's crankcase end (m,
    :attr:`Case.hot_clearance_crankcase`): :attr:`running_clearance` unless
    ``thermal.bore_temperature_crankcase`` differs from the head end's."""
    film_temperature: float
    """The film's temperature (°C) where its viscosity is taken: ``oil.film_temperature``
    (given, or found by ``thermal.film_balance``), else ``oil.temperature``; nan when the
    case gives the viscosity without a temperature."""
    indicated_power: float
    """The cycle's indicated power ``−f ∮ p dV`` (W): the work the piston does on the gas
    per revolution (the trapezoid rule over the steps, periodic; ``V = π R² (c s_stroke +
    s)``), times the crank speed."""
    friction_share: float
    """``friction_power / indicated_power`` (-): what the piston–bore friction costs per
    unit of the gas's indicated power."""
    oil_to_cylinder: float
    """``oil.supply = "bore_film"``: the oil carried into the cylinder past the crown over
    the cycle (m³ per cycle; nan for the other supplies), ``Σ cylinder_oil_flow Δt``."""
    oil_from_crankcase: float
    """``oil.supply = "bore_film"``: the net oil the crankcase supplies at the band's lower
    end over the cycle (m³ per cycle; nan otherwise). Over a settled cycle it equals
    :attr:`oil_to_cylinder` plus the change of the oil on the bore and in the gap."""
    cycles: int
    """Cycles simulated to settle (Jacobian probes included)."""
    multistable: bool | None = None
    """Another settled state was found from other starts (``numerics.check_multistability``;
    ``None``: not checked). :attr:`Result.other_states` has them."""
    plausibility: tuple[str, ...] = ()
    """Why the cycle is physically doubtful (minimum film below 0.5 µm without an asperity
    model, eccentricity above 0.95 C); empty when it is not."""
    contact_ranges: tuple[tuple[float, float], ...] = ()
    """Crank-angle ranges (rad from TDC, first and last step) with asperity contact; a
    range through TDC starts after its end (``(5.0, 0.9)``); contact over the whole cycle
    is the one range ``(0, 2π)``."""
    grid_check: str = ""
    """The verdict on the next coarser grid against this one's, in words
    (``numerics.verdict_check``; ``""``: not checked). :attr:`Result.grid_check` has the
    numbers; when they differ the result's status is ``"grid_dependent"``."""

    def to_dict(self) -> dict[str, object]:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def __eq__(self, other: object) -> bool:
        # Field by field, an undefined (nan) figure equal to an undefined one.
        if not isinstance(other, Summary):
            return NotImplemented
        for f in dataclasses.fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            same_nan = isinstance(a, float) and isinstance(b, float) and a != a and b != b
            if a != b and not same_nan:
                return False
        return True

    __hash__ = None  # type: ignore[assignment]

    def figures(self) -> str:
        """``"friction power 7.974 W, oil leakage 4.142 cm³/h, …"`` (undefined ones left out)."""
        return ", ".join(
            f"{q.label} {q.format(getattr(self, q.name))}"
            for q in units.SUMMARY
            if np.isfinite(getattr(self, q.name)) or not q.optional
        )

    def contact_text(self) -> str:
        """``"58–119°, 284–55° (through TDC)"`` (crank angles in contact), ``"the whole
        cycle"`` or ``"none"``."""
        if not self.contact_ranges:
            return "none"
        parts = []
        for a, b in self.contact_ranges:
            if b < a:
                parts.append(f"{np.degrees(a):.0f}–{np.degrees(b):.0f}° (through TDC)")
            elif (a, b) == (0.0, 2.0 * math.pi):
                parts.append("the whole cycle")
            else:
                parts.append(f"{np.degrees(a):.0f}–{np.degrees(b):.0f}°")
        return ", ".join(parts)

    def __str__(self) -> str:
        contact = f"; asperity contact at {self.contact_text()}" if self.contact_ranges else ""
        return f"{self.figures()}{contact}; {self.cycles} cycles"


# Per-step series: (attribute, column name with its SI unit), from the one table.
COLUMNS: tuple[tuple[str, str], ...] = series.columns()
# Series that results written before they existed lack (read back as nan).
_LATER_COLUMNS = series.LATER


VERDICT_TOLERANCE = 0.25
"""Headline figures of two grids' verdicts agree within this relative difference (friction
power, oil leakage, minimum film; with asperities modelled the minimum film also within
:data:`VERDICT_LAMBDA_TOLERANCE` σ)."""
VERDICT_LAMBDA_TOLERANCE = 0.1
"""With asperities modelled, minimum films within this many roughnesses σ agree."""


@dataclass(frozen=True)
class FilmBalance:
    """How ``thermal.film_balance`` found the film's temperature (:mod:`pistondyn.thermal`)."""

    kind: str
    """``"convective"`` or ``"adiabatic"``."""
    temperature: float
    """The film's temperature (°C), ``oil.film_temperature`` of the result's case."""
    conductance: float
    """``G`` (W/K) at the solution: ``h A``, or ``ρ c_p Q̄ / k``."""
    residual: float
    """``T_f − T_s − P̄/G`` at the solution (K)."""
    history: tuple[tuple[float, float], ...]
    """Every evaluation's ``(T_f °C, P̄ W)``, in order (each one settled cycle)."""

    @staticmethod
    def from_dict(d: dict[str, Any]) -> FilmBalance:
        return FilmBalance(
            kind=str(d["kind"]),
            temperature=float(d["temperature"]),
            conductance=float(d["conductance"]),
            residual=float(d["residual"]),
            history=tuple((float(t), float(p)) for t, p in d["history"]),
        )


@dataclass(frozen=True)
class GridVerdict:
    """The verdict of the same case settled on the next coarser grid
    (``numerics.verdict_check``), and whether it agrees with the result's own."""

    n_theta: int
    """The coarser grid's nodes around the piston."""
    n_z: int
    """… and along the band."""
    status: str
    """Its status: ``"ok"``, ``"not_settled"``, ``"drifting"`` or ``"failed"``."""
    friction_power: float = math.nan
    """Its summary's friction power (W; nan when it failed)."""
    oil_leakage: float = math.nan
    """Its oil leakage (m³/s)."""
    min_film: float = math.nan
    """Its minimum film (m)."""
    error: str = ""
    """Why it failed (the error's type and message), or ``""``."""
    agrees: bool = True
    """Same status and the headline figures within :data:`VERDICT_TOLERANCE`."""
    differences: tuple[str, ...] = ()
    """What differs, in words (empty when it agrees)."""

    def figures(self) -> str:
        """``"friction power 11.64 W, oil leakage 5.503 cm³/h, minimum film 0.112 µm"``."""
        if self.status == "failed":
            return self.error
        return ", ".join(
            f"{q.label} {q.format(getattr(self, q.name))}"
            for q in (units.FRICTION_POWER, units.OIL_LEAKAGE, units.MIN_FILM)
        )

    def text(self, own: str, n_theta: int, n_z: int) -> str:
        """The comparison in words, with the result's own status ``own`` and grid."""
        verdict = "agrees" if self.agrees else "DIFFERS"
        head = (
            f"the verdict on the coarser {self.n_theta}×{self.n_z} grid {verdict} with that "
            f"on {n_theta}×{n_z}: {self.status} ({self.figures()}) against {own}"
        )
        return f"{head} — {'; '.join(self.differences)}" if self.differences else head

    def to_dict(self) -> dict[str, object]:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    @staticmethod
    def from_dict(d: dict[str, object]) -> GridVerdict:
        def num(v: object) -> float:
            return math.nan if v is None else float(v)  # type: ignore[arg-type]

        return GridVerdict(
            n_theta=int(d["n_theta"]),  # type: ignore[call-overload]
            n_z=int(d["n_z"]),  # type: ignore[call-overload]
            status=str(d["status"]),
            friction_power=num(d.get("friction_power")),
            oil_leakage=num(d.get("oil_leakage")),
            min_film=num(d.get("min_film")),
            error=str(d.get("error", "")),
            agrees=bool(d.get("agrees", True)),
            differences=tuple(str(x) for x in d.get("differences", ())),  # type: ignore[attr-defined]
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, GridVerdict):
            return NotImplemented
        a, b = self.to_dict(), other.to_dict()
        return all(
            a[k] == b[k] or (isinstance(a[k], float) and a[k] != a[k] and b[k] != b[k]) for k in a
        )

    __hash__ = None  # type: ignore[assignment]


def compare_verdicts(
    fine: Result, coarse: Result | None, n_theta: int, n_z: int, error: str = ""
) -> GridVerdict:
    """How ``coarse`` (the same case on an ``n_theta × n_z`` grid; ``None`` when it failed
    with ``error``) compares with ``fine``: the status must be the same, and friction
    power, oil leakage and minimum film within :data:`VERDICT_TOLERANCE` (relative; the
    minimum film, with asperities modelled, or within :data:`VERDICT_LAMBDA_TOLERANCE` σ)."""
    if coarse is None:
        return GridVerdict(
            n_theta,
            n_z,
            "failed",
            error=error,
            agrees=False,
            differences=(f"it failed there, {fine.status} here",),
        )
    a, b = fine.summary, coarse.summary
    diffs = []
    if coarse.status != fine.status:
        diffs.append(f"status {coarse.status} there, {fine.status} here")
    sigma = fine.case.contact.roughness if fine.case.contact.model != "none" else 0.0
    for q in (units.FRICTION_POWER, units.OIL_LEAKAGE, units.MIN_FILM):
        x, y = float(getattr(a, q.name)), float(getattr(b, q.name))
        scale = max(abs(x), abs(y))
        close = abs(x - y) <= VERDICT_TOLERANCE * scale
        if q is units.MIN_FILM:
            close = close or abs(x - y) <= VERDICT_LAMBDA_TOLERANCE * sigma
        if not close:
            diffs.append(
                f"{q.label} {q.format(y)} there, {q.format(x)} here "
                f"({abs(x - y) / scale:.0%} apart, more than {VERDICT_TOLERANCE:.0%})"
            )
    return GridVerdict(
        n_theta,
        n_z,
        coarse.status,
        friction_power=b.friction_power,
        oil_leakage=b.oil_leakage,
        min_film=b.min_film,
        agrees=not diffs,
        differences=tuple(diffs),
    )


def film_density(case: Case) -> float | None:
    """The film's density (kg/m³) where the case gives it: ``oil.density``, which the case
    takes at the film's temperature (its viscosity is ``ρ ν(T_film)``, :attr:`Case.viscosity`).
    ``None`` without ``oil.density`` and with ``oil.dilution``: the mixture's density is not
    the oil's (refrigerant liquid is denser) and the case has no data for it, so no mass
    rate is guessed."""
    o = case.oil
    if o.density is None or o.dilution != "none":
        return None
    return float(o.density)


def _film_temperature(case: Case) -> float:
    """:attr:`Summary.film_temperature` (°C)."""
    o = case.oil
    t = o.temperature if o.film_temperature is None else o.film_temperature
    return math.nan if t is None else float(t)


def indicated_power(r: Result) -> float:
    """``−f ∮ p dV`` (W) over the result's steps, which cover one revolution evenly: the
    trapezoid rule, closed periodically, with the cylinder volume ``π R² (c·stroke + s)``.
    For the ideal valve cycle it is the closed form
    ``f n/(n−1) p_s (V_BDC − V_c (p_d/p_s)^(1/n)) ((p_d/p_s)^((n−1)/n) − 1)`` to 4e-5 at
    360 steps (tests/test_result_designer.py)."""
    c = r.case
    area = math.pi * c.piston.radius**2
    volume = area * (c.operating.clearance_volume_ratio * c.crank.stroke + r.displacement)
    p = np.asarray(r.cylinder_pressure, dtype=np.float64)
    work = float(np.sum(0.5 * (p + np.roll(p, -1)) * (np.roll(volume, -1) - volume)))
    return -work * c.operating.speed


def wear_load(r: Result) -> float:
    """The Archard wear load of ``r``'s cycle, ``∫∫∫ p_c |U| dA dt`` (N·m per cycle):
    ``Σ_k W_c,k |U_k| Δt`` over the recorded steps, with ``W_c,k`` the kernel's total
    asperity normal load of step ``k`` (its film at the step's held positions, trapezoid in
    ``z``, rectangle in θ) and ``U_k`` the step's sliding speed (its end's, the speed the
    kernel's boundary friction of the step uses; ``Δt = 1/(f · steps)``): the rule of the
    boundary friction power, ``Σ |F_fc U| Δt`` (docs/theory.md, "Wear")."""
    dt = 1.0 / (r.case.operating.speed * len(r.crank_angle))
    load = np.asarray(r.contact_normal_load, dtype=np.float64)
    return float(np.sum(load * np.abs(r.velocity))) * dt


@dataclass(frozen=True)
class WearMap:
    """Where on the skirt the Archard wear load of a cycle falls (:meth:`Result.wear_map`).

    ``load[i, j]`` is ``∫ p_c |U| dt`` over the cycle at the skirt point ``(theta[i],
    z[j])`` (N/m per cycle: Pa of contact pressure times m of sliding, per m² of skirt);
    :meth:`integral` over the skirt is :attr:`Summary.wear_load`."""

    theta: Array
    """Angles of the nodes (rad, ``2π i/n_theta``): 0 on the thrust side (``+x``), π on the
    anti-thrust side."""
    z: Array
    """Distance of the nodes below the crown (m, ``n_z`` nodes evenly over the longest
    wetted band of the cycle, ``min(L, bore.length)``): points of the piston, not of the
    bore."""
    load: Array
    """``∫ p_c |U| dt`` per unit skirt area over the cycle (N/m per cycle, ``>= 0``),
    ``(n_theta, n_z)``."""
    radius: float
    """The piston's radius (m), for the skirt's area element ``R dθ dz``."""

    def integral(self) -> float:
        """``∫∫ load dA`` (N·m per cycle), with the kernel's rule: the rectangle rule
        around the ring, the trapezoid rule along ``z``."""
        dz = float(self.z[1] - self.z[0])
        rows = np.full(len(self.z), dz)
        rows[[0, -1]] *= 0.5
        dtheta = 2.0 * math.pi / len(self.theta)
        return float(np.sum(self.load * rows[None, :])) * self.radius * dtheta

    def peak(self) -> tuple[float, float, float]:
        """``(load, theta, z)`` of the node with the largest wear load (N/m, rad, m)."""
        i, j = np.unravel_index(int(np.argmax(self.load)), self.load.shape)
        return float(self.load[i, j]), float(self.theta[i]), float(self.z[j])


def wear_map_of(
    films: list[tuple[Array, Array]],
    weights: Array,
    asperity: dict[str, float | str],
    theta: Array,
    radius: float,
    length: float,
) -> WearMap:
    """The :class:`WearMap` of a cycle's steps: ``films[k]`` the band's node positions
    ``z`` (m, ``(n_z,)``) and film ``(n_theta, n_z)`` (m) of step ``k``, ``weights[k]`` its
    ``|U_k| Δt`` (m), ``asperity`` the kernel's contact law (:meth:`Contact.asperity`),
    ``length`` the longest band (m), on which the map's ``n_z`` nodes lie.

    Each step's nodal contact pressure is the kernel's (``_core.asperity_pressure``). A step
    whose band is the longest adds ``p_c |U| Δt`` at each node; on a shorter band (the skirt
    partly below the bore) each band node's ``p_c |U| Δt`` is spread over its trapezoid
    cell (half a cell at the band's ends: the kernel's rule) and each map node takes the
    mean over its own cell: the integral over the skirt is kept exactly, a uniform
    contact stays uniform, the shape is resolved to one map cell."""
    from pistondyn import _core

    n_z = films[0][1].shape[1] if films else 2
    z_map = np.linspace(0.0, length, n_z)
    cell = length / (n_z - 1)
    rows = np.full(n_z, cell)
    rows[[0, -1]] *= 0.5
    cells_lo = np.clip(z_map - 0.5 * cell, 0.0, length)
    cells_hi = np.clip(z_map + 0.5 * cell, 0.0, length)
    load = np.zeros((len(theta), n_z))
    for (z, film), w in zip(films, weights, strict=True):
        if w == 0.0:
            continue
        p_c = _core.asperity_pressure(film, **asperity)  # type: ignore[arg-type]
        if not np.any(p_c):
            continue
        if abs(float(z[-1]) - length) <= 1e-12 * length:  # the band's nodes are the map's
            load += p_c * w
            continue
        # Each band node's trapezoid cell, overlapped with the map nodes' cells.
        half = 0.5 * float(z[1] - z[0])
        lo, hi = np.clip(z - half, 0.0, z[-1]), np.clip(z + half, 0.0, z[-1])
        overlap = np.clip(
            np.minimum(hi[:, None], cells_hi[None, :]) - np.maximum(lo[:, None], cells_lo[None, :]),
            0.0,
            None,
        )
        load += (p_c * w) @ overlap / rows[None, :]
    return WearMap(theta=np.asarray(theta, dtype=np.float64), z=z_map, load=load, radius=radius)


@dataclass(frozen=True)
class BoreFilmHistory:
    """The oil film on the bore over a cycle (``oil.supply = "bore_film"``,
    :meth:`Result.bore_film_history`), and where the skirt covers the bore.

    Sample ``k`` is the bore after crank step ``k`` (at ``crank_angle[k]``, the result's
    series' convention). The bore coordinate ``x`` runs from the crown's TDC position toward
    the crankcase; the film is the kernel's, per half-ring column (θ from 0, the thrust
    side, to π, the anti-thrust side; the other half is its mirror image) and per cell of
    the bore's own grid (docs/theory.md, "The oil supply from the bore")."""

    crank_angle: Array
    """Crank angle of each sample (rad from TDC, ``(steps,)``)."""
    theta: Array
    """Angles of the columns (rad, ``(n_theta/2 + 1,)``): 0 the thrust side (``+x``), π the
    anti-thrust side."""
    edges: Array
    """Edges of the bore's cells (m from the crown's TDC position, ``(cells + 1,)``, from 0
    to ``bore.length``)."""
    film: Array
    """The film on the bore (m of oil per unit of bore area, ``>= 0``), ``(steps, n_theta/2
    + 1, cells)``."""
    ridge: Array
    """The oil pushed ahead of the crown (``[:, 0]``) and of the band's lower end
    (``[:, 1]``), per column (m³), ``(steps, 2, n_theta/2 + 1)``."""
    crown: Array
    """Where the crown is on the bore (m from its TDC position, the piston's displacement),
    ``(steps,)``."""
    lower: Array
    """Where the band's lower end is on the bore (m): the skirt's bottom, or the bore's end
    while the skirt protrudes from it, ``(steps,)``. The skirt covers ``[crown, lower]``."""
    start_film: Array
    """The film the cycle started from (m, ``(n_theta/2 + 1, cells)``)."""
    start_ridge: Array
    """The ridges the cycle started from (m³, ``(2, n_theta/2 + 1)``)."""

    @property
    def x(self) -> Array:
        """Centres of the bore's cells (m from the crown's TDC position)."""
        return np.asarray(0.5 * (self.edges[1:] + self.edges[:-1]))

    @property
    def thrust(self) -> Array:
        """The film on the thrust side (θ = 0), ``(steps, cells)`` (m)."""
        return np.asarray(self.film[:, 0, :])

    @property
    def anti_thrust(self) -> Array:
        """The film on the anti-thrust side (θ = π), ``(steps, cells)`` (m)."""
        return np.asarray(self.film[:, -1, :])

    @property
    def covered(self) -> npt.NDArray[np.bool_]:
        """The cells wholly under the skirt's band at each step, ``(steps, cells)``."""
        tol = 1e-12 * float(self.edges[-1])
        return np.asarray(
            (self.edges[None, :-1] >= self.crown[:, None] - tol)
            & (self.edges[None, 1:] <= self.lower[:, None] + tol)
        )


def lateral_energy_terms(r: Result) -> dict[str, float]:
    """The energy balance of the lateral motion over ``r``'s cycle (J), as the
    :class:`Summary` fields ``lateral_work_*``, ``lateral_kinetic_energy_change``,
    ``lateral_energy_residual`` and ``lateral_step_dissipation``.

    The generalised coordinates are the pin's lateral position and the tilt
    ``α = (e_b − e_t)/L``; the rod's side force acts at the pin, the film's and the
    asperities' moments are about it (docs/theory.md, "Equations of motion"), so the power
    of the lateral loads is ``(T_x + F_h + F_c) ẋ_pin + (M_h + M_f + M_c + M_fc) α̇`` and
    the kinetic energy ``½ m ẋ_g² + ½ I_g α̇²``. Each step's loads are those of its film,
    solved with the step's end velocities, and the work is summed with those velocities
    (``Σ P_k Δt``). The velocity step is backward Euler, ``M Δv_k = Δt Q_k``, so exactly
    ``Σ P_k Δt = ΔK + ½ Σ Δv_kᵀ M Δv_k``. Without a ``start_state`` (a result of an older
    pistondyn) the change, residual and step dissipation are nan."""
    p = r.case.piston
    dt = 1.0 / (r.case.operating.speed * len(r.crank_angle))
    length = p.length

    def zero(a: Array) -> Array:
        return np.nan_to_num(np.asarray(a, dtype=np.float64), nan=0.0)

    v_t, v_b = np.asarray(r.v_top), np.asarray(r.v_bottom)
    v_pin = v_t + (v_b - v_t) * p.pin_z / length
    rate = (v_b - v_t) / length
    work_side = float(np.sum(r.side_force * v_pin)) * dt
    work_pressure = float(np.sum(r.force * v_pin + r.moment * rate)) * dt
    work_friction = float(np.sum(r.friction_moment * rate)) * dt
    work_contact = (
        float(
            np.sum(
                zero(r.contact_force) * v_pin
                + (zero(r.contact_moment) + zero(r.boundary_friction_moment)) * rate
            )
        )
        * dt
    )
    inertia_cg = p.inertia_cg

    def kinetic(vt: Array, vb: Array) -> Array:
        vg = vt + (vb - vt) * p.cg / length
        return np.asarray(0.5 * p.mass * vg**2 + 0.5 * inertia_cg * ((vb - vt) / length) ** 2)

    if r.start_state is None:
        change = step = math.nan
    else:
        vt0, vb0 = r.start_state[2], r.start_state[3]
        change = float(
            kinetic(v_t[-1:], v_b[-1:])[0] - kinetic(np.array([vt0]), np.array([vb0]))[0]
        )
        # ½ Δvᵀ M Δv is the kinetic energy of the velocity change.
        step = float(np.sum(kinetic(np.diff(v_t, prepend=vt0), np.diff(v_b, prepend=vb0))))
    works = work_side + work_pressure + work_friction + work_contact
    return {
        "lateral_work_side_force": work_side,
        "lateral_work_film_pressure": work_pressure,
        "lateral_work_friction_moment": work_friction,
        "lateral_work_contact": work_contact,
        "lateral_kinetic_energy_change": change,
        "lateral_energy_residual": works - change,
        "lateral_step_dissipation": step,
    }


@dataclass(eq=False, repr=False)
class Result:
    """The settled orbit and its loads over one cycle (arrays of ``steps_per_cycle``).

    Sample ``k`` is the end of crank step ``k``, at ``crank_angle[k] = (k + 1) Δφ``.
    ``start_state`` is the state ``(e_top, e_bottom, v_top, v_bottom)`` the cycle started
    from and, for the mass-conserving film, ``start_content`` the oil content (fractions θ
    ``(n_theta, n_z)`` and the band they live on, m; ``None``: flooded), with
    ``oil.supply = "bore_film"`` ``start_bore`` the oil on the bore: rerunning the cycle
    from them reproduces the series bit for bit (:meth:`film_at` does).

    Oil (m³/s, ``+`` into the band at the crown, out of it at the band's end): ``inflow``
    through the crown relative to the crown, ``leakage`` through the band's end relative to
    that end; for ``jfo`` the kernel's conservative face flows with the oil the moving band
    end carries, ``oil_volume`` the oil in the band (m³) and ``mass_residual`` the step's
    balance ``ΔV/Δt − inflow + leakage`` (m³/s, round-off), ``cavitation_violation`` how far
    the step's split is from complementarity (0 when exact); nan for the models that do
    not track the oil. ``cavitated_fraction``: area fraction of the band cavitated.

    Asperity contact (signs of the film's loads): ``contact_force`` ``F_c`` (N, ``+x``),
    ``contact_moment`` ``M_c`` about the pin (N·m), ``contact_normal_load`` ``W_c = ∫∫ p_c
    dA`` (N, ``>= 0``: the total normal load the asperities carry, of which ``F_c`` is the
    net lateral part), ``boundary_friction`` ``F_fc`` (N,
    ``+z``) and its moment ``boundary_friction_moment`` (N·m); ``min_lambda`` is
    ``min_film/σ``. Friction power (W): ``film_friction_power = −F_f U``,
    ``boundary_friction_power = −F_fc U``, ``friction_power`` their sum. Slap:
    ``lateral_kinetic_energy`` ``½ m ẋ_g² + ½ I_g α̇²`` (J) with the step's velocities, and
    ``film_lateral_power`` ``F_h ẋ_pin + (M_h + M_f) α̇`` (W), the power of the film's
    lateral loads on the lateral motion (negative where the film damps it).
    """

    case: Case
    converged: bool
    cycles: int
    periodicity_history: list[float]
    distance_history: list[float]
    multipliers: tuple[complex, complex]
    stable: bool
    message: str
    wall_time: float
    crank_angle: Array
    displacement: Array
    velocity: Array
    cylinder_pressure: Array
    band_end: Array
    side_force: Array
    force: Array
    moment: Array
    friction_force: Array
    friction_moment: Array
    e_top: Array
    e_pin: Array
    e_boundary: Array
    e_bottom: Array
    v_top: Array
    v_bottom: Array
    min_film: Array
    flow_top: Array
    flow_bottom: Array
    leakage: Array
    inflow: Array
    oil_volume: Array
    mass_residual: Array
    cavitation_violation: Array
    supply_crown: Array
    supply_lower: Array
    bore_oil: Array
    cylinder_oil_flow: Array
    crankcase_oil_flow: Array
    cavitated_fraction: Array
    contact_force: Array
    contact_moment: Array
    contact_normal_load: Array
    boundary_friction: Array
    boundary_friction_moment: Array
    min_lambda: Array
    film_friction_power: Array
    boundary_friction_power: Array
    friction_power: Array
    lateral_kinetic_energy: Array
    film_lateral_power: Array
    newton_iterations: Array
    start_state: State | None = None
    start_content: tuple[Array, float] | None = None
    start_bore: Bore | None = None
    """``oil.supply = "bore_film"``: the oil on the bore the cycle started from, the film
    (m, ``(n_theta/2 + 1, cells)``) and the ridges ahead of the crown and of the band's
    lower end (m³, ``(2, n_theta/2 + 1)``; :meth:`bore_film_history`); ``None`` for the
    other supplies, or a file from an older pistondyn (its replays start from a dry
    bore)."""
    content_periodicity_history: list[float] = field(default_factory=list)
    """``jfo``: ``max |θ_end − θ_start|`` of each non-probe cycle the settling simulated
    (aligned with ``periodicity_history``): how far the oil content is from repeating when
    the positions nearly do — the content is slaved to the orbit (nan for other models)."""
    drifting: bool = False
    """No settled state: the orbit drifts toward a wall (``message`` says how)."""
    drift: tuple[float, float] | None = None
    """When not settled: the last cycle's change of ``(e_top, e_bottom)`` (m per cycle)."""
    other_states: tuple[tuple[float, float], ...] | None = None
    """``numerics.check_multistability``: the start-of-cycle ``(e_top, e_bottom)`` (m) of
    the other settled states found (empty: none; ``None``: not checked).
    :func:`pistondyn.settled_states` finds every one, with its basin and kind."""
    grid_check: GridVerdict | None = None
    """``numerics.verdict_check``: the same case settled on the next coarser grid and whether
    its verdict agrees (``None``: not checked). When it does not, :attr:`status` is
    ``"grid_dependent"``: the verdict is not a result of the model but of the grid."""
    film_balance: FilmBalance | None = None
    """``thermal.film_balance``: how the film's temperature was found (``None``: given)."""
    summary: Summary = field(init=False)

    def __post_init__(self) -> None:
        k = int(np.argmin(self.min_film))
        c = self.case.piston.clearance
        ecc = float(np.max(np.maximum(np.abs(self.e_top), np.abs(self.e_boundary)) / c))
        h_min = float(self.min_film[k])
        q_in, q_out = float(np.mean(self.inflow)), float(np.mean(self.leakage))
        amplitude = float(np.max(np.maximum(np.abs(self.inflow), np.abs(self.leakage))))
        residual = self.mass_residual
        ratio = (
            float(np.max(np.abs(residual))) / amplitude
            if amplitude > 0 and np.all(np.isfinite(residual))
            else float("nan")
        )
        contact = (
            (self.contact_force != 0.0)
            | (self.contact_moment != 0.0)
            | (np.nan_to_num(self.contact_normal_load) != 0.0)
            | (self.boundary_friction != 0.0)
        )
        kinetic = np.nan_to_num(self.lateral_kinetic_energy, nan=0.0)
        j = int(np.argmax(kinetic))
        indicated = indicated_power(self)
        step = 1.0 / (self.case.operating.speed * len(self.crank_angle))
        rho = film_density(self.case)
        self.summary = Summary(
            friction_power=float(np.mean(self.friction_power)),
            oil_leakage=q_out,
            oil_leakage_mass=math.nan if rho is None else q_out * rho,
            min_film=h_min,
            min_film_angle=float(self.crank_angle[k]),
            max_eccentricity_ratio=ecc,
            oil_inflow=q_in,
            oil_imbalance=(q_in - q_out) / abs(q_out) if q_out != 0 else float("nan"),
            mass_residual_ratio=ratio,
            film_friction_power=float(np.mean(self.film_friction_power)),
            boundary_friction_power=float(np.mean(self.boundary_friction_power)),
            peak_contact_force=float(np.max(np.abs(self.contact_force))),
            peak_contact_normal_load=float(np.max(self.contact_normal_load)),
            wear_load=wear_load(self),
            min_lambda=float(np.min(self.min_lambda)),
            peak_lateral_energy=float(kinetic[j]),
            peak_lateral_energy_angle=float(self.crank_angle[j]),
            **lateral_energy_terms(self),
            film_viscosity=self.case.viscosity,
            dissolved_fraction=math.nan
            if self.case.dilution is None
            else float(self.case.dilution.mass_fraction),
            running_clearance=self.case.hot_clearance,
            running_clearance_crankcase=self.case.hot_clearance_crankcase,
            film_temperature=_film_temperature(self.case),
            indicated_power=indicated,
            friction_share=float(np.mean(self.friction_power)) / indicated
            if indicated > 0
            else math.nan,
            oil_to_cylinder=float(np.sum(self.cylinder_oil_flow)) * step,
            oil_from_crankcase=float(np.sum(self.crankcase_oil_flow)) * step,
            cycles=self.cycles,
            multistable=None if self.other_states is None else len(self.other_states) > 0,
            plausibility=plausibility(
                h_min,
                ecc,
                self.case.contact.model != "none",
                min_lambda=float(np.min(self.min_lambda)),
                boundary_share=float(np.mean(self.boundary_friction_power))
                / float(np.mean(self.friction_power))
                if float(np.mean(self.friction_power)) > 0
                else math.nan,
                oil_inflow=q_in,
                oil_leakage=q_out,
                bore_film=self.case.oil.supply == "bore_film",
            ),
            contact_ranges=_ranges(self.crank_angle, contact),
            grid_check=""
            if self.grid_check is None
            else self.grid_check.text(
                self._own_status(), self.case.numerics.n_theta, self.case.numerics.n_z
            ),
        )

    def _own_status(self) -> str:
        if self.converged:
            return "ok"
        return "drifting" if self.drifting else "not_settled"

    @property
    def status(self) -> Literal["ok", "not_settled", "drifting", "grid_dependent"]:
        """``"ok"`` when the orbit settled, ``"drifting"`` when it has no settled state to
        reach (it drifts toward a wall), else ``"not_settled"`` (a sweep's status);
        ``"grid_dependent"`` when the next coarser grid gave another verdict
        (:attr:`grid_check`), whichever this one was."""
        if self.grid_check is not None and not self.grid_check.agrees:
            return "grid_dependent"
        own = self._own_status()
        assert own in ("ok", "not_settled", "drifting")
        return own  # type: ignore[return-value]

    @property
    def mu_max(self) -> float:
        """``|μ|max``: the largest modulus of the cycle map's multipliers at the settled
        orbit (dimensionless; < 1: stable). nan when the orbit did not settle on its own
        grid, or without finite multipliers (no Jacobian)."""
        if not self.converged:
            return math.nan
        mods = [abs(complex(m)) for m in self.multipliers]
        if not all(math.isfinite(m) for m in mods):
            return math.nan
        return max(mods)

    @property
    def content_periodicity(self) -> float:
        """``jfo``: ``max |θ_end − θ_start|`` of the reported cycle (nan otherwise)."""
        h = self.content_periodicity_history
        return h[-1] if h else float("nan")

    @property
    def steps(self) -> int:
        return len(self.crank_angle)

    def film_at(self, k: int) -> dict[str, Array]:
        """The film solved in step ``k`` of the settled cycle: ``theta`` (rad, ``n_theta``),
        ``z`` (m below the crown, ``n_z``), ``film`` and ``pressure`` (``(n_theta, n_z)``,
        m and Pa absolute), and for ``jfo`` ``content``, the oil fraction θ the step
        solved for (1 in the full film). The step held the positions of its start with the
        velocities it solved for; the cycle is rerun from :attr:`start_state` (and
        :attr:`start_content`, :attr:`start_bore`) up to step ``k``."""
        return replay_film(self.case, self.start_state, self.start_content, k, self.start_bore)

    def wear_map(self) -> WearMap:
        """Where on the skirt the cycle's Archard wear load :attr:`Summary.wear_load` falls:
        ``∫ p_c |U| dt`` per unit skirt area over the cycle (N/m per cycle) on the film's
        ``n_theta`` angles and ``n_z`` points evenly over the longest wetted band (in the
        piston's frame, below the crown), zero where the film stayed at or above the
        contact onset (to one map cell where the band was shorter). The cycle is rerun
        from :attr:`start_state` (and :attr:`start_content`, :attr:`start_bore`) step by
        step; each step's
        film (the positions held at its start, as for its loads) gives the kernel's nodal
        contact pressure, weighted by the step's ``|U| Δt`` (its end's sliding speed, as
        for :func:`wear_load`): :func:`wear_map_of` has the rule, :meth:`WearMap.integral`
        equals the summary's figure to round-off. Without an asperity model
        (``contact.model = "none"``) the map is zero."""
        case = self.case
        n = case.numerics
        theta = 2.0 * math.pi * np.arange(n.n_theta) / n.n_theta
        length = min(case.piston.length, case.bore.length)
        asperity = case.contact.asperity()
        if asperity is None:
            return WearMap(theta, np.linspace(0.0, length, n.n_z), np.zeros((n.n_theta, n.n_z)),
                           case.piston.radius)  # fmt: skip
        weights = np.abs(self.velocity) * (1.0 / (case.operating.speed * n.steps_per_cycle))
        films: list[tuple[Array, Array]] = []
        for _, _, st in replay_steps(case, self.start_state, self.start_content, self.start_bore):
            film = st.last_film()
            assert film is not None  # a step has run
            films.append((film["z"], film["film"]))
        return wear_map_of(films, weights, asperity, theta, case.piston.radius, length)

    def bore_film_history(self) -> BoreFilmHistory:
        """The oil film on the bore after every step of the settled cycle, and where the
        skirt covers the bore (``oil.supply = "bore_film"`` only): the cycle rerun from
        :attr:`start_state`, :attr:`start_content` and :attr:`start_bore` step by step
        (the replay reproduces the recorded series bit for bit), the kernel's bore film
        read after each step (docs/theory.md, "The bore film as a result"). Another supply
        raises :class:`~pistondyn.errors.CaseError`."""
        case = self.case
        if case.oil.supply != "bore_film":
            raise CaseError(
                "oil.supply", case.oil.supply, "the bore film history needs 'bore_film'"
            )
        n = case.numerics
        columns = n.n_theta // 2 + 1
        cells = bore_cells(case)
        steps = n.steps_per_cycle
        film = np.empty((steps, columns, cells))
        ridge = np.empty((steps, 2, columns))
        for k, _, st in replay_steps(case, self.start_state, self.start_content, self.start_bore):
            got = st.bore_film()
            assert got is not None  # the stepper is fed from the bore
            film[k], ridge[k] = got["film"], got["ridge"]
        if self.start_bore is None:  # an older file: its replay started from a dry bore
            start = (np.zeros((columns, cells)), np.zeros((2, columns)))
        else:
            start = (np.array(self.start_bore[0]), np.array(self.start_bore[1]))
        return BoreFilmHistory(
            crank_angle=np.array(self.crank_angle),
            theta=2.0 * math.pi * np.arange(columns) / n.n_theta,
            edges=np.linspace(0.0, case.bore.length, cells + 1),
            film=film,
            ridge=ridge,
            crown=np.array(self.displacement),
            lower=np.asarray(self.displacement + self.band_end),
            start_film=start[0],
            start_ridge=start[1],
        )

    def to_dataframe(self) -> pd.DataFrame:
        """The per-step series as a DataFrame; column names carry SI units."""
        import pandas as pd

        df = pd.DataFrame({col: getattr(self, attr) for attr, col in COLUMNS})
        df.insert(1, "crank_angle_deg", np.degrees(self.crank_angle))
        return df

    def save(self, path: str | Path) -> None:
        """Write the result to ``path`` (NumPy ``.npz``; the case stored as TOML)."""
        meta = {
            "case": self.case.to_toml(),
            "converged": self.converged,
            "cycles": self.cycles,
            "periodicity_history": self.periodicity_history,
            "distance_history": self.distance_history,
            "multipliers": [[m.real, m.imag] for m in self.multipliers],
            "stable": self.stable,
            "message": self.message,
            "wall_time": self.wall_time,
            "start_state": None if self.start_state is None else list(self.start_state),
            "start_content_band": None if self.start_content is None else self.start_content[1],
            "content_periodicity_history": self.content_periodicity_history,
            "drifting": self.drifting,
            "drift": None if self.drift is None else list(self.drift),
            "other_states": None
            if self.other_states is None
            else [list(x) for x in self.other_states],
            "grid_check": None
            if self.grid_check is None
            else units.json_safe(self.grid_check.to_dict()),
            "film_balance": None
            if self.film_balance is None
            else units.json_safe(dataclasses.asdict(self.film_balance)),
        }
        arrays = {attr: getattr(self, attr) for attr, _ in COLUMNS}
        if self.start_content is not None:
            arrays["start_content"] = self.start_content[0]
        if self.start_bore is not None:
            arrays["start_bore_film"], arrays["start_bore_ridge"] = self.start_bore
        with Path(path).open("wb") as fh:
            np.savez_compressed(fh, meta=np.array(json.dumps(meta)), **arrays)

    @staticmethod
    def load(path: str | Path) -> Result:
        """Read a result written by :meth:`save`; the round trip is exact.

        A file that is not such a result (truncated, corrupt, of another program) raises
        :class:`~pistondyn.errors.ResultFileError` (a ``ValueError``) or ``OSError``.
        """
        import zipfile
        import zlib

        try:
            with Path(path).open("rb") as fh, np.load(fh, allow_pickle=False) as z:
                meta = json.loads(str(z["meta"]))
                arrays = {
                    attr: np.array(z[attr])
                    for attr, _ in COLUMNS
                    if attr in z.files or attr not in _LATER_COLUMNS
                }
                content = np.array(z["start_content"]) if "start_content" in z.files else None
                # A file from an older pistondyn has no bore film: None.
                bore = (
                    (np.array(z["start_bore_film"]), np.array(z["start_bore_ridge"]))
                    if "start_bore_film" in z.files
                    else None
                )
            n = len(arrays["crank_angle"])
            for attr in _LATER_COLUMNS:
                arrays.setdefault(attr, np.full(n, np.nan))
            case = Case.from_dict(tomllib.loads(meta["case"]))
            m = meta["multipliers"]
            start = meta.get("start_state")
            band = meta.get("start_content_band")
            drift = meta.get("drift")
            return Result(
                case=case,
                converged=bool(meta["converged"]),
                cycles=int(meta["cycles"]),
                periodicity_history=list(meta["periodicity_history"]),
                distance_history=list(meta["distance_history"]),
                multipliers=(complex(*m[0]), complex(*m[1])),
                stable=bool(meta["stable"]),
                message=str(meta["message"]),
                wall_time=float(meta["wall_time"]),
                start_state=None if start is None else tuple(float(v) for v in start),  # type: ignore[arg-type]
                start_content=None if content is None else (content, float(band)),
                start_bore=bore,
                content_periodicity_history=[
                    float("nan") if v is None else float(v)
                    for v in meta.get("content_periodicity_history", [])
                ],
                drifting=bool(meta.get("drifting", False)),
                drift=None if drift is None else (float(drift[0]), float(drift[1])),
                other_states=None
                if meta.get("other_states") is None
                else tuple((float(a), float(b)) for a, b in meta["other_states"]),
                grid_check=None
                if meta.get("grid_check") is None
                else GridVerdict.from_dict(meta["grid_check"]),
                film_balance=None
                if meta.get("film_balance") is None
                else FilmBalance.from_dict(meta["film_balance"]),
                **arrays,
            )
        except (
            zipfile.BadZipFile,
            zlib.error,
            KeyError,
            TypeError,
            IndexError,
            EOFError,
            ValueError,
        ) as err:
            raise ResultFileError(
                f"{path}: not a pistondyn result ({type(err).__name__}: {err})"
            ) from err

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Result):
            return NotImplemented
        for f in dataclasses.fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            if f.name == "start_content":
                if (a is None) != (b is None) or (
                    a is not None and (a[1] != b[1] or not np.array_equal(a[0], b[0]))
                ):
                    return False
            elif f.name == "start_bore":
                if (a is None) != (b is None) or (
                    a is not None
                    and not (np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]))
                ):
                    return False
            elif isinstance(a, np.ndarray) or f.name in (
                "periodicity_history",
                "distance_history",
                "content_periodicity_history",
                "multipliers",
            ):
                if not np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True):
                    return False
            elif a != b:
                return False
        return True

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        state = {
            "ok": "settled",
            "not_settled": "NOT settled",
            "drifting": "DRIFTING",
            "grid_dependent": "GRID-DEPENDENT",
        }[self.status]
        stable = "stable" if self.stable else "not stable"
        doubt = "; physically doubtful" if self.summary.plausibility else ""
        s = self.summary
        shown = units.HEADLINE + (units.CONTACT_HEADLINE if s.contact_ranges else ())
        figures = ", ".join(f"{q.label} {q.format(getattr(s, q.name))}" for q in shown)
        return (
            f"<Result {state}, {stable}, {self.cycles} cycles{doubt}: {figures}; "
            f"{self.steps} steps × {len(COLUMNS)} series>"
        )


_ARRAYS = [f.name for f in dataclasses.fields(Result) if f.type == "Array"]
if [name for name, _ in COLUMNS] != _ARRAYS:
    raise ImportError(
        f"Result's series fields {_ARRAYS} are not the table's (pistondyn.series.SERIES)"
    )
