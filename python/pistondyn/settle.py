"""The settling solver: a fixed point of a cycle map, found by following the map.

A cycle map ``P`` takes a start-of-cycle state ``(x, v)`` — two positions ``x`` and their
two rates ``v`` — to the state one cycle later. For the piston (``docs/theory.md``,
"Settling the orbit") ``x = (e_t, e_b)`` and the rates are slaved to the positions, so the
fixed point is one of ``x ↦ P(x)``; but nothing here knows about pistons: :func:`settle`
takes any callable that runs one cycle and returns an object with the cycle's ``start``
and ``end`` states and its ``orbit`` (the positions over the cycle, to compare cycles), so
that the solver is tested on synthetic 2×2 maps with known fixed points.

Methods (``docs/theory.md``):

- ``"plain"``: cycle until consecutive orbits repeat, then check the distance to the fixed
  point with a finite-difference Jacobian.
- ``"envelope"`` (default): after two plain cycles, a finite-difference Jacobian ``J`` of
  the map; then steps that skip ``m`` cycles along the linearised map,
  ``S_m = (J − I)⁻¹ (J^m − I) d`` (``d = P(x) − x``), with the largest ``m`` whose step
  stays inside a trust radius — Newton's step ``−(J − I)⁻¹ d`` once every multiplier is
  stable. A step is accepted when the drift at the new state matches the linear prediction;
  ``J`` is Broyden-updated after accepted steps and refreshed by finite differences every
  six, and whenever the solver is about to stop. Following the map (not Newton from the
  start) keeps the solver off saddles.

A warm start (``warm=True``, what grid sequencing uses, :mod:`pistondyn.sequencing`) has
rates already near the orbit's: its first cycle is the one the method continues from (the
envelope's with its Jacobian), no cycle is spent letting the rates settle.

Settled: the estimated distance ``|(J − I)⁻¹ d|`` is below ``tol·scale`` with a fresh ``J``,
every multiplier inside the unit circle (``envelope``), confirmed by one plain cycle whose
orbit repeats the last one to ``tol·scale``. Every map evaluation counts against
``max_cycles``, Jacobian probes included; the solver never exceeds it.

Drifting (``envelope``, when the positions are bounded by a ``wall``: a box ``|x_i| < wall``
or any convex region given by its *reach*, 1 at the wall): the
orbit has no fixed point it can reach. Each Jacobian gives the *fate* of the linearised map
from the current state, ``x_m = x + S_m``: it settles (every multiplier stable, the fixed
point inside the box and the path to it too) or it reaches the wall after ``m`` cycles.
Far from a fixed point the linearisation misleads — a film stiffens toward the wall, so a
fixed point at 0.97·wall looks like one beyond it even from 0.92·wall; a saddle's unstable
mode turns into a stable node (the baseline's first Jacobian from the centre has a
multiplier 1.003) — so a wall fate alone proves nothing. The solver follows the map, and
when a step would reach the wall it tries the state where that step crosses
``1 − near_wall/2`` of the way; it stops as ``"drifting"`` only on a cycle that starts
within ``near_wall`` (default 0.02) of the wall and still moves toward it, with a wall
fate. A budget stop says what the last
cycle did, not what the linearisation predicts.

Fast fields: a map may carry state of its own from cycle to cycle besides ``(x, v)`` (the
film's oil content). With ``fast=True`` it is called as ``cycle_map(state, basis)``:
``basis`` is ``None`` for the first cycle (the map's initial fields), ``(cycle, "end")`` to
continue from the end of ``cycle`` (plain cycles, the confirming cycle) and
``(cycle, "start")`` for a Jacobian probe or an envelope trial compared with ``cycle`` (they
start from its start's fields, as they start from its rates), so that the map the solver
differentiates is one function of ``x`` (its Jacobian is ``∂P/∂x`` with the fields held).
A cycle with a ``fast_periodicity`` (how far its fast fields are from repeating) settles
only when that is below ``tol`` as well.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Generic, Literal, Protocol, TypeAlias, TypeGuard, TypeVar

import numpy as np
import numpy.typing as npt

from pistondyn.errors import CaseError, ContactError, ConvergenceError, NumericalError

Array = npt.NDArray[np.float64]
State: TypeAlias = tuple[float, float, float, float]
"""``(x_0, x_1, v_0, v_1)``: the two positions and their rates."""

CycleKind: TypeAlias = Literal["plain", "jacobian", "skip", "confirm"]
"""What a simulated cycle was for: ``plain`` cycling, a finite-difference ``jacobian``
probe, an envelope ``skip`` to a trial state, the ``confirm`` cycle at the end."""

Status: TypeAlias = Literal["settled", "not_settled", "drifting"]
Method: TypeAlias = Literal["envelope", "plain"]
Where: TypeAlias = Literal["start", "end"]

NEAR_WALL = 0.02
"""The default ``near_wall`` of :func:`settle`: a state within this fraction of the wall
whose cycle moves it further toward the wall, along a linearised map that reaches the
wall, is drifting (see the module docstring); a step that reaches the wall is cut back to
half of it to see the drift just short of the wall."""


class CycleLike(Protocol):
    """What a cycle map returns for one cycle."""

    @property
    def start(self) -> State: ...
    @property
    def end(self) -> State: ...
    @property
    def orbit(self) -> Array:
        """Positions over the cycle, ``(2, n)``: two cycles are compared sample by sample."""
        ...


CycleT = TypeVar("CycleT", bound=CycleLike)


@dataclass(frozen=True)
class CycleReport:
    """What the solver tells a progress callback after each simulated cycle."""

    cycle: int
    """Simulated cycles so far (1-based)."""
    kind: CycleKind
    periodicity_error: float
    """``max |orbit − previous orbit| / scale`` (nan when not comparable)."""
    distance: float
    """Estimated distance to the fixed point over ``scale`` (inf while unknown or when a
    multiplier is outside the unit circle)."""


Progress: TypeAlias = Callable[[CycleReport], None]


@dataclass(frozen=True)
class Drift:
    """Where the orbit goes when it does not settle: the drift of the last cycle on the
    trajectory and what the linearised map makes of it. Positions in the state's units."""

    state: tuple[float, float]
    """Positions ``x`` at the start of the cycle the drift was measured on."""
    per_cycle: tuple[float, float]
    """``d = P(x) − x``: the change of the positions over that cycle."""
    multipliers: tuple[complex, complex]
    """Eigenvalues of the Jacobian the fate was judged with (nan without one)."""
    wall_cycles: float
    """Cycles after which the linearised map ``x + S_m`` first leaves ``|x_i| < wall``
    (inf when it settles inside, nan when not judged)."""
    exit_state: tuple[float, float]
    """Where the linearised map first reaches the wall (with no fate: ``x + d``)."""
    elapsed_cycles: float = math.nan
    """Cycles of the physical trajectory from the start to ``state``, as the solver followed
    it: its plain cycles and the ``m`` of each accepted envelope step (an estimate; nan
    when unknown, e.g. after a Newton step)."""
    initial_per_cycle: tuple[float, float] = (math.nan, math.nan)
    """The drift of the second cycle from the start (the first with the rates settled)."""
    initial_state: tuple[float, float] = (math.nan, math.nan)
    """Where that cycle started."""

    @property
    def total_cycles(self) -> float:
        """``elapsed_cycles + wall_cycles``: when the physical trajectory reaches the wall,
        in cycles from the start (an estimate)."""
        return self.elapsed_cycles + self.wall_cycles

    @property
    def reaches_wall(self) -> bool:
        """The linearised map reaches the wall."""
        return math.isfinite(self.wall_cycles)

    @property
    def exit_coordinate(self) -> int:
        """The position that is largest where the wall is reached (0 or 1)."""
        return int(np.argmax(np.abs(self.exit_state)))

    @property
    def exit_sign(self) -> int:
        """Toward which wall that position goes: +1 or −1."""
        return 1 if self.exit_state[self.exit_coordinate] >= 0 else -1


