"""Grid and step sequencing of the settling: the orbit found on cheap discretisations first.

Settling the requested grid from the start spends most of its cycles getting near the
orbit (the baseline: 10 cycles at 48×16, of which 2–3 are Newton's once it is close). A
cycle of a coarse grid with coarse crank steps costs a small fraction of one on the
requested grid (24×8 nodes, 90 steps: about 1/20 of 48×16 with 360), and its settled orbit
is near the requested one (within 0.002–0.02 C on the baseline; docs/performance.md). So:

1. settle a coarse discretisation of the case from the case's own start (the same
   envelope solver, the same start), the *side decision*;
2. carry its settled state — the positions and rates at the cycle start, the same crank
   angle on every discretisation — to the requested grid (through the rungs of a ladder
   of discretisations if one is given, each settled from the last one's state) and settle
   there from it (:func:`pistondyn.settle.settle` with ``warm=True``: no cycle spent
   letting the rates settle): the envelope solver's Newton steps on the exact tangent
   finish and its confirming cycle confirms.

The result is then the requested grid's own settled state to the settling tolerance (it is
settled by the same solver and the same criteria there). What the coarse phase may change
is *which* state: a start near the boundary between two basins may fall on the other side
on a coarse grid (on the baseline, along the line from the centre to (−0.5, −0.3) C, the
side flips at 0.544 of the way on 24×8/90 and at 0.551 on 48×16/360). That boundary is
the stable manifold of a saddle, and a trajectory that starts near it passes near the
saddle: from the Jacobians of the coarse cycles (the exact tangent) the coarse phase
measures how near it passed to that manifold (:func:`separatrix_offset`), and a
trajectory that passed nearer than :data:`SEPARATRIX_MARGIN` is not used. Further, the
coarse phase must settle, stable, and the requested grid's settling from its state must
land near it (within :data:`SAME_STATE` of the clearance), stable and settled, and the
manifold must be farther than three times the distance the state moved between the grids
(:func:`accepts`); otherwise :func:`pistondyn.outcome.settle_case` falls back to the
requested grid's own settling from the start (today's path, its cycles on the requested
grid counted against the same ``numerics.max_cycles``).

Not sequenced at all: finite-difference Jacobians (``numerics.jacobian = "differences"``:
no tangent to measure the manifold with), the mass-conserving film (``jfo``: its oil
content would need remapping between grids, and its verdict is seen to change with the
grid, docs/validation.md), ``numerics.settle = "plain"`` (the reference path), a requested
discretisation not much dearer than the coarse one, and a ``max_cycles`` below
:data:`MIN_MAX_CYCLES` (a budget that small asks for the requested grid's first cycles).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal, TypeAlias

import numpy as np
import numpy.typing as npt

from pistondyn.case import Case
from pistondyn.cycle_map import CaseMap, StepperCycle
from pistondyn.errors import ContactError, ConvergenceError, NumericalError
from pistondyn.settle import SettleResult, State, Where, settle

Array = npt.NDArray[np.float64]

__all__ = [
    "COARSE",
    "MIN_MAX_CYCLES",
    "SAME_STATE",
    "WARM_TOL_FRACTION",
    "Level",
    "Sequencing",
    "accepts",
    "at_level",
    "coarse_orbit",
    "counted",
    "ladder",
    "lands_near",
    "not_sequenced_because",
    "promising",
    "separatrix_offset",
]

Sequencing: TypeAlias = Literal["auto", "off"]
"""``"auto"``: sequence where it applies (:func:`not_sequenced_because`); ``"off"``: the
requested grid's own settling from the start."""

Level: TypeAlias = tuple[int, int, int]
"""A discretisation: ``(n_theta, n_z, steps_per_cycle)``."""

COARSE: Level = (24, 8, 90)
"""The side decision's discretisation. On the baseline its cycle costs about 1/20 of one
at 48×16 with 360 steps, and its settled state lies within 0.002 C (thrust side) and
0.02 C (anti-thrust side, the slower node: multiplier 0.997) of the settled states of
48×16, 72×24 and 144×48, from which Newton needs 2 (thrust) or 3 (anti-thrust) tangent
cycles; from 16×6/90 (0.01 and 0.03 C) one more on the thrust side."""

WORK_RATIO = 4.0
"""The requested grid is sequenced only when it is at least this much dearer (nodes ×
steps) than :data:`COARSE` (24×8 with 360 steps is, by its steps)."""

MIN_MAX_CYCLES = 20
"""Below this ``numerics.max_cycles`` the case is not sequenced."""

COARSE_MAX_CYCLES = 60
"""The coarse phase's own budget (its cycles are cheap; it settles the baseline in 16)."""

RUNG_MAX_CYCLES = 8
"""A warm rung's budget: Newton from a near state needs 2–4 cycles and a confirming one."""

NEAR_SADDLE = 0.1
"""A cycle's linearised saddle within this fraction of the clearance is near enough for
its Jacobian to say where the saddle's stable manifold is (:func:`separatrix_offset`); on
the baseline's trajectories the estimate is steady from 0.1 C in (farther it can be off
by 0.03 C)."""

