"""The stepper adapter: a case's cycle map, one crank revolution of the kernel's ``Stepper``
from a start-of-cycle state (:class:`CaseMap`), and what one revolution gives
(:class:`StepperCycle`). ``docs/theory.md`` has the model ("Time stepping").

With the mass-conserving film (``numerics.cavitation = "jfo"``) the stepper also carries the
film's oil content θ from step to step and from cycle to cycle: a fast field of the orbit's
state. The cycle map starts each cycle from an explicit content — the end content of the
cycle it continues, or for a Jacobian probe and an envelope trial the start content of the
cycle they are compared with (:mod:`pistondyn.settle`, "Fast fields") — so that the map the
settling solver differentiates is one function of the positions, and the result keeps the
settled cycle's start content to replay it exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from pistondyn import _core
from pistondyn.case import Case
from pistondyn.errors import ContactError
from pistondyn.kinematics import Drive, drive
from pistondyn.series import KEPT, KERNEL
from pistondyn.settle import State, Where
from pistondyn.walls import wall_point, wall_reach

Array = npt.NDArray[np.float64]

__all__ = ["SERIES", "Bore", "CaseMap", "Content", "StepperCycle", "make_stepper"]

Content = tuple[npt.NDArray[np.float64], float]
"""The mass-conserving film's oil content: fractions θ ``(n_theta, n_z)`` at the positions
of the moment, and the band they live on (m)."""

Bore = tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]
"""``oil.supply = "bore_film"``: the oil on the bore, the film (m, ``(n_theta/2 + 1,
cells)``) and the ridges ahead of the crown and of the band's lower end (m³ per column,
``(2, n_theta/2 + 1)``); ``_core.Stepper.bore_film``."""

SERIES = KERNEL
"""The kernel's per-step series (``_core.STEP_OUTPUTS``), from :mod:`pistondyn.series`."""
# The series a result keeps must come from the kernel (tests/test_package.py checks that
# the kernel's record is exactly KERNEL).
if missing := sorted({s.name for s in KEPT if s.source == "kernel"} - set(_core.STEP_OUTPUTS)):
    raise ImportError(f"the kernel's step outputs lack {missing}: rebuild the package")


@dataclass(frozen=True)
class StepperCycle:
    """One crank revolution of the stepper: its start and end states and the per-step
    series of the kernel (``_core.STEP_OUTPUTS``)."""

    start: State
    end: State
    series: dict[str, Array]
    start_content: Content | None = None
    """``jfo``: the oil content the cycle started from (``None``: flooded, or another
    model)."""
    end_content: Content | None = None
    """``jfo``: the oil content at the cycle's end."""
    start_bore: Bore | None = None
    """``oil.supply = "bore_film"``: the oil on the bore the cycle started from (``None``: a
    dry bore, or another supply)."""
    end_bore: Bore | None = None
    """``oil.supply = "bore_film"``: the oil on the bore at the cycle's end."""
    jacobian: Array | None = None
    """``∂P/∂x`` at ``start`` (2×2, the rates held) from the steps' tangent, when the map
    tracks it (``numerics.jacobian = "tangent"``; for ``jfo`` with the start content's oil
    fractions held, as the finite-difference probes hold them)."""

    @property
    def content_periodicity(self) -> float:
        """``jfo``: ``max |θ_end − θ_start|`` over the nodes (a flooded start counts as
        θ = 1); nan for the other models."""
        if self.end_content is None:
            return math.nan
        end = self.end_content[0]
        start = np.ones_like(end) if self.start_content is None else self.start_content[0]
        return max(float(np.max(np.abs(end - start))), self.bore_periodicity)

    @property
    def bore_periodicity(self) -> float:
        """``oil.supply = "bore_film"``: how far the oil on the bore is from repeating,
        ``max |f_end − f_start|`` over the bore's cells and ``max |R_end − R_start|`` of the
        ridges, both over the largest of their values at the end (a dry start counts as
        zero; 0 for the other supplies)."""
        if self.end_bore is None:
            return 0.0
        film, ridge = self.end_bore
        f0, r0 = (
            (np.zeros_like(film), np.zeros_like(ridge))
            if self.start_bore is None
            else self.start_bore
        )
        scale = max(float(np.max(np.abs(film))), 1e-300)
        ridge_scale = max(float(np.max(np.abs(ridge))), 1e-300)
        return max(
            float(np.max(np.abs(film - f0))) / scale,
            float(np.max(np.abs(ridge - r0))) / ridge_scale if np.any(ridge) else 0.0,
        )

    @property
    def fast_periodicity(self) -> float:
        """:attr:`content_periodicity`, the settling solver's check of the fast field."""
        return self.content_periodicity

    @property
    def orbit(self) -> Array:
        """``(e_top, e_bottom)`` at the end of every step, ``(2, steps)``."""
        return np.stack([self.series["e_top"], self.series["e_bottom"]])