@dataclass(frozen=True)
class SettleResult(Generic[CycleT]):
    """The outcome of :func:`settle` (as ``scipy.integrate.solve_ivp``'s result object)."""

    status: Status
    """``"settled"``, ``"drifting"`` (no reachable fixed point, see the module docstring) or
    ``"not_settled"`` (``max_cycles`` reached first)."""
    message: str
    cycle: CycleT
    """The last cycle simulated on the trajectory: when settled, the periodic one (its
    ``start`` is the fixed point)."""
    multipliers: tuple[complex, complex]
    """Eigenvalues of the last Jacobian (nan before there is one)."""
    jacobian: Array | None
    """The last Jacobian ``∂P/∂x`` (fresh when settled)."""
    distance: float
    """Last estimated distance to the fixed point over ``scale``."""
    cycles: int
    """Map evaluations, Jacobian probes included."""
    periodicity_history: list[float] = field(default_factory=list)
    """Periodicity error of each non-probe cycle."""
    distance_history: list[float] = field(default_factory=list)
    """Distance estimate of each non-probe cycle (inf while unknown)."""
    drift: Drift | None = None
    """The last cycle's drift and the linearised map's fate (``None`` before two cycles)."""

    @property
    def success(self) -> bool:
        return self.status == "settled"

    @property
    def stable(self) -> bool:
        """Settled, and every multiplier inside the unit circle."""
        return self.success and _stable(self.multipliers)


_NAN2 = (complex(math.nan), complex(math.nan))


def _exact(cycle: object) -> Array | None:
    """The cycle map's exact Jacobian at ``cycle.start`` when the map returned one."""
    jac = getattr(cycle, "jacobian", None)
    return None if jac is None else np.array(jac, dtype=np.float64).reshape(2, 2)


