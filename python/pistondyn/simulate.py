"""The cycle driver: from a case to the settled (periodic) piston orbit (DESIGN §7).

The cycle map ``P`` takes the start-of-cycle positions ``x = (e_t, e_b)`` to those one
crank revolution later (the velocities are slaved to the positions: the inertia is
negligible against the squeeze damping). The orbit is settled at a fixed point of ``P``.
Plain cycling converges like ``μ^k`` with the slow multiplier ``μ`` within a few 1e-3 of 1,
so the default solver follows the envelope: it measures the drift of consecutive cycles,
and once the fast transient has died (consecutive drifts are parallel, shrinking by the
same factor ``μ``) it jumps by ``d μ/(1 − μ)`` — the geometric remainder of the slow
approach — with a trust-region cap, then measures again. Convergence is judged by the
estimated distance to the fixed point, ``|(J − I)⁻¹ d|`` with a finite-difference Jacobian
``J = ∂P/∂x``, below ``tol·C``, and confirmed by one plain cycle.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np
import numpy.typing as npt

from pistondyn import _core
from pistondyn.case import Case
from pistondyn.kinematics import Drive, drive

if TYPE_CHECKING:
    import pandas as pd

Array = npt.NDArray[np.float64]
Progress = Callable[["CycleReport"], None]


class NotSettledWarning(RuntimeWarning):
    """The orbit did not settle within ``numerics.max_cycles``."""


@dataclass(frozen=True)
class CycleReport:
    """What the driver tells a progress callback after each simulated cycle."""

    cycle: int
    """Simulated cycles so far (1-based)."""
    kind: str
    """'plain', 'jump' (after an envelope jump) or 'jacobian' (a finite-difference probe)."""
    periodicity_error: float
    """``max_φ |e(φ) − e_prev(φ)| / C`` against the previous cycle (nan when not comparable)."""
    distance: float
    """Estimated distance to the settled orbit over ``C`` (inf while unknown)."""


@dataclass(frozen=True)
class Summary:
    """Cycle figures of the settled orbit. SI units."""

    friction_power: float
    """Cycle mean of ``−F_f U`` (W)."""
    oil_leakage: float
    """Cycle mean flow out through the band's lower end, relative to that end (m³/s)."""
    min_film: float
    """Minimum film thickness over the cycle (m)."""
    min_film_angle: float
    """Crank angle of the minimum film (rad from TDC)."""
    max_eccentricity_ratio: float
    """Largest ``|e|/C`` over the wetted band and the cycle."""
    cycles: int
    """Cycles simulated to settle (Jacobian probes included)."""

    def to_dict(self) -> dict[str, float | int]:
        return dict(self.__dict__)


