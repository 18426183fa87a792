"""Independent cycles run side by side (pistondyn.parallel) with the same bits whatever the
thread count: the starts of settled_states, its finite-difference probes (jfo), the extra
starts of numerics.check_multistability."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from pistondyn import Case, CaseError, parallel, settled_states, simulate

COARSE = Case().replace({"numerics.n_theta": 24, "numerics.n_z": 8})


def same_states(a: object, b: object) -> None:
    assert a.starts == b.starts and a.reached == b.reached and a.fates == b.fates  # type: ignore[attr-defined]
    assert len(a.states) == len(b.states)  # type: ignore[attr-defined]
    for s, t in zip(a.states, b.states, strict=True):  # type: ignore[attr-defined]
        assert (s.kind, s.start, s.multipliers, s.starts) == (
            t.kind,
            t.start,
            t.multipliers,
            t.starts,
        )
        # Every series and figure bit for bit (the wall time is the clock's).
        assert dataclasses.replace(s.result, wall_time=0.0) == dataclasses.replace(
            t.result, wall_time=0.0
        )


def test_settled_states_are_the_same_bits_on_one_and_two_threads() -> None:
    one = settled_states(COARSE, grid=2, threads=1)
    two = settled_states(COARSE, grid=2, threads=2)
    assert len(one.states) == 3  # two attractors and the saddle between them
    same_states(one, two)


def test_the_finite_difference_probes_are_the_same_bits_on_one_and_two_threads() -> None:
    # The probes (numerics.jacobian = "differences") run side by side.
    case = COARSE.replace(
        {
            "numerics.n_theta": 16,
            "numerics.n_z": 5,
            "numerics.cavitation": "jfo",
            "numerics.verdict_check": "off",
            "numerics.jacobian": "differences",
        }
    )
    starts = [(-0.3 * 4e-6, -0.3 * 4e-6), (0.3 * 4e-6, 0.3 * 4e-6)]
    same_states(settled_states(case, starts, threads=1), settled_states(case, starts, threads=2))


def test_the_multistability_check_is_the_same_bits_on_one_and_two_threads() -> None:
    case = COARSE.replace({"numerics.check_multistability": True})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        one, two = simulate(case, threads=1), simulate(case, threads=2)
    assert one.other_states and one.other_states == two.other_states
    assert np.array_equal(one.e_top, two.e_top)


def test_run_all_keeps_the_order_and_checks_the_count() -> None:
    assert parallel.run_all(lambda x: x * x, list(range(7)), 3) == [x * x for x in range(7)]
    assert parallel.thread_count(None) == parallel.cores() >= 1
    for bad in (0, -1, 1.5, True, "2"):
        with pytest.raises(CaseError, match="threads"):
            parallel.thread_count(bad)  # type: ignore[arg-type]