def _stable(mult: tuple[complex, complex] | npt.NDArray[np.generic]) -> bool:
    return all(math.isfinite(abs(complex(m))) and abs(complex(m)) < 1.0 for m in mult)


def _lsolve(a: Array, b: Array) -> Array:
    """``a⁻¹ b``, or the least-squares solution when ``a`` is (near) singular (a neutral
    multiplier): no step along a direction the map does not restore."""
    sol, *_ = np.linalg.lstsq(a, b, rcond=1e-9)
    return np.asarray(sol, dtype=np.float64)


FD_STEP = 1e-3
"""The forward-difference step of a Jacobian probe, a fraction of the map's scale."""


def forward_difference_jacobian(
    ends: Callable[[list[Array]], list[Array]], x: Array, px: Array, delta: float
) -> Array:
    """``∂P/∂x`` at ``x`` (2×2) by forward differences of ``delta``: column ``i`` is
    ``(P(x + δ eᵢ) − P(x)) / δ`` with ``P(x) = px``. ``ends`` maps the probe points (in
    order) to their images; they are independent, so it may evaluate them concurrently."""
    points = []
    for i in range(2):
        xi = x.copy()
        xi[i] += delta
        points.append(xi)
    jac = np.empty((2, 2))
    for i, end in enumerate(ends(points)):
        jac[:, i] = (end - px) / delta
    return jac


def distance(jac: Array, d: Array) -> float:
    """Length of the linearised step to the fixed point, ``|(J − I)⁻¹ d|``."""
    return float(np.linalg.norm(_lsolve(jac - np.eye(2), d)))


def skip_step(jac: Array, d: Array, radius: float) -> Array:
    """The linearised ``m``-cycle step ``(J − I)⁻¹ (J^m − I) d`` with the largest ``m``
    (``∞`` when every multiplier is stable: Newton's step) whose length stays within
    ``radius``; at least the one-cycle step ``d``, shortened to ``radius``."""
    return _skip(jac, d, radius)[0]


def _skip(jac: Array, d: Array, radius: float) -> tuple[Array, float]:
    """:func:`skip_step` and the cycles it stands for (``inf`` for Newton's step, a
    fraction for a shortened one-cycle step)."""
    a = jac - np.eye(2)

    def step(m: int) -> Array:
        return _lsolve(a, (np.linalg.matrix_power(jac, m) - np.eye(2)) @ d)

    if _stable(np.linalg.eigvals(jac)):
        newton = _lsolve(a, -d)
        if float(np.linalg.norm(newton)) <= radius:
            return newton, math.inf
    norm_d = float(np.linalg.norm(d))
    if norm_d >= radius:
        return d * (radius / norm_d), radius / norm_d
    lo, hi = 1, 2
    while hi < 1_000_000 and float(np.linalg.norm(step(hi))) <= radius:
        lo, hi = hi, 2 * hi
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if float(np.linalg.norm(step(mid))) <= radius:
            lo = mid
        else:
            hi = mid
    return step(lo), float(lo)


def linear_path(jac: Array, d: Array, cycles: Array) -> Array:
    """``S_m = (J − I)⁻¹ (J^m − I) d = Σ_{k<m} J^k d`` for each ``m`` in ``cycles``,
    ``(len(cycles), 2)``: where the linearised map takes the positions in ``m`` cycles."""
    m = np.asarray(cycles, dtype=np.float64)
    lam, vec = np.linalg.eig(jac)
    if abs(lam[0] - lam[1]) > 1e-9 * max(1.0, float(np.max(np.abs(lam)))):
        c = np.linalg.solve(vec, d.astype(complex))
        geo = np.empty((len(m), 2), dtype=complex)
        # An unstable multiplier overflows for large m: inf/nan there (beyond any wall).
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            for i in range(2):
                if abs(lam[i] - 1.0) < 1e-12:
                    geo[:, i] = m
                else:
                    geo[:, i] = (lam[i] ** m - 1.0) / (lam[i] - 1.0)
            out = np.real((geo * c[None, :]) @ vec.T)
        return np.asarray(np.where(np.isfinite(out), out, np.inf), dtype=np.float64)
    # A repeated multiplier: sum the powers directly (rare; a coarse set of cycles).
    out = np.empty((len(m), 2))
    acc, power, k = np.zeros(2), np.eye(2), 0
    for row, target in enumerate(m):
        while k < target:
            acc = acc + power @ d
            power = power @ jac
            k += 1
        out[row] = acc
    return out


_FATE_CYCLES: Array = np.unique(
    np.concatenate([np.arange(1.0, 2001.0), np.geomspace(2000, 1e6, 400).round()])
)


Reach = Callable[[Array], Array]
"""How far positions ``(n, 2)`` are toward the wall: ``(n,)``, 1 at the wall."""


