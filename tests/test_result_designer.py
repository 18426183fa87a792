"""Results in the designer's terms (issue 19, item 5, in part): the cycle's indicated power
from the p–V loop against the ideal compressor's closed form, and the friction's share."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from pistondyn import Case, simulate
from pistondyn.kinematics import drive
from pistondyn.result import indicated_power

COARSE = {"numerics.n_theta": 24, "numerics.n_z": 8}


def ideal_indicated_power(case: Case) -> float:
    """The ideal valve cycle with polytropic compression and re-expansion (one exponent):
    ``f n/(n−1) p_s (V_BDC − V_4) ((p_d/p_s)^((n−1)/n) − 1)``, ``V_4 = V_c (p_d/p_s)^(1/n)``
    the volume where re-expansion reaches the suction pressure."""
    n, ps, pd = case.polytropic_exponent, case.suction_pressure, case.discharge_pressure
    area = math.pi * case.piston.radius**2
    v_c = area * case.operating.clearance_volume_ratio * case.crank.stroke
    v_bdc = v_c + area * case.crank.stroke
    v_4 = v_c * (pd / ps) ** (1.0 / n)
    work = n / (n - 1.0) * ps * (v_bdc - v_4) * ((pd / ps) ** ((n - 1.0) / n) - 1.0)
    return float(work * case.operating.speed)


@pytest.mark.parametrize(
    "changes",
    [{}, {"operating.refrigerant": "R134a", "operating.rating_point": "ashrae_lbp"}],
)
def test_indicated_power_is_the_ideal_cycles(changes: dict[str, object]) -> None:
    case = Case().replace({**COARSE, **changes})
    s = simulate(case).summary
    # The trapezoid rule over 360 steps across the valves' kinks: 3.6e-5 measured (the
    # baseline: 89.35 W against 89.35 W); 1e-4 allowed.
    assert s.indicated_power == pytest.approx(ideal_indicated_power(case), rel=1e-4)
    assert 80.0 < s.indicated_power < 100.0
    assert s.friction_share == pytest.approx(s.friction_power / s.indicated_power, rel=1e-15)


def test_a_constant_pressure_does_no_work() -> None:
    case = Case()
    phi = np.arange(1, 361) * 2 * math.pi / 360
    d = drive(case, phi)
    flat = SimpleNamespace(
        case=case, displacement=d.motion.displacement, cylinder_pressure=np.full(360, 3e5)
    )
    assert abs(indicated_power(flat)) < 1e-12 * 3e5 * 1e-5 * case.operating.speed  # type: ignore[arg-type]
    loop = SimpleNamespace(
        case=case, displacement=d.motion.displacement, cylinder_pressure=d.cylinder_pressure
    )
    assert indicated_power(loop) == pytest.approx(ideal_indicated_power(case), rel=1e-4)  # type: ignore[arg-type]
