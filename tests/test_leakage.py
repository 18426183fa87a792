"""Oil leakage: the flows in the frames of the band's ends (docs/theory.md, "Leakage").

Over a cycle the oil that enters the band at the crown leaves it at the band's lower end,
for any wrist-pin offset; the leakage converges as the crank step halves; and a concentric
full film leaks what the closed-form Couette + Poiseuille flow of the same pressure curve
says.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pistondyn import Case, simulate
from pistondyn.kinematics import Drive
from pistondyn.simulate import CaseMap, StepperCycle

OFFSETS = [-5e-3, -1e-3, 0.0, 1e-3, 5e-3]
COARSE = {"numerics.n_theta": 24, "numerics.n_z": 8}


def written_out_flows(
    case: Case, d: Drive, dt: float, flow_top: np.ndarray, flow_bottom: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``(leakage, inflow)`` per step from the bore-frame flows, written out here apart from
    the kernel: the crown moves with the piston, the band's lower end at ``U + dz1/dt``, the
    gap's cross-section is ``2πR (C + δ(z))``, and over step ``k`` the exact displacements
    ``Δs_k = s(φ_k) − s(φ_{k−1})``, ``Δz1_k`` sweep the ends' oil (the sample before the
    first is the last: the same crank position)."""
    p = case.piston
    ring = 2.0 * math.pi * p.radius
    s, z1 = d.motion.displacement, d.band_end
    area_crown = ring * (p.clearance + float(case.deviation(0.0)))
    area_end = ring * (p.clearance + np.asarray(case.deviation(z1)))
    ds = s - np.roll(s, 1)
    dz1 = z1 - np.roll(z1, 1)
    return flow_bottom - area_end * (ds + dz1) / dt, flow_top - area_crown * ds / dt


def one_cycle_from_the_centre(case: Case) -> tuple[CaseMap, StepperCycle, np.ndarray, np.ndarray]:
    cmap = CaseMap(case)
    # The kernel sweeps the ends' oil with the displacements since the step before; a new
    # stepper's first step has none, so one cycle runs first.
    cmap((0.0, 0.0, 0.0, 0.0))
    cycle = cmap((0.0, 0.0, 0.0, 0.0))
    s = cycle.series
    return cmap, cycle, np.asarray(s["leakage"]), np.asarray(s["inflow"])


@pytest.mark.parametrize("cavitation", ["none", "gumbel", "reynolds"])
def test_the_kernels_end_flows_are_the_written_out_conversion_with_a_barrel(
    cavitation: str,
) -> None:
    # A 2 µm barrel: the cross-section at the band's lower end changes by half while the
    # skirt protrudes, where a conversion with the speed at the step's end instead of the
    # displacement over it was off by 63 % in the cycle's leakage (docs/architecture.md).
    case = Case().replace(
        {**COARSE, "numerics.cavitation": cavitation, "skirt.barrel_height": 2e-6}
    )
    cmap, cycle, leakage, inflow = one_cycle_from_the_centre(case)
    s = cycle.series
    ref_leak, ref_in = written_out_flows(case, cmap.drive, cmap.dt, s["flow_top"], s["flow_bottom"])
    # Per step, to the round-off of subtracting the swept flow from the bore-frame flow
    # (both of the size of the largest bore-frame flow; 1e-12 of it leaves a margin of
    # ~1000 over double precision's for the few operations in each).
    scale = float(np.max(np.abs(s["flow_bottom"])))
    assert np.max(np.abs(leakage - ref_leak)) < 1e-12 * scale
    assert np.max(np.abs(inflow - ref_in)) < 1e-12 * scale


@pytest.mark.parametrize("offset", OFFSETS)
def test_full_film_inflow_equals_leakage_with_a_pin_offset(offset: float) -> None:
    # The full film has no settled state (it drifts into the wall over ~50 cycles), but the
    # band's volume 2πRC·z1 depends on the crank angle only, so over any one cycle what
    # enters must leave: one plain cycle from the centre is the test.
    case = Case().replace({**COARSE, "numerics.cavitation": "none", "crank.pin_offset": offset})
    _, cycle, leakage, inflow = one_cycle_from_the_centre(case)
    q_in, q_out = float(np.mean(inflow)), float(np.mean(leakage))
    assert q_out > 0
    # The frames' terms sum to zero over the cycle exactly: inflow and leakage differ by
    # the film's own flow balance (relative to the bore) and nothing else.
    balance = float(np.mean(cycle.series["flow_top"] - cycle.series["flow_bottom"]))
    assert q_in - q_out == pytest.approx(balance, abs=1e-12 * q_out)
    # Achieved at 24×8: ≤ 4.7e-4 (at ±5 mm), ≤ 4e-5 within ±1 mm; tolerance 2× the worst.
    # Before the fix (the frame's velocity masked by "skirt in the bore") +1 mm gave a
    # leakage of −55 % of the inflow.
    assert q_out == pytest.approx(q_in, rel=1e-3)


