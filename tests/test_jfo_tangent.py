"""The exact tangent of the mass-conserving (``jfo``) step against central differences of
the kernel: one step and one whole cycle of the ``jfo`` baseline, straight and with a 1 µm
barrel, at 24×8 and 48×16, the start content's oil fractions held (what the cycle map and
its finite-difference probes hold). The ``jfo`` step tracks the position columns only (what
the settling reads): those are checked, and the velocity columns are NaN. A consistency
check of our own linearisation (the implicit function theorem at the converged semismooth
Newton point, the content remap), not of the physics."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pistondyn import Case
from pistondyn.cycle_map import CaseMap, Content
from pistondyn.settle import State

BASELINE = Path(__file__).parent.parent / "examples" / "baseline_jfo.toml"

# The difference steps: 1e-4 C for one step (the truncation error, O(h²), ~1e-9 of a
# column), 1e-6 C for a whole cycle: in a cycle some node changes between full and
# cavitated within ±1e-4 C of the start in some step, and the map is only piecewise smooth
# there (at 24×8 the error of the 1e-4 C difference is 5e-3, of 1e-5 C 4e-8; the round-off
# of the map's 1e-11 Newton tolerance grows as 1/h below that).
H = {"step": 1e-4, "cycle": 1e-6}
# Achieved (worst over the columns, of each column's departure from the identity): one
# step ≤ 5.5e-9; a whole cycle ≤ 2.6e-7 (24×8 straight), ≤ 8e-8 elsewhere: a margin ≥ 4.
TOL = {"step": 5e-8, "cycle": 1e-6}


def _case(grid: tuple[int, int], barrel: float) -> Case:
    return Case.from_toml(BASELINE).replace(
        {
            "numerics.n_theta": grid[0],
            "numerics.n_z": grid[1],
            "skirt.barrel_height": barrel,
        }
    )


FIRST = 120
"""The checked single step: the 121st of the cycle (the film a quarter cavitated)."""


def _run(cmap: CaseMap, s: State, content: Content | None, first: int, steps: int) -> dict:
    """Set ``s`` and ``content`` and run the cycle's steps ``first .. first + steps``."""
    d, k = cmap.drive, slice(first, first + steps)
    cmap.stepper.set_state(*s)
    if content is None:
        cmap.stepper.reset_content()
    else:
        cmap.stepper.set_content(content[0], content[1])
    return cmap.stepper.run(
        crank_angle=cmap.phi[k],
        dt=cmap.dt,
        sliding_speed=d.motion.velocity[k],
        band_end=d.band_end[k],
        p_top=d.cylinder_pressure[k],
        p_bottom=np.full(steps, cmap.case.suction_pressure),
        axial_force=d.axial_force[k],
        tan_beta=d.motion.tan_beta[k],
        displacement=d.motion.displacement[k],
    )


def _start(cmap: CaseMap, first: int) -> tuple[State, Content | None]:
    """Where the checked runs start: after one cycle from the centre (a content that is
    no longer flooded) and its first ``first`` steps."""
    cmap.stepper.track_tangent(False)
    cmap.run((0.0, 0.0, 0.0, 0.0))
    if first:
        _run(cmap, cmap.stepper.state, cmap.content(), 0, first)
    return cmap.stepper.state, cmap.content()


def _end(cmap: CaseMap, s: State, content: Content | None, first: int, steps: int) -> np.ndarray:
    _run(cmap, s, content, first, steps)
    return np.array(cmap.stepper.state)


@pytest.mark.parametrize("grid", [(24, 8), (48, 16)])
@pytest.mark.parametrize("barrel", [0.0, 1e-6])
@pytest.mark.parametrize("span", ["step", "cycle"])
def test_jfo_tangent_matches_central_differences(
    grid: tuple[int, int], barrel: float, span: str
) -> None:
    cmap = CaseMap(_case(grid, barrel))
    first, steps = (FIRST, 1) if span == "step" else (0, cmap.steps)
    s0, content = _start(cmap, first)
    cmap.stepper.track_tangent(True)
    base = _run(cmap, s0, content, first, steps)
    t = np.array(cmap.stepper.tangent)
    assert t.shape == (4, 4)
    # Not tracked for jfo: NaN, never a stale identity.
    assert np.all(np.isnan(t[:, 2:]))
    # The film cavitates over the span: the tangent's cavitated branch is exercised.
    assert float(np.max(base["cavitated_fraction"])) > 0.05
    cmap.stepper.track_tangent(False)
    c, dt = cmap.case.piston.clearance, cmap.dt
    unit = np.array([1.0, 1.0, dt, dt])  # velocities in the positions' unit over a step
    worst = 0.0
    for col in range(2):
        h = H[span] * c if col < 2 else H[span] * c / dt
        up, down = np.array(s0, dtype=float), np.array(s0, dtype=float)
        up[col] += h
        down[col] -= h
        fd = (
            _end(cmap, tuple(up), content, first, steps)
            - _end(cmap, tuple(down), content, first, steps)
        ) / (2.0 * h)
        dep = (t[:, col] - np.eye(4)[:, col]) * unit
        scale = float(np.max(np.abs(dep)))
        assert scale > 1e-3 * unit[col], "the steps must move the state"
        err = float(np.max(np.abs((t[:, col] - fd) * unit))) / scale
        worst = max(worst, err)
        assert err < TOL[span], (col, t[:, col], fd, err)
    print(f"{grid} barrel {barrel:g} {span}: worst {worst:.2e}")


def test_tracking_the_jfo_tangent_leaves_the_cycle_bit_for_bit() -> None:
    """The settling solver reruns a cycle tracking its tangent and takes it for the same
    cycle: the linearisation must not touch the step's solution."""
    cmap = CaseMap(_case((24, 8), 0.0))
    s0, content = _start(cmap, 0)
    runs = []
    for track in (False, True):
        cmap.stepper.track_tangent(track)
        out = cmap.run(s0, content=content)
        runs.append((np.array(cmap.stepper.state), out["e_top"], out["min_film"]))
    for a, b in zip(runs[0], runs[1], strict=True):
        assert np.array_equal(a, b)
    assert cmap.stepper.tangent is not None


def test_the_jfo_cycle_map_carries_its_jacobian() -> None:
    """With ``numerics.jacobian = "tangent"`` a ``jfo`` cycle asked for its Jacobian
    returns the 2×2 block of the tangent; with ``"differences"`` it returns none."""
    for jac, tracked in (("tangent", True), ("differences", False)):
        cmap = CaseMap(_case((24, 8), 0.0).replace({"numerics.jacobian": jac}))
        cyc = cmap((0.0, 0.0, 0.0, 0.0), jacobian=True)
        assert (cyc.jacobian is not None) == tracked
        if cyc.jacobian is not None:
            assert cyc.jacobian.shape == (2, 2)
            assert np.all(np.isfinite(cyc.jacobian))