def make_stepper(case: Case) -> _core.Stepper:
    """The kernel's ``Stepper`` for ``case``'s piston, oil, grid and models."""
    n, p = case.numerics, case.piston
    kwargs: dict[str, Any] = {
        "mass": p.mass,
        "inertia_pin": p.inertia,
        "radius": p.radius,
        "length": p.length,
        "pin_z": p.pin_z,
        "cg_z": p.cg,
        "clearance": p.clearance,
        "viscosity": case.viscosity,
        "n_theta": n.n_theta,
        "n_z": n.n_z,
        "cavitation": n.cavitation,
        "solver": n.solver,
        "friction_in_rod_force": case.crank.friction_in_rod_force,
        "gumbel_flows": n.gumbel_flows,
        "cavity_pressure": case.oil.cavity_pressure,
        "crown_fraction": case.oil.crown_fraction,
        "skirt_fraction": case.oil.skirt_fraction,
        "cavitation_threshold": n.cavitation_threshold,
        "content_transport": n.content_transport,
        # A straight, round skirt passes no profile: the kernel then computes h exactly as
        # without one (bit for bit).
        "profile": case.profile(),
        "ovality": case.skirt.ovality,
        # Read at each step's displacement; a straight bore passes none (bit for bit).
        "bore_profile": case.bore_profile(),
        "asperity": case.contact.asperity(),
    }
    stepper = _core.Stepper(**kwargs)
    if case.oil.supply == "bore_film":
        set_bore(stepper, case)
    return stepper


def bore_cells(case: Case) -> int:
    """Cells of the bore film's grid: the band's axial spacing, ``L/(n_z − 1)``, over the
    bore's length (so that refining the grid refines both)."""
    dz = case.piston.length / (case.numerics.n_z - 1)
    return max(1, round(case.bore.length / dz))


def set_bore(stepper: _core.Stepper, case: Case, bore: Bore | None = None) -> None:
    """Give ``stepper`` the oil on the bore ``bore`` (``None``: the case's start,
    ``oil.bore_start_film`` on the bore below the skirt, which a cycle starts at TDC: the
    cells the skirt covers there, ``[0, L]``, are bare)."""
    n = case.numerics.n_theta // 2 + 1
    cells = bore_cells(case)
    if bore is None:
        film = np.full((n, cells), case.oil.bore_start_film)
        covered = math.ceil(case.piston.length / (case.bore.length / cells) - 1e-9)
        film[:, :covered] = 0.0
    else:
        film = bore[0]
    ridge = None if bore is None else bore[1]
    stepper.set_bore_film(
        film, length=case.bore.length, crankcase=case.oil.crankcase_supply, ridge=ridge
    )


