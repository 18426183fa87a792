"""The oil supply at the band's ends (``oil.supply``) and the oil film on the bore
(docs/theory.md, "The oil supply from the bore")."""

from __future__ import annotations

import re

import numpy as np
import pytest

from pistondyn import Case, CaseError

JFO = {"numerics.cavitation": "jfo", "numerics.n_theta": 24, "numerics.n_z": 8}


@pytest.mark.parametrize(
    ("changes", "field", "rule"),
    [
        # A fraction means something only when the supply is the fractions.
        ({"oil.crown_fraction": 0.9}, "oil.crown_fraction", "needs oil.supply = 'fractions'"),
        (
            {"oil.skirt_fraction": 0.5, "oil.supply": "bore_film"},
            "oil.skirt_fraction",
            "needs oil.supply = 'fractions' (it is 'bore_film')",
        ),
        ({"oil.crankcase_supply": 0.5}, "oil.crankcase_supply", "needs oil.supply = 'bore_film'"),
        (
            {"oil.crankcase_supply": 1.5, "oil.supply": "bore_film"},
            "oil.crankcase_supply",
            "[0.0, 1.0]",
        ),
        ({"oil.supply": "splash"}, "oil.supply", "one of"),
        ({"oil.bore_start_film": 1e-6}, "oil.bore_start_film", "needs oil.supply = 'bore_film'"),
        (
            {"oil.bore_start_film": -1e-6, "oil.supply": "bore_film"},
            "oil.bore_start_film",
            ">= 0",
        ),
    ],
)
def test_bad_supply_fields_name_field_value_and_rule(
    changes: dict[str, object], field: str, rule: str
) -> None:
    with pytest.raises(CaseError) as info:
        Case().replace({**JFO, **changes})
    assert info.value.field == field and rule in info.value.rule
    assert str(info.value).startswith(f"{field} = ")


def test_the_bore_film_needs_the_mass_conserving_film() -> None:
    with pytest.raises(
        CaseError, match=re.escape("numerics.cavitation = 'jfo' (it is 'gumbel')")
    ) as info:
        Case().replace({"oil.supply": "bore_film"})
    assert info.value.field == "oil.supply" and info.value.value == "bore_film"


def test_the_supplies_that_are_allowed() -> None:
    assert Case().oil.supply == "flooded" and Case().oil.crankcase_supply == 1.0
    c = Case().replace({**JFO, "oil.supply": "fractions", "oil.crown_fraction": 0.9})
    assert c.oil.crown_fraction == 0.9
    c = Case().replace({**JFO, "oil.supply": "bore_film", "oil.crankcase_supply": 0.2})
    assert c.oil.crankcase_supply == 0.2


def _bore_case(**changes: object) -> Case:
    return Case().replace(
        {**JFO, "oil.supply": "bore_film", "numerics.steps_per_cycle": 180, **changes}
    )


def test_a_cycle_balances_the_oil_with_the_bore_the_cylinder_and_the_crankcase() -> None:
    # Over each cycle: supplied by the crankcase − carried into the cylinder = change of
    # the oil on the bore + change of the oil in the gap (conservation; independent of the
    # film solve). Two cycles from the centre, the second from the first's fast fields.
    from pistondyn.cycle_map import CaseMap

    cmap = CaseMap(_bore_case())
    c1 = cmap((0.0, 0.0, 0.0, 0.0))
    c2 = cmap(c1.end, (c1, "end"))
    dt = cmap.dt
    for cyc, bore0, gap0 in ((c2, c1.series["bore_oil"][-1], c1.series["oil_volume"][-1]),):
        s = cyc.series
        supplied = float(np.sum(s["crankcase_oil_flow"])) * dt
        carried = float(np.sum(s["cylinder_oil_flow"])) * dt
        stored = (s["bore_oil"][-1] - bore0) + (s["oil_volume"][-1] - gap0)
        scale = float(np.max(np.abs(s["leakage"]))) * dt * cmap.steps
        # Achieved ~1e-15 of the cycle's leakage volume; round-off margin.
        assert abs(supplied - carried - stored) < 1e-11 * scale
    # The supply recorded: fractions in [0, 1], the crankcase's while the skirt protrudes.
    s = c2.series
    assert np.all((s["supply_crown"] >= 0) & (s["supply_crown"] <= 1))
    out = cmap.drive.band_end < cmap.case.piston.length
    assert np.all(s["supply_lower"][out] == 1.0)
    assert c2.start_bore is not None and c2.end_bore is not None


def test_the_film_on_the_bore_never_goes_negative_under_the_cylinders_pressure() -> None:
    # The default compressor's cylinder pressure drives oil in across the crown; the gap
    # may take in only the oil on the bore (the kernel's cap), so the film on the bore and
    # the ridges stay >= 0 (crates/reynolds/tests/bore_film.rs shows the film going negative
    # without the cap), and nothing comes out of the cylinder.
    from pistondyn.cycle_map import CaseMap

    cmap = CaseMap(_bore_case())
    c1 = cmap((0.0, 0.0, 0.0, 0.0))
    c2 = cmap(c1.end, (c1, "end"))
    clearance = cmap.case.piston.clearance
    for cyc in (c1, c2):
        assert cyc.end_bore is not None
        film, ridge = cyc.end_bore
        # Round-off margin on films of order C.
        assert float(np.min(film)) >= -1e-12 * clearance
        assert float(np.min(ridge)) >= -1e-12 * clearance * cmap.case.piston.length**2
        assert float(np.min(cyc.series["cylinder_oil_flow"])) >= 0.0


def test_a_wetted_start_puts_the_film_on_the_bore_the_skirt_does_not_cover() -> None:
    # oil.bore_start_film on every cell of the bore but those the skirt covers at TDC,
    # [0, L]; a dry bore by default.
    from pistondyn.cycle_map import CaseMap

    dry = CaseMap(_bore_case()).bore()
    assert dry is not None and not np.any(dry[0])
    f0 = 1.5e-6
    cmap = CaseMap(_bore_case(**{"oil.bore_start_film": f0}))
    got = cmap.bore()
    assert got is not None
    film = got[0]
    case = cmap.case
    dx = case.bore.length / film.shape[1]
    x = (np.arange(film.shape[1]) + 1.0) * dx  # each cell's lower edge
    covered = x - dx < case.piston.length
    assert np.all(film[:, covered] == 0.0) and np.all(film[:, ~covered] == f0)
    assert np.any(~covered)


def test_an_unbalanced_bore_film_cycle_is_not_blamed_on_the_cavitation_model() -> None:
    # With the supply from the bore the gap's store changes until the oil on the bore has
    # settled: the doubt says so, and only there blames nothing on the model.
    from pistondyn.result import plausibility

    (bore,) = plausibility(3e-6, 0.1, oil_inflow=1e-9, oil_leakage=3e-9, bore_film=True)
    assert "has not settled" in bore and "loses or creates" not in bore
    (film,) = plausibility(3e-6, 0.1, oil_inflow=1e-9, oil_leakage=3e-9)
    assert "loses or creates oil" in film