def box(wall: float) -> Reach:
    """The reach of the box ``|x_i| < wall``: ``max_i |x_i| / wall``."""

    def reach(x: Array) -> Array:
        return np.asarray(np.max(np.abs(np.atleast_2d(x)), axis=1) / wall)

    return reach


def fate(jac: Array, x: Array, d: Array, reach: Reach, tol: float) -> tuple[float, Array]:
    """``(cycles, exit)``: after how many cycles the linearised map from ``x`` (drift
    ``d``) first reaches the wall (``reach >= 1``) and where; ``(inf, x)`` when it settles
    inside (every multiplier stable and the path inside until it is within ``tol`` of the
    fixed point), judged up to 1e6 cycles."""
    stable = _stable(np.linalg.eigvals(jac))
    path = x[None, :] + linear_path(jac, d, _FATE_CYCLES)
    if stable:
        fixed = x + _lsolve(jac - np.eye(2), -d)
        near = np.max(np.abs(path - fixed[None, :]), axis=1) < tol
        stop = int(np.argmax(near)) if bool(np.any(near)) else len(path)
        path = path[: stop + 1]
    finite = np.all(np.isfinite(path), axis=1)
    hit = ~finite
    hit[finite] = reach(path[finite]) >= 1.0
    if not bool(np.any(hit)):
        return math.inf, x
    row = int(np.argmax(hit))
    exit_ = path[row] if finite[row] else path[max(row - 1, 0)]
    return float(_FATE_CYCLES[row]), np.asarray(exit_, dtype=np.float64)


def describe_drift(drift: Drift) -> str:
    """The drift in the state's own terms (the default of :func:`settle`'s ``describe``)."""
    dx = ", ".join(f"{v:+.3e}" for v in drift.per_cycle)
    text = f"the orbit was moving by ({dx}) per cycle from "
    text += f"({drift.state[0]:.4g}, {drift.state[1]:.4g})"
    if drift.reaches_wall:
        ex = drift.exit_state
        text += (
            f"; the linearised cycle map reaches the wall at ({ex[0]:.4g}, {ex[1]:.4g}) in "
            f"about {drift.wall_cycles:.0f} cycles"
        )
        if math.isfinite(drift.total_cycles):
            text += f", about {drift.total_cycles:.0f} cycles from the start"
    return text


def _x(s: State) -> Array:
    return np.array(s[:2], dtype=np.float64)


def _v(s: State) -> Array:
    return np.array(s[2:], dtype=np.float64)


def _state(x: Array, v: Array) -> State:
    return (float(x[0]), float(x[1]), float(v[0]), float(v[1]))


def _fmt(z: complex) -> str:
    return f"{z.real:.6f}" if abs(z.imag) < 1e-12 else f"{z.real:.6f}{z.imag:+.6f}j"


class _OutOfCyclesError(Exception):
    """Raised internally when the next evaluation would exceed ``max_cycles``."""


class _DriftingError(Exception):
    """Raised internally when a cycle near the wall shows the orbit drifting into it."""

    def __init__(self, cycle: object) -> None:
        super().__init__("drifting")
        self.cycle = cycle