@dataclass
class Result:
    """The settled orbit and its loads over one cycle (arrays of ``steps_per_cycle``).

    Sample ``k`` is the end of crank step ``k``, at ``crank_angle[k] = (k + 1) Δφ``.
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
    friction_power: Array
    newton_iterations: Array
    summary: Summary = field(init=False)

    def __post_init__(self) -> None:
        k = int(np.argmin(self.min_film))
        c = self.case.piston.clearance
        ecc = np.maximum(np.abs(self.e_top), np.abs(self.e_boundary)) / c
        self.summary = Summary(
            friction_power=float(np.mean(self.friction_power)),
            oil_leakage=float(np.mean(self.leakage)),
            min_film=float(self.min_film[k]),
            min_film_angle=float(self.crank_angle[k]),
            max_eccentricity_ratio=float(np.max(ecc)),
            cycles=self.cycles,
        )

    def to_dataframe(self) -> pd.DataFrame:
        """The per-step series as a DataFrame; column names carry SI units."""
        return _result_to_dataframe(self)

    def save(self, path: str | Path) -> None:
        """Write the result to ``path`` (NumPy ``.npz``; the case stored as TOML)."""
        _save(self, path)

    @staticmethod
    def load(path: str | Path) -> Result:
        """Read a result written by :meth:`save`; the round trip is exact."""
        return _load(path)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Result):
            return NotImplemented
        for f in dataclasses.fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            if isinstance(a, np.ndarray):
                if not np.array_equal(a, b, equal_nan=True):
                    return False
            elif f.name in ("periodicity_history", "distance_history") or f.name == "multipliers":
                if not np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True):
                    return False
            elif a != b:
                return False
        return True

    __hash__ = None  # type: ignore[assignment]


# Per-step series: (attribute, column name with its SI unit).
COLUMNS: tuple[tuple[str, str], ...] = (
    ("crank_angle", "crank_angle_rad"),
    ("displacement", "displacement_m"),
    ("velocity", "sliding_speed_m_s"),
    ("cylinder_pressure", "cylinder_pressure_Pa"),
    ("band_end", "band_end_m"),
    ("side_force", "side_force_T_x_N"),
    ("force", "film_force_F_h_N"),
    ("moment", "film_moment_M_h_N_m"),
    ("friction_force", "friction_force_F_f_N"),
    ("friction_moment", "friction_moment_M_f_N_m"),
    ("e_top", "e_crown_m"),
    ("e_pin", "e_pin_m"),
    ("e_boundary", "e_boundary_B_m"),
    ("e_bottom", "e_skirt_bottom_m"),
    ("v_top", "v_crown_m_s"),
    ("v_bottom", "v_skirt_bottom_m_s"),
    ("min_film", "min_film_m"),
    ("flow_top", "flow_crown_vs_bore_m3_s"),
    ("flow_bottom", "flow_band_end_vs_bore_m3_s"),
    ("leakage", "leakage_m3_s"),
    ("inflow", "inflow_m3_s"),
    ("friction_power", "friction_power_W"),
    ("newton_iterations", "newton_iterations"),
)


def _result_to_dataframe(r: Result) -> pd.DataFrame:
    import pandas as pd

    data = {col: getattr(r, attr) for attr, col in COLUMNS}
    df = pd.DataFrame(data)
    df.insert(1, "crank_angle_deg", np.degrees(r.crank_angle))
    return df


def _save(r: Result, path: str | Path) -> None:
    meta = {
        "case": r.case.to_toml(),
        "converged": r.converged,
        "cycles": r.cycles,
        "periodicity_history": r.periodicity_history,
        "distance_history": r.distance_history,
        "multipliers": [[m.real, m.imag] for m in r.multipliers],
        "stable": r.stable,
        "message": r.message,
        "wall_time": r.wall_time,
    }
    arrays = {attr: getattr(r, attr) for attr, _ in COLUMNS}
    with Path(path).open("wb") as fh:
        np.savez_compressed(fh, meta=np.array(json.dumps(meta)), **arrays)


def _load(path: str | Path) -> Result:
    import tomllib

    with np.load(Path(path), allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        arrays = {attr: np.array(z[attr]) for attr, _ in COLUMNS}
    case = Case.from_dict(tomllib.loads(meta["case"]))
    m = meta["multipliers"]
    return Result(
        case=case,
        converged=meta["converged"],
        cycles=meta["cycles"],
        periodicity_history=meta["periodicity_history"],
        distance_history=meta["distance_history"],
        multipliers=(complex(*m[0]), complex(*m[1])),
        stable=meta["stable"],
        message=meta["message"],
        wall_time=meta["wall_time"],
        **arrays,
    )


class CycleMap:
    """One crank revolution of the stepper, from a start-of-cycle state."""

    def __init__(self, case: Case) -> None:
        n = case.numerics
        p = case.piston
        self.case = case
        self.steps = n.steps_per_cycle
        self.phi: Array = (np.arange(self.steps, dtype=np.float64) + 1.0) * (
            2.0 * math.pi / self.steps
        )
        self.dt = 1.0 / (case.operating.speed * self.steps)
        self.drive: Drive = drive(case, self.phi)
        self.stepper = _core.Stepper(
            mass=p.mass,
            inertia_pin=p.inertia,
            radius=p.radius,
            length=p.length,
            pin_z=p.pin_z,
            cg_z=p.cg,
            clearance=p.clearance,
            viscosity=case.oil.viscosity,
            n_theta=n.n_theta,
            n_z=n.n_z,
            cavitation=n.cavitation,
            solver=_solver(n.solver, n.n_z),
        )
        self.p_s = np.full(self.steps, case.operating.suction_pressure)

    def __call__(
        self, state: tuple[float, float, float, float]
    ) -> tuple[dict[str, Array], tuple[float, float, float, float]]:
        self.stepper.set_state(*state)
        d = self.drive
        out = self.stepper.run(
            crank_angle=self.phi,
            dt=self.dt,
            sliding_speed=d.motion.velocity,
            band_end=d.band_end,
            p_top=d.cylinder_pressure,
            p_bottom=self.p_s,
            axial_force=d.axial_force,
            tan_beta=d.motion.tan_beta,
        )
        return out, self.stepper.state


def _orbit(out: dict[str, Array]) -> Array:
    return np.stack([out["e_top"], out["e_bottom"]])


class _Settler:
    """Envelope following + Newton polish on the cycle map (or plain cycling)."""

    def __init__(self, case: Case, progress: Progress | None) -> None:
        self.case = case
        self.map = CycleMap(case)
        self.c = case.piston.clearance
        self.tol = case.numerics.periodic_tol
        self.max_cycles = case.numerics.max_cycles
        self.progress = progress
        self.cycles = 0
        self.periodicity: list[float] = []
        self.distance: list[float] = []

    def run(
        self, state: tuple[float, float, float, float]
    ) -> tuple[dict[str, Array], tuple[float, float, float, float]]:
        self.cycles += 1
        for name, e in (("e_top", state[0]), ("e_bottom", state[1])):
            if abs(e) >= self.c:
                raise _core.ContactError(
                    f"cycle {self.cycles}: the piston starts the cycle at the wall "
                    f"({name} = {e:.4e} m, clearance {self.c:.4e} m)"
                )
        try:
            return self.map(state)
        except _core.ContactError as err:
            raise _core.ContactError(f"cycle {self.cycles}: {err}") from err
        except _core.ConvergenceError as err:
            raise _core.ConvergenceError(f"cycle {self.cycles}: {err}") from err

    def report(self, kind: str, perr: float, dist: float) -> None:
        if kind != "jacobian":
            self.periodicity.append(perr)
            self.distance.append(dist)
        if self.progress is not None:
            self.progress(CycleReport(self.cycles, kind, perr, dist))

    def jacobian(self, x: Array, v: Array, px: Array) -> Array:
        """``∂P/∂x`` by forward differences of ``1e-3 C`` (two cycles)."""
        delta = 1e-3 * self.c
        jac = np.empty((2, 2))
        for i in range(2):
            xi = x.copy()
            xi[i] += delta
            _, e = self.run(_state(xi, v))
            self.report("jacobian", math.nan, math.inf)
            jac[:, i] = (np.array(e[:2]) - px) / delta
        return jac

    def settle(self) -> tuple[dict[str, Array], bool, tuple[complex, complex], str]:
        n = self.case.numerics
        x = np.array([n.initial_e_top, n.initial_e_bottom])
        v = np.zeros(2)
        # Two plain cycles: the first lets the velocities settle from rest.
        out, end = self.run(_state(x, v))
        self.report("plain", math.nan, math.inf)
        x, v = np.array(end[:2]), np.array(end[2:])
        orbit = _orbit(out)
        out, end = self.run(_state(x, v))
        perr = float(np.max(np.abs(_orbit(out) - orbit))) / self.c
        self.report("plain", perr, math.inf)
        if n.settle == "plain":
            return self.plain(x, v, out, end, perr)
        return self.newton(x, v, out, end)

    def finish(
        self, out: dict[str, Array], jac: Array, dist: float
    ) -> tuple[dict[str, Array], bool, tuple[complex, complex], str]:
        mult = np.linalg.eigvals(jac)
        multipliers = (complex(mult[0]), complex(mult[1]))
        stable = bool(np.all(np.abs(mult) < 1.0))
        p = self.case.piston
        s = p.pin_z / p.length
        pin = float(np.mean(out["e_top"] * (1 - s) + out["e_bottom"] * s)) / self.c
        side = "thrust" if pin >= 0 else "anti-thrust"
        msg = (
            f"settled in {self.cycles} cycles (distance {dist:.2e} C) on the {side} side "
            f"(mean pin eccentricity {pin:+.3f} C); cycle-map multipliers "
            f"{_fmt(mult[0])}, {_fmt(mult[1])}"
        )
        if not stable:
            msg += " — UNSTABLE: a multiplier exceeds 1 in modulus"
        return out, True, multipliers, msg

    def confirm(
        self, out: dict[str, Array], end: tuple[float, float, float, float], dist: float
    ) -> tuple[dict[str, Array], tuple[float, float, float, float], float]:
        """One plain cycle from the end of ``out``; its orbit must repeat ``out``'s."""
        out2, end2 = self.run(end)
        perr = float(np.max(np.abs(_orbit(out2) - _orbit(out)))) / self.c
        self.report("confirm", perr, dist)
        return out2, end2, perr

    def plain(
        self,
        x: Array,
        v: Array,
        out: dict[str, Array],
        end: tuple[float, float, float, float],
        perr: float,
    ) -> tuple[dict[str, Array], bool, tuple[complex, complex], str]:
        """Plain cycling; the distance is checked with a fresh Jacobian once cycles repeat."""
        next_check = 0
        while self.cycles < self.max_cycles:
            px = np.array(end[:2])
            if perr < self.tol and self.cycles >= next_check:
                jac = self.jacobian(x, v, px)
                dist = _distance(jac, px - x) / self.c
                self.distance[-1] = dist
                if dist < self.tol:
                    return self.finish(out, jac, dist)
                next_check = self.cycles + 20
            x, v = px, np.array(end[2:])
            prev = _orbit(out)
            out, end = self.run(end)
            perr = float(np.max(np.abs(_orbit(out) - prev))) / self.c
            self.report("plain", perr, math.inf)
        return out, False, _NAN2, f"not settled after {self.cycles} cycles (numerics.max_cycles)"

    def newton(
        self, x: Array, v: Array, out: dict[str, Array], end: tuple[float, float, float, float]
    ) -> tuple[dict[str, Array], bool, tuple[complex, complex], str]:
        """Envelope following on the linearised cycle map, with error control.

        With ``J = ∂P/∂x`` and the drift ``d = P(x) − x``, skipping ``m`` cycles moves the
        state by ``S_m = (J − I)⁻¹ (J^m − I) d``, the sum of ``m`` linearised drifts: it
        follows the physical trajectory, away from saddles. When every multiplier is
        inside the unit circle, ``m → ∞`` gives Newton's step ``−(J − I)⁻¹ d``. ``m`` is
        the largest that keeps the step inside a trust radius; the step is accepted when
        the drift at the new state matches the linear prediction ``d + (J − I) S_m``.
        ``J`` is refreshed by finite differences, and Broyden-updated in between.
        """
        px = np.array(end[:2])
        d = px - x
        jac = self.jacobian(x, v, px)
        fresh = True
        radius = 0.05 * self.c
        broyden = 0
        while self.cycles < self.max_cycles:
            a = jac - np.eye(2)
            stable = bool(np.all(np.abs(np.linalg.eigvals(jac)) < 1.0))
            dist = _distance(jac, d) / self.c if stable else math.inf
            self.distance[-1] = dist
            if dist < self.tol:
                if not fresh:
                    jac, fresh, broyden = self.jacobian(x, v, px), True, 0
                    continue
                out2, end2, perr = self.confirm(out, end, dist)
                if perr < self.tol:
                    return self.finish(out2, jac, dist)
                x, v, out, end = px, np.array(end[2:]), out2, end2
                px = np.array(end[:2])
                d = px - x
                jac, fresh, broyden = self.jacobian(x, v, px), True, 0
                continue
            step = _skip(jac, d, radius)
            x_new = x + step
            try:
                out_new, end_new = self.run(_state(x_new, v))
            except _core.ContactError:
                # The trial state touches the wall somewhere in its cycle: shorten the step.
                self.report("skip", math.nan, dist)
                radius *= 0.25
                continue
            px_new = np.array(end_new[:2])
            d_new = px_new - x_new
            perr = float(np.max(np.abs(_orbit(out_new) - _orbit(out)))) / self.c
            self.report("skip", perr, dist)
            predicted = d + a @ step
            scale = max(float(np.linalg.norm(d_new)), float(np.linalg.norm(d)))
            mismatch = float(np.linalg.norm(d_new - predicted)) / scale
            if mismatch < 0.5:
                y = d_new - d
                a = a + np.outer(y - a @ step, step) / float(step @ step)
                jac = a + np.eye(2)
                fresh = False
                broyden += 1
                if mismatch < 0.1 and float(np.linalg.norm(step)) >= 0.99 * radius:
                    radius = min(2.0 * radius, 0.5 * self.c)
                # Keep v: the Jacobian probes must start as the cycle they difference did.
                x, out, end, px, d = x_new, out_new, end_new, px_new, d_new
                if broyden >= 6:
                    jac, fresh, broyden = self.jacobian(x, v, px), True, 0
            else:
                radius *= 0.25
                if not fresh:
                    jac, fresh, broyden = self.jacobian(x, v, px), True, 0
        return out, False, _NAN2, f"not settled after {self.cycles} cycles (numerics.max_cycles)"


