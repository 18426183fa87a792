"""The settling solver's warm start (``settle(..., warm=True)``, what grid sequencing uses):
the first cycle is the one the method continues from. On synthetic 2×2 maps the warm
solve from ``P(s)`` is the cold solve from ``s`` without its first cycle, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from pistondyn.settle import CycleReport, settle
from test_settle import TOL, TangentMap, fixed_point, linear, rotation, saddle_map, start


def test_a_warm_start_is_the_cold_one_without_the_cycle_that_settles_the_rates() -> None:
    # Cold from s: P(s) first (the rates settle), then the method from P(s). Warm from P(s)
    # must take exactly the same steps, one evaluation fewer.
    fixed = np.array([0.4, 0.1])
    a = rotation(0.99, 0.01)
    cold_map = linear(fixed, a)
    cold = settle(cold_map, start(0.0, 0.0), scale=1.0, tol=TOL)
    first = cold_map(start(0.0, 0.0)).end
    warm = settle(linear(fixed, a), first, scale=1.0, tol=TOL, warm=True)
    assert cold.success and warm.success and warm.stable
    assert warm.cycles == cold.cycles - 1
    assert fixed_point(warm).tolist() == fixed_point(cold).tolist()
    assert np.max(np.abs(fixed_point(warm) - fixed)) < 1e-10


def test_a_warm_start_with_the_exact_tangent_asks_the_first_cycle_for_it() -> None:
    h = 0.05
    f = saddle_map().f

    def jac(x: np.ndarray) -> np.ndarray:
        return np.array([[1 + h * (1 - 3 * x[0] ** 2), 0.0], [0.0, 0.9]])

    kinds: list[str] = []
    m = TangentMap(f, jac)
    res = settle(
        m,
        start(0.97, 0.02),
        scale=1.0,
        tol=TOL,
        tangent=True,
        fast=True,
        warm=True,
        progress=lambda r: kinds.append(r.kind),
    )
    assert res.stable
    assert np.array(res.cycle.start[:2]) == pytest.approx([1.0, 0.0], abs=TOL)
    # No probe: the first cycle and the trials carried the tangent, the confirming one not.
    assert "jacobian" not in kinds
    assert kinds[0] == "plain" and kinds[-1] == "confirm"
    assert m.tracked == kinds.count("skip") + 1


@pytest.mark.parametrize("method", ["envelope", "plain"])
@pytest.mark.parametrize("budget", [1, 2, 3, 4])
def test_a_warm_start_never_exceeds_the_budget(method: str, budget: int) -> None:
    m = linear(np.array([0.4, 0.1]), rotation(0.99, 0.01))
    res = settle(
        m,
        start(0.0, 0.0),
        scale=1.0,
        tol=TOL,
        max_cycles=budget,
        method=method,  # type: ignore[arg-type]
        warm=True,
    )
    assert m.calls == res.cycles <= budget
    assert res.status == "not_settled"
    assert f"max_cycles = {budget}" in res.message


def test_a_warm_plain_cycling_settles_on_the_fixed_point() -> None:
    fixed = np.array([0.3, -0.2])
    a = np.array([[0.6, 0.1], [-0.1, 0.5]])
    reports: list[CycleReport] = []
    res = settle(
        linear(fixed, a),
        start(0.0, 0.0),
        scale=1.0,
        tol=TOL,
        method="plain",
        warm=True,
        progress=reports.append,
    )
    assert res.success
    # Plain cycling stops within the tolerance (the distance is checked with a Jacobian).
    assert np.max(np.abs(fixed_point(res) - fixed)) < TOL
    assert [r.cycle for r in reports] == list(range(1, res.cycles + 1))
