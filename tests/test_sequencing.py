"""Grid and step sequencing (pistondyn.sequencing): the settled state found on a coarse
discretisation first and finished on the requested grid is that grid's own settled state,
from either side of the baseline's two attractors and in asperity contact; where the
coarse state does not lead there the requested grid settles from the start as before."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import pistondyn
from pistondyn import Case, Result
from pistondyn import outcome as outcome_module
from pistondyn.cycle_map import CaseMap
from pistondyn.errors import CaseError
from pistondyn.outcome import settle_case
from pistondyn.sequencing import (
    COARSE,
    SEPARATRIX_MARGIN,
    CoarseOrbit,
    coarse_orbit,
    ladder,
    not_sequenced_because,
)

C = Case().piston.clearance
TOL = Case().numerics.periodic_tol
STARTS = {"centre": (0.0, 0.0), "anti-thrust": (-0.5 * C, -0.3 * C)}
"""The baseline's two sides (docs/validation.md): from the centre it settles on the thrust
side, from (−0.5, −0.3) C on the anti-thrust side."""


def quiet(case: Case, sequencing: str) -> Result:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pistondyn.PistondynWarning)
        return settle_case(case, sequencing=sequencing)  # type: ignore[arg-type]


def assert_same_settled_state(seq: Result, own: Result, sensitivity: float) -> None:
    """Both settled and stable on one state: each stops within TOL·C of the fixed point,
    so their starts and orbits agree to 2·TOL·C, and a figure to 2·TOL times its
    ``sensitivity`` (relative change per C of the positions, measured below)."""
    assert seq.converged and seq.stable and own.converged and own.stable
    assert seq.start_state is not None and own.start_state is not None
    gap = max(abs(a - b) for a, b in zip(seq.start_state[:2], own.start_state[:2], strict=True))
    assert gap < 2 * TOL * C
    orbit = max(np.max(np.abs(seq.e_top - own.e_top)), np.max(np.abs(seq.e_bottom - own.e_bottom)))
    assert orbit < 2 * TOL * C
    for name in ("friction_power", "oil_leakage", "min_film"):
        a, b = getattr(seq.summary, name), getattr(own.summary, name)
        assert a == pytest.approx(b, rel=2 * TOL * sensitivity), name
    # The same kind of state: the multipliers agree as the Jacobians at points 2·TOL·C
    # apart do (achieved 2e-6).
    mu = sorted(seq.multipliers, key=lambda m: (m.imag, m.real))
    mu_own = sorted(own.multipliers, key=lambda m: (m.imag, m.real))
    assert np.allclose(mu, mu_own, atol=1e-3)


def one_more_cycle_repeats(r: Result) -> float:
    """Independently of the solver: one more cycle of the requested grid's map from the
    settled cycle's end repeats its orbit, to this many C."""
    cmap = CaseMap(r.case)
    end = (r.e_top[-1], r.e_bottom[-1], r.v_top[-1], r.v_bottom[-1])
    again = cmap(end)
    return float(
        max(
            np.max(np.abs(again.series["e_top"] - r.e_top)),
            np.max(np.abs(again.series["e_bottom"] - r.e_bottom)),
        )
        / C
    )


@pytest.mark.parametrize("side", list(STARTS))
def test_the_sequenced_baseline_lands_where_the_requested_grid_does(side: str) -> None:
    # The default grid 48×16 from each side of the saddle: sequenced and unsequenced
    # settle on the same attractor. Achieved at 48×16: starts 1.4e-6 C (thrust) and
    # 6.7e-6 C (anti-thrust) apart, figures within 2e-6 (power), 4e-6 (leakage), 1.6e-5
    # (minimum film). A figure's sensitivity: the minimum film moved 1.6e-5 for 6.7e-6 C,
    # 2.4 per C; 5 allowed.
    e_t, e_b = STARTS[side]
    case = Case().replace({"numerics.initial_e_top": e_t, "numerics.initial_e_bottom": e_b})
    assert not_sequenced_because(case) is None
    seq, own = quiet(case, "auto"), quiet(case, "off")
    assert_same_settled_state(seq, own, sensitivity=5.0)
    expected = 1.0 if side == "centre" else -1.0
    assert np.sign(np.mean(seq.e_pin)) == np.sign(np.mean(own.e_pin)) == expected
    # Sequenced, not fallen back: the requested grid's cycles are those of Newton from the
    # coarse state (achieved 3 and 4, against 10 and 8 unsequenced); a fallback would spend
    # more than the unsequenced path.
    assert seq.cycles < own.cycles
    assert seq.cycles <= 5
    assert one_more_cycle_repeats(seq) < TOL


