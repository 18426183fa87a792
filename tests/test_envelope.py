"""The operating envelope (issue 19, item 5, the map): each point is the case at the
refrigerant's saturation pressures, run as one sweep; the figure shows every point."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pistondyn import Case, CaseError, simulate
from pistondyn.envelope import envelope_figure, rating_map
from pistondyn.refrigerant import saturation_pressure

TINY = {
    "numerics.n_theta": 12,
    "numerics.n_z": 4,
    "numerics.steps_per_cycle": 72,
    "numerics.max_cycles": 60,
}
LBP = {"operating.refrigerant": "R134a", "operating.rating_point": "ashrae_lbp"}


def test_each_point_is_the_case_at_its_saturation_pressures(tmp_path: Path) -> None:
    case = Case().replace({**LBP, **TINY})
    frame = rating_map(case, [-30.0, -10.0], [-20.0, 45.0], jobs=1)
    # (−10, −20) is not run: the condensing temperature must be above the evaporating.
    points = list(zip(frame["operating.evaporating_temperature"],
                      frame["operating.condensing_temperature"], strict=True))  # fmt: skip
    assert points == [(-30.0, -20.0), (-30.0, 45.0), (-10.0, 45.0)]
    for (e, c), ps, pd, power in zip(
        points,
        frame["suction_pressure_Pa"],
        frame["discharge_pressure_Pa"],
        frame["friction_power_W"],
        strict=True,
    ):
        assert ps == saturation_pressure("R134a", e)
        assert pd == saturation_pressure("R134a", c)
        direct = Case().replace(
            {
                **TINY,
                "operating.refrigerant": "R134a",
                "operating.evaporating_temperature": e,
                "operating.condensing_temperature": c,
                "operating.suction_temperature": 32.2,  # the LBP return gas, kept
            }
        )
        assert power == simulate(direct).summary.friction_power
    fig = envelope_figure(frame, "R134a")
    fig.savefig(tmp_path / "envelope.png")
    assert (tmp_path / "envelope.png").stat().st_size > 10_000
    # Every point run is a cell: 3 of the 4 cells are coloured.
    cells = fig.axes[0].collections[0].get_array()
    assert cells is not None and np.ma.count(cells) == 3


def test_bad_envelopes() -> None:
    with pytest.raises(CaseError) as info:
        rating_map(Case(), [-20.0], [40.0])
    assert info.value.field == "operating.refrigerant"
    with pytest.raises(CaseError) as info:
        rating_map(Case().replace(LBP), [10.0], [0.0])
    assert info.value.field == "condensing"
    with pytest.raises(CaseError) as info:
        rating_map(Case().replace(LBP), "cold", [0.0])  # type: ignore[arg-type]
    assert info.value.field == "evaporating"
    with pytest.raises(CaseError) as info:
        rating_map(Case().replace(LBP), [-200.0], [40.0])
    assert info.value.field == "operating.evaporating_temperature"