@pytest.fixture(scope="module")
def settled_with_offsets() -> dict[float, object]:
    # μ = 15 mPa·s (a Table 2 row): the piston settles at every offset up to ±5 mm
    # (at 5 mPa·s it reaches the wall at −5 mm).
    base = Case().replace({"oil.viscosity": 15e-3})
    return {d: simulate(base.replace({"crank.pin_offset": d})) for d in OFFSETS}


@pytest.mark.parametrize("offset", OFFSETS)
def test_gumbel_inflow_equals_leakage_over_the_settled_cycle(
    settled_with_offsets: dict[float, object], offset: float
) -> None:
    r = settled_with_offsets[offset]
    assert r.converged  # type: ignore[attr-defined]
    q_in = float(np.mean(r.inflow))  # type: ignore[attr-defined]
    q_out = r.summary.oil_leakage  # type: ignore[attr-defined]
    assert q_out > 0
    # Gumbel's flows are those of the linear (mass-conserving) field; what remains is the
    # discrete flow balance of a very eccentric film (ε up to 0.78 at ±5 mm), which halves
    # and halves again with the grid (10 %, 2.9 %, 0.8 % at 24×8, 48×16, 96×32 for +5 mm).
    # Achieved at 48×16: ≤ 3.1e-3 within ±1 mm, 1.7e-2 / 2.8e-2 at −5 / +5 mm; tolerances
    # 1.6× and 1.4× those.
    rel = 5e-3 if abs(offset) <= 1e-3 else 4e-2
    assert q_out == pytest.approx(q_in, rel=rel)


def test_leakage_converges_as_the_crank_step_halves() -> None:
    # The case: +1 mm offset, 24×8. Before the fix the leakage moved with the step
    # (−2.15, +1.99, +4.06 cm³/h at 360/720/1440 steps, against an inflow of 3.93).
    case = Case().replace({**COARSE, "crank.pin_offset": 1e-3})
    leak = []
    for steps in (360, 720, 1440):
        r = simulate(case.replace({"numerics.steps_per_cycle": steps}))
        assert r.converged
        leak.append(r.summary.oil_leakage)
        # The film's balance at this grid and eccentricity (ε ≈ 0.78) is 1.7 %.
        assert r.summary.oil_leakage == pytest.approx(float(np.mean(r.inflow)), rel=0.025)
    d1, d2 = abs(leak[1] - leak[0]), abs(leak[2] - leak[1])
    assert d2 < 0.6 * d1  # first order or better (achieved: 0.49)
    assert d2 < 1e-3 * leak[2]  # achieved 8.4e-4


def test_concentric_full_film_leaks_the_closed_form_couette_poiseuille_flow() -> None:
    # Independent oracle: a concentric parallel film of length z1 carries, relative to the
    # bore, πRCU + πRC³Δp/(6μ z1) (Couette + Poiseuille; docs/validation.md, parallel
    # piston) through every cross-section. Relative to the band's end, over a cycle from
    # TDC to TDC, the Couette part and the frame's motion cancel (the band's volume
    # 2πRC·z1 returns to its start), leaving the Poiseuille flow of the pressure curve.
    case = Case().replace({"numerics.cavitation": "none"})
    cmap, cycle, leakage, inflow = one_cycle_from_the_centre(case)
    p, d = case.piston, cmap.drive
    ecc = np.max(np.abs(np.r_[cycle.series["e_top"], cycle.series["e_bottom"]])) / p.clearance
    assert ecc < 0.02  # concentric: the (1 + 1.5 ε²) correction is below 1e-3
    dp = d.cylinder_pressure - case.suction_pressure
    couette = math.pi * p.radius * p.clearance * d.motion.velocity
    poiseuille = math.pi * p.radius * p.clearance**3 * dp / (6 * case.oil.viscosity * d.band_end)
    # The kernel's end flows (relative to the bore) at every step, both ends: achieved
    # 8.7e-7 of the largest flow (the squeeze of the small lateral motion); tolerance 3e-6.
    for end in ("flow_top", "flow_bottom"):
        flow = cycle.series[end]
        error = float(np.max(np.abs(flow - (couette + poiseuille))))
        assert error < 3e-6 * float(np.max(np.abs(flow))), end
    # The cycle means in the ends' frames against the Poiseuille mean alone: achieved
    # 5.3e-5 (leakage) and 5.2e-5 (inflow), the O(ε²) of the small lateral motion;
    # tolerance 1e-4 (1.9×).
    mean_poiseuille = float(np.mean(poiseuille))
    assert float(np.mean(leakage)) == pytest.approx(mean_poiseuille, rel=1e-4)
    assert float(np.mean(inflow)) == pytest.approx(mean_poiseuille, rel=1e-4)