BETWEEN_THE_BOUNDARIES = {
    # Along the line from the centre to (−0.5, −0.3) C the side flips at 0.5444–0.5449 of
    # the way on the coarse 24×8/90 and at 0.5508–0.5518 on 48×16/360; along e_t = −0.45 C,
    # e_b from −0.6 to +0.6 C, at 0.7256–0.7266 and 0.7520–0.7529 (bisections of the
    # settled side, measured; docs/performance.md). Each start is the middle of the band
    # between: (start, the coarse phase's side, the requested grid's side).
    "centre to (-0.5, -0.3) C at 0.5476": ((-0.5 * 0.5476 * C, -0.3 * 0.5476 * C), -1, 1),
    "e_t = -0.45 C at 0.739": ((-0.45 * C, (-0.6 + 1.2 * 0.739) * C), 1, -1),
}


@pytest.mark.parametrize("where", list(BETWEEN_THE_BOUNDARIES))
def test_a_start_between_the_grids_basin_boundaries_lands_where_the_requested_grid_does(
    where: str,
) -> None:
    # The coarse phase alone would land on the other node: its trajectory passed the
    # saddle's stable manifold too near, so the requested grid settles from the start.
    (e_t, e_b), coarse_side, own_side = BETWEEN_THE_BOUNDARIES[where]
    case = Case().replace({"numerics.initial_e_top": e_t, "numerics.initial_e_bottom": e_b})
    seed = coarse_orbit(case, (e_t, e_b, 0.0, 0.0))
    assert isinstance(seed, CoarseOrbit)
    assert np.sign(seed.state[0]) == coarse_side
    assert seed.separatrix < SEPARATRIX_MARGIN * C  # achieved 5e-4 C and 3e-3 C
    seq, own = quiet(case, "auto"), quiet(case, "off")
    assert own.start_state is not None and np.sign(own.start_state[0]) == own_side
    assert_same_settled_state(seq, own, sensitivity=5.0)
    assert seq.start_state == own.start_state  # the same path: the unsequenced one


def test_a_contact_case_sequenced_settles_on_its_own_state() -> None:
    # The 1 mPa·s oil in asperity contact (tests/test_contact.py, 24×8: sequenced by its
    # crank steps, the coarse phase at 24×8 with 90). Achieved: starts 2.3e-6 C apart, 4
    # cycles against 39.
    case = Case().replace({"numerics.n_theta": 24, "numerics.n_z": 8, "oil.viscosity": 1e-3})
    assert not_sequenced_because(case) is None
    seq, own = quiet(case, "auto"), quiet(case, "off")
    assert own.summary.contact_ranges and seq.summary.contact_ranges
    assert_same_settled_state(seq, own, sensitivity=5.0)
    assert seq.summary.peak_contact_force == pytest.approx(own.summary.peak_contact_force, rel=1e-2)
    assert seq.cycles < own.cycles
    assert one_more_cycle_repeats(seq) < TOL


def test_where_the_coarse_state_leads_nowhere_the_requested_grid_settles_from_the_start(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # A coarse "state" at the wall's edge: the requested grid's cycle from it fails or
    # settles elsewhere, so the result is the unsequenced one, bit for bit, its cycles
    # counted with the ones the try spent (and within numerics.max_cycles).
    case = Case().replace({"numerics.n_theta": 24, "numerics.n_z": 8, "numerics.max_cycles": 30})

    def far(case: Case, start: object, levels: object = None) -> CoarseOrbit:
        return CoarseOrbit(state=(0.97 * C, -0.97 * C, 0.0, 0.0), cycles=(1,), levels=(COARSE,))

    own = quiet(case, "off")
    monkeypatch.setattr(outcome_module, "coarse_orbit", far)
    seq = quiet(case, "auto")
    assert seq.start_state == own.start_state
    assert np.array_equal(seq.e_top, own.e_top)
    assert seq.summary.friction_power == own.summary.friction_power
    assert own.cycles < seq.cycles <= case.numerics.max_cycles


def test_what_is_not_sequenced() -> None:
    base = Case()
    assert not_sequenced_because(base) is None
    assert ladder(base) == [COARSE, (48, 16, 360)]
    assert "jfo" in str(not_sequenced_because(base.replace({"numerics.cavitation": "jfo"})))
    assert "plain" in str(not_sequenced_because(base.replace({"numerics.settle": "plain"})))
    assert "max_cycles" in str(not_sequenced_because(base.replace({"numerics.max_cycles": 5})))
    fd = base.replace({"numerics.jacobian": "differences"})
    assert "tangent" in str(not_sequenced_because(fd))
    tiny = base.replace(
        {"numerics.n_theta": 24, "numerics.n_z": 8, "numerics.steps_per_cycle": 180}
    )
    assert "dearer" in str(not_sequenced_because(tiny))
    # A coarser case than COARSE in some direction is coarsened no further there.
    coarse_z = base.replace({"numerics.n_z": 6})
    assert ladder(coarse_z)[0] == (24, 6, 90)


def test_an_unknown_sequencing_is_a_case_error() -> None:
    with pytest.raises(CaseError, match="sequencing"):
        settle_case(Case(), sequencing="sometimes")  # type: ignore[arg-type]
