"""Type stubs of the compiled kernel bindings (checked with ``python -m mypy.stubtest``)."""

from collections.abc import Mapping, Sequence
from typing import Any, Literal, Self, final

import numpy as np
import numpy.typing as npt

from pistondyn.errors import CaseError as CaseError
from pistondyn.errors import ContactError as ContactError
from pistondyn.errors import ConvergenceError as ConvergenceError
from pistondyn.errors import NumericalError as NumericalError
from pistondyn.errors import PistondynError as PistondynError

__all__ = [
    "DEFAULT_N_THETA",
    "DEFAULT_N_Z",
    "STEP_OUTPUTS",
    "CaseError",
    "ContactError",
    "ConvergenceError",
    "FilmSolution",
    "FilmSolver",
    "NumericalError",
    "PistondynError",
    "Stepper",
    "__version__",
    "asperity_pressure",
]

__version__: str
DEFAULT_N_THETA: int
"""Default film grid nodes around the piston (48; docs/validation.md, grid convergence)."""
DEFAULT_N_Z: int
"""Default film grid nodes along the wetted band (16)."""
STEP_OUTPUTS: list[str]
"""Names of the per-step series ``Stepper.step``/``run`` return, in the kernel's order."""

def asperity_pressure(
    film: npt.ArrayLike,
    *,
    roughness: float,
    asperity_density: float,
    asperity_ratio: float,
    modulus: float,
    model: Literal["gaussian", "hu_fit"],
    friction_coefficient: float = 0.0,
) -> npt.NDArray[np.float64]:
    """The kernel's asperity contact pressure ``p_c(h)`` (Pa, ``>= 0``, pressing the piston
    and the bore apart) at each film thickness of ``film`` (m, any shape; the result has
    its shape): the law the stepper's contact loads integrate, node by node (the wear map,
    ``Result.wear_map``). The keywords are ``Stepper``'s ``asperity`` mapping
    (``Contact.asperity()``): ``roughness`` σ (m), ``asperity_density`` ηβσ,
    ``asperity_ratio`` σ/β, ``modulus`` E′ (Pa, ``2/E′ = Σ(1−ν²)/E``), ``model`` the law
    ``F(λ)``; ``friction_coefficient`` is checked but does not enter. Zero from the onset up
    (``4σ`` for ``"hu_fit"``, ``7σ`` for ``"gaussian"``); defined for ``h <= 0``. Raises
    ``CaseError`` naming the argument (``film`` when a thickness is not finite)."""

@final
class FilmSolution:
    """The film at one instant. SI units; signs as in docs/theory.md ("Loads")."""

    @property
    def force(self) -> float:
        """Film force ``F_h = -∫∫ p cos θ dA`` (N), positive toward ``+x`` (thrust side)."""
    @property
    def moment(self) -> float:
        """Film moment about the pin ``M_h`` (N·m); positive turns the skirt bottom to ``+x``."""
    @property
    def friction_force(self) -> float:
        """Friction force on the piston ``F_f`` (N), positive toward ``+z`` (crankcase)."""
    @property
    def friction_moment(self) -> float:
        """Friction moment about the pin ``M_f = -∫∫ τ R cos θ dA`` (N·m)."""
    @property
    def flow_top(self) -> float:
        """Axial flow through the crown end, relative to the bore (m³/s, ``+z``)."""
    @property
    def flow_bottom(self) -> float:
        """Axial flow through the band's lower end, relative to the bore (m³/s, ``+z``)."""
    @property
    def min_film(self) -> float:
        """Minimum film thickness over the band (m)."""
    @property
    def min_film_z(self) -> float:
        """Axial position of the minimum film below the crown (m)."""
    @property
    def min_film_theta(self) -> float:
        """Angle of the minimum film (rad): 0 on the thrust side, π on the anti-thrust side."""
    @property
    def cavitated_fraction(self) -> float:
        """Area fraction of the band held at the gas pressure (0 with ``cavitation='none'``)."""
    @property
    def iterations(self) -> int:
        """SOR sweeps, or linear solves of the direct method (1 without the active set)."""
    @property
    def residual(self) -> float:
        """Largest relative residual of the solved equations over the free nodes."""
    @property
    def pressure(self) -> npt.NDArray[np.float64] | None:
        """Film pressure ``(n_theta, n_z)`` (Pa, absolute) when asked for, else ``None``.

        Node ``(i, j)`` sits at ``θ = 2π i / n_theta`` and ``z = j · band_end / (n_z - 1)``.
        """
    @property
    def content(self) -> npt.NDArray[np.float64] | None:
        """``cavitation="jfo"``: the oil fraction θ ``(n_theta, n_z)`` after the solve (1 in
        the full film); ``None`` for the other models."""
    @property
    def oil_volume(self) -> float | None:
        """``jfo``: oil in the band's interior cells after the solve (m³)."""
    @property
    def mass_residual(self) -> float | None:
        """``jfo``: the oil balance ``ΔV/Δt − (Q_in − Q_out)`` of the conservative face
        flows (m³/s; ``Q_in − Q_out`` when steady), zero to round-off."""