class _Solver(Generic[CycleT]):
    def __init__(
        self,
        cycle_map: Callable[[State], CycleT],
        scale: float,
        tol: float,
        max_cycles: int,
        progress: Progress | None,
        wall: float | Reach | None = None,
        fast: bool = False,
        describe: Callable[[Drift], str] | None = None,
        near_wall: float = 0.02,
        tangent: bool = False,
    ) -> None:
        self.map = cycle_map
        self.tangent = tangent
        self.near_wall = near_wall
        self.describe = describe_drift if describe is None else describe
        self.elapsed = 0.0
        """Trajectory cycles from the start to the current cycle's start (an estimate)."""
        self.initial: tuple[tuple[float, float], tuple[float, float]] | None = None
        self.reach: Reach | None = box(wall) if isinstance(wall, int | float) else wall
        self.fast = fast
        self.scale = scale
        self.tol = tol
        self.max_cycles = max_cycles
        self.progress = progress
        self.cycles = 0
        self.periodicity: list[float] = []
        self.distance_h: list[float] = []
        self.jac: Array | None = None
        self.last_distance = math.inf
        self.last_cycle: CycleT | None = None
        self.drift: Drift | None = None
        """The drift of the last cycle on (or tried for) the trajectory, judged when it
        could be."""
        """The last cycle accepted on the trajectory (what a budget stop returns)."""

    # -- evaluations -------------------------------------------------------------------
    def need(self, n: int) -> None:
        if self.cycles + n > self.max_cycles:
            raise _OutOfCyclesError

    def run(
        self,
        state: State,
        basis: tuple[CycleT, Where] | None = None,
        trial: bool = False,
        jacobian: bool = False,
    ) -> CycleT:
        """One map evaluation from ``state`` with the fast fields of ``basis`` (and its
        Jacobian, when ``jacobian`` and the map tracks its tangent); a located error gets
        the cycle it happened in and, on the trajectory (not a ``trial``), what the orbit
        was doing: the drift it was on."""
        self.need(1)
        self.cycles += 1
        try:
            if self.tangent:
                return self.map(state, basis, jacobian=jacobian)  # type: ignore[call-arg]
            if self.fast:
                return self.map(state, basis)  # type: ignore[call-arg]
            return self.map(state)
        except (ContactError, ConvergenceError, NumericalError) as err:
            out = err if err.cycle is not None else err.with_cycle(self.cycles)
            if not trial and self.drift is not None:
                out = out.with_note(self.drift_note())
                out.drift = self.drift  # type: ignore[attr-defined]
            raise out.with_traceback(err.__traceback__) from None

    def drift_note(self) -> str:
        """The drift in words (``describe``; a real map's adapter says it in its terms)."""
        assert self.drift is not None
        return self.describe(self.drift)

    def note_drift(self, cycle: CycleT, jac: Array | None = None, ahead: float = 0.0) -> Drift:
        """Record the drift of a trajectory ``cycle``, judged with ``jac`` when given;
        ``ahead``: the cycles it starts after the current cycle (a trial's ``m``)."""
        x, d = _x(cycle.start), _x(cycle.end) - _x(cycle.start)
        mult, cycles, exit_ = _NAN2, math.nan, x + d
        if jac is not None:
            ev = np.linalg.eigvals(jac)
            mult = (complex(ev[0]), complex(ev[1]))
            if self.reach is not None:
                cycles, exit_ = fate(jac, x, d, self.reach, self.tol * self.scale)
                if not math.isfinite(cycles):
                    exit_ = x + d
        first = self.initial or ((math.nan, math.nan), (math.nan, math.nan))
        self.drift = Drift(
            state=(float(x[0]), float(x[1])),
            per_cycle=(float(d[0]), float(d[1])),
            multipliers=mult,
            wall_cycles=cycles,
            exit_state=(float(exit_[0]), float(exit_[1])),
            elapsed_cycles=self.elapsed + ahead,
            initial_per_cycle=first[1],
            initial_state=first[0],
        )
        return self.drift

    def drifting_into_wall(self) -> bool:
        """The last judged drift reaches the wall, points into it and starts within
        ``NEAR_WALL·wall`` of it."""
        dr = self.drift
        if dr is None or not dr.reaches_wall:
            return False
        assert self.reach is not None
        x, d = np.array(dr.state), np.array(dr.per_cycle)
        now, nxt = self.reach(np.stack([x, x + d]))
        return bool(nxt > now) and 1.0 - float(now) <= self.near_wall

    def report(self, kind: CycleKind, perr: float, dist: float) -> None:
        if kind != "jacobian":
            self.periodicity.append(perr)
            self.distance_h.append(dist)
        if self.progress is not None:
            self.progress(CycleReport(self.cycles, kind, perr, dist))

    def set_distance(self, dist: float) -> None:
        """The distance estimated at the start of the last reported cycle."""
        self.last_distance = dist
        if self.distance_h:
            self.distance_h[-1] = dist

    def perr(self, a: CycleT, b: CycleT) -> float:
        oa, ob = np.asarray(a.orbit), np.asarray(b.orbit)
        if oa.shape != ob.shape:
            return math.nan
        return float(np.max(np.abs(oa - ob))) / self.scale

    def jacobian(self, cycle: CycleT) -> Array:
        """``∂P/∂x`` at ``cycle.start``: the cycle's own (a map that tracks the tangent of
        its steps returns it with the cycle, ``cycle.jacobian``), else by forward
        differences of ``1e-3·scale`` (two cycles, each started with the rates of
        ``cycle``)."""
        exact = _exact(cycle)
        if exact is None and self.tangent:
            # The cycle again, tracking its tangent (the same steps, bit for bit).
            again = self.run(cycle.start, (cycle, "start"), jacobian=True)
            self.report("jacobian", math.nan, math.inf)
            exact = _exact(again)
        if exact is not None:
            self.jac = exact
            return exact
        self.need(2)
        x, v, px = _x(cycle.start), _v(cycle.start), _x(cycle.end)

        def end_of(xi: Array) -> Array:
            try:
                probe = self.run(_state(xi, v), (cycle, "start"))
            except ContactError:
                # A probe 1e-3·scale off a cycle that drifts into the wall touches it: the
                # trajectory reaches the wall too, if the last Jacobian agrees.
                if (
                    self.reach is not None
                    and self.jac is not None
                    and self.wall_evidence(cycle, self.jac)
                ):
                    raise _DriftingError(cycle) from None
                raise
            self.report("jacobian", math.nan, math.inf)
            return _x(probe.end)

        jac = forward_difference_jacobian(
            lambda pts: [end_of(p) for p in pts], x, px, FD_STEP * self.scale
        )
        self.jac = jac
        return jac

    def dist(self, jac: Array, d: Array, require_stable: bool) -> float:
        if require_stable and not _stable(np.linalg.eigvals(jac)):
            return math.inf
        return distance(jac, d) / self.scale

    # -- results -----------------------------------------------------------------------
    def result(self, status: Status, cycle: CycleT, message: str) -> SettleResult[CycleT]:
        mult = _NAN2
        if self.jac is not None:
            ev = np.linalg.eigvals(self.jac)
            mult = (complex(ev[0]), complex(ev[1]))
        return SettleResult(
            status=status,
            message=message,
            cycle=cycle,
            multipliers=mult,
            jacobian=None if self.jac is None else self.jac.copy(),
            distance=self.last_distance,
            cycles=self.cycles,
            periodicity_history=self.periodicity,
            distance_history=self.distance_h,
            drift=self.drift,
        )

    def settled(self, cycle: CycleT, dist: float) -> SettleResult[CycleT]:
        self.last_distance = dist
        res = self.result("settled", cycle, "")
        msg = (
            f"settled in {self.cycles} cycles (distance {dist:.2e} of the scale); "
            f"cycle-map multipliers {_fmt(res.multipliers[0])}, {_fmt(res.multipliers[1])}"
        )
        if not _stable(res.multipliers):
            msg += " — UNSTABLE: a multiplier is not inside the unit circle"
        return dataclasses.replace(res, message=msg)

    def trial(self, x_new: Array, v: Array, cycle: CycleT, dist: float) -> CycleT | Exception:
        """An envelope trial cycle from ``x_new`` compared with ``cycle``, or the error it
        failed with (wall contact, a failed iteration)."""
        try:
            trial = self.run(_state(x_new, v), (cycle, "start"), trial=True, jacobian=True)
        except (ContactError, ConvergenceError, NumericalError) as err:
            self.report("skip", math.nan, dist)
            return err
        self.report("skip", self.perr(trial, cycle), dist)
        return trial

    def wall_evidence(self, cycle: CycleT, jac: Array) -> bool:
        """``cycle`` moves toward the wall and, judged with ``jac``, the linearised map
        from it reaches the wall (its drift is recorded either way)."""
        self.note_drift(cycle, jac)
        dr = self.drift
        assert dr is not None and self.reach is not None
        x, d = np.array(dr.state), np.array(dr.per_cycle)
        now, nxt = self.reach(np.stack([x, x + d]))
        return bool(nxt > now) and dr.reaches_wall

    def wall_fraction(self, x: Array, step: Array) -> float | None:
        """The fraction ``s`` of ``step`` from ``x`` that ends ``near_wall/2`` short of the
        wall, when the step goes out that far; else ``None``."""
        if self.reach is None:
            return None
        reach = self.reach
        target = 1.0 - 0.5 * self.near_wall
        if float(reach(x)[0]) >= target or float(reach(x + step)[0]) <= target:
            return None
        lo, hi = 0.0, 1.0  # reach is convex along the step: one crossing
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if float(reach(x + mid * step)[0]) < target:
                lo = mid
            else:
                hi = mid
        return lo if lo > 0.0 else None

    def drifting(self, cycle: CycleT, why: str) -> SettleResult[CycleT]:
        msg = f"no settled state ({why}): {self.drift_note()}"
        return self.result("drifting", cycle, msg)

    def not_settled(self, cycle: CycleT) -> SettleResult[CycleT]:
        msg = f"not settled after {self.cycles} cycles (max_cycles = {self.max_cycles})"
        if self.jac is not None:
            ev = np.linalg.eigvals(self.jac)
            worst = max(abs(m) for m in ev)
            if worst >= 1.0:
                msg += f"; a cycle-map multiplier has modulus {worst:.6f} ≥ 1"
        if self.drift is not None:
            # What the last cycle did, without the fate (far from the wall a linearisation
            # that reaches it proves nothing).
            measured = dataclasses.replace(self.drift, wall_cycles=math.nan)
            msg += "; " + self.describe(measured)
        return self.result("not_settled", cycle, msg)

    # -- methods -----------------------------------------------------------------------
    def solve(self, start: State, method: Method, warm: bool = False) -> SettleResult[CycleT]:
        if warm:
            return self.solve_warm(start, method)
        first = self.run(start)
        self.report("plain", math.nan, math.inf)
        self.note_drift(first)
        last = first
        try:
            # Two plain cycles: the first lets the rates settle from the start's.
            second = self.run(first.end, (first, "end"), jacobian=method == "envelope")
            self.elapsed = 1.0
            xs, ds = _x(second.start), _x(second.end) - _x(second.start)
            self.initial = ((float(xs[0]), float(xs[1])), (float(ds[0]), float(ds[1])))
            self.note_drift(second)
            last = second
            self.report("plain", self.perr(second, first), math.inf)
            if method == "plain":
                return self.plain(second)
            return self.envelope(second)
        except _OutOfCyclesError:
            return self.not_settled(self.last_cycle if self.last_cycle is not None else last)
        except _DriftingError as stop:
            return self.drifting(stop.cycle, "it drifts into the wall")  # type: ignore[arg-type]

    def solve_warm(self, start: State, method: Method) -> SettleResult[CycleT]:
        """From a start whose rates are already the orbit's there: the first cycle is the
        one the methods continue from (with its Jacobian for ``envelope``), no cycle to let
        the rates settle."""
        try:
            first = self.run(start, jacobian=method == "envelope")
            self.report("plain", math.nan, math.inf)
            xs, ds = _x(first.start), _x(first.end) - _x(first.start)
            self.initial = ((float(xs[0]), float(xs[1])), (float(ds[0]), float(ds[1])))
            self.note_drift(first)
            self.last_cycle = first
            if method == "plain":
                return self.plain(first)
            return self.envelope(first)
        except _OutOfCyclesError:
            assert self.last_cycle is not None  # the first cycle fits: max_cycles >= 1
            return self.not_settled(self.last_cycle)
        except _DriftingError as stop:
            return self.drifting(stop.cycle, "it drifts into the wall")  # type: ignore[arg-type]

    def plain(self, cycle: CycleT) -> SettleResult[CycleT]:
        """Plain cycling; the distance is checked with a fresh Jacobian once cycles repeat."""
        self.last_cycle = cycle
        next_check = 0
        perr = self.periodicity[-1]
        while True:
            if perr < self.tol and self.cycles >= next_check:
                jac = self.jacobian(cycle)
                dist = self.dist(jac, _x(cycle.end) - _x(cycle.start), require_stable=False)
                self.set_distance(dist)
                if dist < self.tol:
                    return self.settled(cycle, dist)
                next_check = self.cycles + 20
            nxt = self.run(cycle.end, (cycle, "end"))
            self.elapsed += 1.0
            self.note_drift(nxt)
            perr = self.perr(nxt, cycle)
            self.report("plain", perr, math.inf)
            cycle = nxt
            self.last_cycle = cycle

    def envelope(self, cycle: CycleT) -> SettleResult[CycleT]:
        """Envelope following on the linearised cycle map, with error control."""
        self.last_cycle = cycle
        x, v = _x(cycle.start), _v(cycle.start)
        d = _x(cycle.end) - x
        jac = self.jacobian(cycle)
        fresh = True
        radius = 0.05 * self.scale
        broyden = 0
        judged: CycleT | None = None
        while True:
            a = jac - np.eye(2)
            if judged is not cycle:
                # A new cycle on the trajectory: its drift and fate (the wall is judged with
                # a fresh Jacobian only).
                judged = cycle
                self.note_drift(cycle, jac)
                if self.drifting_into_wall():
                    if not fresh:
                        jac, fresh, broyden = self.jacobian(cycle), True, 0
                        judged = None
                        continue
                    return self.drifting(cycle, "it drifts into the wall")
            dist = self.dist(jac, d, require_stable=True)
            self.set_distance(dist)
            if dist < self.tol:
                if not fresh:
                    jac, fresh, broyden = self.jacobian(cycle), True, 0
                    continue
                confirm = self.run(cycle.end, (cycle, "end"))
                perr = self.perr(confirm, cycle)
                self.report("confirm", perr, dist)
                # Judged again on the confirming cycle: it continues the trajectory with its
                # own fast fields, where a trial started from those of the cycle before.
                d_confirm = _x(confirm.end) - _x(confirm.start)
                dist_confirm = self.dist(jac, d_confirm, require_stable=True)
                # A map's fast fields must repeat too (``fast_periodicity``, if it has one).
                fast = float(getattr(confirm, "fast_periodicity", math.nan))
                repeats = not math.isfinite(fast) or fast < self.tol
                if perr < self.tol and dist_confirm < self.tol and repeats:
                    return self.settled(confirm, max(dist, dist_confirm))
                cycle = confirm
                self.elapsed += 1.0
                self.last_cycle = cycle
                x, v = _x(cycle.start), _v(cycle.start)
                d = _x(cycle.end) - x
                jac, fresh, broyden = self.jacobian(cycle), True, 0
                continue
            step, m = _skip(jac, d, radius)
            got = self.trial(x + step, v, cycle, dist)
            if isinstance(got, Exception):
                # The trial state's cycle touches the wall somewhere, or cannot be
                # simulated: shorten the step (on the trajectory the error is raised) — and
                # if the step went out toward the wall, look at the drift just short of it.
                radius *= 0.25
                s_wall = self.wall_fraction(x, step)
                if s_wall is None:
                    continue
                step, m = s_wall * step, s_wall * m
                got = self.trial(x + step, v, cycle, dist)
                if isinstance(got, ContactError) and self.wall_evidence(cycle, jac):
                    # Started near_wall/2 short of the wall along a drift into it, the
                    # cycle touches it.
                    return self.drifting(cycle, "it drifts into the wall")
                if isinstance(got, Exception):
                    continue
                self.note_drift(got, jac, ahead=m)
                if self.drifting_into_wall():
                    return self.drifting(got, "it drifts into the wall")
            trial = got
            x_new = x + step
            d_new = _x(trial.end) - x_new
            predicted = d + a @ step
            size = max(float(np.linalg.norm(d_new)), float(np.linalg.norm(d)))
            mismatch = float(np.linalg.norm(d_new - predicted)) / size if size > 0 else 0.0
            if mismatch < 0.5:
                step2 = float(step @ step)
                exact = _exact(trial)
                if exact is not None:
                    jac, fresh, broyden = exact, True, 0
                    self.jac = jac
                elif step2 > 0.0:
                    y = d_new - d
                    a = a + np.outer(y - a @ step, step) / step2
                    jac = a + np.eye(2)
                    self.jac = jac
                    fresh = False
                    broyden += 1
                if mismatch < 0.1 and float(np.linalg.norm(step)) >= 0.99 * radius:
                    radius = min(2.0 * radius, 0.5 * self.scale)
                # Keep v: the Jacobian probes start with the rates of the cycle they
                # difference against.
                x, cycle, d = x_new, trial, d_new
                self.elapsed += m
                self.last_cycle = cycle
                if broyden >= 6:
                    jac, fresh, broyden = self.jacobian(cycle), True, 0
            else:
                radius *= 0.25
                if not fresh:
                    jac, fresh, broyden = self.jacobian(cycle), True, 0