SEPARATRIX_MARGIN = 0.04
"""A coarse trajectory that passes a saddle's stable manifold nearer than this fraction
of the clearance may be on the other side of it on the requested grid: not used. On the
baseline the manifold moved by 0.004 C and 0.011 C between 24×8/90 and 48×16/360, at the
two places it was measured (bisecting the settled side along two lines of starts,
docs/performance.md); this is 3.6 times the larger."""

WARM_TOL_FRACTION = 0.25
"""The requested grid's settling from the coarse state stops at this fraction of
``numerics.periodic_tol``. Newton's last step usually lands far below the tolerance anyway
(1e-7–1e-5 C on the baseline, so no cycle more there), and so do most unsequenced stops:
two settlings that each stop anywhere below the tolerance differ by up to twice it (the
−5 mm pin offset at 48×16 stopped at 9.5e-5 C sequenced, 2.8e-7 C unsequenced, and the
power's third decimal differed); a stop between a quarter of it and it costs one cycle
more."""

SAME_STATE = 0.1
"""How near (a fraction of the clearance, largest position difference) a rung's settled
state must be to the state it started from to be the same orbit: the baseline's two
attractors lie about 1 C apart, the coarse and fine states of each 0.01–0.03 C."""


def _work(level: Level) -> float:
    return float(level[0] * level[1] * level[2])


def _level_of(case: Case) -> Level:
    n = case.numerics
    return (n.n_theta, n.n_z, n.steps_per_cycle)


def not_sequenced_because(case: Case) -> str | None:
    """Why ``case`` is settled on its own grid only (``None``: it is sequenced)."""
    n = case.numerics
    if n.cavitation == "jfo":
        return "the mass-conserving film ('jfo') is not sequenced"
    if n.settle != "envelope":
        return "plain cycling ('numerics.settle = plain') is not sequenced"
    if n.jacobian != "tangent":
        return "the separatrix check needs the exact tangent ('numerics.jacobian = tangent')"
    if n.max_cycles < MIN_MAX_CYCLES:
        return f"numerics.max_cycles < {MIN_MAX_CYCLES}"
    if _work(_level_of(case)) < WORK_RATIO * _work(COARSE):
        return "the requested grid is not much dearer than the coarse one"
    return None


def ladder(case: Case) -> list[Level]:
    """The discretisations settled one after the other: :data:`COARSE` (no finer than the
    case in any direction), then the requested one. An intermediate rung (48×16/180 for
    72×24, 48×16/360 for 144×48) was measured to save no cycle on the requested grid:
    from the coarse state Newton needs its 2–3 tangent cycles either way
    (docs/performance.md)."""
    target = _level_of(case)
    coarse = (min(COARSE[0], target[0]), min(COARSE[1], target[1]), min(COARSE[2], target[2]))
    return [coarse, target]


def at_level(case: Case, level: Level) -> Case:
    """``case`` on the discretisation ``level``, without the checks a result adds."""
    return case.replace(
        {
            "numerics.n_theta": level[0],
            "numerics.n_z": level[1],
            "numerics.steps_per_cycle": level[2],
            "numerics.check_multistability": False,
            "numerics.verdict_check": "off",
        }
    )


@dataclass(frozen=True)
class CoarseOrbit:
    """What the coarse phase (and the rungs of a given ladder) give the requested grid."""

    state: State
    """The start-of-cycle state (positions m, rates m/s) the requested grid starts from."""
    cycles: tuple[int, ...]
    """Cycles simulated on each discretisation before the requested one."""
    levels: tuple[Level, ...]
    """Those discretisations."""
    separatrix: float = math.inf
    """How near (m) the coarse trajectory passed to the stable manifold of a saddle: the
    least :func:`separatrix_offset` over its cycles (inf when it passed near none)."""


def separatrix_offset(x: Array, d: Array, jac: Array, clearance: float) -> float:
    """How far (m) positions ``x`` with drift ``d = P(x) − x`` lie from the stable
    manifold of a saddle, judged with the cycle map's Jacobian ``jac`` there: the
    saddle's linearised position ``x_s = x − (J − I)⁻¹ d`` and the component of
    ``x − x_s`` along the unstable eigenvector (its sign says the side the orbit leaves
    to). ``inf`` unless ``jac`` has one real multiplier above 1 and one below and
    ``x_s`` is within :data:`NEAR_SADDLE` of ``x`` (farther, the linearisation does not
    tell where the saddle is)."""
    lam, vec = np.linalg.eig(jac)
    if np.any(np.abs(lam.imag) > 1e-12):
        return math.inf
    lam, vec = lam.real, vec.real
    if not (lam.max() > 1.0 > lam.min()):
        return math.inf
    try:
        x_s = x + np.linalg.solve(jac - np.eye(2), -d)
        coef = np.linalg.solve(vec, x - x_s)
    except np.linalg.LinAlgError:
        return math.inf
    if not float(np.linalg.norm(x - x_s)) < NEAR_SADDLE * clearance:
        return math.inf
    u = int(np.argmax(lam))
    return float(abs(coef[u]) * np.linalg.norm(vec[:, u]))