@final
class FilmSolver:
    """Reynolds film solver on an ``n_theta × n_z`` node grid over the wetted band.

    ``cavitation``: ``"none"`` (full film), ``"gumbel"`` (the default, as in ``Stepper``
    and the case: clamp to the gas line after the linear solve), ``"reynolds"``
    (Swift–Stieber complementarity) or ``"jfo"`` (mass-conserving: pressure and oil
    content, cavity at a constant pressure).
    ``solver`` (the factorisation, as ``Stepper``'s and ``numerics.solver``): ``"auto"``
    (``"banded"`` up to ``n_z = 26``, ``"direct"`` beyond),
    ``"direct"`` (faer sparse Cholesky; the symbolic factorisation is done once per
    solver), ``"banded"`` (band
    Cholesky of the same system, faster on short bands) or ``"sor"`` (red–black SOR with
    relaxation ``omega``, default the concentric-film optimum, stopping when the estimated
    error is below ``tol`` times the largest gauge pressure). ``n_theta`` must be even and
    >= 8, ``n_z`` >= 4; a grid whose factorisation would need more than 4.3 GB is refused
    (``CaseError``). ``"jfo"`` always factorises its band LU: ``"auto"`` and ``"banded"``
    name it (``solver`` then reads ``"banded"``), ``"direct"`` and ``"sor"`` would be ignored
    and are refused here (``CaseError`` naming ``solver``). Long solves honour Ctrl-C.
    """

    def __new__(
        cls,
        n_theta: int = 48,
        n_z: int = 16,
        cavitation: Literal["none", "gumbel", "reynolds", "jfo"] = "gumbel",
        solver: Literal["auto", "direct", "banded", "sor"] = "auto",
        *,
        omega: float | None = None,
        tol: float = 1e-8,
        max_iter: int = 200_000,
    ) -> Self: ...
    @property
    def n_theta(self) -> int: ...
    @property
    def n_z(self) -> int: ...
    @property
    def cavitation(self) -> str: ...
    @property
    def solver(self) -> str:
        """The factorisation in use (``"auto"`` resolved; ``"banded"`` for ``"jfo"``)."""
    def solve(
        self,
        *,
        radius: float,
        clearance: float,
        viscosity: float,
        piston_length: float,
        band_end: float,
        pin_z: float,
        e_top: float,
        e_bottom: float,
        de_top: float,
        de_bottom: float,
        sliding_speed: float,
        p_top: float,
        p_bottom: float,
        profile: Sequence[tuple[float, float]] | None = None,
        ovality: float = 0.0,
        bore_profile: Sequence[tuple[float, float]] | None = None,
        crown_position: float = 0.0,
        content: npt.NDArray[np.float64] | None = None,
        dt: float | None = None,
        cavity_pressure: float | None = None,
        crown_fraction: float = 1.0,
        skirt_fraction: float = 1.0,
        cavitation_threshold: Literal["gas_line", "cavity_pressure"] = "gas_line",
        return_pressure: bool = False,
        content_transport: Literal["upwind", "limited"] = "upwind",
    ) -> FilmSolution:
        """Solve the film at one instant. SI units, absolute pressures.

        ``e_top``/``e_bottom`` (m) are the lateral displacements of the piston axis at the
        crown and the skirt bottom (``z = piston_length``), ``+x`` the thrust side;
        ``de_top``/``de_bottom`` (m/s) their rates. ``sliding_speed`` (m/s) is the piston's
        axial speed relative to the bore, positive toward the crankcase. ``p_top`` acts at
        the crown, ``p_bottom`` at ``band_end``. Moments are about ``pin_z`` (m below the
        crown). ``profile``: the skirt as machined, ``(z, δ)`` pairs (m) from the crown
        (``z = 0``) to the skirt bottom (``z = piston_length``), linear in between, adding
        ``δ(z)`` to the gap; ``ovality`` adds ``δ₂ cos 2θ`` (m). ``bore_profile``: the
        bore's own profile, ``(ζ, δ)`` pairs (m) with ``ζ`` from the bore's head end (the
        crown's position at TDC), linear in between and constant beyond, positive = more
        clearance; the gap adds ``δ_b(crown_position + z)`` and the bore's sliding squeeze
        ``U δ_b'`` (docs/theory.md), ``crown_position`` (m) the crown's displacement from
        TDC (refused with ``"jfo"``, whose squeeze over a step needs the content's history:
        use ``Stepper``). ``cavitation="jfo"`` only:
        ``content`` the oil fractions θ ``(n_theta, n_z)`` at the start (default flooded),
        ``dt`` (s) one implicit step from it (``None``: the steady film, which needs
        ``de_top = de_bottom = 0``), ``cavity_pressure`` (Pa, default ``p_bottom``; at most
        both end pressures), ``crown_fraction`` and ``skirt_fraction`` the oil fractions
        supplied at the crown and at the band's lower end (0..1, 1: flooded; below 1 only
        with ``"jfo"``: the other models' ends are full).
        ``content_transport`` (``"jfo"``): the face oil fraction of the Couette
        transport, ``"upwind"`` (first order) or ``"limited"`` (van Leer, second order
        where the content is smooth), as in ``Stepper``.
        ``cavitation_threshold``: where ``"gumbel"``/``"reynolds"`` cavitate, as in
        ``Stepper``: the paper's ``"gas_line"`` or ``"cavity_pressure"``, the constant
        ``cavity_pressure`` (default ``p_bottom``); a ``cavity_pressure`` with
        ``"gas_line"`` would be ignored and is refused. Releases the GIL. Raises
        ``CaseError`` (a ``ValueError``) naming the
        argument for bad input (absolute pressures must be >= 0), ``ContactError`` when
        ``|e(z)|`` reaches the clearance on the band, ``NumericalError`` when the inputs are
        so extreme that the arithmetic overflows.
        """

