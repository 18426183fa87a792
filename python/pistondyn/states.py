"""Every settled state of a case: the stable orbits with their basins, and the unstable ones.

A case may have several periodic orbits (docs/validation.md: the baseline settles on the
thrust side from a centred start, on the anti-thrust side from an anti-thrust start, with a
saddle between them), and which one a running compressor sits on decides its minimum film.

- **Stable orbits** are found by following the cycle map (:func:`pistondyn.simulate`, the
  envelope solver) from a grid of starts inside the clearance; the fraction of the grid
  that reaches each is its basin.
- **Unstable orbits** are found by Newton's method on the cycle map, `x ← x − (J − I)⁻¹ d`,
  which converges to saddles as readily as to nodes: from the midpoints between the
  attractors and from the starts that reached none. `J` comes with each cycle from the
  stepper's tangent (docs/theory.md, "Time stepping"; for the mass-conserving film with
  the start content's fractions held), or by finite differences with
  ``numerics.jacobian = "differences"``.

The search itself, :func:`find_fixed_points`, works on any map with its Jacobian and any
way to follow it, so that it is tested on synthetic 2×2 maps with known fixed points.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal, TypeAlias

import numpy as np
import numpy.typing as npt

from pistondyn.case import Case
from pistondyn.errors import CaseError, PistondynError
from pistondyn.parallel import run_all, thread_count

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from pistondyn.result import Result

Array = npt.NDArray[np.float64]
Kind: TypeAlias = Literal[
    "stable node", "stable focus", "saddle", "unstable node", "unstable focus"
]


def kind_of(multipliers: Sequence[complex]) -> Kind:
    """The kind of a fixed point from the multipliers of its map."""
    m = [complex(x) for x in multipliers]
    inside = [abs(x) < 1.0 for x in m]
    spiral = any(abs(x.imag) > 1e-12 for x in m)
    if all(inside):
        return "stable focus" if spiral else "stable node"
    if any(inside):
        return "saddle"
    return "unstable focus" if spiral else "unstable node"


@dataclass
class FixedPoint:
    """A fixed point of a map found by :func:`find_fixed_points`."""

    x: Array
    multipliers: tuple[complex, complex]
    kind: Kind
    starts: list[Array] = field(default_factory=list)
    """The starts whose followed trajectory reached it (empty for an unstable one)."""
    found_by: Literal["following", "newton"] = "following"


def find_fixed_points(
    step: Callable[[Array], tuple[Array, Array]],
    follow: Callable[[Array], Array | None],
    starts: Sequence[Array],
    *,
    scale: float,
    tol: float = 1e-4,
    same: float = 1e-2,
    max_newton: int = 30,
    inside: Callable[[Array], bool] | None = None,
) -> list[FixedPoint]:
    """The fixed points of a map ``P``: attractors by following it from ``starts``, the
    unstable ones by Newton from the attractors' midpoints and the starts that reached none.

    ``step(x)`` returns ``(P(x), J(x))``; ``follow(x0)`` returns the fixed point reached
    from ``x0`` (``None`` if none: a wall, no settling). Points closer than ``same·scale``
    are one. Newton stops at a step below ``tol·scale``; a point leaving ``inside`` is
    abandoned.
    """
    points: list[FixedPoint] = []
    stray: list[Array] = []

    def known(x: Array) -> FixedPoint | None:
        for p in points:
            if float(np.max(np.abs(p.x - x))) < same * scale:
                return p
        return None

    def classify(x: Array) -> tuple[tuple[complex, complex], Kind]:
        _, jac = step(x)
        mult = np.linalg.eigvals(jac)
        pair = (complex(mult[0]), complex(mult[1]))
        return pair, kind_of(pair)

    for x0 in starts:
        x0 = np.asarray(x0, dtype=np.float64)
        reached = follow(x0)
        if reached is None:
            stray.append(x0)
            continue
        hit = known(reached)
        if hit is None:
            mult, kind = classify(reached)
            hit = FixedPoint(np.asarray(reached, dtype=np.float64), mult, kind)
            points.append(hit)
        hit.starts.append(x0)
    attractors = [p for p in points]
    seeds = [0.5 * (a.x + b.x) for i, a in enumerate(attractors) for b in attractors[i + 1 :]]
    seeds += stray
    for seed in seeds:
        x = np.asarray(seed, dtype=np.float64)
        for _ in range(max_newton):
            px, jac = step(x)
            d = px - x
            try:
                dx = -np.linalg.solve(jac - np.eye(2), d)
            except np.linalg.LinAlgError:
                break
            x = x + dx
            if inside is not None and not inside(x):
                break
            if float(np.max(np.abs(dx))) < tol * scale:
                if known(x) is None:
                    mult, kind = classify(x)
                    points.append(FixedPoint(x, mult, kind, found_by="newton"))
                break
    return points


@dataclass
class SettledState:
    """A periodic orbit of a case. SI units."""

    kind: Kind
    start: tuple[float, float]
    """Start-of-cycle ``(e_top, e_bottom)`` (m): the fixed point of the cycle map."""
    multipliers: tuple[complex, complex]
    """Eigenvalues of the cycle map's Jacobian there (inside the unit circle: stable)."""
    result: Result
    """The periodic cycle: its series and :attr:`summary`."""
    basin_fraction: float
    """Fraction of the start grid that reaches it (0 for an unstable orbit)."""
    starts: list[tuple[float, float]]
    """The starts that reached it."""

    @property
    def summary(self) -> object:
        return self.result.summary

    @property
    def stable(self) -> bool:
        return self.kind.startswith("stable")