def lands_near(before: State, res: SettleResult[StepperCycle], clearance: float) -> bool:
    """``res`` settled, stable, on a state within :data:`SAME_STATE` of ``before``."""
    if not (res.success and res.stable):
        return False
    x = res.cycle.start
    gap = max(abs(x[0] - before[0]), abs(x[1] - before[1]))
    return math.isfinite(gap) and gap < SAME_STATE * clearance


def promising(seed: CoarseOrbit, clearance: float) -> bool:
    """The coarse trajectory kept :data:`SEPARATRIX_MARGIN` from every saddle's stable
    manifold (else the requested grid is not tried from its state: :func:`accepts` would
    refuse it)."""
    return seed.separatrix > SEPARATRIX_MARGIN * clearance


def accepts(seed: CoarseOrbit, res: SettleResult[StepperCycle], clearance: float) -> bool:
    """The requested grid's settling ``res`` from ``seed.state`` is the state its own
    settling from the start would reach: it :func:`lands_near` the seed, and the coarse
    trajectory passed no saddle's stable manifold nearer than the margin the grids may
    move it by — :data:`SEPARATRIX_MARGIN`, or three times the distance the settled state
    moved from the coarse one to the requested grid, if that is more."""
    if not lands_near(seed.state, res, clearance):
        return False
    x = res.cycle.start
    moved = max(abs(x[0] - seed.state[0]), abs(x[1] - seed.state[1]))
    return seed.separatrix > max(SEPARATRIX_MARGIN * clearance, 3.0 * moved)


class _Recorder:
    """A cycle map that keeps ``(x, d, J)`` of every cycle that carried its Jacobian."""

    def __init__(self, cmap: CaseMap) -> None:
        self.cmap = cmap
        self.tracking = cmap.tracking
        self.records: list[tuple[Array, Array, Array]] = []

    def __call__(
        self,
        state: State,
        basis: tuple[StepperCycle, Where] | None = None,
        jacobian: bool = False,
    ) -> StepperCycle:
        cycle = self.cmap(state, basis, jacobian=jacobian)
        if cycle.jacobian is not None:
            x = np.array(cycle.start[:2])
            self.records.append((x, np.array(cycle.end[:2]) - x, np.array(cycle.jacobian)))
        return cycle


def _settle_on(
    case: Case, start: State, warm: bool, budget: int
) -> tuple[SettleResult[StepperCycle] | None, float]:
    """``case`` settled from ``start`` (``None`` when its cycle fails: a wall, an
    iteration) and the least :func:`separatrix_offset` of its cycles. No wall judgement:
    a coarse orbit that does not settle in its budget is not used, whether it drifts or
    creeps."""
    cmap = _Recorder(CaseMap(case))
    n = case.numerics
    c = case.piston.clearance
    try:
        res = settle(
            cmap,
            start,
            scale=c,
            tol=n.periodic_tol,
            max_cycles=budget,
            method=n.settle,
            fast=True,
            tangent=cmap.tracking,
            warm=warm,
        )
    except (ContactError, ConvergenceError, NumericalError):
        return None, math.inf
    offsets = [separatrix_offset(x, d, jac, c) for x, d, jac in cmap.records]
    return res, min(offsets, default=math.inf)


def coarse_orbit(case: Case, start: State, levels: list[Level] | None = None) -> CoarseOrbit | str:
    """Settle ``case`` on the rungs of ``levels`` (default :func:`ladder`) below the
    requested grid — the first from ``start``, each next one from the last one's settled
    state — and return the state the requested grid starts from, or why not (a rung that
    does not settle, is unstable, fails, or lands elsewhere)."""
    rungs = ladder(case) if levels is None else list(levels)
    c = case.piston.clearance
    state, cycles = start, []
    nearest = math.inf
    for i, level in enumerate(rungs[:-1]):
        sub = at_level(case, level)
        res, offset = _settle_on(
            sub, state, warm=i > 0, budget=COARSE_MAX_CYCLES if i == 0 else RUNG_MAX_CYCLES
        )
        where = f"{level[0]}×{level[1]}/{level[2]}"
        if res is None:
            return f"the cycle on {where} failed"
        cycles.append(res.cycles)
        if not (res.success and res.stable):
            return f"{where}: {res.status}, stable {res.stable}"
        if i > 0 and not lands_near(state, res, c):
            return f"{where} settled elsewhere than the coarser rung"
        nearest = min(nearest, offset)
        state = res.cycle.start
    return CoarseOrbit(
        state=state, cycles=tuple(cycles), levels=tuple(rungs[:-1]), separatrix=nearest
    )


def counted(cmap: Callable[..., StepperCycle]) -> tuple[Callable[..., StepperCycle], list[int]]:
    """``cmap`` and a one-element list counting its calls (the failing ones too)."""
    count = [0]

    def call(*args: object, **kwargs: object) -> StepperCycle:
        count[0] += 1
        return cmap(*args, **kwargs)

    return call, count