def _skip(jac: Array, d: Array, radius: float) -> Array:
    """The linearised ``m``-cycle step ``(J − I)⁻¹ (J^m − I) d`` with the largest ``m``
    (``∞`` when all multipliers are stable) whose length stays within ``radius``."""
    a = jac - np.eye(2)

    def step(m: int) -> Array:
        try:
            return np.asarray(np.linalg.solve(a, (np.linalg.matrix_power(jac, m) - np.eye(2)) @ d))
        except np.linalg.LinAlgError:
            return m * d

    if np.all(np.abs(np.linalg.eigvals(jac)) < 1.0):
        try:
            newton = np.asarray(-np.linalg.solve(a, d))
            if float(np.linalg.norm(newton)) <= radius:
                return newton
        except np.linalg.LinAlgError:
            pass
    if float(np.linalg.norm(d)) >= radius:
        return d * (radius / float(np.linalg.norm(d)))
    lo, hi = 1, 2
    while hi < 1_000_000 and float(np.linalg.norm(step(hi))) <= radius:
        lo, hi = hi, 2 * hi
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if float(np.linalg.norm(step(mid))) <= radius:
            lo = mid
        else:
            hi = mid
    return step(lo)


_NAN2 = (complex(math.nan), complex(math.nan))


def _solver(choice: str, n_z: int) -> Literal["banded", "direct"]:
    """'auto': the band factorisation while the band (n_z − 2) is short, measured faster
    up to n_z ≈ 26 on this project's machines (docs/performance.md), faer's sparse beyond."""
    if choice == "banded" or (choice == "auto" and n_z <= 26):
        return "banded"
    return "direct"