def _is_number(v: object) -> TypeGuard[float]:
    return isinstance(v, int | float | np.integer | np.floating) and not isinstance(v, bool)


def settle(
    cycle_map: Callable[..., CycleT],
    start: State,
    *,
    scale: float,
    tol: float = 1e-4,
    max_cycles: int = 400,
    method: Method = "envelope",
    progress: Progress | None = None,
    wall: float | Reach | None = None,
    fast: bool = False,
    describe: Callable[[Drift], str] | None = None,
    near_wall: float = NEAR_WALL,
    tangent: bool = False,
    warm: bool = False,
) -> SettleResult[CycleT]:
    """Find a periodic cycle of ``cycle_map`` from ``start``.

    ``scale`` is the length that tolerances, finite-difference probes (``1e-3·scale``) and
    the trust radius (``0.05``–``0.5·scale``) are relative to (the piston's clearance).
    ``cycle_map(state)`` runs one cycle; it may raise :class:`~pistondyn.ContactError` —
    on a trial state of the envelope method that shortens the step, elsewhere it
    propagates — and the located errors of :mod:`pistondyn.errors` get the cycle number.
    Never more than ``max_cycles`` evaluations; if that is not enough the result has
    ``status = "not_settled"``. ``wall``: the positions' bound — a number for the box
    ``|x_i| < wall``, or a :data:`Reach` (1 at the wall) — which makes a ``"drifting"``
    status possible, judged within ``near_wall`` of it (a fraction); ``fast``: the map carries
    fast fields and takes a ``basis`` (module docstring); ``tangent``: the map (also fast)
    takes ``jacobian=True`` and then returns a cycle whose ``jacobian`` is ``∂P/∂x`` at
    its start (the envelope's trials ask for it; finite differences are not needed);
    ``warm``: the start's rates are already the orbit's near it (carried from a settled
    cycle of a coarser discretisation, :mod:`pistondyn.sequencing`), so the first cycle
    is not spent letting them settle: it is the one the method continues from (for
    ``envelope`` with its Jacobian); ``describe`` says a
    :class:`Drift` in words (for messages). A trial state of the envelope
    method whose cycle fails (wall contact, a failed iteration) shortens the step; on the
    trajectory the error propagates, its message ending with the drift the orbit was on.
    """
    if (
        isinstance(max_cycles, bool)
        or not isinstance(max_cycles, int | np.integer)
        or max_cycles < 1
    ):
        raise CaseError("max_cycles", max_cycles, "must be an integer >= 1")
    if not (_is_number(scale) and scale > 0 and math.isfinite(scale)):
        raise CaseError("scale", scale, "must be a positive number")
    if not (_is_number(tol) and 0 < tol < 1):
        raise CaseError("tol", tol, "must be a number in (0, 1)")
    if _is_number(wall) and not (wall > 0 and math.isfinite(wall)):
        raise CaseError("wall", wall, "must be a positive number, a reach or None")
    if not (_is_number(near_wall) and 0.0 < near_wall < 1.0):
        raise CaseError("near_wall", near_wall, "must lie in (0, 1)")
    if method not in ("envelope", "plain"):
        raise CaseError("method", method, "must be 'envelope' or 'plain'")
    solver: _Solver[CycleT] = _Solver(
        cycle_map, scale, tol, max_cycles, progress, wall, fast, describe, near_wall, tangent
    )
    return solver.solve(start, method, warm)