@dataclass
class States:
    """What :func:`settled_states` found: the orbits and, per start, which one it reached."""

    states: list[SettledState]
    starts: list[tuple[float, float]]
    reached: list[int | None]
    """Index into :attr:`states` of the orbit each start reached (``None``: none — a wall,
    no settled state)."""
    fates: list[str]
    """What happened to each start, in words."""


def start_grid(case: Case, n: int = 4, extent: float = 0.6) -> list[tuple[float, float]]:
    """An ``n × n`` grid of start-of-cycle ``(e_top, e_bottom)`` over ``±extent·C``."""
    c = case.piston.clearance
    axis = np.linspace(-extent, extent, n) * c
    return [(float(a), float(b)) for a in axis for b in axis]


def settled_states(
    case: Case,
    starts: Sequence[tuple[float, float]] | None = None,
    *,
    grid: int = 4,
    progress: Callable[[str], None] | None = None,
    threads: int | None = None,
) -> States:
    """Every settled state reachable from ``starts`` (default: :func:`start_grid` of
    ``grid × grid`` starts), with its kind, multipliers, summary and basin.

    The starts are settled concurrently on ``threads`` threads (default: every core;
    :mod:`pistondyn.parallel`), and so are the finite-difference probes of the Newton
    search where the map has no exact Jacobian; the result is the same bit for bit
    whatever the thread count."""
    from pistondyn.cycle_map import CaseMap, StepperCycle
    from pistondyn.outcome import result_of
    from pistondyn.settle import FD_STEP, SettleResult, forward_difference_jacobian
    from pistondyn.simulate import simulate

    if not isinstance(case, Case):
        raise CaseError("case", case, "must be a pistondyn.Case")
    if isinstance(grid, bool) or not isinstance(grid, int | np.integer) or grid < 1:
        raise CaseError("grid", grid, "must be an integer >= 1 (starts per axis)")
    workers = thread_count(threads)
    starts = list(start_grid(case, grid) if starts is None else starts)
    if not starts:
        raise PistondynError("settled_states needs at least one start")
    c = case.piston.clearance
    followed: dict[tuple[float, float], Result] = {}
    fates: list[str] = []

    def settle_from(key: tuple[float, float]) -> Result | PistondynError:
        sub = case.replace({"numerics.initial_e_top": key[0], "numerics.initial_e_bottom": key[1]})
        try:
            return simulate(sub, threads=1)
        except PistondynError as err:
            return err

    unique = list(dict.fromkeys((float(s[0]), float(s[1])) for s in starts))
    with warnings.catch_warnings():
        # Process-wide: set here, around the threads, not inside them.
        warnings.simplefilter("ignore")
        settled = dict(zip(unique, run_all(settle_from, unique, workers), strict=True))

    def follow(x0: Array) -> Array | None:
        key = (float(x0[0]), float(x0[1]))
        r = settled[key]
        if isinstance(r, PistondynError):
            fates.append(f"{type(r).__name__}: {r}")
            return None
        if not (r.converged and r.stable):
            fates.append(r.message)
            return None
        fates.append(r.message)
        followed[key] = r
        if progress is not None:
            progress(f"start ({key[0] / c:+.2f}, {key[1] / c:+.2f}) C: {r.message}")
        start = r.start_state
        if start is None:
            return None
        return np.array(start[:2])

    cmap = CaseMap(case)
    probes = [cmap, CaseMap(case)] if workers > 1 else [cmap, cmap]
    velocity = np.zeros(2)
    last: dict[str, object] = {}

    def step(x: Array) -> tuple[Array, Array]:
        nonlocal velocity
        state = (float(x[0]), float(x[1]), float(velocity[0]), float(velocity[1]))
        cyc = cmap(state, jacobian=True)
        velocity = np.array(cyc.end[2:])
        end = np.array(cyc.end[:2])
        last["cycle"] = cyc
        if cyc.jacobian is not None:
            jac = np.array(cyc.jacobian)
        else:

            def end_of(job: tuple[CaseMap, Array]) -> Array:
                probe_map, xi = job
                probe = probe_map((float(xi[0]), float(xi[1]), state[2], state[3]), (cyc, "start"))
                return np.array(probe.end[:2])

            jac = forward_difference_jacobian(
                lambda pts: run_all(end_of, list(zip(probes, pts, strict=True)), workers),
                x,
                end,
                FD_STEP * c,
            )
        return end, jac

    def inside(x: Array) -> bool:
        return bool(np.all(np.abs(x) < 0.98 * c))

    def safe_step(x: Array) -> tuple[Array, Array]:
        try:
            return step(x)
        except PistondynError:
            # A Newton iterate whose cycle reaches the wall: report a map that leaves.
            return x + 2.0 * c, np.eye(2) * 2.0

    points = find_fixed_points(
        safe_step,
        follow,
        [np.array(s) for s in starts],
        scale=c,
        tol=case.numerics.periodic_tol,
        inside=inside,
    )
    states: list[SettledState] = []
    reached: list[int | None] = [None] * len(starts)
    for p in points:
        key_starts = [(float(s[0]), float(s[1])) for s in p.starts]
        if key_starts:
            result = followed[key_starts[0]]
        else:
            # The unstable orbit's own periodic cycle, from one more cycle at the point.
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                for _ in range(2):
                    step(p.x)
                cyc = last["cycle"]
                assert isinstance(cyc, StepperCycle)
                res = SettleResult(
                    status="settled",
                    message="",
                    cycle=cyc,
                    multipliers=p.multipliers,
                    jacobian=None,
                    distance=math.nan,
                    cycles=0,
                )
                result = result_of(case, cmap, res, 0.0)
        result.message = f"{p.kind} at ({p.x[0] / c:+.4f}, {p.x[1] / c:+.4f}) C"
        idx = len(states)
        for s in key_starts:
            reached[starts.index(s)] = idx
        states.append(
            SettledState(
                kind=p.kind,
                start=(float(p.x[0]), float(p.x[1])),
                multipliers=p.multipliers,
                result=result,
                basin_fraction=len(key_starts) / len(starts),
                starts=key_starts,
            )
        )
    return States(states, starts, reached, fates)