def _state(x: Array, v: Array) -> tuple[float, float, float, float]:
    return (float(x[0]), float(x[1]), float(v[0]), float(v[1]))


def _distance(jac: Array, d: Array) -> float:
    try:
        return float(np.linalg.norm(np.linalg.solve(jac - np.eye(2), d)))
    except np.linalg.LinAlgError:
        return math.inf


def _fmt(z: complex) -> str:
    return f"{z.real:.6f}" if abs(z.imag) < 1e-12 else f"{z.real:.6f}{z.imag:+.6f}j"


def simulate(case: Case | None = None, progress: Progress | None = None) -> Result:
    """Integrate the piston until its orbit is periodic; return the settled cycle.

    Raises ``ContactError`` if the film vanishes (crank angle, cycle and position in the
    message) and ``ConvergenceError`` if a step's Newton iteration fails. If the orbit has
    not settled within ``numerics.max_cycles`` the result has ``converged = False`` and a
    ``NotSettledWarning`` is issued.
    """
    case = Case() if case is None else case
    t0 = time.perf_counter()
    settler = _Settler(case, progress)
    out, converged, multipliers, message = settler.settle()
    if not converged:
        warnings.warn(message, NotSettledWarning, stacklevel=2)
    d = settler.map.drive
    p = case.piston
    length = p.length
    e_t, e_b = out["e_top"], out["e_bottom"]

    def ecc(z: Array | float) -> Array:
        return np.asarray(e_t + (e_b - e_t) * np.asarray(z) / length)

    u = d.motion.velocity
    film_area = 2.0 * math.pi * p.radius * p.clearance
    # The band's lower end moves with the piston while the skirt is inside the bore.
    at_skirt = d.band_end >= length * (1.0 - 1e-12)
    leakage = out["flow_bottom"] - np.where(at_skirt, film_area * u, 0.0)
    inflow = out["flow_top"] - film_area * u
    mult = multipliers
    stable = bool(converged and all(math.isfinite(abs(m)) and abs(m) < 1.0 for m in mult))
    return Result(
        case=case,
        converged=converged,
        cycles=settler.cycles,
        periodicity_history=settler.periodicity,
        distance_history=settler.distance,
        multipliers=mult,
        stable=stable,
        message=message,
        wall_time=time.perf_counter() - t0,
        crank_angle=settler.map.phi,
        displacement=d.motion.displacement,
        velocity=u,
        cylinder_pressure=d.cylinder_pressure,
        band_end=d.band_end,
        side_force=out["side_force"],
        force=out["force"],
        moment=out["moment"],
        friction_force=out["friction_force"],
        friction_moment=out["friction_moment"],
        e_top=e_t,
        e_pin=ecc(p.pin_z),
        e_boundary=ecc(d.band_end),
        e_bottom=e_b,
        v_top=out["v_top"],
        v_bottom=out["v_bottom"],
        min_film=out["min_film"],
        flow_top=out["flow_top"],
        flow_bottom=out["flow_bottom"],
        leakage=leakage,
        inflow=inflow,
        friction_power=-out["friction_force"] * u,
        newton_iterations=out["newton_iterations"],
    )