@final
class Stepper:
    """Secondary-dynamics stepper of docs/theory.md, "Time stepping" (SI units).

    Holds the piston state ``(e_top, e_bottom, v_top, v_bottom)`` (m, m/s; ``+x`` the thrust
    side) and a film solver on an ``n_theta × n_z`` grid. Each step holds the positions,
    solves the film once (one factorisation, three right-hand sides superposed) and finds
    the new velocities by Newton on the equations of motion; then ``e += v dt``.
    ``inertia_pin`` is about the wrist pin; ``cg_z`` and ``pin_z`` are below the crown.
    ``solver``: ``"auto"`` (band up to ``n_z = 26``), ``"banded"`` or ``"direct"``.
    ``friction_in_rod_force``: include the film friction in the rod's side force
    ``T_x = −(F_gas − m a + F_f) tan β``. ``gumbel_flows``: Gümbel's end flows from the
    ``"linear"`` (mass-conserving) field or the ``"clamped"`` one the loads use.
    ``profile``/``ovality``: the skirt as machined (as ``FilmSolver.solve``).
    ``bore_profile``: the bore's own profile (as ``FilmSolver.solve``), read at each step's
    ``displacement``, which every step must then give. ``asperity``:
    Greenwood–Tripp contact, a mapping with ``roughness`` σ (m), ``asperity_density`` ηβσ,
    ``asperity_ratio`` σ/β, ``modulus`` E′ (Pa, ``2/E′ = Σ(1−ν²)/E``),
    ``friction_coefficient`` and optionally ``model``, the law ``F(λ)``: ``"gaussian"``
    (default, the exact Greenwood–Tripp integral) or ``"hu_fit"``; ``None``: no contact
    model (a vanishing film is an error).
    ``cavity_pressure`` (Pa, default the crankcase pressure ``p_bottom``) and
    ``crown_fraction``/``skirt_fraction`` (0..1, the oil fractions fed at the crown and at
    the band's lower end; below 1 only with ``"jfo"``) are the mass-conserving film's
    boundary data; its oil content is carried from step to step (``content``,
    ``set_content``); ``content_transport`` the face oil fraction of its Couette
    transport, ``"upwind"`` (the upwind node's, first order where the film cavitates) or
    ``"limited"`` (a van Leer limited reconstruction: second order where the content is
    smooth, the upwind node's at a jump).
    ``cavitation_threshold``: where ``"gumbel"``/``"reynolds"`` cavitate, the paper's
    ``"gas_line"`` or the constant ``"cavity_pressure"`` (to compare with ``"jfo"``).
    """

    def __new__(
        cls,
        *,
        mass: float,
        inertia_pin: float,
        radius: float,
        length: float,
        pin_z: float,
        cg_z: float,
        clearance: float,
        viscosity: float,
        n_theta: int = 48,
        n_z: int = 16,
        cavitation: Literal["none", "gumbel", "reynolds", "jfo"] = "gumbel",
        solver: Literal["auto", "banded", "direct"] = "auto",
        friction_in_rod_force: bool = True,
        gumbel_flows: Literal["linear", "clamped"] = "linear",
        profile: Sequence[tuple[float, float]] | None = None,
        ovality: float = 0.0,
        bore_profile: Sequence[tuple[float, float]] | None = None,
        asperity: Mapping[str, float | str] | None = None,
        cavity_pressure: float | None = None,
        crown_fraction: float = 1.0,
        skirt_fraction: float = 1.0,
        cavitation_threshold: Literal["gas_line", "cavity_pressure"] = "gas_line",
        content_transport: Literal["upwind", "limited"] = "upwind",
    ) -> Self: ...
    @property
    def solver(self) -> str:
        """The factorisation in use: ``"banded"`` or ``"direct"`` (``"banded"`` for
        ``"jfo"``: its band LU; ``"direct"`` is refused with it)."""
    @property
    def state(self) -> tuple[float, float, float, float]:
        """``(e_top, e_bottom, v_top, v_bottom)`` (m, m/s)."""
    def set_state(
        self, e_top: float, e_bottom: float, v_top: float = 0.0, v_bottom: float = 0.0
    ) -> None:
        """Set the state; ``|e|`` must be below the clearance."""
    def step(
        self,
        *,
        crank_angle: float,
        dt: float,
        sliding_speed: float,
        band_end: float,
        p_top: float,
        p_bottom: float,
        axial_force: float,
        tan_beta: float,
        displacement: float | None = None,
    ) -> dict[str, float]:
        """Advance one step; inputs are those at the end of the step.

        ``displacement``: the piston's axial displacement from TDC (m, ``+z``); when given
        (and in the step before), the superposed models convert the end flows (``inflow``,
        ``leakage``) with the exact displacements over the step, else with
        ``sliding_speed · dt`` (exact over a cycle only for the straight skirt).

        ``axial_force`` is ``F_gas − m a`` (N, ``+z``); the rod's lateral force is
        ``T_x = −(axial_force + F_f) tan_beta``. Returns the state after the step, the film
        loads (``force``, ``moment``, ``friction_force``, ``friction_moment``), ``side_force``,
        the asperity loads at the step's held positions (``contact_force`` ``F_c``, N, ``+x``,
        the net lateral resultant; ``contact_moment`` N·m; ``contact_normal_load``
        ``W_c = ∫∫ p_c dA``, N, ``>= 0``, the total normal load the asperities carry over the
        ring; ``boundary_friction``, ``boundary_friction_moment``), the flows relative to the
        bore (``flow_top``, ``flow_bottom``), ``min_film``, ``min_film_z``,
        ``cavitated_fraction``, ``newton_iterations``, ``factorizations`` and ``residual``
        (names: ``STEP_OUTPUTS``). Raises ``ContactError`` (the film vanishes at
        the step's start or end; the state is left as it was), ``ConvergenceError`` or
        ``NumericalError``, each with ``crank_angle``.
        """
    def run(
        self,
        *,
        crank_angle: npt.ArrayLike,
        dt: float,
        sliding_speed: npt.ArrayLike,
        band_end: npt.ArrayLike,
        p_top: npt.ArrayLike,
        p_bottom: npt.ArrayLike,
        axial_force: npt.ArrayLike,
        tan_beta: npt.ArrayLike,
        displacement: npt.ArrayLike | None = None,
    ) -> dict[str, npt.NDArray[np.float64]]:
        """Advance over equal-length 1-D arrays (any numeric dtype) of step inputs in one call
        (GIL released, Ctrl-C noticed between steps); returns the outputs of ``step`` as
        arrays. A step that leaves a film thinner than 1e-4 of the clearance is wall contact
        (without asperities the squeeze film lets the piston creep toward the wall forever)."""
    def content(self) -> tuple[npt.NDArray[np.float64], float] | None:
        """``jfo``: the oil fraction θ ``(n_theta, n_z)`` at the current positions and the band
        it lives on (m); ``None`` before the first step (the band starts flooded). Kept
        across ``set_state``, which keeps each node's fraction at the new positions."""
    def set_content(self, theta: npt.NDArray[np.float64], band_end: float) -> None:
        """Set the ``jfo`` oil fractions (``(n_theta, n_z)``, even in θ, in [0, 1]) on the band
        ``band_end`` (m) at the current positions."""
    def set_position(self, *, band_end: float, displacement: float | None = None) -> None:
        """Where the piston was before the next step: ``displacement`` the crown's
        displacement from TDC (m; ``None``: unknown, the first step then sweeps with
        ``U Δt``) and ``band_end`` the band's lower end below the crown (m). Without it a
        run starts from where the last step ended (also after a failed run)."""
    def reset_content(self) -> None:
        """Flood the band again at the next step."""
    def bore_film(self) -> dict[str, Any] | None:
        """``oil.supply = "bore_film"``: the oil on the bore, or ``None``. ``film`` (m,
        ``(n_theta/2 + 1, cells)``: half-ring columns from θ = 0, cells along the bore from
        the crown's TDC position), ``ridge`` (m³ per column, ``(2, n_theta/2 + 1)``: ahead
        of the crown and of the band's lower end), ``length`` (m), ``crankcase`` (-),
        ``to_cylinder`` and ``from_crankcase`` (m³ since it was set)."""
    def set_bore_film(
        self,
        film: npt.NDArray[np.float64] | None,
        length: float = 1.0,
        crankcase: float = 1.0,
        ridge: npt.NDArray[np.float64] | None = None,
    ) -> None:
        """Feed the ends from the oil on the bore (``jfo`` only; docs/theory.md, "The oil
        supply from the bore"): ``film`` (m, ``(n_theta/2 + 1, cells)``) over the bore's
        ``length`` (m), the ridges ``ridge`` (m³, ``(2, n_theta/2 + 1)``; ``None``: none),
        the crankcase's fill fraction ``crankcase``; the counters start at 0. ``film = None``
        feeds the ends from the fractions again. Needs each step's ``displacement``."""
    def track_tangent(self, on: bool) -> None:
        """Track the tangent of the steps, ``∂state/∂state₀`` over ``(e_top, e_bottom,
        v_top, v_bottom)`` (4×4), reset to the identity by ``set_state``: the cycle map's
        Jacobian from one cycle (two more solves per step with its factorisation; for
        ``jfo`` the linearised coupled step, the start content's oil fractions held, and only
        the position columns: after a ``jfo`` step the velocity columns are NaN)."""
    @property
    def tangent(self) -> npt.NDArray[np.float64] | None:
        """The tracked tangent since the last ``set_state`` (4×4), or ``None`` when not
        tracking (or a step's linearisation was singular)."""
    def last_film(self) -> dict[str, npt.NDArray[np.float64]] | None:
        """The film solved in the last step (positions held at the step's start, velocities
        of the step): ``theta`` ``(n_theta,)`` rad, ``z`` ``(n_z,)`` m, ``film`` and
        ``pressure`` ``(n_theta, n_z)`` (m, Pa absolute); ``None`` before the first step
        after ``set_state``."""