def basin_figure(found: States, case: Case) -> Figure:
    """The start grid coloured by the orbit it reaches, the settled states marked by kind,
    the orbit of each state overlaid (crown against skirt bottom, over the clearance)."""
    from matplotlib.figure import Figure

    c = case.piston.clearance
    fig = Figure(figsize=(6.4, 6.4), layout="constrained")
    ax = fig.add_subplot()
    colours = [f"C{i}" for i in range(10)]
    shown: list[float] = []  # every plotted coordinate (over C), for the axes' extent
    marks = {
        "stable node": "o",
        "stable focus": "o",
        "saddle": "X",
        "unstable node": "s",
        "unstable focus": "s",
    }
    for (et, eb), idx in zip(found.starts, found.reached, strict=True):
        colour = "0.75" if idx is None else colours[idx % 10]
        ax.plot(et / c, eb / c, "s", ms=9, color=colour, alpha=0.45)
        shown += [et / c, eb / c]
    for i, s in enumerate(found.states):
        r = s.result
        ax.plot(r.e_top / c, r.e_bottom / c, "-", lw=1.0, color=colours[i % 10])
        shown += [float(np.min(r.e_top)) / c, float(np.max(r.e_top)) / c]
        shown += [float(np.min(r.e_bottom)) / c, float(np.max(r.e_bottom)) / c]
        h_um, basin = r.summary.min_film * 1e6, 100 * s.basin_fraction
        label = f"{s.kind}: h_min {h_um:.2f} µm, basin {basin:.0f} %"
        ax.plot(
            s.start[0] / c,
            s.start[1] / c,
            marks[s.kind],
            ms=11,
            color=colours[i % 10],
            mec="k",
            label=label,
        )
    if any(idx is None for idx in found.reached):
        ax.plot([], [], "s", color="0.75", alpha=0.45, label="start reaching no settled state")
    ax.set_xlabel("crown e_t/C at the cycle start (+ thrust side)")
    ax.set_ylabel("skirt bottom e_b/C at the cycle start")
    # The square that holds the starts and the orbits (with a margin), inside the walls.
    reach = min(1.0, 1.12 * max((abs(v) for v in shown), default=1.0))
    ax.set_xlim(-reach, reach)
    ax.set_ylim(-reach, reach)
    ax.set_aspect("equal")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), fontsize="small", ncol=1)
    ax.set_title("Settled states and their basins")
    return fig