class CaseMap:
    """The cycle map of a case: one crank revolution of the stepper from a state.

    The crank steps end at ``phi[k] = (k + 1) Δφ``; the step inputs (sliding speed, band
    end, cylinder pressure, ``F_gas − m a``, ``tan β``) are those at the end of the step.
    """

    def __init__(self, case: Case) -> None:
        self.case = case
        self.steps = case.numerics.steps_per_cycle
        self.phi: Array = (np.arange(self.steps, dtype=np.float64) + 1.0) * (
            2.0 * math.pi / self.steps
        )
        self.dt = 1.0 / (case.operating.speed * self.steps)
        self.drive: Drive = drive(case, self.phi)
        self.stepper = make_stepper(case)
        self.tracking = case.numerics.jacobian == "tangent"
        """Cycles asked for their Jacobian carry it exactly (the stepper tracks its
        tangent, about 60 % more per cycle for the superposed models; for ``jfo`` the
        linearised step reuses the Newton's last factorisation)."""
        self._p_s = np.full(self.steps, case.suction_pressure)
        self.last_content_periodicity = math.nan
        """:attr:`StepperCycle.content_periodicity` of the last cycle (nan if it failed)."""

    @property
    def jfo(self) -> bool:
        """The film carries an oil content (``numerics.cavitation = "jfo"``)."""
        return self.case.numerics.cavitation == "jfo"

    def content(self) -> Content | None:
        """The stepper's oil content now (``None`` for the other models, or flooded)."""
        if not self.jfo:
            return None
        got = self.stepper.content()
        return None if got is None else (np.array(got[0]), float(got[1]))

    @property
    def bore_film(self) -> bool:
        """The ends are fed from the oil on the bore (``oil.supply = "bore_film"``)."""
        return self.case.oil.supply == "bore_film"

    def bore(self) -> Bore | None:
        """The oil on the bore now (``None`` for the other supplies)."""
        got = self.stepper.bore_film() if self.bore_film else None
        return None if got is None else (np.array(got["film"]), np.array(got["ridge"]))

    def run(
        self,
        state: State,
        steps: int | None = None,
        content: Content | None = None,
        bore: Bore | None = None,
    ) -> dict[str, Array]:
        """Set ``state`` (and for ``jfo`` the oil ``content`` at its positions; ``None``:
        flooded; with the bore film the oil on the bore ``bore``, ``None``: the case's start)
        and run the first ``steps`` crank steps (default: the cycle)."""
        self.start(state, content, bore)
        k = self.steps if steps is None else steps
        d = self.drive
        return self.stepper.run(
            crank_angle=self.phi[:k],
            dt=self.dt,
            sliding_speed=d.motion.velocity[:k],
            band_end=d.band_end[:k],
            p_top=d.cylinder_pressure[:k],
            p_bottom=self._p_s[:k],
            axial_force=d.axial_force[:k],
            tan_beta=d.motion.tan_beta[:k],
            displacement=d.motion.displacement[:k],
        )

    def start(self, state: State, content: Content | None = None, bore: Bore | None = None) -> None:
        """Set the stepper to the start of a cycle: ``state``, the piston at TDC, then for
        ``jfo`` the oil ``content`` at its positions (``None``: flooded), then with the bore
        film the oil on the bore ``bore`` (``None``: the case's start)."""
        self._check_start(state)
        d = self.drive
        self.stepper.set_state(*state)
        # Every cycle starts at TDC, where the last crank step ends: not where the last
        # (possibly failed) run stopped.
        self.stepper.set_position(
            band_end=float(d.band_end[-1]), displacement=float(d.motion.displacement[-1])
        )
        if self.jfo:
            if content is None:
                self.stepper.reset_content()
            else:
                self.stepper.set_content(content[0], content[1])
        if self.bore_film:
            set_bore(self.stepper, self.case, bore)

    def __call__(
        self,
        state: State,
        basis: tuple[StepperCycle, Where] | None = None,
        jacobian: bool = False,
    ) -> StepperCycle:
        """One cycle from ``state``, with the oil content of ``basis`` (its cycle's start or
        end content; ``None``: flooded); with ``jacobian`` (and :attr:`tracking`) the
        cycle carries ``∂P/∂x`` at its start."""
        track = jacobian and self.tracking
        self.stepper.track_tangent(track)
        content, bore = None, None
        if basis is not None:
            cycle, where = basis
            content = cycle.start_content if where == "start" else cycle.end_content
            bore = cycle.start_bore if where == "start" else cycle.end_bore
        self.last_content_periodicity = math.nan
        out = self.run(state, content=content, bore=bore)
        tangent = self.stepper.tangent if track else None
        done = StepperCycle(
            start=state,
            end=self.stepper.state,
            series=out,
            start_content=content,
            end_content=self.content(),
            start_bore=bore,
            end_bore=self.bore(),
            jacobian=None if tangent is None else np.array(tangent)[:2, :2],
        )
        self.last_content_periodicity = done.content_periodicity
        return done

    def _check_start(self, state: State) -> None:
        # The wall is where the gap on the thrust axis, C + δ(z) + δ₂, closes: a barrel or
        # an edge relief gives the skirt's ends more room than the clearance.
        x = (state[0], state[1])
        if float(wall_reach(self.case)(np.array(x))[0]) >= 1.0:
            z, _ = wall_point(self.case, x)
            p = self.case.piston
            e = x[0] + (x[1] - x[0]) * z / p.length
            gap = p.clearance + float(self.case.deviation(z)) + self.case.skirt.ovality
            raise ContactError(
                f"the piston starts the cycle at the wall (e = {e:.4e} m at {z * 1e3:.3g} mm "
                f"below the crown, where the gap on the thrust axis is {gap:.4e} m; "
                f"e_top = {x[0]:.4e} m, e_bottom = {x[1]:.4e} m)",
                crank_angle=0.0,
                z=z,
                h_min=gap - abs(e),
            )
